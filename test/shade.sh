#!/bin/sh
# test/shade.sh -- the shading blocks (src/shade.c) keep every shadow edge:
# test/shd/grate.nff, thin bars whose shadows (one to four pixels wide)
# cross the 4x4 blocks and fall between their corners, rendered with
# shade=fast (the default) and shade=exact (every pixel exact).  Against
# exact, fast may differ only by its interpolation of smooth light:
# relative L1 <= 5e-4 and no pixel channel off by more than 0.01 (measured
# 2026-12-18: 6.0e-5 and 2.4e-4; blocks proven by their corners alone,
# the criterion the first prototype used, lose bits of the thin shadows:
# 134 pixels lit that are in shadow, max 0.38, rel. L1 3.5e-3).  And fast
# must interpolate somewhere (images not bit-identical), or this test
# could not fail.  Also: the knob's words and a bad value.  Run from the
# top directory.
B=${B:-build}
. test/tlib.sh
tmpdir shade
S=test/shd/grate.nff
lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 <= b + 0) }'; }
for m in fast exact; do
  ./zbem --quiet -s 200x200 -q shade=$m -o "$T/$m.pcx" --raw "$T/$m.pfm" "$S" ||
    { fail "zbem -q shade=$m renders $S" "exit $?"; finish shade; }
done
./zbem --quiet -s 200x200 -o "$T/def.pcx" --raw "$T/def.pfm" "$S" ||
  { fail "zbem renders $S" "exit $?"; finish shade; }
if cmp -s "$T/def.pfm" "$T/fast.pfm"; then ok "shade=fast is the default"
else fail "shade=fast is the default" "the default render differs from shade=fast"; fi
c=$("$B/pfmtool" cmp "$T/fast.pfm" "$T/exact.pfm")
l=$(field "$c" rel_l1); mx=$(field "$c" max_abs)
where=$("$B/pfmtool" argmax "$T/fast.pfm" "$T/exact.pfm")
if cmp -s "$T/fast.pfm" "$T/exact.pfm"; then
  fail "grate: shade=fast interpolates some blocks" "bit-identical to shade=exact"
else ok "grate: shade=fast interpolates some blocks (rel_l1 $l against exact)"; fi
if lt "$l" 0.0005 && lt "$mx" 0.01; then
  ok "grate: thin shadows kept: fast within rel_l1 5e-4, max 0.01 of exact ($l, $mx)"
else
  fail "grate: thin shadows kept: fast within rel_l1 5e-4, max 0.01 of exact" \
       "rel_l1 $l max_abs $mx (largest lit-for-shadow at $where)"
fi
if ./zbem --quiet -q shade=slow -o "$T/x.pcx" "$S" 2>"$T/err"; then
  fail "shade=slow is refused" "exit 0"
else
  st=$?
  if [ $st -eq 2 ] && grep -q "fast or exact" "$T/err"; then ok "shade=slow is refused (exit 2, names fast or exact)"
  else fail "shade=slow is refused (exit 2, names fast or exact)" "exit $st: $(cat "$T/err")"; fi
fi
finish shade
