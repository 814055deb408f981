#!/bin/sh
# test/shape.sh -- the shape of the code and of the build (issue 12).
# For every C file of src/ (the engine, main.c, the platform layers and
# src/dos/: all of it is shipped C89) and include/:
#   - no function longer than SHAPE_FUNC (80) lines: a function is a "{" in
#     column 0 after a line ending in ")", its length the lines from that
#     "{" to the next "}" in column 0, both counted;
#   - no file longer than SHAPE_FILE (1000) lines;
#   - comments open with "/* ", not "/* **" (Lua's "** " stays the form of a
#     comment's further lines).
# And the build:
#   - the test list is in one place: only test/tests.mk appends to
#     TEST_PROGS or TEST_SCRIPTS or gives test: prerequisites;
#   - every C test (test/**/test_*.c) reports through test/tgroup.h and
#     prints no closing line of its own;
#   - make help names every .PHONY target.
# Run from the top directory.
. test/tlib.sh
FUNC=${SHAPE_FUNC:-80}
FILE=${SHAPE_FILE:-1000}

for f in src/*.c src/*.h src/dos/*.c include/*.h; do
  [ -f "$f" ] || continue
  r=$(awk -v max="$FUNC" '
    /^[A-Za-z_]/ { sig = $0 }
    /^\{/ { if (prev ~ /\)[ \t]*$/) { start = NR; name = sig } }
    /^\}/ { if (start) {
              n = NR - start + 1
              if (n > longest) { longest = n; lname = name }
              if (n > max) over = over sprintf(" %s (line %d, %d lines);", fname(name), start, n)
              start = 0 } }
    NF { prev = $0 }
    function fname(s) { sub(/\(.*/, "", s); sub(/.*[ *]/, "", s); return s }
    END { lname = fname(lname)
          printf "%d|%d|%s|%s\n", NR, longest, lname, over }' "$f")
  lines=${r%%|*}; r=${r#*|}; longest=${r%%|*}; r=${r#*|}; lname=${r%%|*}; over=${r#*|}
  why=
  [ "$lines" -gt "$FILE" ] && why="$lines lines, over $FILE;"
  [ -n "$over" ] && why="${why:+$why }functions over $FUNC lines:$over"
  if [ -z "$why" ]; then
    if [ "$longest" -gt 0 ]; then
      ok "shape $f: $lines lines, longest function $lname $longest lines"
    else
      ok "shape $f: $lines lines, no function"
    fi
  else
    fail "shape $f" "$why"
  fi
done

# comments opening with "/* **"
n=$(cat src/*.c src/*.h src/dos/*.c include/*.h 2>/dev/null | grep -c '/\* \*\*')
where=$(grep -c '/\* \*\*' src/*.c src/*.h src/dos/*.c include/*.h 2>/dev/null | grep -v ':0$' |
        sed 's/:/ /' | sort -k2 -rn | head -n 3 | awk '{ printf "%s%s %s", (NR > 1 ? ", " : ""), $1, $2 }')
if [ "$n" -eq 0 ]; then
  ok "comments open with '/* ' (none with '/* **')"
else
  fail "comments open with '/* '" "$n open with '/* **' (most: $where)"
fi

# the test list in one place
bad=$(grep -lE '^[[:space:]]*(TEST_PROGS|TEST_SCRIPTS)[[:space:]]*[+:]?=|^test[[:space:]]*:' \
        Makefile test/*.mk src/dos/*.mk 2>/dev/null | grep -v '^test/tests.mk$' | tr '\n' ' ')
if [ -z "$bad" ]; then ok "the test list is in one place (test/tests.mk)"
else fail "the test list is in one place (test/tests.mk)" "also in $bad"; fi

# one reporter
bad=
for f in $(find test -name 'test_*.c' | sort); do
  grep -q '#include "\(\.\./\)*tgroup.h"' "$f" || { bad="$bad $f (no tgroup.h)"; continue; }
  grep -q 'passed, %d failed' "$f" && bad="$bad $f (a closing line of its own)"
done
if [ -z "$bad" ]; then ok "every C test reports through test/tgroup.h"
else fail "every C test reports through test/tgroup.h" "$bad"; fi

# make help names every .PHONY target
help=$(make -s --no-print-directory help 2>/dev/null)
miss=
for t in $(sed -n 's/^\.PHONY:\(.*\)/\1/p' Makefile test/*.mk src/dos/*.mk | tr ' ' '\n' | sort -u); do
  printf '%s\n' "$help" | grep -qE "^  make $t( |$)" || miss="$miss $t"
done
# (all is the default goal, listed as plain "make")
miss=$(printf '%s\n' $miss | grep -vx all | tr '\n' ' ')
if [ -z "$(printf '%s' "$miss" | tr -d ' ')" ]; then ok "make help names every .PHONY target"
else fail "make help names every .PHONY target" "missing:$miss"; fi

finish shape
