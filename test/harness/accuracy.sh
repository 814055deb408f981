#!/bin/sh
# test/harness/accuracy.sh -- what accuracy costs in time (doc/DESIGN.txt s. 8).
#
#   sh test/harness/accuracy.sh [-B build] [-z ZBEM] [-Z ZBEM_I386] [-o DIR]
#                               [-n RUNS] [-s WxH] [-quick] SCENE.nff ...
#
# For each scene: the exact reference by zref (cached in DIR/ref/, redone
# when the scene or zref is newer; its caustic region converged, zref -conv
# $REF_CONV, default 0.003: those pixels supersampled until N/2 and N agree
# to 0.3%, -flux: a fold's pixels in flux form, the other pixels at their centres, zbem's own sample points; a
# "# reference" line per scene gives its N and agreement), then zbem at its defaults, one quality
# knob at a time (zem, shadow, tess, tesserr, lpstep, lpadapt, aa, curv, palette, dither) and a "best"
# setting, and the light tracer ltrace over a photon-count sweep.  Each run:
# native wall time (median of RUNS, default 5), the executed instruction
# count of ZBEM_I386 under valgrind (cachegrind without cache simulation,
# three times faster than callgrind, when both are there; NPAR at a time,
# after the timings) of the whole run: the region ZBEM.COM times
# (rnd_render + pal_make, bench/dlc486) is ~99.5% of it, scene reading and
# image writing the rest) and the 486DLC-33 seconds it projects to,
# instructions / (8500 * 1000) (doc/TIMING.txt, DOSBox-style), and
# the harness's error against the reference per mask: caustic region
# (rel_l1, rmse), direct region (rel_l1), mirror pixels (rel_l1), and PSNR of
# the displayed image (zbem: its PCX through the palette; ltrace: its
# radiance through the display curve) at the scene's exposure.
# Writes DIR/accuracy.txt (default DIR bench/results), DIR/accuracy.svg
# (caustic rel_l1 against time, log-log, zbem points and the ltrace curve)
# and, per scene, the light tracer's time at zbem's default caustic error
# (log-log interpolation of its curve; "extrapolated" when outside it) and
# the speed-up.
set -u
B=build; Z=./zbem; Z32=; OUT=bench/results; RUNS=5; SIZE=; QUICK=0; CONV=${REF_CONV:-0.003}
NPAR=$(nproc 2>/dev/null || echo 1)
while [ $# -gt 0 ]; do
  case "$1" in
    -B) B=$2; shift 2 ;;
    -z) Z=$2; shift 2 ;;
    -Z) Z32=$2; shift 2 ;;
    -o) OUT=$2; shift 2 ;;
    -n) RUNS=$2; shift 2 ;;
    -s) SIZE=$2; shift 2 ;;
    -quick) QUICK=1; RUNS=1; shift ;;
    -*) echo "accuracy.sh: unknown option $1" >&2; exit 2 ;;
    *) break ;;
  esac
done
[ $# -gt 0 ] || { echo "usage: accuracy.sh [-B build] [-z zbem] [-Z zbem_i386] [-o dir] [-n runs] [-s WxH] [-quick] scene.nff ..." >&2; exit 2; }
for t in "$B/zref" "$B/ltrace" "$B/zbem-cmp" "$Z"; do
  [ -x "$t" ] || { echo "accuracy.sh: $t missing (make $t)" >&2; exit 2; }
done
VG=; if [ -n "$Z32" ] && command -v valgrind >/dev/null 2>&1 && [ -x "$Z32" ]; then VG=valgrind; fi
mkdir -p "$OUT/ref" "$OUT/tmp"
TXT="$OUT/accuracy.txt"; TMP="$OUT/tmp"
printf '# accuracy.sh %s: time = median wall seconds of %s runs; instr = i386 instructions of the whole run (cachegrind); dlc_s = instr / 8.5e6 (486DLC-33, N = 8500); errors against zref\n' \
  "$(date -u +%Y-%m-%d)" "$RUNS" > "$TXT"
printf '# zbem caus/dir/mir errors are of its --raw radiance (before palette and dither); psnr of the displayed PCX\n' >> "$TXT"
[ -n "${BENCH_REV:-}" ] && printf '# engine: %s\n' "$BENCH_REV" >> "$TXT"
printf '# machine: %s, %s CPUs\n' "$(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -n 1)" "$(nproc 2>/dev/null)" >> "$TXT"
printf '%-10s %-7s %-22s %10s %12s %8s %10s %10s %10s %10s %8s\n' scene tool setting time_s instr dlc_s \
  caus_rl1 caus_rmse dir_rl1 mir_rl1 psnr >> "$TXT"

now() { date +%s.%N; }
median() { sort -g | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
field() { printf '%s\n' "$1" | sed -n "s/.*$2=\([^ ]*\).*/\1/p"; }
# wall time of a command, median of RUNS
timeit() {
  i=0; : > "$TMP/times"
  while [ $i -lt "$RUNS" ]; do
    t0=$(now); "$@" >/dev/null 2>&1 || { echo fail; return; }; t1=$(now)
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.6f\n", b - a }' >> "$TMP/times"; i=$((i + 1))
  done
  median < "$TMP/times"
}
# errors of IMAGE (radiance) against the reference of scene $N; DISP: image
# for the PSNR (8-bit or radiance)
errors() {
  r="$OUT/ref/$N"
  c=$("$B/zbem-cmp" compare "$1" "$r.pfm" -m "${r}_mask.pfm" -mc 0)
  d=$("$B/zbem-cmp" compare "$1" "$r.pfm" -m "${r}_mask.pfm" -mc 1)
  m=$("$B/zbem-cmp" compare "$1" "$r.pfm" -m "${r}_mask.pfm" -mc 2)
  p=$("$B/zbem-cmp" compare "$2" "$r.pfm" -e "$EXPO")
  echo "$(field "$c" rel_l1) $(field "$c" rmse) $(field "$d" rel_l1) $(field "$m" rel_l1) $(field "$p" psnr)"
}

for S in "$@"; do
  N=$(basename "$S" .nff)
  EXPO=$(awk '$1 == "exposure" { e = $2 } END { print (e == "" ? 1 : e) }' "$S")
  SZ=; [ -n "$SIZE" ] && SZ="-r $SIZE"
  ZS=; [ -n "$SIZE" ] && ZS="-s $SIZE"
  R="$OUT/ref/$N"
  if [ ! -f "$R.pfm" ] || [ "$S" -nt "$R.pfm" ] || [ "$B/zref" -nt "$R.pfm" ]; then
    echo "accuracy.sh: reference for $N ..." >&2
    t0=$(now)
    "$B/zref" $SZ -conv "$CONV" -flux -o "$R.pfm" -c "$R" "$S" || { echo "accuracy.sh: zref failed on $S" >&2; continue; }
    t1=$(now)
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "zref_s=%.2f\n", b - a }' > "${R}_time.txt"
  fi
  printf '# reference %s: %s %s\n' "$N" "$(cat "${R}_conv.txt")" "$(cat "${R}_time.txt" 2>/dev/null)" >> "$TXT"
  # zbem settings: label and -q arguments
  if [ $QUICK = 1 ]; then
    SETS="default:
zem=32:-q zem=32
zem=128:-q zem=128"
  else
    SETS="default:
zem=16:-q zem=16
zem=32:-q zem=32
zem=128:-q zem=128
zem=256:-q zem=256
shadow=64:-q shadow=64
shadow=128:-q shadow=128
shadow=512:-q shadow=512
shadow=1024:-q shadow=1024
tess=8:-q tess=8
tess=32:-q tess=32
tess=64:-q tess=64
tesserr=1:-q tesserr=1
tesserr=4:-q tesserr=4
lpstep=1:-q lpstep=1
lpadapt=off:-q lpadapt=off
aa=2:-q aa=2
curv=off:-q curv=off
filter=0:-q filter=0
filter=2:-q filter=2
palette=ramps:-q palette=ramps
dither=off:-q dither=off
low:-q preset=low
high:-q preset=high
best:-q preset=best
high@16M:-q preset=high --mem 16M
best@16M:-q preset=best --mem 16M
err=0.05:-q err=0.05
err=0.02:-q err=0.02"
  fi
  # every row has --mem 1G, so that a knob is measured as asked; the
  # @16M rows are the presets as a user gets them in the default budget
  # (the plan may halve the shadow buffers or the maps: zbem warns)
  # native times and errors first (nothing else of ours running), then the
  # instruction counts, deterministic, NPAR valgrind runs at a time
  : > "$TMP/rows"; : > "$TMP/jobs"
  printf '%s\n' "$SETS" | { k=0; while IFS=: read -r lab args; do
    k=$((k + 1)); o="$TMP/$N-zbem"
    # shellcheck disable=SC2086
    t=$(timeit "$Z" --quiet --mem 1G $ZS $args -o "$o.pcx" --raw "$o.pfm" "$S")
    if [ "$t" = fail ]; then echo "$k $lab FAILED" >> "$TMP/rows"; continue; fi
    echo "$k $lab $t $(errors "$o.pfm" "$o.pcx")" >> "$TMP/rows"
    echo "$VG --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null $Z32 --quiet --mem 1G $ZS $args -o $TMP/$N-$k-32.pcx $S > $TMP/vg.$k 2>&1" >> "$TMP/jobs"
  done; }
  [ -n "$VG" ] && tr '\n' '\0' < "$TMP/jobs" | xargs -0 -P "$NPAR" -n 1 sh -c
  while read -r k lab t e1 e2 e3 e4 e5; do
    if [ "$t" = FAILED ]; then printf '%-10s %-7s %-22s %10s\n' "$N" zbem "$lab" FAILED >> "$TXT"; continue; fi
    ins=-; [ -f "$TMP/vg.$k" ] && ins=$(sed -n 's/.*I *refs: *\([0-9,]*\).*/\1/p' "$TMP/vg.$k" | tr -d ,)
    [ -n "$ins" ] || ins=-
    dlc=-; [ "$ins" != - ] && dlc=$(awk -v n="$ins" 'BEGIN { printf "%.2f", n / 8.5e6 }')
    printf '%-10s %-7s %-22s %10.4f %12s %8s %10.5f %10.5f %10.5f %10.5f %8.3f\n' "$N" zbem "$lab" "$t" "$ins" "$dlc" \
      "$e1" "$e2" "$e3" "$e4" "$e5" >> "$TXT"
  done < "$TMP/rows"
  rm -f "$TMP"/vg.* "$TMP/$N"-*-32.pcx
  if [ $QUICK = 1 ]; then PH="10000 100000 1000000"; else PH=${LT_PHOTONS:-"10000 30000 100000 300000 1000000 3000000"}; fi
  for n in $PH; do
    o="$TMP/$N-lt"
    # shellcheck disable=SC2086
    t=$(timeit "$B/ltrace" $SZ -n "$n" -o "$o.pfm" "$S")
    set -- $(errors "$o.pfm" "$o.pfm")
    printf '%-10s %-7s %-22s %10.4f %12s %8s %10.5f %10.5f %10.5f %10.5f %8.3f\n' "$N" ltrace "photons=$n" "$t" - - \
      "$1" "$2" "$3" "$4" "$5" >> "$TXT"
  done
done

# speed-up at equal caustic error, per scene, for zbem's default and best
# settings: the light tracer's time at that error by log-log interpolation
# of its photon sweep (its last segment extended when zbem is below it)
awk '
  $1 ~ /^#/ || $1 == "scene" || $4 == "FAILED" { next }
  $2 == "zbem" && ($3 == "default" || $3 == "best") { zt[$1 SUBSEP $3] = $4; ze[$1 SUBSEP $3] = $7; sc[$1] = 1 }
  $2 == "ltrace" && $7 > 0 { k = ++n[$1]; lt[$1, k] = log($4); le[$1, k] = log($7) }
  END {
    for (s in sc) for (w = 1; w <= 2; w++) {
      lab = (w == 1 ? "default" : "best"); key = s SUBSEP lab
      if (!(key in zt) || !(s in n) || ze[key] <= 0) continue
      e = log(ze[key]); best = ""; how = "interpolated"
      for (k = 1; k < n[s]; k++) {
        e0 = le[s, k]; e1 = le[s, k + 1]
        if ((e0 - e) * (e1 - e) <= 0 && e0 != e1) { best = lt[s, k] + (e - e0) / (e1 - e0) * (lt[s, k + 1] - lt[s, k]) }
      }
      hi = -1e300
      for (k = 1; k <= n[s]; k++) if (le[s, k] > hi) { hi = le[s, k]; khi = k }
      if (best == "" && e > hi) {
        printf "# speed-up %s %s: zbem caustic rel_l1 %.4f in %.4f s; the light tracer is more accurate already at its cheapest run (%.4f in %.4f s): %.2fx or less\n", \
          s, lab, ze[key], zt[key], exp(le[s, khi]), exp(lt[s, khi]), exp(lt[s, khi]) / zt[key]
        continue
      }
      if (best == "" && n[s] >= 2) {
        k = n[s] - 1; e0 = le[s, k]; e1 = le[s, k + 1]
        if (e0 != e1 && e1 < e0) { best = lt[s, k] + (e - e0) / (e1 - e0) * (lt[s, k + 1] - lt[s, k]); how = "extrapolated" }
      }
      if (best == "") { printf "# speed-up %s %s: zbem caustic rel_l1 %.4f in %.4f s; the light tracer curve does not reach it\n", s, lab, ze[key], zt[key]; continue }
      printf "# speed-up %s %s: zbem caustic rel_l1 %.4f in %.4f s; ltrace at that error %.4f s (%s): %.1fx\n", \
        s, lab, ze[key], zt[key], exp(best), how, exp(best) / zt[key]
    }
  }' "$TXT" | sort >> "$TXT.tmp" && cat "$TXT.tmp" >> "$TXT" && rm -f "$TXT.tmp"

# SVG: one panel per scene, log10 time across, log10 caustic rel_l1 up
awk '
  $1 ~ /^#/ || $1 == "scene" || $4 == "FAILED" || $4 <= 0 || $7 <= 0 { next }
  { if (!($1 in seen)) { seen[$1] = 1; order[++ns] = $1 }
    k = ++np[$1]; tool[$1, k] = $2; lab[$1, k] = $3; x[$1, k] = log($4) / log(10); y[$1, k] = log($7) / log(10) }
  END {
    W = 640; H = 360; M = 60
    printf "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" font-family=\"sans-serif\" font-size=\"11\">\n", W, H * ns
    printf "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
    for (i = 1; i <= ns; i++) {
      s = order[i]; oy = (i - 1) * H
      x0 = 1e9; x1 = -1e9; y0 = 1e9; y1 = -1e9
      for (k = 1; k <= np[s]; k++) { if (x[s,k] < x0) x0 = x[s,k]; if (x[s,k] > x1) x1 = x[s,k]; if (y[s,k] < y0) y0 = y[s,k]; if (y[s,k] > y1) y1 = y[s,k] }
      x0 = int(x0 - 1) ; x1 = int(x1 + 1); y0 = int(y0 - 1); y1 = int(y1 + 1)
      if (x1 - x0 < 1) x1 = x0 + 1; if (y1 - y0 < 1) y1 = y0 + 1
      printf "<text x=\"%d\" y=\"%d\" font-size=\"14\">%s: caustic-region relative L1 against time (log-log)</text>\n", M, oy + 20, s
      printf "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"black\"/>\n", M, oy + 30, W - 2 * M, H - 80
      for (v = x0; v <= x1; v++) { px = M + (v - x0) / (x1 - x0) * (W - 2 * M)
        printf "<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\" stroke=\"#ddd\"/><text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">1e%d s</text>\n", px, oy + 30, px, oy + H - 50, px, oy + H - 36, v }
      for (v = y0; v <= y1; v++) { py = oy + 30 + (y1 - v) / (y1 - y0) * (H - 80)
        printf "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#ddd\"/><text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">1e%d</text>\n", M, py, W - M, py, M - 4, py + 4, v }
      path = ""
      for (k = 1; k <= np[s]; k++) {
        px = M + (x[s,k] - x0) / (x1 - x0) * (W - 2 * M); py = oy + 30 + (y1 - y[s,k]) / (y1 - y0) * (H - 80)
        if (tool[s,k] == "ltrace") { path = path (path == "" ? "M" : " L") sprintf("%.1f %.1f", px, py)
          printf "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3\" fill=\"#c22\"/>\n", px, py }
        else printf "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4\" fill=\"#22c\"/><text x=\"%.1f\" y=\"%.1f\" fill=\"#22c\" font-size=\"9\">%s</text>\n", px, py, px + 5, py - 3, lab[s,k]
      }
      if (path != "") printf "<path d=\"%s\" fill=\"none\" stroke=\"#c22\"/>\n", path
      printf "<text x=\"%d\" y=\"%d\" fill=\"#22c\">blue: zbem settings</text><text x=\"%d\" y=\"%d\" fill=\"#c22\">red: light tracer (photon sweep)</text>\n", W - M - 300, oy + 45, W - M - 300, oy + 58
    }
    print "</svg>"
  }' "$TXT" > "$OUT/accuracy.svg"
rm -rf "$TMP"
cat "$TXT"
