#!/bin/sh
# test/recv.sh -- reflected light at the eye's pixels (src/rcv.c, quality
# recv, issue 14 item 4) on scenes/dish.nff, 200x200, against zref at the
# pixel centres: the wall's disc, whose edge a map texel (64 a face) blurs
# over several pixels.  recv=screen keeps the flux the maps hold (the
# wall's radiance within 1% of recv=map's: measured 2026-12-18 0.6%), and
# in zref's direct region (channel 1 of its mask: the pixels around the
# disc) is below recv=map's (4.80%).  A splat's light goes only to pixel
# centres some light sample's footprint covers (rcv.h, the gate): in the
# direct region within 0.75% of zref (0.47%, 2026-12-18; 1.48% before the
# gate, whose kernels spilt a ring round the disc), and no pixel dark
# inside lit ones (a gap between gates: pfmtool holes, against a render
# without caustics) on dish, cap, cup and paper.  With aa 2 it renders
# too.  Run from the top directory.
B=${B:-build}
. test/tlib.sh
tmpdir recv
S=scenes/dish.nff
lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 <= b + 0) }'; }
for p in screen map; do
  ./zbem --quiet -s 200x200 -q recv=$p -o "$T/$p.pcx" --raw "$T/$p.pfm" "$S" ||
    { fail "zbem -q recv=$p renders $S" "exit $?"; finish recv; }
done
ws=$(field "$("$B/pfmtool" region "$T/screen.pfm" 150 40 200 160)" sum)
wm=$(field "$("$B/pfmtool" region "$T/map.pfm" 150 40 200 160)" sum)
if awk -v a="$ws" -v b="$wm" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(b > 0 && d <= 0.01 * b) }'; then
  ok "dish: the wall's radiance with recv=screen within 1% of recv=map's ($ws, $wm)"
else fail "dish: the wall's radiance with recv=screen within 1% of recv=map's" "$ws against $wm"; fi
if [ -x "$B/zbem-cmp" ]; then
  if ! "$B/zref" -r 200x200 -o "$T/ref.pfm" -c "$T/ref" "$S" >/dev/null 2>&1; then
    fail "zref renders $S" "exit $?"; finish recv
  fi
  ds=$(field "$("$B/zbem-cmp" compare "$T/screen.pfm" "$T/ref.pfm" -m "$T/ref_mask.pfm" -mc 1)" rel_l1)
  dm=$(field "$("$B/zbem-cmp" compare "$T/map.pfm" "$T/ref.pfm" -m "$T/ref_mask.pfm" -mc 1)" rel_l1)
  if lt "$ds" 0.0075 && lt "$ds" "$dm"; then
    ok "dish: direct region within 0.75% of zref with recv=screen, and below recv=map ($ds; map $dm)"
  else
    fail "dish: direct region within 0.75% of zref with recv=screen, and below recv=map" "screen $ds, map $dm"
  fi
else
  echo "dish: direct region check skipped (no $B/zbem-cmp: OpenEXR missing)"
fi
for n in dish cap cup paper; do
  if ./zbem --quiet -s 200x200 -q recv=screen --raw "$T/h.pfm" -o "$T/h.pcx" "scenes/$n.nff" &&
     ./zbem --quiet -s 200x200 -q recv=screen --effects shadows,reflections --raw "$T/h0.pfm" \
       -o "$T/h0.pcx" "scenes/$n.nff"; then
    hs=$(field "$("$B/pfmtool" holes "$T/h.pfm" "$T/h0.pfm")" holes)
    if [ "$hs" = 0 ]; then ok "$n: no pixel without reflected light inside lit ones"
    else fail "$n: no pixel without reflected light inside lit ones" "holes=$hs"; fi
  else fail "$n: renders with and without caustics" "exit $?"; fi
done
if ./zbem --quiet -s 100x100 -q aa=2 -q recv=screen -o "$T/aa.pcx" "$S"; then
  ok "dish: recv=screen with aa=2 renders"
else fail "dish: recv=screen with aa=2 renders" "exit $?"; fi
finish recv
