#!/bin/sh
# bench/icount.sh -- i386 instructions of zbem's timed region (rnd_render +
# pal_make, as bench/dlc486/run.sh counts them) for each scene given, one
# line a scene: "SCENE INSTRUCTIONS".  Exact and repeatable, so a change is
# measured by running this before and after it (same options).
# usage: make build/zbem_i386 && sh bench/icount.sh [-o 'ZBEM OPTIONS'] SCENE...
#        (default options: -s 200x200)
OPTS="-s 200x200"
if [ "$1" = "-o" ]; then OPTS=$2; shift 2; fi
Z=${ZBEM32:-build/zbem_i386}
[ -x "$Z" ] || { echo "icount.sh: no $Z (make build/zbem_i386)" >&2; exit 2; }
t=$(mktemp -d "${TMPDIR:-/tmp}/icountXXXXXX") || exit 1
trap 'rm -rf "$t"' EXIT
for s in "$@"; do
  valgrind --tool=callgrind --toggle-collect=rnd_render --toggle-collect=pal_make \
    --callgrind-out-file="$t/cg" "$Z" $OPTS --quiet -o "$t/o.pcx" "$s" >/dev/null 2>&1 ||
    { echo "$s failed"; continue; }
  n=$(sed -n 's/^summary: //p' "$t/cg")
  echo "$s $n"
done
