#!/bin/sh
# test/batch.sh -- issue 16: the maps made, lit and compacted in batches
# (mem.h).  Batching must not change a pixel: rings_s1 and balls_s1 of
# bench/scenes/spd at 200x200, and every scene of scenes/ at its own size,
# rendered in one batch and in batches of one map (ZBEM_BATCH, the
# hidden knob that forces the maps a batch) are bit-identical; and it
# must lower the peak: rings_s1 in the memory plan's batches and
# balls_s1 in forced ones peak below their one batch (--stats, a count
# of bytes, not a timing), rings_s1 within 8 MB, and --stats says the
# batches.  Run from the top directory after make zbem.
. test/tlib.sh
tmpdir batch
Z=./zbem
D=bench/scenes/spd
peak() { sed -n 's/.*memory: peak \([0-9]*\) bytes.*/\1/p' "$1"; }
# render NAME SCENE BATCH [OPTIONS]: $T/NAME.pcx and $T/NAME.stats
render() {
  rn=$1 rs=$2 rb=$3; shift 3
  ZBEM_BATCH=$rb "$Z" --stats "$@" -o "$T/$rn.pcx" "$rs" > "$T/$rn.stats" 2>&1
}
for s in rings_s1 balls_s1; do
  render "$s-one" "$D/$s.nff" 1000000 -s 200x200 || fail "$s: one batch" "exit $?"
  render "$s-plan" "$D/$s.nff" "" -s 200x200 || fail "$s: the plan's batches" "exit $?"
  render "$s-each" "$D/$s.nff" 1 -s 200x200 || fail "$s: a map a batch" "exit $?"
  for v in plan each; do
    case $v in plan) w="the plan's batches" ;; *) w="a map a batch" ;; esac
    if cmp -s "$T/$s-one.pcx" "$T/$s-$v.pcx"; then
      ok "$s: the image of $w is one batch's, bit for bit"
    else
      fail "$s: $w = one batch" "the images differ"
    fi
  done
  if grep -q "light passes: the maps in 1 batch, all whole" "$T/$s-one.stats" &&
     grep -q "light passes: the maps in [0-9]* batches of up to 1 (forced" "$T/$s-each.stats"; then
    ok "$s: --stats says the batches"
  else
    fail "$s: --stats says the batches" "$(grep 'light passes' "$T/$s-one.stats" "$T/$s-each.stats")"
  fi
done
# the peak: rings_s1's plan batches it, within 8 MB; balls_s1's keeps one
# batch (it fits), forced to a map a batch it peaks lower
p1=$(peak "$T/rings_s1-one.stats"); pp=$(peak "$T/rings_s1-plan.stats")
if [ -n "$p1" ] && [ -n "$pp" ] && [ "$pp" -lt "$p1" ] && [ "$pp" -le 8388608 ] &&
   grep -q "light passes: the maps in [0-9]* batches of up to [0-9]* (the memory plan" "$T/rings_s1-plan.stats"; then
  ok "rings_s1: the plan's batches peak at $pp bytes (one batch $p1), within 8 MB"
else
  fail "rings_s1: the plan's batches peak lower, within 8 MB" "one $p1, plan $pp"
fi
p1=$(peak "$T/balls_s1-one.stats"); pe=$(peak "$T/balls_s1-each.stats")
if [ -n "$p1" ] && [ -n "$pe" ] && [ "$pe" -lt "$p1" ] &&
   cmp -s "$T/balls_s1-one.pcx" "$T/balls_s1-plan.pcx" &&
   grep -q "light passes: the maps in 1 batch" "$T/balls_s1-plan.stats"; then
  ok "balls_s1: one batch as planned; a map a batch peaks at $pe bytes (one batch $p1)"
else
  fail "balls_s1: a map a batch peaks lower" "one $p1, each $pe"
fi
# the scenes of scenes/ (their maps fit: one batch) forced to a map a batch
for s in scenes/*.nff; do
  n=$(basename "$s" .nff)
  render "$n-one" "$s" "" && render "$n-each" "$s" 1 || { fail "$n" "exit $?"; continue; }
  if cmp -s "$T/$n-one.pcx" "$T/$n-each.pcx" &&
     ! grep -q "light passes: the maps in [0-9]* batches" "$T/$n-one.stats"; then
    ok "$n: one batch as planned, and a map a batch is bit-identical"
  else
    fail "$n: one batch, bit-identical to a map a batch" "$(grep 'light passes' "$T/$n-one.stats")"
  fi
done
finish batch
