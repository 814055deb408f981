#!/bin/sh
# mkmz.sh ELF BIN OUT -- writes OUT: a 32-byte MZ header (no relocations)
# followed by BIN (objcopy -O binary of ELF, offset 0 = load segment).
# CS:IP = 0:_start, SS:SP = 0:rm_stack_top, extra memory = bss + stack
# (_end - file size), maximum = all (the arena fallback wants the rest).
set -e
elf=$1; bin=$2; out=$3
sym() {
  v=$(nm "$elf" | awk -v s="$1" '$3 == s { print $1 }')
  [ -n "$v" ] || { echo "mkmz.sh: no $1 in $elf" >&2; exit 1; }
  echo $((0x$v))
}
ip=$(sym _start); sp=$(sym rm_stack_top); end=$(sym _end)
size=$(wc -c < "$bin")
tot=$((size + 32))
minpar=$(( (end - size + 15) / 16 + 1 ))
[ "$ip" -lt 65536 ] && [ "$sp" -lt 65536 ] || { echo "mkmz.sh: stub past 64 KB" >&2; exit 1; }
le16() { printf "\\$(printf %03o $(($1 & 255)))\\$(printf %03o $((($1 >> 8) & 255)))"; }
{
  printf 'MZ'
  le16 $((tot % 512)); le16 $(((tot + 511) / 512)); le16 0; le16 2
  le16 $minpar; le16 65535; le16 0; le16 $sp; le16 0; le16 $ip; le16 0
  le16 28; le16 0; le16 0; le16 0
  cat "$bin"
} > "$out.tmp"
mv "$out.tmp" "$out"
