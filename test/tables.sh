#!/bin/sh
# test/tables.sh -- the generated tables of src/ must equal a fresh run of
# their generators in bench/ (gen_curve.py's own asserts check monotonicity
# and the pal_curve8(pal_uncurve8(c)) == c round trip on the exact integer
# formula; gen_sqrttab.py's that each start entry is the least upper bound).
. test/tlib.sh
tmpdir tables
for p in gen_curve.py:pal_curve.h gen_sintab.py:fx_sin.h gen_sqrttab.py:fx_sqrt.h; do
  g=${p%%:*}; h=${p#*:}
  if python3 "bench/$g" "$T/$h" && cmp -s "$T/$h" "src/$h"; then
    ok "$h regenerates identically"
  else
    fail "$h regenerates identically" "expected no diff from bench/$g, got a difference"
  fi
done
finish
