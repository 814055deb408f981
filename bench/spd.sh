#!/bin/sh
# bench/spd.sh -- the SPD scenes against issue 16's goals: time and peak
# memory per scene, hosted and projected onto a 486DLC-33.
# usage: make bench-spd   (or: make zbem build/zbem_i386 &&
#        sh bench/spd.sh [SCENE...]; default every bench/scenes/spd/*.nff)
# Environment:
#   SPD_OPTS       zbem options (default -s 200x200: the goal's size, at
#                  default quality)
#   SPD_RUNS       native runs a scene, the median is kept (default 3)
#   SPD_ICOUNT_MAX native seconds (the median) above which a scene's i386
#                  instructions are not counted (default 10): callgrind
#                  runs the i386 build about 60-150 times slower than
#                  native, so balls_s3 (36-100 s native) would take hours;
#                  such a scene's count, projection and time goal say
#                  "not measured" (nothing is estimated).  0: count every
#                  scene.
#   ZBEM, ZBEM32   the hosted and i386 builds (default ./zbem and
#                  build/zbem_i386); B the build directory (scratch files)
# Per scene:
#   peak     --stats "memory: peak" of the render kept (x86-64 ./zbem;
#            ZBEM.COM's 32-bit pointers make its peak a little lower)
#   reduced  the budget's ladder (rnd.c coarser()): "no", or the steps it
#            took (--stats "memory: reduced K times") and what they cut
#   native   ./zbem's timed region (--stats "total (no file I/O)": the
#            render and palette, no scene reading, no file writing), the
#            median of SPD_RUNS runs: wall-clock time on a shared machine,
#            NOISY, for scale only
#   cpu      user + system seconds of the whole run (/usr/bin/time; the
#            scene reading and PCX writing too), median: NOISY as well
#   instr    i386 instructions of the same region (build/zbem_i386 under
#            valgrind --tool=callgrind, the count bench/icount.sh gives;
#            exact and repeatable)
#   N=8500   instr / 8.5e6: seconds on a 486DLC-33 by doc/TIMING.txt (a),
#            DOSBox-style, N = 8500 (6000..10000: -15% .. +42%)
#   model    doc/TIMING.txt (b): bench/dlc486/model.py's clocks per
#            instruction form, with its memory assumption, at 33.33 MHz
#            (+-30%)
# Goals (issue 16): peak <= 16 MB (16777216 bytes) for every scene, <= 8 MB
# (8388608) for balls_s1 gears_s1 jacks_s1 rings_s1 tetra_s2; N = 8500
# time <= 600 s (the sketch's 10 minutes).  Each "met" or "MISSED".
set -u
OPTS=${SPD_OPTS--s 200x200}
RUNS=${SPD_RUNS:-3}
MAXS=${SPD_ICOUNT_MAX:-10}
Z=${ZBEM:-./zbem}
Z32=${ZBEM32:-build/zbem_i386}
TSV=bench/dlc486/dlc486_cycles.tsv
SMALL="balls_s1 gears_s1 jacks_s1 rings_s1 tetra_s2"
[ $# -gt 0 ] || set -- bench/scenes/spd/*.nff
for p in "$Z" "$Z32"; do
  [ -x "$p" ] || { echo "spd.sh: no $p (make zbem build/zbem_i386)" >&2; exit 2; }
done
command -v valgrind >/dev/null 2>&1 || echo "spd.sh: no valgrind: instructions not measured" >&2
W=${B:-build}/spd
rm -rf "$W"; mkdir -p "$W" || exit 1
cp "$Z32" "$W/zbem32"

# the CPU seconds of a whole run (user + system: scene reading and file
# writing included), when /usr/bin/time is there
TIME=
/usr/bin/time -f 'cpu=%U' true > /dev/null 2>&1 && TIME="/usr/bin/time -a -o /dev/stderr -f cpu=%U+%S"
stat_us() { sed -n 's/.*total (no file I\/O) *\([0-9]*\) us.*/\1/p' "$1"; }
row() {   # scene: one table row on stdout, the details in $W/NAME.*
  s=$1; n=$(basename "$s" .nff)
  k=0; : > "$W/$n.us"; : > "$W/$n.cpu"
  while [ $k -lt "$RUNS" ]; do
    k=$((k + 1))
    $TIME "$Z" $OPTS --stats --quiet -o "$W/$n.pcx" "$s" > "$W/$n.err$k" 2>&1 ||
      { printf '%-15s render failed (exit %d): %s\n' "$n" $? "$(tail -n 1 "$W/$n.err$k")"; return; }
    stat_us "$W/$n.err$k" >> "$W/$n.us"
    sed -n 's/^cpu=//p' "$W/$n.err$k" | awk -F+ '{ printf "%.2f\n", $1 + $2 }' >> "$W/$n.cpu"
  done
  us=$(sort -n "$W/$n.us" | awk -v r="$RUNS" 'NR == int((r + 1) / 2)')
  cpu=$(sort -n "$W/$n.cpu" | awk -v r="$RUNS" 'NR == int((r + 1) / 2)')
  [ -n "$us" ] || { printf "%-15s no --stats total in %s\n" "$n" "$W/$n.err1"; return; }
  peak=$(sed -n 's/.*memory: peak \([0-9]*\) bytes.*/\1/p' "$W/$n.err1")
  # the steps, then what they cut (the steps alone if that text changed)
  red=$(sed -n 's/.*memory: reduced \([0-9]*\) times.*/\1/p' "$W/$n.err1")
  [ -n "$red" ] && red=$red:$(sed -n 's/.*memory: reduced \([0-9]*\) times.*environment maps \([0-9]*\) -> \([0-9]*\) texels.*shadow buffers \([0-9]*\) -> \([0-9]*\), segments \([0-9]*\) -> \([0-9]*\).*/\2>\3,\4>\5,\6>\7/p' "$W/$n.err1")
  ins=; cyc=
  if command -v valgrind >/dev/null 2>&1 &&
     awk -v u="$us" -v m="$MAXS" 'BEGIN { exit !(m == 0 || u <= m * 1e6) }'; then
    # the cycle model's callgrind run (bench/dlc486/run.sh's): its
    # instruction total is bench/icount.sh's
    if valgrind --tool=callgrind --dump-instr=yes --collect-jumps=yes \
         --toggle-collect=rnd_render --toggle-collect=pal_make \
         --callgrind-out-file="$W/$n.cg" "$W/zbem32" $OPTS --quiet \
         -o "$W/$n.i386.pcx" "$s" > "$W/$n.cg.log" 2>&1 &&
       python3 bench/dlc486/model.py "$W/$n.cg" "$W/zbem32" "$TSV" > "$W/$n.model"; then
      ins=$(sed -n 's/^instructions=//p' "$W/$n.model")
      cyc=$(awk -F= '$1 == "clocks_core" { c = $2 } $1 == "clocks_mem" { m = $2 }
                     END { printf "%.1f", (c + m) / 33.333e6 }' "$W/$n.model")
      cmp -s "$W/$n.pcx" "$W/$n.i386.pcx" ||
        echo "spd.sh: $n: the i386 build's image differs from ./zbem's" >&2
    fi
    rm -f "$W/$n.cg"
  fi
  case " $SMALL " in *" $n "*) lim=8388608 ;; *) lim=16777216 ;; esac
  awk -v n="$n" -v us="$us" -v pk="${peak:-0}" -v red="${red:-no}" -v ins="$ins" \
      -v cyc="$cyc" -v lim="$lim" -v cpu="${cpu:--}" 'BEGIN {
    pg = (pk <= lim ? "met" : "MISSED") sprintf(" (<= %d MB)", lim / 1048576)
    if (ins == "") { i = "not measured"; t = "-"; c = "-"; tg = "not measured" }
    else { i = ins; t = sprintf("%.1f", ins / 8.5e6); c = cyc
           tg = ins / 8.5e6 <= 600 ? "met" : "MISSED" }
    printf "%-15s %9d %-16s %8.3f %6s %13s %9s %8s  %-17s %s\n", n, pk, red, us / 1e6,
      cpu, i, t, c, pg, tg }'
}

echo "SPD scenes against issue 16's goals (make bench-spd, bench/spd.sh)"
[ -n "${BENCH_REV:-}" ] && echo "engine: $BENCH_REV"
echo "date: $(date -u '+%Y-%m-%d %H:%M UTC'); machine: $(sed -n 's/^model name[^:]*: //p' /proc/cpuinfo 2>/dev/null | head -n 1), $(nproc 2>/dev/null) cores, $(uname -sm), shared"
echo "options: $OPTS (default quality); native: median of $RUNS runs; instructions counted below $MAXS s native (SPD_ICOUNT_MAX; 0: all)"
echo "peak: --stats bytes of the render kept; reduced: no, or steps:maps>maps,shadow>shadow,segments>segments"
echo "native s: ./zbem's timed region (--stats total), wall clock; cpu s: user + system of the"
echo "whole run (reading, writing too); both medians, NOISY (shared machine), for scale only"
echo "N=8500 s: i386 instructions / 8.5e6 (doc/TIMING.txt (a)); model s: cycle model with"
echo "memory (doc/TIMING.txt (b), +-30%)"
echo "goals: peak <= 16 MB (8 MB: $SMALL); N = 8500 time <= 600 s"
echo
printf '%-15s %9s %-16s %8s %6s %13s %9s %8s  %-17s %s\n' scene "peak B" reduced "native s" \
  "cpu s" instructions "N=8500 s" "model s" "peak goal" "time goal"
for s in "$@"; do row "$s"; done > "$W/table"
cat "$W/table"
echo
awk '{ g = 0   # the first met/MISSED of a row is its peak goal, the second its time goal
       for (k = 1; k <= NF; k++) if ($k == "met" || $k == "MISSED") { g++
         if ($k == "met") m++; else { x++; l = l ", " $1 (g == 1 ? " peak" : " time") } } }
     / not measured/ { u++; nl = nl " " $1 }
     / render failed| no --stats/ { f++; fl = fl " " $1 }
     END { ml = x ? " (" substr(l, 3) ")" : ""; ul = u ? " (" substr(nl, 2) ")" : ""
           printf "goals: %d met, %d missed%s; time not measured: %d%s", m, x, ml, u, ul
           printf "%s\n", f ? sprintf("; FAILED to render: %d (%s)", f, substr(fl, 2)) : "" }' "$W/table"
