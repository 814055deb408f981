#!/bin/sh
# test/run.sh -- runs each test given (a program or a .sh script), shows its
# output, sums the "N passed, N failed" closing lines and closes with the
# total.  A test that exits non-zero or prints no closing line is a failure.
P=0; F=0
for t in "$@"; do
  case "$t" in *.sh) cmd="sh $t" ;; *) cmd="./$t" ;; esac
  out=$($cmd 2>&1); rc=$?
  printf '%s\n' "$out" | sed 's/^/  /'
  last=$(printf '%s\n' "$out" | grep -E '^([A-Za-z-]+: )?[0-9]+ passed, [0-9]+ failed' | tail -n 1)
  if [ -z "$last" ]; then
    echo "$t: no closing line (exit $rc)"; F=$((F + 1)); continue
  fi
  p=$(printf '%s' "$last" | sed -E 's/^([A-Za-z-]+: )?([0-9]+) passed, ([0-9]+) failed.*/\2/')
  f=$(printf '%s' "$last" | sed -E 's/^([A-Za-z-]+: )?([0-9]+) passed, ([0-9]+) failed.*/\3/')
  if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi
  echo "$t: $p passed, $f failed"
  P=$((P + p)); F=$((F + f))
done
echo "$P passed, $F failed"
[ "$F" -eq 0 ]
