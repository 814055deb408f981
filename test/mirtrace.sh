#!/bin/sh
# test/mirtrace.sh -- a curved mirror's pixels traced on the mesh where
# that costs less than its map (quality mirtrace, src/mir.c mir_cheaper):
# - test/mirtrace/spheres96.nff (96 small mirror spheres at 120x120): most
#   reflectors are traced on the mesh, and what they show is nearer to
#   zref's (pixel centres, its mirror mask) than their maps' 8-texel
#   walks show (measured 2026-12-18: 4.19% against mirtrace=map's 5.69%);
# - cup.nff (11,259 mirror pixels of 2 reflectors): the maps stay;
# - spheres96 counts no fixed-point overflow (--stats);
# - mirtrace=map: no pixel traced on the mesh; a bad value: exit 2.
# Needs $(B)/zref and $(B)/zbem-cmp (OpenEXR: test/tests.mk runs it only
# with it).  Run from the top directory after make.
B=${B:-build}
. test/tlib.sh
tmpdir mirtrace
lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 <= b + 0) }'; }
S=test/mirtrace/spheres96.nff
cast() { sed -n 's/.*traced on the mesh, not a map (mirtrace=auto): \([0-9]*\), of \([0-9]*\) reflectors (the.*/\2/p'; }
if ! "$B/zref" -r 120x120 -o "$T/ref.pfm" -c "$T/ref" "$S" >/dev/null 2>&1; then
  fail "zref renders $S" "exit $?"
else
  for q in auto map; do
    out=$(./zbem --stats -s 120x120 -q mirtrace=$q -o "$T/$q.pcx" --raw "$T/$q.pfm" "$S" 2>&1) ||
      fail "zbem renders $S (mirtrace=$q)" "exit $?"
    eval "n_$q=\$(printf '%s\n' \"\$out\" | cast)"
    eval "v_$q=\$(printf '%s\n' \"\$out\" | sed -n 's/.*overflows: \([0-9]*\).*/\1/p')"
    m=$("$B/zbem-cmp" compare "$T/$q.pfm" "$T/ref.pfm" -m "$T/ref_mask.pfm" -mc 2)
    eval "e_$q=\$(field \"\$m\" rel_l1)"
  done
  if [ "${n_auto:-0}" -ge 60 ] && [ -z "$n_map" ]; then
    ok "spheres96: $n_auto of 97 reflectors traced on the mesh (auto), none with mirtrace=map"
  else
    fail "spheres96: most reflectors traced on the mesh, none with mirtrace=map" "auto '$n_auto', map '$n_map'"
  fi
  # a ray's plane met far off a triangle is not weighed (the run's sphere
  # first): its barycentrics would saturate, counted as overflows (4 here
  # before, 22 on rings_s1)
  if [ "$v_auto" = 0 ]; then ok "spheres96: no overflow counted with the mesh traced"
  else fail "spheres96: no overflow counted with the mesh traced" "overflows '$v_auto'"; fi
  # the mesh's hits are exact: clearly nearer zref than the maps' walks
  lim=$(awk -v m="$e_map" 'BEGIN { print m * 0.85 }')
  if [ -s "$T/ref_mask.pfm" ] && [ -n "$e_auto" ] && [ -n "$e_map" ] &&
     lt "$e_auto" 0.05 && lt "$e_auto" "$lim"; then
    ok "spheres96: mirror pixels within 5% of zref ($e_auto), below 0.85 x mirtrace=map's ($e_map)"
  else
    fail "spheres96: mirror pixels within 5% of zref and below 0.85 x the maps'" "auto $e_auto, map $e_map"
  fi
fi
out=$(./zbem --stats -s 200x200 -o "$T/cup.pcx" scenes/cup.nff 2>&1); rc=$?
if [ $rc -eq 0 ] && [ -z "$(printf '%s\n' "$out" | cast)" ] &&
   printf '%s\n' "$out" | grep -q "mirror pixels 11259"; then
  ok "cup: its 11,259 mirror pixels keep their maps"
else
  fail "cup: its mirror pixels keep their maps" "rc $rc: $(printf '%s\n' "$out" | grep 'mirror pixels')"
fi
out=$(./zbem -q mirtrace=mesh -o "$T/x.pcx" scenes/cup.nff 2>&1); rc=$?
if [ $rc -eq 2 ] && printf '%s\n' "$out" | grep -q "mirtrace takes auto or map"; then
  ok "mirtrace=mesh: exit 2, says what it takes"
else
  fail "mirtrace=mesh: exit 2 with what it takes" "rc $rc: $out"
fi
finish mirtrace
