#!/bin/sh
# bench/aa.sh -- antialiasing (quality aa=N) against the exact reference:
# per scene and N, relative L1 of linear radiance over zref's three masks
# (found at pixel centres, zref -c): caustic against the converged
# reference (zref -conv $REF_CONV -flux, as bench/planar.sh), direct
# and mirror against zref -aa N (the same N x N sample points,
# box-filtered: the fair reference with aa on) and, for contrast, against
# zref's pixel centres (-aa 1); and zbem's peak memory (--stats).
#   sh bench/aa.sh [-s WxH] [-n "1 2 3"] [-o DIR] SCENE.nff ...
# Needs ./zbem, build/zref, build/zbem-cmp.  References are cached in DIR
# (default bench/results/aa, not tracked).  One line per scene and N:
#   SCENE aa=N caustic=.. direct=.. mirror=.. direct1=.. mirror1=.. peak=..
# (direct1, mirror1: against zref -aa 1).  Instructions: bench/icount.sh
# -o "-s WxH -q aa=N".
set -u
SIZE=200x200; NS="1 2 3"; OUT=bench/results/aa; B=${B:-build}; CONV=${REF_CONV:-0.003}
while [ $# -gt 0 ]; do
  case "$1" in
    -s) SIZE=$2; shift 2 ;;
    -n) NS=$2; shift 2 ;;
    -o) OUT=$2; shift 2 ;;
    *) break ;;
  esac
done
mkdir -p "$OUT"
. bench/zref_cached.sh
field() { printf '%s\n' "$1" | sed -n "s/.*$2=\([^ ]*\).*/\1/p"; }
cmpm() { field "$("$B/zbem-cmp" compare "$1" "$2" -m "$3" -mc "$4")" rel_l1; }
for S in "$@"; do
  N=$(basename "$S" .nff)
  C="$OUT/$N-$SIZE-conv$CONV-flux"
  zref_cached "$S" "$C" -r "$SIZE" -conv "$CONV" -flux -c "$C" ||
    { echo "$S: zref -conv failed"; continue; }
  R1="$OUT/$N-$SIZE-aa1"
  zref_cached "$S" "$R1" -r "$SIZE" -aa 1 -c "$R1" || { echo "$S: zref failed"; continue; }
  M="${R1}_mask.pfm"
  for A in $NS; do
    R="$OUT/$N-$SIZE-aa$A"
    zref_cached "$S" "$R" -r "$SIZE" -aa "$A" || { echo "$S: zref -aa $A failed"; continue; }
    o="$OUT/$N-$SIZE-zbem-aa$A"
    ./zbem --quiet --stats -s "$SIZE" -q aa="$A" -o "$o.png" --raw "$o.pfm" "$S" > "$o.stats" 2>&1 ||
      { echo "$S aa=$A: zbem failed"; continue; }
    peak=$(sed -n 's/.*memory: peak \([0-9]*\) bytes.*/\1/p' "$o.stats")
    echo "$N aa=$A caustic=$(cmpm "$o.pfm" "$C.pfm" "${C}_mask.pfm" 0)" \
         "direct=$(cmpm "$o.pfm" "$R.pfm" "$M" 1) mirror=$(cmpm "$o.pfm" "$R.pfm" "$M" 2)" \
         "direct1=$(cmpm "$o.pfm" "$R1.pfm" "$M" 1) mirror1=$(cmpm "$o.pfm" "$R1.pfm" "$M" 2) peak=$peak"
  done
done
