#!/bin/sh
# check.sh -- the DOS build's guards (called by src/dos/dos.mk); each fails
# the build with a message.
#   check.sh undef FILE.o   FILE.o: every object of the program linked with
#                           ld -r.  Any undefined symbol fails (there is no
#                           libc or libgcc: float helpers like __mulsf3 or
#                           __adddf3 and 64-bit ones like __udivdi3 would be
#                           undefined), except those the linker script defines.
#   check.sh tiny|pm32 FILE.elf   disassembles the compiled code (.text) as
#                           16-bit (tiny) or 32-bit (pm32) code and fails on
#                           any string instruction with 16-bit SI/DI
#                           addressing (corrupts data above 64 KB) and on
#                           x87/SSE/MMX code; prints the memory use.
set -e
mode=$1; f=$2
case "$mode" in
undef)
  u=$(nm -u "$f" | awk '{print $NF}' | grep -v -x -E '__bss_start|__bss_end|_end|_edata|_etext|_text|_stack32_top|dos_heap0' || true)
  if [ -n "$u" ]; then
    echo "DOS build: undefined symbols in $f (no libc, no libgcc):" >&2
    for s in $u; do
      case "$s" in
        __*[sdtx]f[0-9]|__*[sdtx]f|__float*|__fix*|__*di[0-9]|__*di) k=" (float or 64-bit helper)" ;;
        *) k="" ;;
      esac
      echo "  $s$k" >&2
    done
    exit 1
  fi
  ;;
tiny|pm32)
  [ "$mode" = tiny ] && m=i8086 || m=i386
  dis=$(objdump -d -j .text -M $m "$f")
  bad=$(printf '%s\n' "$dis" | awk -F'\t' 'NF >= 3 { print $1 $3 }' |
        grep -E '(^|[ :])(rep[a-z]* )?(movs|stos|lods|cmps|scas|ins|outs)[bwl]? .*\(%(si|di)\)' || true)
  if [ -n "$bad" ]; then
    echo "DOS build: 16-bit string instructions in $f:" >&2
    printf '%s\n' "$bad" | head -20 >&2
    exit 1
  fi
  fpu=$(printf '%s\n' "$dis" | awk -F'\t' 'NF >= 3 { split($3, w, " "); m = w[1];
          if (m ~ /^(addr32|data32|rep|repz|repnz|lock|cs|ds|es|fs|gs|ss)$/) m = w[2];
          if (m ~ /^f/ || $3 ~ /%(x|y)?mm[0-9]/ || $3 ~ /%st/) print $1 $3 }' || true)
  if [ -n "$fpu" ]; then
    echo "DOS build: x87/MMX/SSE instructions in $f:" >&2
    printf '%s\n' "$fpu" | head -20 >&2
    exit 1
  fi
  sym() {
    v=$(nm "$f" | awk -v s="$1" '$3 == s { print $1 }')
    [ -n "$v" ] || { echo "DOS build: $f has no $1 (not linked by com.ld?)" >&2; exit 1; }
    echo $((0x$v))
  }
  etext=$(sym _etext); edata=$(sym _edata); end=$(sym _end); bss0=$(sym __bss_start)
  if [ "$mode" = tiny ]; then
    code=$((etext - 256)); data=$((edata - etext)); bss=$((end - bss0))
    stack=8192; free=$((65536 - end - stack))
    echo "$(basename "$f" .elf): segment: code $code + data $data + bss $bss + stack $stack + PSP 256 = $((65536 - free)) bytes; $free free of 65536"
    [ "$free" -ge 0 ] || { echo "DOS build: $f overflows its 64 KB segment" >&2; exit 1; }
  else
    text=$(sym _text); stub=$(sym _stub_end)
    code=$((etext - text)); data=$((edata - etext)); bss=$((end - bss0 - 65536))
    echo "$(basename "$f" .elf): real-mode stub $stub + code $code + data $data + bss $bss + stack 65536 = $end bytes of conventional memory (limit 524288: src/dos/pm.ld)"
  fi
  ;;
*) echo "usage: check.sh undef|image FILE" >&2; exit 2 ;;
esac
