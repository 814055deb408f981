#!/bin/sh
# bench/planar.sh -- flat mirrors, exact (planar=exact) against the map path
# (planar=zem): relative L1 of linear radiance against the exact reference
# (test/ref zref) over its three masks, per scene and path.  The caustic
# region's reference is converged (zref -conv $REF_CONV, default 0.003: its
# pixels supersampled until N/2 and N agree to 0.3%, and with -flux those the
# grid leaves unconverged at a fold in flux form: test/ref/rflux.c); the direct and mirror
# regions are compared at pixel centres, zbem's own sample points.
#   sh bench/planar.sh [-s WxH] [-e EFFECTS] [-o DIR] [-r REF.nff] SCENE.nff ...
# -r: every SCENE against REF's reference instead of its own (a
# tessellated scene against its curved original: balls_s1_tess against
# balls_s1, issue 16).
# Needs ./zbem, build/zref, build/zbem-cmp; with valgrind and
# build/zbem_i386 (make build/zbem_i386) also the timed region's i386
# instructions (bench/icount.sh).  References are cached in DIR (default
# bench/results/planar, not tracked).  One line per scene and path:
#   SCENE PATH caustic=.. direct=.. mirror=.. instr=.. peak=.. ref_aa=.. ref_agree=..
# (ref_aa, ref_agree: the largest N x N and the N/2-vs-N agreement of the
# caustic region's reference, zref's PREFIX_conv.txt)
# (instr: i386 instructions, "-" without valgrind; peak: bytes, --stats)
set -u
SIZE=200x200; FX=; REFS=; OUT=bench/results/planar; B=${B:-build}; CONV=${REF_CONV:-0.003}
while [ $# -gt 0 ]; do
  case "$1" in
    -s) SIZE=$2; shift 2 ;;
    -e) FX="--effects $2"; shift 2 ;;
    -o) OUT=$2; shift 2 ;;
    -r) REFS=$2; shift 2 ;;
    *) break ;;
  esac
done
mkdir -p "$OUT"
. bench/zref_cached.sh
field() { printf '%s\n' "$1" | sed -n "s/.*$2=\([^ ]*\).*/\1/p"; }
for S in "$@"; do
  N=$(basename "$S" .nff)
  RS=${REFS:-$S}
  R="$OUT/$(basename "$RS" .nff)-$SIZE-conv$CONV-flux"
  zref_cached "$RS" "$R" -r "$SIZE" -conv "$CONV" -flux -c "$R" || { echo "$RS: zref failed"; continue; }
  cv=$(cat "${R}_conv.txt")
  for P in exact zem; do
    o="$OUT/$N-$SIZE-$P"
    # shellcheck disable=SC2086
    ./zbem --quiet --stats -s "$SIZE" $FX -q planar=$P -o "$o.pcx" --raw "$o.pfm" "$S" \
      > "$o.stats" 2>&1 || { echo "$S $P: zbem failed"; continue; }
    peak=$(sed -n 's/.*memory: peak \([0-9]*\) bytes.*/\1/p' "$o.stats")
    ins=-
    if command -v valgrind >/dev/null 2>&1 && [ -x "$B/zbem_i386" ]; then
      # shellcheck disable=SC2086
      ins=$(ZBEM32=$B/zbem_i386 sh bench/icount.sh -o "-s $SIZE $FX -q planar=$P" "$S" | sed 's/.* //')
    fi
    c=$("$B/zbem-cmp" compare "$o.pfm" "$R.pfm" -m "${R}_mask.pfm" -mc 0)
    d=$("$B/zbem-cmp" compare "$o.pfm" "$R.pfm" -m "${R}_mask.pfm" -mc 1)
    m=$("$B/zbem-cmp" compare "$o.pfm" "$R.pfm" -m "${R}_mask.pfm" -mc 2)
    echo "$N $P caustic=$(field "$c" rel_l1) direct=$(field "$d" rel_l1) mirror=$(field "$m" rel_l1) instr=$ins peak=$peak ref_aa=$(field "$cv" aa_max) ref_agree=$(field "$cv" agree)"
  done
done
