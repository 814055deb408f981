#!/bin/sh
# test/mirhit.sh -- what curved mirrors show has its true silhouettes
# (src/mir.c mir_accept): a map texel holds every triangle seen through
# any part of it, and the walk alone took a plane met beyond its triangle
# (the floor's far edge against the sky grew by a texel's footprint in
# the mirror).  zbem at 200x200 against zref at pixel centres over zref's
# mirror mask: ball.nff <= 1% (measured 2026-12-18: 0.39%; the walk
# alone 2.74%), cap.nff <= 1% (0.33%; 10.2%), dish.nff <= 2% (1.15%;
# 7.24%, what is left being 6 rim pixels whose ray meets the dish again:
# zref shows its diffuse part, black, zbem's map leaves the dish out;
# its 804 mirror pixels are traced on the mesh now, mir.c mirtrace: the
# same 1.15%).
# Needs $(B)/zref and $(B)/zbem-cmp (OpenEXR: test/tests.mk runs it only
# with it).  Run from the top directory after make.
B=${B:-build}
. test/tlib.sh
tmpdir mirhit
lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 <= b + 0) }'; }
[ -x "$B/zbem-cmp" ] || { fail "mirhit: $B/zbem-cmp is built" "missing (OpenEXR)"; finish mirhit; }
for t in ball:0.01 cap:0.01 dish:0.02; do
  n=${t%%:*}; lim=${t#*:}; S=scenes/$n.nff
  if ! "$B/zref" -r 200x200 -o "$T/$n-ref.pfm" -c "$T/$n-ref" "$S" >/dev/null 2>&1; then
    fail "zref renders $S" "exit $?"; continue
  fi
  ./zbem --quiet -s 200x200 -o "$T/$n.pcx" --raw "$T/$n.pfm" "$S" ||
    { fail "zbem renders $S" "exit $?"; continue; }
  m=$("$B/zbem-cmp" compare "$T/$n.pfm" "$T/$n-ref.pfm" -m "$T/$n-ref_mask.pfm" -mc 2)
  r=$(field "$m" rel_l1); c=$(field "$m" n)
  if [ "${c:-0}" -ge 100 ] && lt "$r" "$lim"; then ok "$n: $c mirror pixels within $lim of zref ($r)"
  else fail "$n: mirror pixels within $lim of zref" "n $c, rel_l1 $r"; fi
done
finish mirhit
