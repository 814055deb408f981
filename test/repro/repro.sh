#!/bin/sh
# test/repro/repro.sh -- the reproducers of test/repro (see README.txt
# there): each scene renders under ASan + UBSan with ZB_CHECK invariants
# on, with no report, at low quality and at the defaults, and the
# sanitized and the shipping build count the same overflows.
# Run from the top directory (B = build directory, default build).
B=${B:-build}
ZS=${ZSAN:-$B/asan/zbem}
Z=${ZBEM:-./zbem}
. test/tlib.sh
tmpdir repro
for t in "$ZS" "$Z"; do
  [ -x "$t" ] || { echo "repro: $t missing (make $t)"; echo "repro: 0 passed, 1 failed"; exit 1; }
done
for s in test/repro/ub_*.nff test/repro/dish_deep_ubsan.nff; do
  n=$(basename "$s" .nff)
  for q in low default; do
    if [ $q = low ]; then set -- -q tess=8 -q shadow=32 -q zem=16; else set --; fi
    ASAN_OPTIONS=detect_leaks=1 "$ZS" --stats -s 24x24 "$@" -o "$T/$n.san.pcx" "$s" >"$T/$n.san" 2>&1
    rc=$?
    rep=$(grep -m1 -E 'runtime error|ERROR: AddressSanitizer|ERROR: LeakSanitizer|check failed|SUMMARY: ' "$T/$n.san")
    if [ $rc -eq 0 ] && [ -z "$rep" ]; then
      ok "$n ($q): ASan+UBSan+ZB_CHECK render exits 0 with no report"
    else
      fail "$n ($q): ASan+UBSan+ZB_CHECK render exits 0 with no report" "exit $rc: ${rep:-$(tail -n 1 "$T/$n.san")}"
      continue
    fi
    "$Z" --stats -s 24x24 "$@" -o "$T/$n.pcx" "$s" >"$T/$n.log" 2>&1
    a=$(sed -n 's/^ *overflows: //p' "$T/$n.san"); b=$(sed -n 's/^ *overflows: //p' "$T/$n.log")
    if [ -n "$a" ] && [ "$a" = "$b" ]; then
      ok "$n ($q): both builds count $a overflows"
    else
      fail "$n ($q): both builds count the same overflows" "sanitized '$a', shipping '$b'"
    fi
  done
done
finish repro
