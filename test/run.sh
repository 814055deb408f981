#!/bin/sh
# test/run.sh TEST... -- runs each test given (a program or a .sh script)
# and sums their "N passed, N failed" closing lines.  A test that exits
# non-zero or prints no closing line is a failure.  (Test names have no
# spaces.)  TEST_JOBS tests run at once (default: the number of CPUs),
# started in the order given.  As it goes it prints
#   - a line as each test starts:
#       [     ]   start  test/golden.sh
#   - a line as each test ends, numbered in the order they end, with its
#     seconds, its counts and how many of its checks were skipped:
#       [ 3/24]  12.4 s  test/golden.sh: 7 passed, 0 failed
# then, for each test that failed only, its whole output (indented) and
# its closing line, and last the total "N passed, N failed"; the exit
# status is 0 only when nothing failed.  Every test's whole output is kept
# in TEST_LOGS (default build/test-logs), one file a test, K-NAME.out
# (K its place in the list); TEST_VERBOSE=1 prints them all at the end
# too, in list order, as the failed ones.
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

# the log of test K named T in DIR
logname() { echo "$1/$2-$(printf '%s' "$3" | tr '/' '_').out"; }

if [ "$1" = "--one" ]; then
  d=$2; k=$3; t=$4
  case "$t" in *.sh) cmd="sh $t" ;; *) cmd="./$t" ;; esac
  log=$(logname "$d" "$k" "$t")
  echo "S $t"
  t0=$(now)
  $cmd > "$log" 2>&1
  rc=$?
  t1=$(now)
  echo $rc > "$d/$k.rc"
  closing "$log" $rc
  secs=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%5.1f", b - a }')
  sk=$(grep -c '\.\.\. skipped' "$log" 2>/dev/null)
  case "$sk" in ''|0) sk= ;; *) sk=" ($sk skipped)" ;; esac
  if [ -z "$p" ]; then
    echo "E $secs s  $t: no closing line (exit $rc)"
  else
    echo "E $secs s  $t: $p passed, $f failed$sk"
  fi
  exit 0
fi

J=${TEST_JOBS:-$(getconf _NPROCESSORS_ONLN 2>/dev/null || echo 1)}
[ "$J" -ge 1 ] 2>/dev/null || J=1
TESTS="$*"
N=$#
d=${TEST_LOGS:-build/test-logs}
mkdir -p "$d" || exit 1
rm -f "$d"/*.out "$d"/*.rc
echo "test/run.sh: $N tests, $J at a time (their outputs: $d/)"

# each test once, J at a time (xargs starts the next as soon as one ends):
# its output to its log, its exit status to $d/K.rc (K: its place in the
# list); each worker prints one line as its test starts and one as it
# ends (short writes, so lines of tests starting or ending together do not
# mix) and awk numbers the ends
i=0
for t in $TESTS; do i=$((i + 1)); echo "$i $t"; done |
  xargs -n 2 -P "$J" sh "$0" --one "$d" |
  awk -v n="$N" '
    /^S / { printf "[%*s]   start  %s\n", 3 + length(n ""), "", substr($0, 3); fflush(); next }
    /^E / { e++; printf "[%2d/%d] %s\n", e, n, substr($0, 3); fflush() }'

P=0; F=0; i=0
for t in $TESTS; do
  i=$((i + 1))
  log=$(logname "$d" "$i" "$t")
  rc=$(cat "$d/$i.rc" 2>/dev/null || echo 1)
  closing "$log" "$rc"
  if [ -z "$p" ] || [ "$f" -ne 0 ] || [ "${TEST_VERBOSE:-0}" = 1 ]; then
    echo
    sed 's/^/  /' "$log" 2>/dev/null
  fi
  if [ -z "$p" ]; then
    echo "$t: no closing line (exit $rc)"; F=$((F + 1)); continue
  fi
  if [ "$f" -ne 0 ] || [ "${TEST_VERBOSE:-0}" = 1 ]; then echo "$t: $p passed, $f failed"; fi
  P=$((P + p)); F=$((F + f))
done
echo "$P passed, $F failed"
[ "$F" -eq 0 ]
