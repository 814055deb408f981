#!/bin/sh
# test/mirgrid.sh -- curved mirrors' pixels on the 4x4 grid (src/mir.c,
# quality mirgrid, issue 15) against every pixel by its own map walk
# (mirgrid=off): on the curved mirror scenes (scenes/cup.nff, paper.nff,
# ball.nff, dish.nff) at 200x200, at a size whose blocks do not tile the
# mirror (61x47) and at aa=2, the two paths' linear radiance (--raw) agree
# within relative L1 1e-4 over the image and 0.01 in any pixel (measured
# 2026-12-18: bit for bit, 0 -- a pixel on its block's corners' triangle
# gets the very point and distance the walk gives it; a grid that took
# the first corner's triangle alone: cup 0.0015, max 0.32); and the grid path is taken: on cup and
# paper at least half the mirror pixels meet their block's corner hits
# (measured 68% and 77%), with mirgrid=off none.  Run from the top
# directory after make (./zbem, $(B)/pfmtool).
B=${B:-build}
. test/tlib.sh
tmpdir mirgrid
lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 <= b + 0) }'; }
# mirror pixels and those on their block's corner hits, from --stats
fast() { sed -n "s/.*mirror pixels \([0-9]*\) (.*; \([0-9]*\) on their 4x4 block's corner hits).*/\1 \2/p" "$1"; }
run() {   # NAME SCENE OPTIONS...: renders with mirgrid on and off, compares
  n=$1; s=$2; shift 2
  for g in on off; do
    ./zbem --quiet --stats "$@" -q mirgrid=$g -o "$T/$n-$g.pcx" --raw "$T/$n-$g.pfm" "$s" \
      > "$T/$n-$g.stats" 2>&1 || { fail "$n: zbem -q mirgrid=$g $* renders" "exit $?"; return 1; }
  done
  c=$("$B/pfmtool" cmp "$T/$n-on.pfm" "$T/$n-off.pfm")
  e=$(field "$c" rel_l1); x=$(field "$c" max_abs)
  if [ -n "$e" ] && [ -n "$x" ] && lt "$e" 0.0001 && lt "$x" 0.01; then ok "$n: grid and per-pixel paths agree ($c; $(fast "$T/$n-on.stats" | awk '{printf "%d of %d pixels on corner hits", $2, $1}'))"
  else fail "$n: grid and per-pixel paths agree within rel_l1 1e-4, max_abs 0.01" "${c:-pfmtool cmp failed}"; fi
}
for s in cup paper ball dish; do run "$s" "scenes/$s.nff" -s 200x200; done
run cup-61x47 scenes/cup.nff -s 61x47
run paper-aa2 scenes/paper.nff -s 80x80 -q aa=2
for s in cup paper; do
  set -- $(fast "$T/$s-on.stats"); m=${1:-0}; f=${2:-0}
  set -- $(fast "$T/$s-off.stats"); f0=${2:-x}
  if [ "$m" -gt 0 ] && [ $((2 * f)) -ge "$m" ] && [ "$f0" = 0 ]; then
    ok "$s: $f of $m mirror pixels on their block's corner hits (mirgrid=off: $f0)"
  else fail "$s: at least half the mirror pixels on their block's corner hits, none with mirgrid=off" "on: $f of $m, off: $f0"; fi
done
finish mirgrid
