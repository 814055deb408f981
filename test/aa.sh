#!/bin/sh
# test/aa.sh -- antialiasing (quality aa=N, issue 17 item 7): aa=1 is the
# renderer as before, bit for bit (PNG and --raw, against no -q at all, on
# an edge scene and on the flat and curved mirror scenes); aa=2 blends the
# hard edges of test/aa/edge.nff (pfmtool edge: no pixel between the two
# sides of a step at aa=1, a hundred and more at aa=2) and matches zref
# -aa 2, the same 2 x 2 samples box-filtered, within 0.3% relative L1
# (measured 2026-12-18: 0.14%; aa=1 against it 0.62%) and under half of
# aa=1's error against it; the light pass and the shadow buffers do not
# depend on aa (--stats: the same shadow texel writes, lit mirror
# texels, deposits and flux; faces are built as the eye's samples ask,
# and the mirror pixels' traces count with the light pass's); the
# flat mirror (scenes/flat.nff) at aa=2 within 0.3% of zref -aa 2 (0.14%);
# sizes whose samples exceed 1024 a side and aa out of 1..4 are refused
# (exit 2, naming the option or FILE:LINE and what is accepted).
B=${B:-build}
. test/tlib.sh
tmpdir aa
S=test/aa/edge.nff
lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 <= b + 0) }'; }
for s in "$S" scenes/flat.nff scenes/ball.nff; do
  n=$(basename "$s" .nff)
  ./zbem --quiet -s 64x64 -o "$T/$n-d.png" --raw "$T/$n-d.pfm" "$s" &&
    ./zbem --quiet -s 64x64 -q aa=1 -o "$T/$n-1.png" --raw "$T/$n-1.pfm" "$s" ||
    { fail "$n renders at aa=1" "exit $?"; continue; }
  if cmp -s "$T/$n-d.png" "$T/$n-1.png" && cmp -s "$T/$n-d.pfm" "$T/$n-1.pfm"; then
    ok "$n: aa=1 is the default, bit for bit (PNG and --raw)"
  else fail "$n: aa=1 is the default, bit for bit" "the files differ"; fi
done
for a in 1 2; do
  ./zbem --quiet --stats -q aa=$a -o "$T/e$a.png" --raw "$T/e$a.pfm" "$S" > "$T/e$a.stats" 2>&1 ||
    { fail "edge renders at aa=$a" "exit $?"; finish aa; }
done
e1=$("$B/pfmtool" edge "$T/e1.pfm"); e2=$("$B/pfmtool" edge "$T/e2.pfm")
m1=$(field "$e1" mid); m2=$(field "$e2" mid)
if [ "$m1" -le 5 ] && [ "$m2" -ge 100 ]; then
  ok "edge: aa=2 blends the hard edges ($m2 pixels between a step's sides; aa=1 $m1)"
else fail "edge: aa=2 blends the hard edges" "aa=1: $e1; aa=2: $e2"; fi
if "$B/zref" -aa 2 -o "$T/r2.pfm" "$S" >/dev/null 2>&1; then
  d1=$(field "$("$B/pfmtool" cmp "$T/e1.pfm" "$T/r2.pfm")" rel_l1)
  d2=$(field "$("$B/pfmtool" cmp "$T/e2.pfm" "$T/r2.pfm")" rel_l1)
  if lt "$d2" 0.003 && lt "$d2" "$(awk -v a="$d1" 'BEGIN { print a / 2 }')"; then
    ok "edge: aa=2 within 0.3% of zref -aa 2 ($d2; aa=1 $d1)"
  else fail "edge: aa=2 within 0.3% of zref -aa 2 and under half aa=1's error" "aa=2 $d2, aa=1 $d1"; fi
else fail "zref -aa 2 renders $S" "exit $?"; fi
./zbem --quiet -s 100x100 -q aa=2 -o "$T/f2.png" --raw "$T/f2.pfm" scenes/flat.nff &&
  "$B/zref" -r 100x100 -aa 2 -o "$T/fr2.pfm" scenes/flat.nff >/dev/null 2>&1 ||
  fail "flat renders at aa=2, zbem and zref" "exit $?"
f=$(field "$("$B/pfmtool" cmp "$T/f2.pfm" "$T/fr2.pfm")" rel_l1)
if [ -n "$f" ] && lt "$f" 0.003; then ok "flat (the flat mirror's path): aa=2 within 0.3% of zref -aa 2 ($f)"
else fail "flat: aa=2 within 0.3% of zref -aa 2" "rel_l1 '$f'"; fi
# the light's passes: what --stats says of them is the same at any aa
for a in 1 2; do
  ./zbem --quiet --stats -s 64x64 -q aa=$a -o "$T/b$a.png" scenes/ball.nff 2>&1 |
    sed -n 's/.*, \([0-9]* texel writes\),.*/\1/p
            s/.*\(light pass: .* lost\);.*/\1/p; /flux/p' > "$T/b$a.lp"
done
if [ -s "$T/b1.lp" ] && cmp -s "$T/b1.lp" "$T/b2.lp"; then
  ok "ball: shadow buffers and light pass the same at aa=1 and aa=2 ($(wc -l < "$T/b1.lp") --stats lines)"
else fail "ball: shadow buffers and light pass the same at aa=1 and aa=2" "$(diff "$T/b1.lp" "$T/b2.lp" | head -4)"; fi
if grep -q "camera: aa 2: 192x192 samples" "$T/e2.stats"; then ok "--stats says the samples at aa=2"
else fail "--stats says the samples at aa=2" "$(grep camera "$T/e2.stats")"; fi
# refused
chk() {  # label, expected message part, args...
  l=$1; w=$2; shift 2
  ./zbem --quiet -o "$T/x.png" "$@" > "$T/msg" 2>&1; rc=$?
  if [ "$rc" -eq 2 ] && grep -q -- "$w" "$T/msg"; then ok "$l (exit 2: $(head -n 1 "$T/msg"))"
  else fail "$l" "exit $rc: $(cat "$T/msg")"; fi
}
chk "-q aa=5 refused" "aa takes an integer from 1 to 4" -q aa=5 "$S"
chk "-q aa=0 refused" "aa takes an integer from 1 to 4" -q aa=0 "$S"
chk "-s 600x600 -q aa=2 refused" "zbem: -q aa=2: aa 2 renders 1200x1200 samples.*at most 512x512" -s 600x600 -q aa=2 "$S"
sed 's/^resolution 96 96/resolution 400 300\nquality aa 3/' "$S" > "$T/q.nff"
chk "a scene's quality aa 3 at 400x300 refused" "q.nff:12: aa 3 renders 1200x900 samples.*at most 341x341" "$T/q.nff"
if ./zbem --quiet -s 512x512 -q aa=2 -o "$T/big.png" "$S" 2>"$T/msg"; then ok "-s 512x512 -q aa=2 renders (1024x1024 samples)"
else fail "-s 512x512 -q aa=2 renders" "$(cat "$T/msg")"; fi
finish aa
