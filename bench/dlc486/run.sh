#!/bin/sh
# bench/dlc486/run.sh -- zbem against a Cyrix 486DLC-33 (doc/TIMING.txt).
# usage: ZBEM32=build/zbem_i386 sh bench/dlc486/run.sh SCENE...
#        (make bench-dlc sets it; ZBOPTS: zbem options, default -s 200x200)
# For each scene, the timed region of zbem (rnd_render + pal_make: the
# render and palette, no scene reading, no file writing) measured three ways:
#  (a) DOSBox-style: instructions of an i386 hosted build counted by callgrind
#      (REP iterations one each), seconds = instructions / (N * 1000),
#      N = 8500 (range 6000-10000).
#  (b) cycle model: the same instruction stream, clocks per instruction form
#      from bench/dlc486/dlc486_cycles.tsv (bench/dlc486/model.py) at 33.33 MHz,
#      with and without the memory penalty stated by model.py.
#  (c) ZBEM.COM in DOSBox (cputype 486_slow, cycles fixed 100000 and 50000):
#      its own emulated time of the same region, as instructions
#      (= us * N / 1000) and rescaled to N = 8500; plus the per-pass split.
set -e
TSV=${DLC_TSV:-bench/dlc486/dlc486_cycles.tsv}
OPTS=${ZBOPTS--s 200x200}
B=${B:-build}
W=$B/dlc486
mkdir -p "$W"
W=$(cd "$W" && pwd)

# ZBEM32: the i386 hosted build (test/bench.mk's $(B)/zbem_i386): the DOS
# build's code generation (-O3, the engine as one translation unit) minus
# -mregparm=3 and -ffreestanding, which glibc's ABI forbids; no libgcc
# helpers, CET off (no endbr32 in the engine), static, and the DOS build's
# own memcpy/memset (REP MOVSD / STOSD) instead of glibc's SSE ones.
if [ -z "${ZBEM32:-}" ] || [ ! -x "$ZBEM32" ]; then
  echo "run.sh: ZBEM32 must name the i386 build (make bench-dlc builds it)" >&2
  exit 2
fi
cp "$ZBEM32" "$W/zbem32"

# One DOSBox session at cycles fixed $1 running ZBEM.COM on every scene.
dosbox_run() {
  d=$W/box$1; rm -rf "$d"; mkdir -p "$d/home"; cp ZBEM.COM "$d/"
  {
    echo "[dosbox]"; echo "memsize=16"
    echo "[cpu]"; echo "core=normal"; echo "cputype=486_slow"; echo "cycles=fixed $1"
    echo "[mixer]"; echo "nosound=true"; echo "[sblaster]"; echo "sbtype=none"
    echo "[gus]"; echo "gus=false"; echo "[speaker]"; echo "pcspeaker=false"; echo "tandy=off"
    echo "[midi]"; echo "mpu401=none"
    echo "[dos]"; echo "xms=true"; echo "ems=false"; echo "umb=true"
    echo "[autoexec]"; echo "mount c \"$d\""; echo "c:"
    i=0
    for s in $SCENES; do
      i=$((i + 1)); cp "$s" "$d/S$i.NFF"
      echo "ZBEM.COM $OPTS --stats --quiet -o S$i.PCX S$i.NFF > S$i.OUT"
    done
    echo "exit"
  } > "$d/box.conf"
  HOME=$d/home SDL_VIDEODRIVER=dummy SDL_AUDIODRIVER=dummy \
    timeout 3600 dosbox -conf "$d/box.conf" > "$d/dosbox.log" 2>&1
}
# functions whose inclusive instruction counts are listed
FUNCS=${DLC_FUNCS:-"rnd_render tess_build zem_build zem_finalize zem_trace shd_face lp_run rast_scan pal_make"}
SCENES="$*"
[ -n "${BENCH_REV:-}" ] && echo "engine: $BENCH_REV"
# DLC_PARTIAL=1 (make bench-dlc over a subset): said at the top, so the
# table is never taken for the whole set's
[ -n "${DLC_PARTIAL:-}" ] && echo "partial run: scenes $*; options $OPTS (not the tracked bench/results/dlc486.txt)"
dosbox_run 100000
dosbox_run 50000
# DLC_DIRECT (default scenes/paper.nff when measured): also run at cycles
# fixed 8500 itself (emulated time passes at wall-clock speed: ~10 s)
DIRECT=${DLC_DIRECT-scenes/paper.nff}
DSCENES=$SCENES; SCENES=; for s in $DSCENES; do [ "$s" = "$DIRECT" ] && SCENES=$s; done
[ -n "$SCENES" ] && dosbox_run 8500
SCENES=$DSCENES

echo "zbem against a Cyrix Cx486DLC-33 (doc/TIMING.txt); options: $OPTS"
echo "timed region: rnd_render + pal_make (render and palette; no scene"
echo "reading, no file writing), the region ZBEM.COM times itself."
i=0
for s in $SCENES; do
  i=$((i + 1))
  echo
  echo "== $s"
  valgrind --tool=callgrind --dump-instr=yes --collect-jumps=yes \
    --toggle-collect=rnd_render --toggle-collect=pal_make \
    --callgrind-out-file="$W/cg.$i" "$W/zbem32" $OPTS --quiet -o "$W/h$i.pcx" "$s" \
    > "$W/cg.$i.log" 2>&1
  python3 bench/dlc486/model.py "$W/cg.$i" "$W/zbem32" "$TSV" > "$W/model.$i"
  get() { sed -n "s/^$1=//p" "$W/model.$i"; }
  ins=$(get instructions)
  awk -v n="$ins" 'BEGIN {
    printf "(a) DOSBox-style: %d instructions (i386 build, callgrind)\n", n
    printf "    N = 8500: %.2f s   (N = 10000: %.2f s .. N = 6000: %.2f s)\n",
      n / 8.5e6, n / 1e7, n / 6e6 }'
  awk -v c="$(get clocks_core)" -v m="$(get clocks_mem)" -v n="$ins" 'BEGIN {
    printf "(b) cycle model at 33.33 MHz: %.2f s with cache hits only, %.2f s with\n", c / 33.333e6, (c + m) / 33.333e6
    printf "    memory (%.2f clocks/instruction; +-30%%: %.2f .. %.2f s)\n", (c + m) / n, 0.7 * (c + m) / 33.333e6, 1.3 * (c + m) / 33.333e6
    printf "    memory assumed: 1 KB write-through cache, 65%% hits, miss = 2-clock\n"
    printf "    bus cycle + 1 wait state; stores 2 extra clocks; code fetch not charged\n" }'
  o1=$W/box100000/S$i.OUT; o2=$W/box50000/S$i.OUT
  if [ -f "$o1" ] && grep -q "total (no file I/O)" "$o1"; then
    u1=$(tr -d '\r' < "$o1" | sed -n 's/.*total (no file I\/O) *\([0-9]*\) us.*/\1/p')
    u2=$(tr -d '\r' < "$o2" | sed -n 's/.*total (no file I\/O) *\([0-9]*\) us.*/\1/p')
    awk -v u1="$u1" -v u2="$u2" -v n="$ins" 'BEGIN {
      i1 = u1 * 100; i2 = u2 * 50
      printf "(c) ZBEM.COM in DOSBox: %d us emulated at N = 100000, %d us at N = 50000\n", u1, u2
      printf "    = %d / %d instructions (agree to %.3f%%); at N = 8500: %.2f s\n", i1, i2, 100 * (i1 - i2) / i1, i1 / 8.5e6
      printf "    ZBEM.COM / i386 build instructions: %.3f (same engine code; the DOS\n", i1 / n
      printf "    build passes arguments in registers, -mregparm=3, which glibc forbids\n"
      printf "    in the hosted build: fewer PUSH/POP and stack loads; plus PIT reads)\n" }'
    echo "    per pass at N = 8500 (from ZBEM.COM --stats, N = 100000 rescaled):"
    tr -d '\r' < "$o1" | awk '/pass |total \(no/ {
      for (k = 1; k <= NF; k++) if ($k == "us" || $k == "us;") { us = $(k - 1); break }
      name = $0; sub(/^ */, "", name); sub(/ *[0-9]+ us.*/, "", name)
      printf "      %-28s %8.2f s\n", name, us * 100000 / 8500 / 1e6 }'
    tr -d '\r' < "$o1" | grep -E "memory: peak" | sed 's/^ */    ZBEM.COM /'
    if [ "$s" = "$DIRECT" ] && [ -f "$W/box8500/S1.OUT" ]; then
      u3=$(tr -d '\r' < "$W/box8500/S1.OUT" | sed -n 's/.*total (no file I\/O) *\([0-9]*\) us.*/\1/p')
      awk -v u3="$u3" -v u1="$u1" 'BEGIN {
        printf "    run at cycles fixed 8500 itself: %.2f emulated s (rescaled from\n", u3 / 1e6
        printf "    N = 100000: %.2f s; PIT tick 55 ms)\n", u1 * 100000 / 8500 / 1e6 }'
    fi
    d=$(find "$W/box100000" -maxdepth 1 -iname "S$i.PCX" | head -n 1)
    if [ -n "$d" ] && cmp -s "$d" "$W/h$i.pcx"; then
      echo "    ZBEM.COM's PCX is bit-identical to the i386 build's"
    else
      echo "    WARNING: ZBEM.COM's PCX differs from the i386 build's"
    fi
  else
    echo "(c) ZBEM.COM in DOSBox: no output ($o1)"
  fi
  echo "    i386 build by function (callgrind, inclusive; zem_build runs lazily,"
  echo "    from the mirror pass or the light pass), instructions and N = 8500 s:"
  callgrind_annotate --inclusive=yes "$W/cg.$i" 2>/dev/null | tr -d ',' | awk -v n="$ins" -v fl="$FUNCS" '
    BEGIN { split(fl, f, " "); for (k in f) want[f[k]] = 1 }
    { for (k = 2; k <= NF; k++) { g = $k; sub(/^.*:/, "", g)
        if ((g in want) && !(g in seen) && $1 ~ /^[0-9]+$/) { seen[g] = 1
          printf "      %-13s %12d %6.1f%% %8.2f s\n", g, $1, 100 * $1 / n, $1 / 8.5e6 } } }'
  echo "    instruction mix (top classes by DLC clocks):"
  grep '^# ' "$W/model.$i" | sed -n '2,9p' | sed 's/^# /      /'
done
