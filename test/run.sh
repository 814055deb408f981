#!/bin/sh
# test/run.sh -- runs each test given (a program or a .sh script), shows its
# output, sums the "N passed, N failed" closing lines and closes with the
# total.  A test that exits non-zero or prints no closing line is a failure.
# TEST_JOBS tests run at once (default: the number of CPUs); each one's
# output is shown whole, in the order given.  (Test names have no spaces.)
J=${TEST_JOBS:-$(getconf _NPROCESSORS_ONLN 2>/dev/null || echo 1)}
[ "$J" -ge 1 ] 2>/dev/null || J=1
TESTS="$*"
d=$(mktemp -d "${TMPDIR:-/tmp}/zbtestXXXXXX")
trap 'rm -rf "$d"' EXIT

# each test once, J at a time (xargs starts the next as soon as one ends):
# its output to $d/N.out, its exit status to $d/N.rc (N: its place in the
# list)
i=0
for t in $TESTS; do i=$((i + 1)); echo "$i $t"; done |
  xargs -n 2 -P "$J" sh -c '
    case "$2" in *.sh) cmd="sh $2" ;; *) cmd="./$2" ;; esac
    $cmd > "$0/$1.out" 2>&1; echo $? > "$0/$1.rc"' "$d"

P=0; F=0; i=0
for t in $TESTS; do
  i=$((i + 1))
  out=$(cat "$d/$i.out"); rc=$(cat "$d/$i.rc" 2>/dev/null || echo 1)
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
