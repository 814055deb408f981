#!/bin/sh
# test/docs.sh -- the project documents itself (issue 17):
#   - no tracked file names the outside folder the design notes and data
#     once came from (a user's clone has none of it): the pattern is built
#     from two halves so that this file does not match itself
#   - every statement of src/scn.c's table scn_stmts, every quality key of
#     knob_set (src/knob.c) and every effect word has its entry in doc/SCENES.txt
#   - the scene of doc/TUTORIAL.txt (its "cat > spot.nff" block, run as
#     written) renders with ./zbem, its mirror deposits light and nothing
#     overflows; the whole scene of doc/SCENES.txt renders too
#   - the documents README.txt points to exist
# Run from the top directory after make (it uses ./zbem).
. test/tlib.sh
tmpdir zbdocs
ZBEM=${ZBEM:-./zbem}
sh_dir=shar; sh_dir=${sh_dir}ed

# ---- no outside paths ----
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  files=$(git ls-files)
else
  files=$(find . -type f ! -path './build/*' ! -path './.git/*' | sed 's#^\./##')
fi
hits=$(printf '%s\n' "$files" | while read -r f; do
  [ -f "$f" ] || continue
  if grep -I -l -e "\.\./$sh_dir" -e "/work/$sh_dir" "$f" >/dev/null 2>&1; then echo "$f"; fi
done | tr '\n' ' ')
if [ -z "$files" ]; then fail "tracked files listed" "none found"
elif [ -z "$hits" ]; then ok "no file refers to ../$sh_dir or /work/$sh_dir"
else fail "no file refers to ../$sh_dir or /work/$sh_dir" "in $hits"; fi

# ---- every statement, quality key and effect word documented ----
# a statement is documented by a line of doc/SCENES.txt starting with it
kws=$(sed -n '/scn_stmts\[\] = {/,/{ 0, 0 }/p' src/scn.c | grep -o '"[a-z]*"' | tr -d '"')
n=$(printf '%s\n' $kws | grep -c .)
if [ "$n" -lt 15 ]; then
  fail "scn.c's statement table read" "found $n keywords: is the table still scn_stmts?"
else
  ok "scn.c's statement table read ($n statements)"
fi
miss=
for k in $kws; do
  grep -q -E "^$k( |\$)" doc/SCENES.txt || miss="$miss $k"
done
if [ -z "$miss" ]; then ok "every statement of scn_stmts has its entry in doc/SCENES.txt"
else fail "every statement of scn_stmts has its entry in doc/SCENES.txt" "missing:$miss"; fi
# quality keys (knob_set's names) and effect words (knob_effect's names):
# each must appear as a word in doc/SCENES.txt's quality or effects entry
body() { sed -n "/^$1 /,/Example:/p" doc/SCENES.txt; }
names() { sed -n "/$1/,/^}/p" src/knob.c | sed -n '/names\[\] = {/,/};/p' | grep -o '"[a-z]*"' | tr -d '"'; }
qk=$(names '^int knob_set('); ew=$(names '^int knob_effect(')
miss=
for k in $qk; do body quality | grep -q -w "$k" || miss="$miss $k"; done
if [ -z "$qk" ]; then fail "quality keys documented" "knob_set's names not found in src/knob.c"
elif [ -z "$miss" ]; then ok "every quality key ($(echo $qk | tr ' ' ,)) documented"
else fail "every quality key documented" "missing in doc/SCENES.txt's quality entry:$miss"; fi
miss=
for k in $ew; do body effects | grep -q -w "$k" || miss="$miss $k"; done
if [ -z "$ew" ]; then fail "effect words documented" "knob_effect's names not found in src/knob.c"
elif [ -z "$miss" ]; then ok "every effect word ($(echo $ew | tr ' ' ,)) documented"
else fail "every effect word documented" "missing in doc/SCENES.txt's effects entry:$miss"; fi

# ---- the tutorial's scene renders ----
sed -n "/^cat > spot.nff <<'EOF'\$/,/^EOF\$/p" doc/TUTORIAL.txt > "$T/mk.sh"
top=$(pwd)
if [ "$(grep -c . "$T/mk.sh")" -lt 5 ]; then
  fail "doc/TUTORIAL.txt has its cat > spot.nff block" "not found"
elif ! (cd "$T" && sh mk.sh) || [ ! -s "$T/spot.nff" ]; then
  fail "the tutorial's block writes spot.nff" "it did not"
else
  ok "the tutorial's block writes spot.nff ($(grep -v '^#' "$T/spot.nff" | grep -c .) lines of scene)"
  out=$(cd "$T" && "$top/$ZBEM" spot.nff -o spot.png --stats 2>&1); rc=$?
  dep=$(printf '%s\n' "$out" | sed -n 's/.*lit mirror texels, \([0-9]*\) deposits.*/\1/p' | head -n 1)
  ovf=$(printf '%s\n' "$out" | sed -n 's/^ *overflows: \([0-9]*\).*/\1/p')
  if [ "$rc" -ne 0 ] || [ ! -s "$T/spot.png" ]; then
    fail "the tutorial's scene renders" "exit $rc: $(printf '%s' "$out" | head -n 3)"
  elif [ -z "$dep" ] || [ "$dep" -lt 1000 ] || [ "$ovf" != 0 ]; then
    fail "the tutorial's mirror throws its light" "deposits '$dep', overflows '$ovf'"
  else
    ok "the tutorial's scene renders: $dep deposits, 0 overflows"
  fi
fi

# ---- doc/SCENES.txt's whole scene renders ----
sed -n '/^A whole scene$/,/^(scenes/p' doc/SCENES.txt | sed -n 's/^    //p' > "$T/whole.nff"
if [ "$(grep -c . "$T/whole.nff")" -lt 5 ]; then
  fail "doc/SCENES.txt's whole scene found" "no indented scene under 'A whole scene'"
elif "$ZBEM" --quiet "$T/whole.nff" -o "$T/whole.pcx" && [ -s "$T/whole.pcx" ]; then
  ok "doc/SCENES.txt's whole scene renders"
else
  fail "doc/SCENES.txt's whole scene renders" "zbem failed"
fi

# ---- what README.txt points to exists ----
miss=
for f in $(grep -o -E '(doc|bench)/[A-Za-z0-9_./-]*[A-Za-z0-9]' README.txt | sort -u); do
  [ -e "$f" ] || miss="$miss $f"
done
if [ -z "$miss" ]; then ok "every doc/ and bench/ path README.txt names exists"
else fail "every doc/ and bench/ path README.txt names exists" "missing:$miss"; fi

finish docs
