#!/bin/sh
# test/preset.sh -- the presets (-q preset=low|default|high|best, issue 14
# item 7): each is exactly the knobs it stands for (bench/README.txt
# measures them under those names); a later knob overrides a preset and a
# preset overrides earlier knobs; a scene's 'quality preset NAME' is the
# same as -q preset=NAME; a bad name is exit 2 with the option or
# FILE:LINE and the accepted names.  -q err=P: the presets in turn until
# two agree within P (the finer kept), else a warning and the finer of the
# closest pair; bad values exit 2.
Z=${ZBEM:-./zbem}
S=scenes/dish.nff
. test/tlib.sh
tmpdir preset
[ -x "$Z" ] || { fail "zbem built" "$Z missing"; finish preset; }
r() { o=$1; shift; "$Z" --quiet -s 48x48 "$@" -o "$T/$o.pcx" "$S" 2>"$T/$o.err"; }
same() {   # same NAME A B: the two renders are the same picture
  if cmp -s "$T/$2.pcx" "$T/$3.pcx"; then ok "$1"
  else fail "$1" "$T/$2.pcx and $T/$3.pcx differ"; fi
}
r none
r low -q preset=low;         r lowk -q zem=32 -q shadow=128 -q tess=8
r def -q preset=default
r high -q preset=high;       r highk -q zem=128 -q shadow=512 -q tesserr=1
r best -q preset=best
r bestk -q zem=256 -q shadow=1024 -q tesserr=0.5 -q filter=2 -q lpstep=1
same "preset=low is zem=32 shadow=128 tess=8" low lowk
same "preset=default is no knob" def none
same "preset=high is zem=128 shadow=512 tesserr=1" high highk
same "preset=best is zem=256 shadow=1024 tesserr=0.5 filter=2 lpstep=1" best bestk
if cmp -s "$T/low.pcx" "$T/high.pcx"; then fail "presets differ" "low and high are the same picture"
else ok "presets differ (low is not high)"; fi
r later -q preset=high -q zem=64
r laterk -q shadow=512 -q tesserr=1
same "a later knob overrides the preset" later laterk
r earlier -q zem=16 -q lpstep=1 -q preset=high
same "the preset overrides earlier knobs" earlier high
sed 's/^v$/quality preset high\nv/' "$S" > "$T/q.nff"
if ! grep -q '^quality preset high' "$T/q.nff"; then fail "scene statement" "no quality line written"
else
  "$Z" --quiet -s 48x48 -o "$T/scene.pcx" "$T/q.nff" 2>"$T/scene.err"
  same "scene 'quality preset high' is -q preset=high" scene high
fi
"$Z" -s 48x48 -q preset=fast -o "$T/bad.pcx" "$S" 2>"$T/bad.err"; rc=$?
if [ $rc -eq 2 ] && grep -q "preset=fast" "$T/bad.err" && grep -q "low, default, high or best" "$T/bad.err" && [ ! -f "$T/bad.pcx" ]
then ok "-q preset=fast: exit 2, '$(head -n 1 "$T/bad.err")'"
else fail "-q preset=fast" "exit $rc: '$(head -n 1 "$T/bad.err")'"; fi
sed 's/^v$/quality preset fast\nv/' "$S" > "$T/b.nff"
l=$(grep -n '^quality preset fast' "$T/b.nff" | cut -d: -f1)
"$Z" -s 48x48 -o "$T/bad2.pcx" "$T/b.nff" 2>"$T/bad2.err"; rc=$?
if [ $rc -eq 2 ] && grep -q "b.nff:$l:" "$T/bad2.err" && grep -q "low, default, high or best" "$T/bad2.err"
then ok "quality preset fast: exit 2, '$(head -n 1 "$T/bad2.err")'"
else fail "quality preset fast" "exit $rc: '$(head -n 1 "$T/bad2.err")'"; fi
# ---- -q err=P (tgt.h): presets from low on until two in a row differ by
# at most P; the finer one is kept
"$Z" -s 48x48 -q err=0.5 -o "$T/e5.pcx" "$S" 2>"$T/e5.err"; rc=$?
if [ $rc -eq 0 ] && grep -q "preset default kept (low differs from it by" "$T/e5.err" && cmp -s "$T/e5.pcx" "$T/def.pcx"
then ok "err=0.5: low and default agree within 50%: default's picture kept"
else fail "err=0.5" "exit $rc: '$(head -n 1 "$T/e5.err")'"; fi
"$Z" -s 48x48 --stats -q err=0.001 -o "$T/e0.pcx" "$S" 2>"$T/e0.err"; rc=$?
kept=$(sed -n 's/.*err target: 4 renders in [0-9]* us, preset \([a-z]*\) kept, not reached.*/\1/p' "$T/e0.err")
# the kept preset is the finer of the closest pair (stats: "A against B: caustic X% direct Y% mirror Z%")
want=$(awk '/ against / && /caustic/ { m = 0; for (i = 1; i <= NF; i++) if ($i ~ /%$/) { v = $i + 0; if (v > m) m = v }
                                         if (best == "" || m < best) { best = m; fin = $3; sub(":", "", fin) } }
            END { print fin }' "$T/e0.err")
case $kept in low) kp=low;; default) kp=def;; high) kp=high;; best) kp=best;; *) kp=none;; esac
if [ $rc -eq 0 ] && grep -q "warning: .*err 0.0010 not reached: preset $kept kept" "$T/e0.err" && [ -n "$kept" ] &&
   [ "$kept" = "$want" ] && cmp -s "$T/e0.pcx" "$T/$kp.pcx"
then ok "err=0.001 not reached: warned, 4 renders, the closest pair's finer ($kept) kept"
else fail "err=0.001" "exit $rc, kept '$kept', closest pair's finer '$want': '$(grep -m1 warning "$T/e0.err")'"; fi
for v in 0 0.0005 0.6 abc; do
  "$Z" -s 48x48 -q err=$v -o "$T/eb.pcx" "$S" 2>"$T/eb.err"; rc=$?
  if [ $rc -eq 2 ] && grep -q "err takes a relative error from 0.001 to 0.5" "$T/eb.err" && [ ! -f "$T/eb.pcx" ]
  then ok "-q err=$v: exit 2"
  else fail "-q err=$v" "exit $rc: '$(head -n 1 "$T/eb.err")'"; fi
done
finish preset
