#!/bin/sh
# test/curve_table.sh -- src/pal_curve.h must equal a fresh run of
# bench/gen_curve.py (whose own asserts check monotonicity and the
# pal_curve8(pal_uncurve8(c)) == c round trip on the exact integer formula).
t=$(mktemp) || exit 1
if python3 bench/gen_curve.py "$t" && cmp -s "$t" src/pal_curve.h; then
  echo "pal_curve.h regenerates identically... ok"; echo "1 passed, 0 failed"; r=0
else
  echo "pal_curve.h regenerates identically... FAILED: expected no diff, got a difference"
  echo "0 passed, 1 failed"; r=1
fi
rm -f "$t"; exit $r
