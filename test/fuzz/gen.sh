#!/bin/sh
# test/fuzz/gen.sh [SECONDS | --long COUNT] -- runs the structured scene
# generator ($B/fuzz/gen_scene: valid scenes rendered under ASan + UBSan
# with ZB_CHECK on; test/fuzz/gen_scene.c).  make test: SECONDS (default
# 10) of scenes from 0 on, one process.  make gen-long: COUNT scenes
# (default 10^6) split over two processes, numbered from 0.  A failure
# leaves the scene in $B/fuzz/gen-fail*.nff; gen_scene -s K -n 1
# reproduces scene K.  Run from the top directory.
B=${B:-build}
G=$B/fuzz/gen_scene
. test/tlib.sh
[ -x "$G" ] || { echo "gen: $G missing (make $G)"; echo "gen: 0 passed, 1 failed"; exit 1; }
mkdir -p "$B/fuzz"
export ASAN_OPTIONS=detect_leaks=1:malloc_limit_mb=1024:abort_on_error=1 UBSAN_OPTIONS=abort_on_error=1:print_stacktrace=1
if [ "$1" = "--long" ]; then
  N=${2:-1000000}; H=$((N / 2))
  mkdir -p "$B/fuzz/g0" "$B/fuzz/g1"     # both, before either process starts
  ( cd "$B/fuzz/g0" && ../gen_scene -s 0 -n $H >../gen0.log 2>&1; echo $? >../gen0.rc ) &
  ( cd "$B/fuzz/g1" && ../gen_scene -s $H -n $((N - H)) >../gen1.log 2>&1; echo $? >../gen1.rc ) &
  wait
  for i in 0 1; do
    rc=$(cat "$B/fuzz/gen$i.rc"); last=$(tail -n 1 "$B/fuzz/gen$i.log")
    if [ "$rc" = 0 ]; then ok "gen (process $i): $last"
    else fail "gen (process $i)" "exit $rc: $(grep -m1 -E 'runtime error|ERROR:|check failed|died at' "$B/fuzz/gen$i.log") (scene in $B/fuzz/g$i/gen-fail.nff)"; fi
  done
  finish gen
fi
S=${1:-10}
d=$B/fuzz/gq; mkdir -p "$d"
for k in $(sed -n 's/^\([0-9][0-9]*\) .*/\1/p' test/fuzz/gen_regress.txt); do
  if ( cd "$d" && ../gen_scene -s "$k" -n 1 ) >"$B/fuzz/gen-$k.log" 2>&1; then
    ok "gen: scene $k (test/fuzz/gen_regress.txt) renders with no report"
  else
    fail "gen: scene $k (test/fuzz/gen_regress.txt)" "$(grep -m1 -E 'runtime error|ERROR:|check failed' "$B/fuzz/gen-$k.log")"
  fi
done
( cd "$d" && ../gen_scene -s 0 -n 100000000 -t "$S" ) >"$B/fuzz/gen.log" 2>&1
rc=$?
last=$(tail -n 1 "$B/fuzz/gen.log")
if [ $rc -eq 0 ]; then
  ok "gen: ${S} s: $last; no sanitizer report, no broken invariant"
else
  fail "gen: ${S} s" "exit $rc: $(grep -m1 -E 'runtime error|ERROR:|check failed|died at' "$B/fuzz/gen.log") (scene in $d/gen-fail.nff)"
fi
finish gen
