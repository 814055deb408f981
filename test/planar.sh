#!/bin/sh
# test/planar.sh -- flat mirrors (src/pm.c) against the exact reference
# where the map path fails: test/mirror/graze_eye.nff, a mirror seen at
# grazing angles, 200x200.  zbem (planar=exact) against zref: relative L1
# of the linear radiance over the whole image <= 0.3% (measured
# 2026-12-18: 0.086%; planar=zem: 0.85%), and, where zbem-cmp is built
# (OpenEXR), over zref's mirror mask <= 0.5% (0.058%; planar=zem 5.9%)
# with at least 500 mirror pixels (1385).  Run from the top directory.
B=${B:-build}
. test/tlib.sh
tmpdir planar
S=test/mirror/graze_eye.nff
lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 <= b + 0) }'; }
if ! "$B/zref" -r 200x200 -o "$T/ref.pfm" -c "$T/ref" "$S" >/dev/null 2>&1; then
  fail "zref renders $S" "exit $?"; finish planar
fi
for p in exact zem; do
  ./zbem --quiet -s 200x200 -q planar=$p -o "$T/$p.pcx" --raw "$T/$p.pfm" "$S" ||
    { fail "zbem -q planar=$p renders $S" "exit $?"; finish planar; }
done
e=$(field "$("$B/pfmtool" cmp "$T/exact.pfm" "$T/ref.pfm")" rel_l1)
z=$(field "$("$B/pfmtool" cmp "$T/zem.pfm" "$T/ref.pfm")" rel_l1)
if lt "$e" 0.003; then ok "graze_eye: planar=exact within 0.3% of zref over the image ($e; planar=zem $z)"
else fail "graze_eye: planar=exact within 0.3% of zref over the image" "rel_l1 $e (planar=zem $z)"; fi
if [ -x "$B/zbem-cmp" ]; then
  m=$("$B/zbem-cmp" compare "$T/exact.pfm" "$T/ref.pfm" -m "$T/ref_mask.pfm" -mc 2)
  mz=$("$B/zbem-cmp" compare "$T/zem.pfm" "$T/ref.pfm" -m "$T/ref_mask.pfm" -mc 2)
  n=$(field "$m" n); r=$(field "$m" rel_l1)
  if [ "${n:-0}" -ge 500 ] && lt "$r" 0.005; then
    ok "graze_eye: planar=exact's $n mirror pixels within 0.5% of zref ($r; planar=zem $(field "$mz" rel_l1))"
  else
    fail "graze_eye: planar=exact's mirror pixels within 0.5% of zref" "n $n, rel_l1 $r"
  fi
else
  echo "graze_eye: mirror mask check skipped (no $B/zbem-cmp: OpenEXR missing)"
fi
finish planar
