#!/bin/sh
# bench/summary.sh -- the figures README.txt quotes, from the bench results.
#   sh bench/summary.sh [DIR]      (DIR default bench/results; make bench
#                                   runs it last) -> DIR/summary.txt
# Reads DIR/accuracy.txt (test/harness/accuracy.sh) and prints:
#  - the accuracy goals of issue 4 (caustic-region relative L1 <= 5% at
#    default quality on flat, cap, dish, ball, cup; <= 2% at the best
#    setting the bench tries, i.e. the lowest caustic error of any zbem row;
#    direct region <= 1% at default quality), each "met" or "MISSED by";
#  - a compact table per scene: default, low, high, best and the light
#    tracer's rows.
set -u
D=${1:-bench/results}
A=$D/accuracy.txt
[ -f "$A" ] || { echo "summary.sh: $A missing (make bench)" >&2; exit 2; }
{
  echo "# summary of $A ($(sed -n '1s/^# accuracy.sh \([0-9-]*\).*/\1/p' "$A"))"
  echo "# goals (issue 4 item 5): caustic rel L1 <= 0.05 at default, <= 0.02 at the"
  echo "# best setting tried; direct rel L1 <= 0.01 at default"
  awk '
    $1 ~ /^#/ || $1 == "scene" || $4 == "FAILED" || $2 != "zbem" { next }
    $3 == "default" { dc[$1] = $7; dd[$1] = $9 }
    { if (!($1 in bc) || $7 < bc[$1]) { bc[$1] = $7; bl[$1] = $3 } }
    END {
      split("flat cap dish ball cup", g, " ")
      for (i = 1; i <= 5; i++) {
        s = g[i]
        if (!(s in dc)) { printf "%-5s not measured\n", s; continue }
        printf "%-5s caustic default %.4f %s; best %.4f (%s) %s; direct default %.4f %s\n", s,
          dc[s], dc[s] <= 0.05 ? "met" : sprintf("MISSED by %.4f", dc[s] - 0.05),
          bc[s], bl[s], bc[s] <= 0.02 ? "met" : sprintf("MISSED by %.4f", bc[s] - 0.02),
          dd[s], dd[s] <= 0.01 ? "met" : sprintf("MISSED by %.4f", dd[s] - 0.01)
      }
    }' "$A"
  echo
  printf '%-6s %-7s %-16s %9s %8s %8s %8s %8s %7s\n' scene tool setting time_s dlc_s caus_rl1 dir_rl1 mir_rl1 psnr
  awk '
    $1 ~ /^#/ || $1 == "scene" { next }
    $2 == "ltrace" || $3 == "default" || $3 == "low" || $3 == "high" || $3 == "best" {
      printf "%-6s %-7s %-16s %9.4f %8s %8.4f %8.4f %8.4f %7.2f\n", $1, $2, $3, $4, $6, $7, $9, $10, $11 }' "$A"
  echo
  echo "# -q err=P (issue 14 item 7): the kept picture's errors against zref, each"
  echo "# region's within P or not; cost against default (same run, instructions)"
  awk '
    $1 ~ /^#/ || $1 == "scene" || $4 == "FAILED" || $2 != "zbem" { next }
    $3 == "default" { di[$1] = $5 }
    $3 ~ /^err=/ { n++; row[n] = $0 }
    END {
      for (i = 1; i <= n; i++) {
        split(row[i], f, " "); p = substr(f[3], 5) + 0; w = "within"; k = ""
        for (j = 7; j <= 10; j++) {
          if (j == 8) continue
          if (f[j] != "-" && f[j] + 0 > p) { w = "OVER"; k = k " " (j == 7 ? "caustic" : j == 9 ? "direct" : "mirror") }
        }
        printf "%-6s %-9s caustic %s direct %s mirror %s: %s%s; %.1fx default'"'"'s instructions\n", f[1], f[3], f[7], f[9], f[10], w, k,
          (f[1] in di && di[f[1]] > 0) ? f[5] / di[f[1]] : 0
      }
    }' "$A"
  echo
  grep '^# speed-up' "$A"
} > "$D/summary.txt"
cat "$D/summary.txt"
