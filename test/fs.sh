#!/bin/sh
# test/fs.sh -- output safety (issue 11, cases A-J), run from the top
# directory by make test:
#   A  symlinks planted at the old fixed temporary names and at the next
#      temporary names this very run will try: nothing written through
#      them, the image lands in the target as a new file
#   B  unrelated files with temporary-like names are left alone
#   C  --raw onto a folder: refused before any work (exit 1, the message
#      names the PFM), the existing PCX untouched
#   D  -o onto an empty folder: refused (exit 1), the folder stays
#   E  output paths and names over 258 characters: written whole where
#      asked, nothing made or lost in the parent folder
#   F  the output folder is a mount point (root and mount; else skipped)
#   G  two runs writing one output name: the file is one complete image,
#      the last renamed; x.pcx and x.pcX do not meet (strace; else skipped)
#   H  --dump into a missing folder: one message, exit 1, nothing written
#   I  SIGTERM and SIGINT while the image or the --dump files are written
#      (writes slowed by strace; else skipped), SIGXFSZ (ulimit -f): no
#      temporary left, the old output as it was
#   J  views the renderer cannot take: exit 2 with FILE:LINE, or naming
#      -s; the limit each message states renders
Z=${ZBEM:-./zbem}
S=scenes/paper.nff
R=scenes/room.nff
. test/tlib.sh
tmpdir fs
[ -x "$Z" ] || { fail "zbem built" "$Z missing"; finish fs; }
D=$T/d
mkdir -p "$D"
pcx() { [ -f "$1" ] && [ ! -L "$1" ] && [ "$(head -c 4 "$1" | od -An -tx1 | tr -d ' ')" = 0a050108 ]; }
listing() { (cd "$1" && ls -A | sort | tr '\n' ' '); }
temps() { ls -A "$1" | grep '\.tmp$' | tr '\n' ' '; }
has_strace=0
DEFSIG=
command -v strace >/dev/null 2>&1 && command -v pgrep >/dev/null 2>&1 &&
  strace -o /dev/null true 2>/dev/null && has_strace=1
skip() { echo "$1... skipped: $2"; }

# ---- A, B: a run whose pid is known before it starts (sh -c ... exec
# waits on a fifo), so that its temporary names can be planted first
# (name: the target's, then .zbPID-N.tmp; N counts every try)
mkfifo "$T/gate"
printf 'VICTIM\n' >"$D/victim"
printf 'MINE\n' >"$D/out.pc~"
ln -s victim "$D/out.~pc"
sh -c 'read x < "$0"; exec "$@"' "$T/gate" "$Z" --quiet -s 16x16 -o "$D/out.pcx" "$S" \
  2>"$T/err" &
pid=$!
k=1
while [ $k -le 20 ]; do ln -s victim "$D/out.pcx.zb$pid-$k.tmp"; k=$((k + 1)); done
printf 'MINE\n' >"$D/out.pcx.zb$pid-21.tmp"
echo go >"$T/gate"
wait $pid; rc=$?
links=$(find "$D" -name "out.pcx.zb$pid-*.tmp" -type l | wc -l)
if [ $rc -eq 0 ] && pcx "$D/out.pcx" && [ "$(cat "$D/victim")" = VICTIM ] &&
   [ -L "$D/out.~pc" ] && [ "$links" -eq 20 ]; then
  ok "A: symlinks at out.~pc and at the run's next 20 temporary names: victim untouched, out.pcx a new PCX"
else
  fail "A: planted symlinks" "rc $rc, victim '$(head -c 8 "$D/victim")', $links links, out.pcx: $(ls -l "$D/out.pcx" 2>&1)"
fi
if [ "$(cat "$D/out.pc~")" = MINE ] && [ "$(cat "$D/out.pcx.zb$pid-21.tmp")" = MINE ]; then
  ok "B: files named out.pc~ and like the run's temporaries are left as they were"
else
  fail "B: unrelated files kept" "out.pc~: $(cat "$D/out.pc~" 2>&1)"
fi
rm -rf "$D"; mkdir "$D"

# a render leaves nothing but its outputs
"$Z" --quiet -s 16x16 -o "$D/n.pcx" --raw "$D/n.pfm" "$S"; rc=$?
[ $rc -eq 0 ] && [ "$(listing "$D")" = "n.pcx n.pfm " ] && ok "a good run leaves its two outputs and nothing else" \
  || fail "a good run leaves only its outputs" "rc $rc: $(listing "$D")"
rm -f "$D"/*

# ---- C, D: folders where an output should go
printf 'OLD\n' >"$D/k.pcx"
mkdir -p "$D/k.pfm/sub"
"$Z" --quiet -s 16x16 -o "$D/k.pcx" --raw "$D/k.pfm" "$S" 2>"$T/err"; rc=$?
if [ $rc -eq 1 ] && [ "$(cat "$D/k.pcx")" = OLD ] && [ -d "$D/k.pfm/sub" ] &&
   grep -q "k.pfm: is a folder" "$T/err" && ! grep -q "k.pcx" "$T/err" &&
   [ "$(listing "$D")" = "k.pcx k.pfm " ]; then
  ok "C: --raw onto a folder: exit 1, '$(head -n 1 "$T/err")', k.pcx untouched"
else
  fail "C: --raw onto a folder" "rc $rc, k.pcx '$(head -c 3 "$D/k.pcx")', '$(head -n 1 "$T/err")', $(listing "$D")"
fi
mkdir "$D/e.pcx"
"$Z" --quiet -s 16x16 -o "$D/e.pcx" "$S" 2>"$T/err"; rc=$?
[ $rc -eq 1 ] && [ -d "$D/e.pcx" ] && grep -q "e.pcx: is a folder" "$T/err" &&
  ok "D: -o onto an empty folder: exit 1, '$(head -n 1 "$T/err")', the folder stays" ||
  fail "D: -o onto an empty folder" "rc $rc, e.pcx: $(ls -ld "$D/e.pcx" 2>&1), '$(head -n 1 "$T/err")'"
rm -rf "$D"; mkdir "$D"

# ---- E: long paths and names
L=$(printf 'd%.0s' $(seq 1 250))
mkdir -p "$D/lp/$L"
O=$D/lp/$L/x.pcx
V="$(printf '%s' "$O" | cut -c1-257)~"       # the old code's cut-short name
printf 'VICTIM\n' >"$V"
before=$(listing "$D/lp")
"$Z" --quiet -s 16x16 -o "$O" "$S" 2>"$T/err"; rc=$?
if [ $rc -eq 0 ] && pcx "$O" && [ "$(cat "$V")" = VICTIM ] && [ "$(listing "$D/lp")" = "$before" ] &&
   [ "$(listing "$D/lp/$L")" = "x.pcx " ]; then
  ok "E: a ${#O}-character path: written whole there, the parent folder as it was"
else
  fail "E: long path" "rc $rc '$(head -n 1 "$T/err")', parent: $(listing "$D/lp" | cut -c1-80)"
fi
N=$(printf 'n%.0s' $(seq 1 250)).pcx
M=$(printf 'm%.0s' $(seq 1 100))
mkdir "$D/lp/$L/$M"
"$Z" --quiet -s 16x16 -o "$D/$N" --dump "$D/lp/$L/$M/p" "$S" 2>"$T/err"; rc=$?
nd=$(ls "$D/lp/$L/$M" | grep -c '^p-.*pcx$')
[ $rc -eq 0 ] && pcx "$D/$N" && [ "$nd" -gt 0 ] && [ -z "$(temps "$D")$(temps "$D/lp/$L/$M")" ] &&
  ok "E: a 254-character file name and ${#D}+370-character --dump names: written ($nd dumps)" ||
  fail "E: long names" "rc $rc '$(head -n 1 "$T/err")', $nd dumps"
rm -rf "$D"; mkdir "$D"

# ---- F: the output folder is a mount point (another file system)
if [ "$(id -u)" != 0 ] || ! command -v mount >/dev/null 2>&1; then
  skip "F: mount point" "needs root and mount"
elif ! { mkdir -p "$D/lp/$L" && mount -t tmpfs -o size=4m tmpfs "$D/lp/$L" 2>/dev/null; }; then
  skip "F: mount point" "mount -t tmpfs failed here"
else
  printf 'OLD\n' >"$D/lp/$L/x.pcx"
  "$Z" --quiet -s 16x16 -o "$D/lp/$L/x.pcx" --raw "$D/lp/$L/x.pfm" "$S" 2>"$T/err"; rc=$?
  got=$(listing "$D/lp/$L"); par=$(listing "$D/lp")
  pcx "$D/lp/$L/x.pcx"; new=$?
  umount "$D/lp/$L"
  [ $rc -eq 0 ] && [ $new -eq 0 ] && [ "$got" = "x.pcx x.pfm " ] && [ "$par" = "$L " ] &&
    ok "F: output folder a mount point: exit 0, x.pcx replaced, nothing else on either side" ||
    fail "F: mount point" "rc $rc '$(head -n 1 "$T/err")', inside: $got"
fi
rm -rf "$D"; mkdir "$D"

# slow: zbem with every write(2) delayed by $1 microseconds (strace)
slow() { d=$1; shift; strace -f -o /dev/null -e trace=write -e inject=write:delay_enter="$d" "$@"; }
# first_bytes FILE-GLOB-DIR: wait (up to 20 s) until a temporary in $1 has data
first_bytes() {
  i=0
  while [ $i -lt 2000 ]; do
    for f in "$1"/*.tmp; do [ -s "$f" ] && return 0; done
    sleep 0.01; i=$((i + 1))
  done
  return 1
}

# ---- G: two runs, one output name (and x.pcx / x.pcX)
if [ $has_strace -eq 0 ]; then
  skip "G: two runs on one name" "no strace (writes cannot be slowed)"
else
  "$Z" --quiet -s 256x256 -o "$T/paper.pcx" "$S"
  "$Z" --quiet -s 256x256 -o "$T/room.pcx" "$R"
  for second in x.pcx x.pcX; do
    slow 100000 "$Z" --quiet -s 256x256 -o "$D/x.pcx" "$S" 2>/dev/null & p=$!
    first_bytes "$D"; seen=$?
    "$Z" --quiet -s 256x256 -o "$D/$second" "$R"; rc2=$?
    wait $p; rc1=$?
    if [ $second = x.pcx ]; then
      [ $seen -eq 0 ] && [ $rc1 -eq 0 ] && [ $rc2 -eq 0 ] && cmp -s "$D/x.pcx" "$T/paper.pcx" &&
        [ -z "$(temps "$D")" ] &&
        ok "G: two runs on x.pcx at once: both exit 0, x.pcx is the whole image of the run that renamed last" ||
        fail "G: two runs on one name" "seen $seen, rc $rc1 $rc2, $(cmp "$D/x.pcx" "$T/paper.pcx" 2>&1)"
    else
      [ $seen -eq 0 ] && [ $rc1 -eq 0 ] && [ $rc2 -eq 0 ] && cmp -s "$D/x.pcx" "$T/paper.pcx" &&
        cmp -s "$D/x.pcX" "$T/room.pcx" && [ -z "$(temps "$D")" ] &&
        ok "G: x.pcx and x.pcX at once: each its own whole image" ||
        fail "G: x.pcx and x.pcX" "seen $seen, rc $rc1 $rc2"
    fi
    rm -f "$D"/*
  done
fi

# ---- H: --dump into a missing folder
printf 'OLD\n' >"$D/keep.pcx"
"$Z" --quiet -s 16x16 --dump "$D/nodir/p" -o "$D/keep.pcx" "$S" 2>"$T/err"; rc=$?
[ $rc -eq 1 ] && [ "$(wc -l <"$T/err")" -eq 1 ] && [ "$(cat "$D/keep.pcx")" = OLD ] &&
  [ "$(listing "$D")" = "keep.pcx " ] &&
  ok "H: --dump into a missing folder: exit 1, one message ('$(cat "$T/err")'), nothing written" ||
  fail "H: --dump into a missing folder" "rc $rc, $(wc -l <"$T/err") messages, $(listing "$D")"
"$Z" --quiet -s 16x16 --dump "$D/p" -o "$D/keep.pcx" "$S" 2>"$T/err"; rc=$?
nd=$(ls "$D" | grep -c '^p-.*\.pcx$')
[ $rc -eq 0 ] && [ "$nd" -ge 6 ] && pcx "$D/keep.pcx" && [ -z "$(temps "$D")" ] &&
  ok "H: --dump into a folder: exit 0, $nd dump files and the image" ||
  fail "H: --dump" "rc $rc, $nd dumps '$(head -n 1 "$T/err")'"
rm -rf "$D"; mkdir "$D"

# ---- I: signals
# killed SIG WHAT OPTS...: a run (pid known: sh -c exec) whose writes are
# slowed, sent SIG once its first temporary has data: it dies of the
# signal, leaves no temporary, and the old outputs are as they were
killed() {
  sig=$1; what=$2; shift 2
  printf 'OLD\n' >"$D/big.ppm"
  sh -c 'echo $$ > "$0"; exec $DEFSIG strace -o /dev/null -e trace=write -e inject=write:delay_enter=20000 "$@"' \
    "$T/pid" "$Z" --quiet -o "$D/big.ppm" "$@" "$S" 2>/dev/null &
  p=$!
  first_bytes "$D"; seen=$?
  z=$(pgrep -P "$(cat "$T/pid")" | head -n 1)
  [ -n "$z" ] && kill -"$sig" "$z"
  wait $p; rc=$?
  left=$(listing "$D")
  if [ $seen -eq 0 ] && [ -n "$z" ] && [ $rc -gt 128 ] && [ "$(cat "$D/big.ppm")" = OLD ] &&
     [ "$left" = "big.ppm " ]; then
    ok "I: SIG$sig while $what: died of it (status $rc), no temporary left, big.ppm as it was"
  else
    fail "I: SIG$sig while $what" "seen $seen, pid '$z', status $rc, folder: $left"
  fi
  rm -f "$D"/*
}
if [ $has_strace -eq 0 ]; then
  skip "I: SIGTERM, SIGINT during the write" "no strace (writes cannot be slowed)"
else
  killed TERM "the image is written" -s 512x512
  # (a job started with & has SIGINT ignored, and zbem keeps an ignored
  # signal ignored: env --default-signal gives it back)
  if env --default-signal=INT true 2>/dev/null; then
    DEFSIG="env --default-signal=INT" killed INT "the image is written" -s 512x512
  else
    skip "I: SIGINT" "no env --default-signal (coreutils 8.31) to undo the job's ignored SIGINT"
  fi
  killed TERM "the --dump files are written (before the image)" -s 64x64 --dump "$D/p"
fi
printf 'OLD\n' >"$D/big.ppm"
(ulimit -f 64; exec "$Z" --quiet -s 512x512 -o "$D/big.ppm" "$S") 2>"$T/err"; rc=$?
[ $rc -eq 1 ] && [ "$(cat "$D/big.ppm")" = OLD ] && [ "$(listing "$D")" = "big.ppm " ] &&
  ok "I: over the file-size limit (SIGXFSZ): exit 1, '$(head -n 1 "$T/err")', big.ppm as it was" ||
  fail "I: SIGXFSZ" "rc $rc, '$(head -n 1 "$T/err")', $(listing "$D")"
rm -rf "$D"; mkdir "$D"

# ---- J: views the renderer cannot take (refused ones write nothing)
# (the lines of the scene's angle and resolution statements, read from it:
# a comment added to the scene moves them)
AL=$(grep -n '^angle ' "$S" | head -n 1 | cut -d: -f1)
RL=$(grep -n '^resolution ' "$S" | head -n 1 | cut -d: -f1)
"$Z" --quiet -s 1024x40 -o "$D/w.pcx" "$S" 2>"$T/err"; rc=$?
most=$(sed -n 's/.*at most \([0-9]*\)x40.*/\1/p' "$T/err")
[ $rc -eq 2 ] && grep -q "^zbem: -s 1024x40: .*paper.nff:$AL" "$T/err" && [ -n "$most" ] &&
  [ ! -e "$D/w.pcx" ] &&
  ok "J: -s 1024x40: exit 2, '$(cat "$T/err")'" ||
  fail "J: -s 1024x40" "rc $rc '$(cat "$T/err")'"
if [ -n "$most" ]; then
  "$Z" --quiet -s "${most}x40" -o "$D/w.pcx" "$S"; rc1=$?
  "$Z" --quiet -s "$((most + 1))x40" -o "$D/w.pcx" "$S" 2>/dev/null; rc2=$?
  [ $rc1 -eq 0 ] && [ $rc2 -eq 2 ] && ok "J: the width it states (${most}x40) renders, one more is refused" ||
    fail "J: the stated limit" "${most}x40: rc $rc1, $((most + 1))x40: rc $rc2"
fi
sed 's/^angle 42/angle 166/' "$S" >"$T/a166.nff"
rm -f "$D/w.pcx"
"$Z" --quiet -o "$D/w.pcx" "$T/a166.nff" 2>"$T/err"; rc=$?
[ $rc -eq 2 ] && [ ! -e "$D/w.pcx" ] && grep -q "a166.nff:$AL: .*near 'angle'" "$T/err" &&
  ok "J: angle 166: exit 2, '$(cat "$T/err")'" || fail "J: angle 166" "rc $rc '$(cat "$T/err")'"
sed 's/^angle 42/angle 165/' "$S" >"$T/a165.nff"
"$Z" --quiet -o "$D/w.pcx" "$T/a165.nff"; rc=$?
[ $rc -eq 0 ] && pcx "$D/w.pcx" && ok "J: angle 165 renders" || fail "J: angle 165 renders" "rc $rc"
rm -f "$D/w.pcx"
"$Z" --quiet -o "$D/w.pcx" test/repro/wideview_angle179.99.nff 2>"$T/err"; rc=$?
[ $rc -eq 2 ] && [ ! -e "$D/w.pcx" ] && grep -q "wideview_angle179.99.nff:5: " "$T/err" &&
  ok "J: angle 179.99: exit 2, FILE:LINE" || fail "J: angle 179.99" "rc $rc '$(cat "$T/err")'"
sed 's/^resolution 200 200/resolution 1024 40/' "$S" >"$T/r.nff"
"$Z" --quiet -o "$D/w.pcx" "$T/r.nff" 2>"$T/err"; rc=$?
[ $rc -eq 2 ] && [ ! -e "$D/w.pcx" ] && grep -q "r.nff:$RL: resolution 1024x40 .*near 'resolution'" "$T/err" &&
  ok "J: resolution 1024 40: exit 2, '$(cat "$T/err")'" || fail "J: resolution 1024 40" "rc $rc '$(cat "$T/err")'"

finish fs
