#!/bin/sh
# test/hard/lost.sh -- nothing lost (issue 6, item 3).  Run from the top
# directory by make test (B = build directory, default build).
#   - images are written under a temporary name and renamed: rendering over
#     a symbolic link replaces the link and leaves the file it pointed to
#     as it was (writing in place would go through the link);
#   - a failed render (bad scene, missing or unwritable directory, out of
#     memory at the Nth allocation for every N from 1 until the render
#     succeeds) ends with a message on stderr and a non-zero exit status
#     (2 bad input, 1 out of memory or I/O: README.txt), leaves no file
#     behind, and the existing PCX and PFM outputs are untouched.
# The renders use the ASan + UBSan build, so that every failure path is
# also checked for leaks and undefined behaviour.
B=${B:-build}
Z=${ZSAN:-$B/asan/zbem}
. test/tlib.sh
tmpdir lost
[ -x "$Z" ] || { echo "lost: $Z missing"; echo "0 passed, 1 failed"; exit 1; }
S=test/hard/lost.nff
D=$T/out
mkdir -p "$D"
printf 'precious pcx\n' >"$D/keep.pcx"
printf 'precious pfm\n' >"$D/keep.pfm"
cp "$D/keep.pcx" "$T/keep.pcx.orig"; cp "$D/keep.pfm" "$T/keep.pfm.orig"
listing() { (cd "$D" && ls -A | sort | tr '\n' ' '); }
BEFORE=$(listing)

# untouched WHAT RC: the outputs are what they were, the folder holds
# nothing new, the run said why on stderr
untouched() {
  why=""
  cmp -s "$D/keep.pcx" "$T/keep.pcx.orig" || why="$why keep.pcx changed;"
  cmp -s "$D/keep.pfm" "$T/keep.pfm.orig" || why="$why keep.pfm changed;"
  [ "$(listing)" = "$BEFORE" ] || why="$why folder now: $(listing);"
  [ -s "$T/err" ] || why="$why no message;"
  grep -q -E 'runtime error|Sanitizer' "$T/err" && why="$why sanitizer: $(grep -m1 -E 'runtime error|Sanitizer' "$T/err");"
  [ "$2" -ne 0 ] || why="$why exit 0;"
  echo "$why"
}

# 1. temporary name and rename: a render over a symlink replaces the link
printf 'victim\n' >"$T/victim"
ln -s "$T/victim" "$T/link.pcx"
if "$Z" -s 16x16 -o "$T/link.pcx" "$S" 2>"$T/err" && [ -f "$T/link.pcx" ] &&
   [ ! -L "$T/link.pcx" ] && [ "$(cat "$T/victim")" = victim ] &&
   [ "$(head -c 1 "$T/link.pcx" | od -An -tx1 | tr -d ' ')" = 0a ]; then
  ok "written under a temporary name and renamed (a symlink target is replaced, not written through)"
else
  fail "written under a temporary name and renamed" "link: $(ls -l "$T/link.pcx"), victim: $(cat "$T/victim")"
fi
n=$(ls -A "$T" | grep -c -e '~' -e '\.tmp$')
[ "$n" -eq 0 ] && ok "no temporary file left after a good render" || fail "no temporary file left after a good render" "$(ls -A "$T")"

# 2. a bad scene: exit 2 and FILE:LINE message
printf 'v\nfrom 0 0 0\nat 1 1 1\nbogus 1 2 3\n' >"$T/bad.nff"
"$Z" -s 16x16 -o "$D/keep.pcx" --raw "$D/keep.pfm" "$T/bad.nff" 2>"$T/err"; rc=$?
why=$(untouched bad $rc)
[ $rc -eq 2 ] || why="$why exit $rc, not 2;"
grep -q "bad.nff:4:" "$T/err" || why="$why message '$(head -n 1 "$T/err")';"
[ -z "$why" ] && ok "bad scene: exit 2, '$(head -n 1 "$T/err")', outputs untouched" || fail "bad scene: outputs untouched" "$why"

# 3. the output's folder does not exist / is a file / is read-only
"$Z" -s 16x16 -o "$T/nowhere/x.pcx" "$S" 2>"$T/err"; rc=$?
if [ $rc -eq 1 ] && [ -s "$T/err" ] && [ ! -e "$T/nowhere" ]; then
  ok "missing folder: exit 1, '$(head -n 1 "$T/err")'"
else
  fail "missing folder: exit 1 and a message" "exit $rc: $(head -n 1 "$T/err")"
fi
printf 'x\n' >"$T/afile"
"$Z" -s 16x16 -o "$T/afile/x.pcx" "$S" 2>"$T/err"; rc=$?
[ $rc -eq 1 ] && [ -s "$T/err" ] && [ "$(cat "$T/afile")" = x ] && ok "folder is a file: exit 1, '$(head -n 1 "$T/err")'" \
  || fail "folder is a file: exit 1 and a message" "exit $rc: $(head -n 1 "$T/err")"
# the PFM's folder is missing: the run fails (exit 1), so the existing PCX
# must stay as it was too, and no temporary file is left anywhere
"$Z" -s 16x16 -o "$D/keep.pcx" --raw "$T/nowhere/x.pfm" "$S" 2>"$T/err"; rc=$?
why=$(untouched raw $rc)
[ $rc -eq 1 ] || why="$why exit $rc, not 1;"
[ -z "$why" ] && ok "--raw into a missing folder: exit 1, '$(head -n 1 "$T/err")', keep.pcx untouched" \
  || fail "--raw into a missing folder: exit 1, message, keep.pcx untouched" "$why"
cp "$T/keep.pcx.orig" "$D/keep.pcx"
if [ "$(id -u)" != 0 ]; then
  chmod a-w "$D"
  "$Z" -s 16x16 -o "$D/keep.pcx" --raw "$D/keep.pfm" "$S" 2>"$T/err"; rc=$?
  chmod u+w "$D"
  why=$(untouched ro $rc)
  [ -z "$why" ] && ok "read-only folder: exit $rc, '$(head -n 1 "$T/err")', outputs untouched" || fail "read-only folder: outputs untouched" "$why"
else
  # root writes into read-only folders; /proc takes no new files
  "$Z" -s 16x16 -o /proc/zbem-lost-test.pcx "$S" 2>"$T/err"; rc=$?
  [ $rc -eq 1 ] && [ -s "$T/err" ] && ok "unwritable folder (/proc): exit 1, '$(head -n 1 "$T/err")'" \
    || fail "unwritable folder (/proc): exit 1 and a message" "exit $rc: $(head -n 1 "$T/err")"
fi

# 4. out of memory at the Nth allocation, for every N until the render
# succeeds (then the count of allocations of this render is N - 1)
N=1; bad=0; maxn=${LOST_MAXN:-3000}; first=""
while [ $N -le $maxn ]; do
  "$Z" --fail-alloc $N -s 16x16 -o "$D/keep.pcx" --raw "$D/keep.pfm" "$S" 2>"$T/err"; rc=$?
  if [ $rc -eq 0 ]; then break; fi
  why=$(untouched oom $rc)
  [ $rc -eq 1 ] || why="$why exit $rc, not 1 (out of memory);"
  grep -q "out of memory" "$T/err" || why="$why message '$(head -n 1 "$T/err")';"
  if [ -n "$why" ]; then
    bad=$((bad + 1))
    [ -n "$first" ] || first="N=$N:$why"
    echo "  --fail-alloc $N: $why"
  fi
  N=$((N + 1))
done
if [ $N -gt $maxn ]; then
  fail "--fail-alloc: the render succeeds once N passes its allocation count" "still failing at N=$maxn"
else
  ok "--fail-alloc: the render makes $((N - 1)) allocations (N = $N succeeds)"
  cmp -s "$D/keep.pcx" "$T/keep.pcx.orig" && fail "--fail-alloc $N: the good render replaces the output" "unchanged" \
    || ok "--fail-alloc $N: the good render replaces the output"
fi
[ $bad -eq 0 ] && ok "--fail-alloc 1..$((N - 1)): each exit 1, 'out of memory', no file left, outputs untouched" \
  || fail "--fail-alloc 1..$((N - 1)): each exit 1, 'out of memory', no file left, outputs untouched" "$bad cases failed, first $first"

finish lost
