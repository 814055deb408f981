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
for s in balls_s1 gears_s1 jacks_s1 tetra_s2; do
  out=$("$Z" -s 200x200 --stats -o "$T/$s.pcx" "$D/$s.nff" 2>&1); rc=$?
  p=$(peak "$out")
  if [ $rc -eq 0 ] && [ -n "$p" ] && [ "$p" -le 8388608 ] &&
     ! printf '%s\n' "$out" | grep -q "reduced [0-9]* times"; then
    ok "$s at 200x200: peak $p bytes, within 8 MB, no retry"
  else
    fail "$s at 200x200: peak within 8 MB, no retry" "rc $rc, peak '$p'"
  fi
done
out=$("$Z" -s 200x200 --stats -o "$T/r.pcx" "$D/rings_s1.nff" 2>&1); rc=$?
p=$(peak "$out")
if [ $rc -eq 0 ] && [ -n "$p" ] && [ "$p" -le 8388608 ] &&
   ! printf '%s\n' "$out" | grep -q "reduced [0-9]* times" &&
   printf '%s\n' "$out" | grep -q "estimated before the first attempt: .* texels a face.*chosen to fit" &&
   printf '%s\n' "$out" | grep -q "warning: .*rings_s1.nff does not fit .*environment maps of"; then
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
finish mem
