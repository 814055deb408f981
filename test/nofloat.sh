#!/bin/sh
# test/nofloat.sh -- proves the engine has no floating point: every engine
# source is compiled for i386 (no SSE) and the objects must hold no x87 or
# SSE instruction and reference no soft-float or 64-bit helper.
# (-mno-80387 alone would not stop float code; the disassembly is the proof.)
CC32=${CC32:-gcc}
dir=build/nofloat
mkdir -p $dir
pass=0; fail=0
for src in $(make -s --no-print-directory print-engine); do
  case "$src" in src/*.c) ;; *) continue ;; esac
  o=$dir/$(basename "$src" .c).o
  if ! $CC32 -m32 -march=i386 -mno-sse -mno-mmx -std=c89 -pedantic-errors -O2 -Iinclude -c -o "$o" "$src" 2>$dir/err.txt; then
    echo "nofloat $src... FAILED: does not compile for i386: $(head -n 1 $dir/err.txt)"; fail=$((fail + 1)); continue
  fi
  bad=$(objdump -d "$o" | awk -F'\t' 'NF >= 3 { split($3, a, " "); print a[1] }' | \
        grep -E '^(f[a-z0-9]+|[a-z]*(ss|sd|ps|pd)|cvt[a-z0-9]+|movs[sd]|ucomis[sd]|comis[sd])$' | \
        grep -vE '^(fwait)$' | sort -u | tr '\n' ' ')
  xmm=$(objdump -d "$o" | grep -c '%xmm\|%st' )
  helpers=$(nm -u "$o" | grep -E '__(add|sub|mul|div|neg|cmp|eq|ne|lt|le|gt|ge|un|float|fix|trunc|extend)[a-z]*[sdt]f[0-9]?|__(u?divdi3|u?moddi3|mulxc3)' | tr '\n' ' ')
  if [ -n "$bad" ] || [ "$xmm" -ne 0 ] || [ -n "$helpers" ]; then
    echo "nofloat $src... FAILED: float instructions [$bad] x87/xmm operands $xmm helpers [$helpers]"; fail=$((fail + 1))
  else
    echo "nofloat $src... ok"; pass=$((pass + 1))
  fi
done
# and the check itself must be able to fail: a file with a double in it
printf 'double zb_f(double a){return a*3.0;}\n' > $dir/canary.c
$CC32 -m32 -march=i386 -mno-sse -O2 -c -o $dir/canary.o $dir/canary.c 2>/dev/null
if objdump -d $dir/canary.o | grep -qE '\sf(ld|mul|stp)'; then
  echo "nofloat canary (a double is detected)... ok"; pass=$((pass + 1))
else
  echo "nofloat canary (a double is detected)... FAILED"; fail=$((fail + 1))
fi
echo "nofloat: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
