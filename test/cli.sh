#!/bin/sh
# test/cli.sh -- what zbem says (issue 17 items 3, 4, 6), run from the top
# directory by make test:
#   - --help states the formats, the size limit and the exit codes
#   - every bad option or scene value: exit 2, the option or FILE:LINE,
#     what is wrong and what is accepted; --raw into a missing folder:
#     exit 1, the output's name (never a temporary's) and the system's
#     reason; warnings (T > 0, tiny shadow buffers and maps) with their
#     origin
#   - a good run: one line "zbem: wrote FILE (WxH, ...)", none with
#     --quiet; the default name is SCENE.png in the current folder
#   - a PNG render is the PCX render's picture (ImageMagick's compare;
#     skipped without it)
#   - progress: on a terminal (script(1); skipped without it) the pass, a
#     per cent and the time left, in place; never when stderr is a file
Z=${ZBEM:-./zbem}
S=scenes/paper.nff
. test/tlib.sh
tmpdir cli
[ -x "$Z" ] || { fail "zbem built" "$Z missing"; finish cli; }
skip() { echo "$1... skipped: $2"; }
# run NAME WANT_RC ARGS...: $T/err gets stderr, $rc the status
run() { n=$1; want=$2; shift 2; "$Z" "$@" >"$T/out" 2>"$T/err"; rc=$?; }
# says TEXT...: every TEXT in $T/err
says() { for w in "$@"; do grep -qF -- "$w" "$T/err" || return 1; done; }
check() {   # check NAME WANT_RC TEXT...: after run
  n=$1; want=$2; shift 2
  if [ "$rc" -eq "$want" ] && says "$@"; then ok "$n: exit $rc, '$(head -n 1 "$T/err")'"
  else fail "$n" "exit $rc (want $want): '$(head -n 1 "$T/err")'"; fi
}
scene() {   # scene FILE LINES...: a small scene with extra lines at its end
  f=$1; shift
  printf 'v\nfrom 0 -5 1\nat 0 0 0\nup 0 0 1\nangle 40\nresolution 32 24\n' > "$f"
  printf 'l 0 -3 3\nf 1 1 1 1 0 0 0 0\np 3\n-1 0 0\n1 0 0\n0 0 1\n' >> "$f"
  for l in "$@"; do printf '%s\n' "$l" >> "$f"; done
}

# ---- --help
"$Z" --help > "$T/help" 2>&1
if grep -q '1024 a side' "$T/help" && grep -q '^exit status: 0' "$T/help" &&
   grep -q '2 bad input' "$T/help" && grep -q '\.png \.pcx \.bmp \.ppm' "$T/help" &&
   grep -q "SCENE's name with .png" "$T/help"; then
  ok "--help: formats, default name, size limit, exit codes"
else fail "--help: formats, default name, size limit, exit codes" "$(head -n 3 "$T/help")"; fi

# ---- bad options: exit 2, the option, what is accepted
run q 2 -q filter=10 -o "$T/a.png" $S
check "-q filter=10" 2 "-q filter=10" "filter takes an integer from 0 to 8"
run q 2 -q curv=maybe -o "$T/a.png" $S
check "-q curv=maybe" 2 "-q curv=maybe" "on or off"
run q 2 -q shine=3 -o "$T/a.png" $S
check "-q shine=3" 2 "unknown quality key 'shine'" "shadow zem tess filter lpstep"
run q 2 -q zem -o "$T/a.png" $S
check "-q zem" 2 "not KEY=VALUE"
run e 2 --effects shadow -o "$T/a.png" $S
check "--effects shadow" 2 "--effects shadow" "'shadow'" "shadows caustics reflections highlights all none"
run e 2 --effects shadows,,caustics -o "$T/a.png" $S
check "--effects with an empty word" 2 "empty word" "shadows caustics"
run o 2 -o "$T/a.gif" $S
check "-o a.gif" 2 "-o $T/a.gif" ".png, .pcx, .bmp or .ppm"
[ ! -e "$T/a.gif" ] && ok "-o a.gif: nothing written" || fail "-o a.gif: nothing written" "$T/a.gif exists"
run r 2 --raw "$T/r.pcx" -o "$T/a.png" $S
check "--raw r.pcx" 2 "--raw $T/r.pcx" ".pfm"
run s 2 -s 2000x10 -o "$T/a.png" $S
check "-s 2000x10" 2 "-s 2000x10: bad size" "from 1 to 1024"

# ---- --raw into a missing folder: exit 1, the output named, the reason
run r 1 --raw /nonexistent-zbem/r.pfm -o "$T/a.png" $S
check "--raw /nonexistent-zbem/r.pfm" 1 "--raw /nonexistent-zbem/r.pfm:" "cannot create" "No such file or directory"
if grep -q '\.tmp\|\.zb[0-9]' "$T/err"; then fail "--raw message names no temporary" "$(cat "$T/err")"
else ok "--raw message names no temporary"; fi
run o 1 -o /nonexistent-zbem/a.png $S
check "-o /nonexistent-zbem/a.png" 1 "-o /nonexistent-zbem/a.png:" "No such file or directory"

# ---- scenes: quality key=value accepted; bad values located
scene "$T/q.nff" "quality zem=32 shadow 64"
run q 0 -o "$T/q.png" "$T/q.nff"
check "scene 'quality zem=32 shadow 64' accepted" 0 "zbem: wrote"
scene "$T/q0.nff" "quality zem=0"
run q 2 -o "$T/q.png" "$T/q0.nff"
check "scene 'quality zem=0'" 2 "$T/q0.nff:13:" "zem takes an integer from 1 to 1024" "near 'zem=0'"
scene "$T/qk.nff" "quality zen 3"
run q 2 -o "$T/q.png" "$T/qk.nff"
check "scene 'quality zen 3'" 2 "$T/qk.nff:13:" "unknown quality key (accepted: shadow zem"
scene "$T/fx.nff" "effects shadows glitter"
run q 2 -o "$T/q.png" "$T/fx.nff"
check "scene 'effects shadows glitter'" 2 "$T/fx.nff:13:" "accepted: shadows caustics" "near 'glitter'"

# ---- warnings: where they come from
scene "$T/t.nff" "f 1 1 1 1 0 0 0.5 1.5" "p 3" "-1 0 0" "1 0 0" "0 0 1"
run t 0 -o "$T/t.png" "$T/t.nff"
check "T > 0 warning" 0 "$T/t.nff:13: warning: 1 surface with T > 0" "treated as opaque"
run t 0 -q shadow=1 -o "$T/t.png" "$T/q.nff"
check "-q shadow=1 warned" 0 "zbem: -q shadow=1: warning: shadow 1" "under 16"
run t 0 -q zem=1 -o "$T/t.png" "$T/q.nff"
check "-q zem=1 warned" 0 "zbem: -q zem=1: warning: zem 1" "under 16"
scene "$T/qs.nff" "quality shadow 8"
run t 0 -o "$T/t.png" "$T/qs.nff"
check "scene 'quality shadow 8' warned" 0 "$T/qs.nff:13: warning: shadow 8"
run t 0 --effects none -q shadow=1 -q zem=1 -o "$T/t.png" "$T/q.nff"
if [ $rc -eq 0 ] && ! grep -q warning "$T/err"; then ok "tiny maps without the effects they serve: no warning"
else fail "tiny maps without the effects they serve: no warning" "exit $rc: $(head -n 1 "$T/err")"; fi

# ---- the 'wrote' line, --quiet, the default name
run w 0 -s 64x48 -o "$T/w.png" --raw "$T/w.pfm" $S
if [ $rc -eq 0 ] && [ "$(cat "$T/err")" = "zbem: wrote $T/w.png (64x48, 8-bit palettized PNG); radiance: $T/w.pfm" ] &&
   [ ! -s "$T/out" ]; then ok "one line says where the image went: '$(cat "$T/err")'"
else fail "one line says where the image went" "exit $rc: '$(cat "$T/err")'"; fi
run w 0 -s 64x48 -o "$T/w.pcx" $S
check "the 'wrote' line names the PCX" 0 "zbem: wrote $T/w.pcx (64x48, 8-bit palettized PCX)"
run w 0 --quiet -s 64x48 -o "$T/w.png" $S
if [ $rc -eq 0 ] && [ ! -s "$T/err" ] && [ ! -s "$T/out" ]; then ok "--quiet: nothing said"
else fail "--quiet: nothing said" "exit $rc: '$(cat "$T/err")'"; fi
mkdir "$T/here" && cp $S "$T/here/my.scene.nff"
(cd "$T/here" && "$OLDPWD/$Z" -s 32x24 my.scene.nff 2>err) ; rc=$?
if [ $rc -eq 0 ] && [ -f "$T/here/my.scene.png" ] && grep -q "wrote my.scene.png" "$T/here/err" &&
   [ "$(head -c 8 "$T/here/my.scene.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ]; then
  ok "default output: SCENE's name with .png in the current folder"
else fail "default output: SCENE's name with .png" "exit $rc: $(ls "$T/here" | tr '\n' ' ')"; fi

# ---- a PNG render is the PCX render's picture
"$Z" --quiet -o "$T/p.png" $S && "$Z" --quiet -o "$T/p.pcx" $S
if command -v compare >/dev/null 2>&1 && compare -version >/dev/null 2>&1; then
  ae=$(compare -metric AE "$T/p.png" "$T/p.pcx" null: 2>&1)
  [ "$ae" = 0 ] && ok "paper.nff: PNG and PCX renders are the same picture (ImageMagick compare)" \
    || fail "paper.nff: PNG and PCX renders the same picture" "compare -metric AE: $ae"
else skip "PNG and PCX renders the same picture" "no ImageMagick compare"; fi

# ---- progress: on a terminal only
# (ZBEM_PROGRESS_AFTER=0: from the start, not after a second of this
# machine's time, so the test does not depend on its speed or load)
BIG="-s 320x320 scenes/dish.nff"
if command -v script >/dev/null 2>&1 && script -qc true /dev/null >/dev/null 2>&1; then
  ZBEM_PROGRESS_AFTER=0 script -qc "$Z -o $T/big.png $BIG" /dev/null > "$T/tty" 2>&1
  if tr '\r' '\n' < "$T/tty" | grep -q '^zbem: light 1/1, [a-z ]*: *[0-9]*%, about [0-9]*:[0-9][0-9] left' &&
     grep -q "zbem: wrote $T/big.png" "$T/tty"; then
    ok "terminal: progress with pass, per cent and time left, then the 'wrote' line"
  else fail "terminal: progress with pass, per cent and time left" "$(tr '\r' '\n' < "$T/tty" | grep . | head -n 3)"; fi
else skip "terminal: progress" "no script(1)"; fi
ZBEM_PROGRESS_AFTER=0 "$Z" -o "$T/big.png" $BIG 2> "$T/err"
if [ "$(cat "$T/err")" = "zbem: wrote $T/big.png (320x320, 8-bit palettized PNG)" ]; then
  ok "stderr a file: no progress in it, only the 'wrote' line"
else fail "stderr a file: no progress in it" "$(tr '\r' '\n' < "$T/err" | head -n 2)"; fi
finish cli
