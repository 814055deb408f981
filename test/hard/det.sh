#!/bin/sh
# test/hard/det.sh -- determinism (issue 6, item 4): zbem built by different
# compilers, optimisation levels, word sizes and byte orders renders every
# scene of scenes/ (at -s 96x96) to bit-identical PCX and PFM files, and
# the first scene also to bit-identical PNG, BMP and PPM files (each
# writer's byte order: PNG's big-endian fields and CRCs, BMP's
# little-endian ones).
#   sh test/hard/det.sh --quick   gcc -O0, gcc -O2, gcc -m32 (make test,
#                                 through test/hard/det_quick.sh)
#   sh test/hard/det.sh --full    also gcc -O3, gcc -O2 portable C
#                                 (ZB_USE_ASM=0), clang -O2, tcc, and a
#                                 big-endian s390x build (static, run under
#                                 qemu-s390x) (make determinism)
# Each build compiles the engine sources (make print-engine) with
# src/plat_std.c and src/main.c straight into $B/det-NAME/zbem (rebuilt
# when a source is newer).  The reference is gcc -O2.  tcc and s390x have
# no ZB_USE_ASM (the portable C core), so the matrix also proves that the
# asm and portable paths give the same pictures.  In --full mode a
# missing tool is a failure; in --quick mode a missing -m32 is a skip.
B=${B:-build}
MODE=${1:---quick}
. test/tlib.sh
skip() { if [ "$MODE" = --full ]; then fail "$1" "$2"; else echo "$1... skipped: $2"; fi; }
SRC="$(make -s --no-print-directory print-engine) src/plat_std.c src/main.c"
C89="-std=c89 -pedantic-errors -Wall -Wextra"
tmpdir det

# build NAME RUNNER CC FLAGS...: $B/det-NAME/zbem
build() {
  name=$1; cc=$3; shift 3
  d=$B/det-$name
  mkdir -p "$d"
  if [ -x "$d/zbem" ] && [ -z "$(find src include -newer "$d/zbem" -name '*.[ch]' | head -n 1)" ]; then
    return 0
  fi
  # shellcheck disable=SC2086
  $cc "$@" -Iinclude -o "$d/zbem" $SRC 2>"$d/build.log"
}

have() { command -v "$1" >/dev/null 2>&1; }

# variants: NAME RUNNER CC FLAGS (RUNNER '-' = run natively)
VARIANTS="gcc-O2|-|gcc|$C89 -O2
gcc-O0|-|gcc|$C89 -O0
gcc-m32|-|gcc|$C89 -O2 -m32"
if [ "$MODE" = --full ]; then
  VARIANTS="$VARIANTS
gcc-O3|-|gcc|$C89 -O3
gcc-O2-portable|-|gcc|$C89 -O2 -DZB_USE_ASM=0
clang-O2|-|clang|$C89 -O2
tcc|-|tcc|-Wall
s390x|qemu-s390x|s390x-linux-gnu-gcc|$C89 -O2 -static"
fi

SCENES=$(ls scenes/*.nff)
REF=""
echo "$VARIANTS" | while IFS='|' read -r name run cc flags; do echo "$name|$run|$cc|$flags"; done >"$T/list"
while IFS='|' read -r name run cc flags; do
  if ! have "$cc" || { [ "$run" != - ] && ! have "$run"; }; then
    skip "det: $name build" "$cc${run#-} not installed"; continue
  fi
  # shellcheck disable=SC2086
  if ! build "$name" "$run" "$cc" $flags; then
    skip "det: $name build" "$(head -n 3 "$B/det-$name/build.log" | tr '\n' ' ')"; continue
  fi
  mkdir -p "$T/$name"
  nbad=0; nsc=0; what=""
  for s in $SCENES; do
    b=$(basename "$s" .nff)
    if [ "$run" = - ]; then
      "$B/det-$name/zbem" --quiet -s 96x96 -o "$T/$name/$b.pcx" --raw "$T/$name/$b.pfm" "$s" 2>"$T/$name/$b.err"
    else
      "$run" "$B/det-$name/zbem" --quiet -s 96x96 -o "$T/$name/$b.pcx" --raw "$T/$name/$b.pfm" "$s" 2>"$T/$name/$b.err"
    fi
    rc=$?
    nsc=$((nsc + 1))
    if [ $rc -ne 0 ]; then nbad=$((nbad + 1)); what="$what $b: exit $rc;"; continue; fi
    if [ -n "$REF" ]; then
      if ! cmp -s "$T/$name/$b.pcx" "$T/$REF/$b.pcx"; then
        nbad=$((nbad + 1)); what="$what $b.pcx differs ($(cmp "$T/$name/$b.pcx" "$T/$REF/$b.pcx" | sed 's/.*differ: //'));"
      elif ! cmp -s "$T/$name/$b.pfm" "$T/$REF/$b.pfm"; then
        nbad=$((nbad + 1)); what="$what $b.pfm differs ($(cmp "$T/$name/$b.pfm" "$T/$REF/$b.pfm" | sed 's/.*differ: //'));"
      fi
    fi
  done
  s=$(echo $SCENES | sed 's/ .*//'); b=$(basename "$s" .nff)
  for k in png bmp ppm; do
    r=; [ "$run" = - ] || r=$run
    $r "$B/det-$name/zbem" --quiet -s 96x96 -o "$T/$name/$b.$k" "$s" 2>"$T/$name/$b.$k.err" ||
      { nbad=$((nbad + 1)); what="$what $b.$k: exit $?;"; continue; }
    if [ -n "$REF" ] && ! cmp -s "$T/$name/$b.$k" "$T/$REF/$b.$k"; then
      nbad=$((nbad + 1)); what="$what $b.$k differs ($(cmp "$T/$name/$b.$k" "$T/$REF/$b.$k" | sed 's/.*differ: //'));"
    fi
  done
  if [ -z "$REF" ]; then
    if [ $nbad -eq 0 ]; then ok "det: $name (reference) renders the $nsc scenes"; REF=$name
    else fail "det: $name (reference) renders the $nsc scenes" "$what"; break; fi
  elif [ $nbad -eq 0 ]; then
    ok "det: $name: $nsc scenes, PCX and PFM (and $b's PNG, BMP, PPM) bit-identical to $REF"
  else
    fail "det: $name: $nsc scenes bit-identical to $REF" "$nbad differ:$what"
  fi
done <"$T/list"
finish determinism
