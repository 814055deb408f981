#!/bin/sh
# test/ubsan.sh -- runs test_fix and test_fmt built with UBSan (make
# test-ubsan) and closes with their summed "N passed, N failed".  A build
# failure or a sanitizer abort (no closing line, non-zero exit) counts as a
# failure.
cd "$(dirname "$0")/.." || exit 1
out=$(make -s test-ubsan 2>&1); rc=$?
printf '%s\n' "$out"
P=0; F=0; n=0
for l in $(printf '%s\n' "$out" | sed -n -E 's/^([0-9]+) passed, ([0-9]+) failed$/\1:\2/p'); do
  P=$((P + ${l%%:*})); F=$((F + ${l##*:})); n=$((n + 1))
done
if [ "$n" -lt 2 ] || { [ "$rc" -ne 0 ] && [ "$F" -eq 0 ]; }; then F=$((F + 1)); fi
echo "ubsan: $P passed, $F failed"
[ "$F" -eq 0 ]
