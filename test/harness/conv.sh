#!/bin/sh
# test/harness/conv.sh -- zref -conv reports its convergence honestly
# (issue 14): the agreement it prints is the caustic region's rel. L1
# between N/2 x N/2 and N x N renders, as zbem-cmp measures it from the two
# images; and a reference converged to 0.3% is within 0.3% of a render at
# twice the largest N it claims.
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
finish conv
