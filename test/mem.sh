#!/bin/sh
# test/mem.sh -- issue 16 items 2-3: memory by need at 200x200 under the
# default budget (16 MiB).  The peak --stats reports is a count of bytes
# allocated, deterministic (not a timing): balls_s1, gears_s1, jacks_s1
# and tetra_s2 of bench/scenes/spd must stay within 8 MB (8388608), and
# rings_s1 must be planned to fit before its first attempt: no "reduced
# ... times to fit" (a retry), and the plan's line says what was chosen;
# within 8 MB too (its maps in batches, mem.h; test/batch.sh).
# Also: after the light pass the maps keep only a part of their entries
# (mem_compact), said by --stats.  Run from the top directory after make
# zbem.
. test/tlib.sh
tmpdir mem
Z=./zbem
D=bench/scenes/spd
peak() { printf '%s\n' "$1" | sed -n 's/.*memory: peak \([0-9]*\) bytes.*/\1/p'; }
# has RE: the last render's output ($out) has a line matching RE
has() { printf '%s\n' "$out" | grep -q "$1"; }
for s in balls_s1 gears_s1 jacks_s1 tetra_s2; do
  out=$("$Z" -s 200x200 --stats -o "$T/$s.pcx" "$D/$s.nff" 2>&1); rc=$?
  p=$(peak "$out")
  if [ $rc -eq 0 ] && [ -n "$p" ] && [ "$p" -le 8388608 ] &&
     ! has "reduced [0-9]* times"; then
    ok "$s at 200x200: peak $p bytes, within 8 MB, no retry"
  else
    fail "$s at 200x200: peak within 8 MB, no retry" "rc $rc, peak '$p'"
  fi
done
out=$("$Z" -s 200x200 --stats -o "$T/r.pcx" "$D/rings_s1.nff" 2>&1); rc=$?
p=$(peak "$out")
if [ $rc -eq 0 ] && [ -n "$p" ] && [ "$p" -le 8388608 ] &&
   ! has "reduced [0-9]* times" &&
   has "estimated before the first attempt: .* texels a face.*chosen to fit" &&
   has "warning: .*rings_s1.nff does not fit .*environment maps of"; then
  ok "rings_s1 at 200x200: planned before the first attempt, no retry, within 8 MB (peak $p)"
else
  fail "rings_s1: planned, no retry, within 8 MB" "rc $rc, peak '$p': $(printf '%s\n' "$out" | grep -E 'memory:' | head -n 3)"
fi
kept=$(printf '%s\n' "$out" | sed -n 's/.*after the light pass: \([0-9]*\) of the maps. \([0-9]*\) entries kept.*/\1 \2/p')
set -- $kept
if [ -n "$2" ] && [ "$1" -lt "$2" ]; then
  ok "rings_s1: $1 of $2 entries kept after the light pass"
else
  fail "rings_s1: entries dropped after the light pass" "'$kept'"
fi
# the plan halves what holds more: -q preset=best (shadow 1024, maps 256)
# in the default 16 MB keeps cap's maps of 256 and halves the shadow
# buffers (before: maps 256 -> 32 by the ladder, shadow 1024 -> 512 too:
# caustic error 3.5% -> 32%); flat (no curved map) plans its shadow
# buffers, no retry
for s in cap flat; do
  out=$("$Z" -s 200x200 --stats -q preset=best -o "$T/b.pcx" "scenes/$s.nff" 2>&1); rc=$?
  if [ $rc -eq 0 ] && ! has "reduced [0-9]* times" &&
     ! has "warning: .*environment maps of" &&
     has "estimated before the first attempt: .*texels a face.*shadow buffers of 512 (not 1024).*chosen to fit" &&
     has "warning: .*shadow buffers of 512 (not as asked)"; then
    ok "$s preset=best in 16 MB: shadow buffers halved by the plan, maps kept, no retry"
  else
    fail "$s preset=best in 16 MB: shadow halved, maps kept" "rc $rc: $(printf '%s\n' "$out" | grep -E 'memory:|warning' | head -n 3)"
  fi
done
# cup's plan halves the shadow, then its maps (256 -> 128) in 16 MB
out=$("$Z" -s 200x200 --stats -q preset=best -o "$T/c.pcx" scenes/cup.nff 2>&1); rc=$?
if [ $rc -eq 0 ] && has "warning: .*environment maps of 128 texels a face (not 256), shadow buffers of 512 (not as asked)"; then
  ok "cup preset=best in 16 MB: maps 128, shadow 512"
else
  fail "cup preset=best in 16 MB: maps 128, shadow 512" "rc $rc: $(printf '%s\n' "$out" | grep -E 'memory:|warning' | head -n 3)"
fi
# the ladder never goes finer than the attempt that did not fit: in
# 10 MB cup's plan (maps 128, shadow 512) is short, and the retry halves
# the maps with the shadow kept at 512 (the ladder's own level 3 is maps
# 64 with shadow 1024)
out=$("$Z" -s 200x200 --stats --mem 10000000 -q preset=best -o "$T/c.pcx" scenes/cup.nff 2>&1); rc=$?
if [ $rc -eq 0 ] && has "reduced [0-9]* times" &&
   has "warning: .*environment maps of 64 texels a face (not 256), shadow buffers of 512 (not as asked)"; then
  ok "cup preset=best in 10 MB: retried, maps 64, shadow kept at the plan's 512"
else
  fail "cup preset=best in 10 MB: retry keeps the plan's shadow" "rc $rc: $(printf '%s\n' "$out" | grep -E 'memory:|warning' | head -n 4)"
fi
# at most MEM_BATCH_MAX (8) batches: each makes every shadow buffer again
# (before: rings_s1_tess2 11 in 16 MB; the i386 build made balls_s3 809)
for m in 16M 12M; do
  out=$("$Z" -s 200x200 --stats --mem $m -o "$T/t.pcx" "$D/rings_s1_tess2.nff" 2>&1); rc=$?
  nb=$(printf '%s\n' "$out" | sed -n 's/.*the maps in \([0-9]*\) batch.*/\1/p')
  if [ $rc -eq 0 ] && [ -n "$nb" ] && [ "$nb" -le 8 ]; then
    ok "rings_s1_tess2 in $m: $nb batches, at most 8"
  else
    fail "rings_s1_tess2 in $m: at most 8 batches" "rc $rc, batches '$nb'"
  fi
done
finish mem
