#!/bin/sh
# test/tables.sh -- the generated tables of src/ must equal a fresh run of
# their generators in bench/ (gen_curve.py's own asserts check monotonicity
# and the pal_curve8(pal_uncurve8(c)) == c round trip on the exact integer
# formula; gen_sqrttab.py's that each start entry is the least upper bound).
t=$(mktemp) || exit 1
pass=0; fail=0
for p in gen_curve.py:pal_curve.h gen_sintab.py:fx_sin.h gen_sqrttab.py:fx_sqrt.h; do
  g=${p%%:*}; h=${p#*:}
  if python3 "bench/$g" "$t" && cmp -s "$t" "src/$h"; then
    echo "$h regenerates identically... ok"; pass=$((pass + 1))
  else
    echo "$h regenerates identically... FAILED: expected no diff from bench/$g, got a difference"
    fail=$((fail + 1))
  fi
done
rm -f "$t"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
