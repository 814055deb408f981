#!/bin/sh
# test/run.sh TEST... -- runs each test given (a program or a .sh script)
# and sums their "N passed, N failed" closing lines.  A test that exits
# non-zero or prints no closing line is a failure.  (Test names have no
# spaces.)  TEST_JOBS tests run at once (default: the number of CPUs),
# started in the order given.  It prints
#   - one line as each test ends, in the order they end:
#       [ 3/24]  12.4 s  test/golden.sh: 7 passed, 0 failed
#   - then every test's whole output (indented) in the order given, each
#     followed by "TEST: N passed, N failed"
#   - and last the total "N passed, N failed"; the exit status is 0 only
#     when nothing failed.
# (sh test/run.sh --one DIR K TEST is the worker that runs one of them.)

# closing LOG RC: sets p and f from LOG's last "[LABEL: ]N passed, N failed"
# line (a non-zero RC with no failure counted counts one); p is empty when
# there is no such line.
closing() {
  last=$(grep -E '^([A-Za-z-]+: )?[0-9]+ passed, [0-9]+ failed' "$1" 2>/dev/null | tail -n 1)
  p=; f=1
  [ -n "$last" ] || return 0
  p=$(printf '%s' "$last" | sed -E 's/^([A-Za-z-]+: )?([0-9]+) passed, ([0-9]+) failed.*/\2/')
  f=$(printf '%s' "$last" | sed -E 's/^([A-Za-z-]+: )?([0-9]+) passed, ([0-9]+) failed.*/\3/')
  if [ "$2" -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi
}

# seconds since the epoch, to the nanosecond where date knows %N
now() {
  s=$(date +%s.%N 2>/dev/null)
  case "$s" in *[!0-9.]*|'') date +%s ;; *) echo "$s" ;; esac
}

if [ "$1" = "--one" ]; then
  d=$2; k=$3; t=$4
  case "$t" in *.sh) cmd="sh $t" ;; *) cmd="./$t" ;; esac
  t0=$(now)
  $cmd > "$d/$k.out" 2>&1
  rc=$?
  t1=$(now)
  echo $rc > "$d/$k.rc"
  closing "$d/$k.out" $rc
  secs=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%5.1f", b - a }')
  if [ -z "$p" ]; then
    echo "$secs s  $t: no closing line (exit $rc)"
  else
    echo "$secs s  $t: $p passed, $f failed"
  fi
  exit 0
fi

J=${TEST_JOBS:-$(getconf _NPROCESSORS_ONLN 2>/dev/null || echo 1)}
[ "$J" -ge 1 ] 2>/dev/null || J=1
TESTS="$*"
N=$#
d=$(mktemp -d "${TMPDIR:-/tmp}/zbtestXXXXXX")
trap 'rm -rf "$d"' EXIT
echo "test/run.sh: $N tests, $J at a time"

# each test once, J at a time (xargs starts the next as soon as one ends):
# its output to $d/K.out, its exit status to $d/K.rc (K: its place in the
# list); each worker prints one line when its test ends (one short write,
# so lines of tests ending together do not mix) and awk numbers them
i=0
for t in $TESTS; do i=$((i + 1)); echo "$i $t"; done |
  xargs -n 2 -P "$J" sh "$0" --one "$d" |
  awk -v n="$N" '{ printf "[%2d/%d] %s\n", NR, n, $0; fflush() }'

echo
P=0; F=0; i=0
for t in $TESTS; do
  i=$((i + 1))
  rc=$(cat "$d/$i.rc" 2>/dev/null || echo 1)
  out=$(cat "$d/$i.out" 2>/dev/null)
  printf '%s\n' "$out" | sed 's/^/  /'
  closing "$d/$i.out" "$rc"
  if [ -z "$p" ]; then
    echo "$t: no closing line (exit $rc)"; F=$((F + 1)); continue
  fi
  echo "$t: $p passed, $f failed"
  P=$((P + p)); F=$((F + f))
done
echo "$P passed, $F failed"
[ "$F" -eq 0 ]
