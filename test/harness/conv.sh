#!/bin/sh
# test/harness/conv.sh -- zref -conv reports its convergence honestly
# (issue 14): the agreement it prints is the caustic region's rel. L1
# between N/2 x N/2 and N x N renders, as zbem-cmp measures it from the two
# images; and a reference converged to 0.3% is within 0.3% of a render at
# twice the largest N it claims.  -flux (the pixels the grid leaves apart
# in flux form, rflux.c): where the grid converges the flux form of the
# same pixels agrees with it; its agreement is again what zbem-cmp
# measures; and cap.nff's focal arc, which the grid leaves apart, converges
# and is within T of a render at twice its M.
B=${B:-build}
. test/tlib.sh
tmpdir conv
near() { awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= 1e-3 * b + 1e-9) }'; }
le() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 <= b + 0) }'; }

# 1. the report: every region pixel at 8 x 8; its agreement against 4 x 4
S=test/ref/scenes/ball.nff
"$B/zref" -r 32x24 -conv 0 -aamax 8 -o "$T/b8.pfm" -c "$T/b8" "$S" 2>/dev/null &&
"$B/zref" -r 32x24 -conv 0 -aamax 4 -o "$T/b4.pfm" -c "$T/b4" "$S" 2>/dev/null ||
  fail "zref -conv renders ball.nff" "exit status $?"
cv=$(cat "$T/b8_conv.txt")
m=$(field "$("$B/zbem-cmp" compare "$T/b4.pfm" "$T/b8.pfm" -m "$T/b8_mask.pfm" -mc 0)" rel_l1)
a=$(field "$cv" agree)
if [ "$(field "$cv" aa_max)" = 8 ] && [ "$(field "$cv" pixels)" -gt 100 ] && near "$a" "$m"; then
  ok "reported agreement $a = measured 4x4 vs 8x8 $m over $(field "$cv" pixels) pixels"
else
  fail "reported agreement = measured 4x4 vs 8x8" "report '$cv', measured $m"
fi

# 2. the claim: converged to T, then within T of twice its largest N
S=test/ref/scenes/flat.nff; TOL=0.003
"$B/zref" -r 48x36 -conv $TOL -o "$T/fc.pfm" -c "$T/fc" "$S" 2>/dev/null || fail "zref -conv flat.nff" "exit $?"
cv=$(cat "$T/fc_conv.txt"); n=$(field "$cv" aa_max); a=$(field "$cv" agree)
if le "$a" $TOL && [ "$(field "$cv" unconverged)" = 0 ] && [ "$n" -ge 2 ]; then
  ok "flat.nff converged: agreement $a <= $TOL, N up to $n"
else
  fail "flat.nff converged to $TOL" "$cv"
fi
"$B/zref" -r 48x36 -conv 0 -aamax $((2 * n)) -o "$T/f2.pfm" -c "$T/f2" "$S" 2>/dev/null
e=$(field "$("$B/zbem-cmp" compare "$T/fc.pfm" "$T/f2.pfm" -m "$T/fc_mask.pfm" -mc 0)" rel_l1)
if le "$e" $TOL; then ok "converged flat.nff within $TOL of $((2 * n))x$((2 * n)): $e"
else fail "converged flat.nff within $TOL of $((2 * n))x$((2 * n))" "rel_l1 $e"; fi
# outside the caustic region: the pixel centres, as -aa 1
"$B/zref" -r 48x36 -o "$T/f1.pfm" -c "$T/f1" "$S" 2>/dev/null
d=$(field "$("$B/zbem-cmp" compare "$T/fc.pfm" "$T/f1.pfm" -m "$T/f1_mask.pfm" -mc 1)" rel_l1)
[ "$d" = 0 ] && ok "direct region at pixel centres (= -aa 1)" || fail "direct region = -aa 1" "rel_l1 $d"
# 3. flux form = the grid's box filter where the grid converges: every
# region pixel of ball.nff in flux form (T = 0 sends them all to it)
S=test/ref/scenes/ball.nff
"$B/zref" -r 32x24 -conv 0.003 -o "$T/bg.pfm" -c "$T/bg" "$S" 2>/dev/null &&
"$B/zref" -r 32x24 -conv 0 -aamax 2 -flux -fluxmax 512 -o "$T/bf.pfm" -c "$T/bf" "$S" 2>/dev/null ||
  fail "zref -flux renders ball.nff" "exit status $?"
cv=$(cat "$T/bf_conv.txt")
e=$(field "$("$B/zbem-cmp" compare "$T/bf.pfm" "$T/bg.pfm" -m "$T/bg_mask.pfm" -mc 0)" rel_l1)
if [ "$(field "$cv" flux_pixels)" = "$(field "$cv" pixels)" ] && [ "$(field "$cv" pixels)" -gt 100 ] && le "$e" $TOL; then
  ok "flux form within $TOL of the converged grid over $(field "$cv" pixels) pixels: $e"
else
  fail "flux form within $TOL of the converged grid" "rel_l1 $e, $cv"
fi
# 4. the report with -flux: direct at 4 x 4 + reflected at M = 256 against
# direct at 2 x 2 + reflected at 128
"$B/zref" -r 32x24 -conv 0 -aamax 4 -flux -fluxmax 256 -o "$T/f4.pfm" -c "$T/f4" "$S" 2>/dev/null &&
"$B/zref" -r 32x24 -conv 0 -aamax 2 -flux -fluxmax 128 -o "$T/f2.pfm" -c "$T/f2" "$S" 2>/dev/null ||
  fail "zref -flux -fluxmax renders ball.nff" "exit status $?"
cv=$(cat "$T/f4_conv.txt")
m=$(field "$("$B/zbem-cmp" compare "$T/f2.pfm" "$T/f4.pfm" -m "$T/f4_mask.pfm" -mc 0)" rel_l1)
a=$(field "$cv" agree)
if [ "$(field "$cv" flux_m)" = 256 ] && near "$a" "$m"; then
  ok "flux: reported agreement $a = measured $m"
else
  fail "flux: reported agreement = measured" "report '$cv', measured $m"
fi
# 5. cap.nff's focal arc: apart at 2 x 2, converged in flux form, and
# within T of twice its M (every region pixel in flux form there).  (Two
# of its 6 pixels pass the grid's test at N = 2 or 4 with 12% and 4.5%
# left, both grids missing the fold; -flux takes their converged flux form,
# which 64 x 64 confirms.)
S=scenes/cap.nff
"$B/zref" -r 48x48 -conv $TOL -aamax 2 -flux -o "$T/cc.pfm" -c "$T/cc" "$S" 2>/dev/null ||
  fail "zref -flux cap.nff" "exit $?"
cv=$(cat "$T/cc_conv.txt"); fm=$(field "$cv" flux_m); a=$(field "$cv" agree)
if [ "$(field "$cv" flux_pixels)" -gt 0 ] && [ "$(field "$cv" unconverged)" = 0 ] && le "$a" $TOL; then
  ok "cap.nff converged with $(field "$cv" flux_pixels) pixels in flux form: agreement $a, M $fm"
else
  fail "cap.nff converged with -flux" "$cv"
fi
"$B/zref" -r 48x48 -conv 0 -aamax 16 -flux -fluxmax $((2 * fm)) -o "$T/c2.pfm" -c "$T/c2" "$S" 2>/dev/null
e=$(field "$("$B/zbem-cmp" compare "$T/cc.pfm" "$T/c2.pfm" -m "$T/cc_mask.pfm" -mc 0)" rel_l1)
if le "$e" $TOL; then ok "converged cap.nff within $TOL of M = $((2 * fm)): $e"
else fail "converged cap.nff within $TOL of M = $((2 * fm))" "rel_l1 $e"; fi
finish conv
