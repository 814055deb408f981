#!/bin/sh
# test/surf.sh -- issue 16: a reflector is a surface (src/srf.c), and the
# memory budget (--mem, 'memory', rnd_render's ladder).  Run from the top
# directory after make zbem.
#   grouping: test/mirror/tess_ball.nff's sphere of 48 pp patches is one
#     reflector ("a surface of 48 primitives"), its mirror cube six (the
#     creases split it), its wall of two coplanar polygons one planar
#     reflector of 4 triangles: 8 in all; bench/scenes/spd/balls_s1_tess.nff
#     (480 patches, 10 spheres) has 10 reflectors, as balls_s1.nff has.
#   budget: a tight --mem still renders (exit 0, an image) with a warning
#     naming what was reduced, --stats' "reduced" line and a peak within
#     the budget; 'memory SIZE' in the scene does the same; a budget that
#     nothing fits fails with exit 1, a message and no image; a bad size
#     is bad input (exit 2, the option or FILE:LINE named).
#   tessellated as accurate as curved: balls_s1_tess (480 pp patches)
#     against balls_s1's zref at 80x80 (shadows, caustics, reflections):
#     relative L1 over zref's masks of mirror, caustic and direct each
#     within 1.15 times balls_s1's own (measured 2026-12-18: curved 5.0% /
#     1.4% / 0.115%; the patches as flat facets, before pch.c: 14.1% /
#     4.0% / 0.222%; cut onto their surface, light kept per surface: 6.4%
#     / 2.2% / 0.133%; one mesh across the seams, every patch's light
#     kept, the back lit only from behind, patches cut by the curved
#     surfaces' turn bound: 4.8% / 1.5% / 0.117%).  Needs $B/zref and
#     $B/zbem-cmp (OpenEXR), else skipped.
B=${B:-build}
. test/tlib.sh
tmpdir surf
Z=./zbem
S=test/mirror/tess_ball.nff
B1=bench/scenes/spd/balls_s1.nff
BT=bench/scenes/spd/balls_s1_tess.nff

# --- grouping ---
out=$("$Z" --stats -o "$T/tb.pcx" "$S" 2>&1); rc=$?
nr=$(printf '%s\n' "$out" | sed -n 's/.* \([0-9]*\) reflectors$/\1/p')
if [ $rc -eq 0 ] && [ "$nr" = 8 ] &&
   printf '%s\n' "$out" | grep -q "reflector 0 (line 25): a surface of 48 primitives, map" &&
   [ "$(printf '%s\n' "$out" | grep -c '^  reflector .*planar, exact')" -eq 7 ] &&
   printf '%s\n' "$out" | grep -q "planar reflector 6 (line 249): exact, 1 primitives, 4 triangles"; then
  ok "tess_ball: the 48 patches are one reflector, the cube six, the wall one ($nr in all)"
else
  fail "tess_ball: 48 patches one reflector, cube six, wall one" "rc $rc, $nr reflectors"
fi
for s in "$B1" "$BT"; do
  out=$("$Z" -s 48x48 -q zem=16 --stats -o "$T/b.pcx" "$s" 2>&1); rc=$?
  nr=$(printf '%s\n' "$out" | sed -n 's/.* \([0-9]*\) reflectors$/\1/p')
  ns=$(printf '%s\n' "$out" | grep -c 'a surface of 48 primitives')
  want=0; [ "$s" = "$BT" ] && want=10
  if [ $rc -eq 0 ] && [ "$nr" = 10 ] && [ "$ns" -eq $want ]; then
    ok "$(basename "$s"): 10 reflectors ($ns surfaces of 48 patches)"
  else
    fail "$(basename "$s"): 10 reflectors" "rc $rc, $nr reflectors, $ns surfaces of 48"
  fi
done

# --- the budget ---
# balls_s1 at 100x100 needs about 7 MB as asked; 3M makes it coarser
out=$("$Z" -s 100x100 --mem 3M --stats -o "$T/tight.pcx" "$B1" 2>&1); rc=$?
peak=$(printf '%s\n' "$out" | sed -n 's/.*memory: peak \([0-9]*\) bytes of a budget of 3145728.*/\1/p')
if [ $rc -eq 0 ] && [ -s "$T/tight.pcx" ] &&
   printf '%s\n' "$out" | grep -q "^zbem: warning: .*balls_s1.nff does not fit in 3145728 bytes.*environment maps of [0-9]* texels a face (not 64)" &&
   printf '%s\n' "$out" | grep -q "memory: reduced [0-9]* times to fit" &&
   [ -n "$peak" ] && [ "$peak" -le 3145728 ]; then
  ok "--mem 3M: a warning, still rendered, peak $peak <= 3145728"
else
  fail "--mem 3M: a warning and still renders" "rc $rc: $(printf '%s\n' "$out" | grep -E 'warning|reduced|peak|zbem:' | head -n 3)"
fi
out=$("$Z" -s 100x100 --quiet --mem 3M -o "$T/quiet.pcx" "$B1" 2>&1); rc=$?
if [ $rc -eq 0 ] && [ -z "$out" ] && cmp -s "$T/quiet.pcx" "$T/tight.pcx"; then
  ok "--mem 3M --quiet: no warning, the same image"
else
  fail "--mem 3M --quiet" "rc $rc '$out'"
fi
# the same budget from the scene: memory 3M, and -q mem=3M
{ echo "memory 3M"; cat "$B1"; } > "$T/m.nff"
"$Z" -s 100x100 -o "$T/stmt.pcx" "$T/m.nff" 2>"$T/err"; rc=$?
"$Z" -s 100x100 -q mem=3M -o "$T/q.pcx" "$B1" 2>/dev/null; rq=$?
if [ $rc -eq 0 ] && grep -q "does not fit in 3145728 bytes" "$T/err" &&
   cmp -s "$T/stmt.pcx" "$T/tight.pcx" && [ $rq -eq 0 ] && cmp -s "$T/q.pcx" "$T/tight.pcx"; then
  ok "'memory 3M' and -q mem=3M: the same warning and image as --mem 3M"
else
  fail "'memory 3M' in the scene" "rc $rc rq $rq '$(cat "$T/err")'"
fi
# --mem overrides the scene's statement
"$Z" -s 100x100 --mem 64M -o "$T/big.pcx" "$T/m.nff" 2>"$T/err"; rc=$?
"$Z" -s 100x100 -o "$T/def.pcx" "$B1" 2>/dev/null
if [ $rc -eq 0 ] && ! grep -q warning "$T/err" && cmp -s "$T/big.pcx" "$T/def.pcx"; then
  ok "--mem 64M overrides 'memory 3M': no warning, the image as asked"
else
  fail "--mem overrides 'memory'" "rc $rc '$(cat "$T/err")'"
fi
# a budget nothing fits: exit 1, a message, no image
out=$("$Z" -s 100x100 --mem 300K -o "$T/none.pcx" "$B1" 2>&1); rc=$?
if [ $rc -eq 1 ] && [ ! -e "$T/none.pcx" ] &&
   printf '%s\n' "$out" | grep -q "^zbem: $B1: out of memory: 307200 bytes (--mem or 'memory') do not hold this render, not even with maps of 4 and shadow buffers of 32"; then
  ok "--mem 300K: exit 1, '$out'"
else
  fail "--mem 300K: exit 1 and a message" "rc $rc '$out'"
fi
# bad sizes: exit 2 naming the option or FILE:LINE
for m in 0 16Q -5 4G 99999999999; do
  out=$("$Z" --mem "$m" -o "$T/bad.pcx" "$B1" 2>&1); rc=$?
  if [ $rc -eq 2 ] && [ ! -e "$T/bad.pcx" ] && printf '%s\n' "$out" | grep -q "^zbem: --mem $m: not a size; accepted: bytes, or with K, M or G"; then
    ok "--mem $m: exit 2"
  else
    fail "--mem $m: exit 2" "rc $rc '$(printf '%s\n' "$out" | head -n 1)'"
  fi
done
{ echo "memory 12X"; cat "$B1"; } > "$T/bad.nff"
"$Z" -o "$T/bad.pcx" "$T/bad.nff" 2>"$T/err"; rc=$?
if [ $rc -eq 2 ] && grep -q "bad.nff:1: memory wants a size.* near '12X'" "$T/err"; then
  ok "memory 12X: exit 2, '$(cat "$T/err")'"
else
  fail "memory 12X: exit 2 with FILE:LINE" "rc $rc '$(cat "$T/err")'"
fi
# --- tessellated as accurate as curved ---
if [ -x "$B/zref" ] && [ -x "$B/zbem-cmp" ]; then
  lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 <= b + 0) }'; }
  if "$B/zref" -r 80x80 -o "$T/ref.pfm" -c "$T/ref" "$B1" >/dev/null 2>&1; then
    for s in "$B1" "$BT"; do
      "$Z" --quiet -s 80x80 --effects shadows,caustics,reflections -o "$T/x.pcx" \
        --raw "$T/$(basename "$s" .nff).pfm" "$s"
    done
    # relative L1 of render $1 over zref's mask channel $2 (0 caustic, 1 direct, 2 mirror)
    err() { field "$("$B/zbem-cmp" compare "$T/$1.pfm" "$T/ref.pfm" -m "$T/ref_mask.pfm" -mc "$2")" rel_l1; }
    tm=$(err balls_s1_tess 2); tc=$(err balls_s1_tess 0); td=$(err balls_s1_tess 1)
    cm=$(err balls_s1 2); cc=$(err balls_s1 0); cd=$(err balls_s1 1)
    msg="mirror $tm, caustic $tc, direct $td (curved $cm, $cc, $cd)"
    m15() { awk -v a="$1" 'BEGIN { print a * 1.15 }'; }
    if lt "$tm" "$(m15 "$cm")" && lt "$tc" "$(m15 "$cc")" && lt "$td" "$(m15 "$cd")"; then
      ok "balls_s1_tess against balls_s1's zref: $msg"
    else
      fail "balls_s1_tess against balls_s1's zref within 1.15 times the curved's" "$msg"
    fi
  else
    fail "zref renders $B1" "exit $?"
  fi
else
  echo "balls_s1_tess against zref: skipped (no $B/zref or $B/zbem-cmp)"
fi
finish surf
