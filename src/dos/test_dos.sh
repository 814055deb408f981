#!/bin/sh
# test_dos.sh -- runs the DOS build headless in DOSBox (doc/DOS.txt): the
# platform self-test DOSTEST.COM, then ZBEM.COM on each scene, and checks
# that every PCX it writes is bit-identical to the hosted ./zbem's render of
# the same scene with the same options.  One DOSBox session for everything
# (start-up costs ~0.6 s).  Closes with "dos: N passed, N failed".
# Then the SPD scenes (issue 16) under their own 8.3 names with 16 MB of
# XMS: ZBEM.COM's budget is the XMS block it finds (--stats says it),
# which must be all of the memory above the HMA, and the hosted ./zbem
# renders with that same budget (--mem) for the bit comparison.
# Environment (dos.mk sets them): DOS_B (build dir), DOS_TEST_SCENES,
# DOS_TEST_OPTS (options for both programs), DOSBOX_CYCLES (fixed N),
# DOS_SPD_SCENES, DOS_SPD_OPTS (the SPD runs), DOSBOX_MEMSIZE (DOSBox's
# memsize, MB: 17 is 1 MB of conventional memory and HMA, 16 MB of XMS).
B=${DOS_B:-build/dos}
N=${DOSBOX_CYCLES:-100000}
SCENES=${DOS_TEST_SCENES-$(ls scenes/*.nff 2>/dev/null)}
OPTS=${DOS_TEST_OPTS--s 96x96}
SPD=${DOS_SPD_SCENES-bench/scenes/spd/tetra_s2.nff bench/scenes/spd/jacks_s1.nff}
SPD_OPTS=${DOS_SPD_OPTS--s 200x200}
MEMSIZE=${DOSBOX_MEMSIZE:-17}
. test/tlib.sh

if ! command -v dosbox >/dev/null 2>&1; then
  fail "dosbox installed" "no dosbox on PATH"; finish dos
fi
if [ ! -f "$B/DOSTEST.COM" ]; then
  fail "DOSTEST.COM built" "missing (make dostest)"; finish dos
fi
run=$B/run
rm -rf "$run"; mkdir -p "$run/home"
run=$(cd "$run" && pwd)
cp "$B/DOSTEST.COM" "$run/"
mkdir "$run/DOSDIR.PCX"                # a folder where an output would go
{
  echo "mount c \"$run\""
  echo "c:"
  echo "DOSTEST.COM a \"b c\" d > DOSTEST.OUT"
  case "$B" in *16) ;; *) echo "DOSTEST.COM f > FAULT.OUT" ;; esac
} > "$run/auto.txt"

withzbem=0
if [ -f src/main.c ] || [ -f ZBEM.COM ]; then
  if [ ! -f ZBEM.COM ] || [ ! -x ./zbem ]; then
    fail "ZBEM.COM and zbem built" "missing (make dos zbem)"
  else
    withzbem=1
    cp ZBEM.COM "$run/"
    i=0
    for s in $SCENES; do
      i=$((i + 1))
      cp "$s" "$run/S$i.NFF"
      echo "ZBEM.COM $OPTS -o S$i.PCX S$i.NFF > S$i.OUT" >> "$run/auto.txt"
    done
    # over an existing file (DOS's rename cannot replace it: plat_rename
    # goes through a backup name), and onto a folder (refused)
    printf 'old image\n' > "$run/OLD.PCX"
    echo "ZBEM.COM $OPTS -o OLD.PCX S1.NFF > OLD.OUT" >> "$run/auto.txt"
    echo "ZBEM.COM $OPTS -o DOSDIR.PCX S1.NFF > DIR.OUT" >> "$run/auto.txt"
    # /v on the last scene: mode 13h pictures as it renders, then the
    # finished one; the key it waits for comes from KEY.TXT
    printf 'x' > "$run/KEY.TXT"
    [ $i -gt 0 ] && echo "ZBEM.COM $OPTS /v --stats -o V.PCX S$i.NFF < KEY.TXT > V.OUT" >> "$run/auto.txt"
    # the SPD scenes under their own names cut to 8.3 (P<k> when that
    # name is taken), default budget: the XMS found
    k=0; spdnames=
    for p in $SPD; do
      k=$((k + 1))
      n=$(basename "$p" .nff | cut -c1-8 | tr 'a-z' 'A-Z')
      case " $spdnames " in *" $n "*) n=P$k ;; esac
      case "$n" in S[0-9]*|V|OLD|DIR|KEY|DOSTEST|FAULT|P[0-9]*) n=P$k ;; esac
      spdnames="$spdnames $n"
      cp "$p" "$run/$n.NFF"
      echo "ZBEM.COM $SPD_OPTS --stats -o $n.PCX $n.NFF > $n.OUT" >> "$run/auto.txt"
    done
  fi
fi
echo "exit" >> "$run/auto.txt"

cat > "$run/box.conf" <<EOC
[sdl]
fullscreen=false
[dosbox]
memsize=$MEMSIZE
[cpu]
core=normal
cputype=486_slow
cycles=fixed $N
[mixer]
nosound=true
[sblaster]
sbtype=none
[gus]
gus=false
[speaker]
pcspeaker=false
tandy=off
disney=false
[midi]
mpu401=none
[dos]
xms=true
ems=false
umb=true
[autoexec]
$(cat "$run/auto.txt")
EOC

HOME=$run/home SDL_VIDEODRIVER=dummy SDL_AUDIODRIVER=dummy \
  timeout 1800 dosbox -conf "$run/box.conf" > "$run/dosbox.log" 2>&1
rc=$?
[ $rc -eq 0 ] && ok "dosbox ran (cycles fixed $N)" || fail "dosbox ran" "exit $rc"

# DOS may have written the names in any case.
dosfile() { find "$run" -maxdepth 1 -iname "$1" | head -n 1; }

out=$(dosfile DOSTEST.OUT)
if [ -z "$out" ]; then
  fail "DOSTEST.COM output" "no DOSTEST.OUT"
else
  tr -d '\r' < "$out" | sed 's/^/  /'
  last=$(tr -d '\r' < "$out" | grep -E '^[0-9]+ passed, [0-9]+ failed' | tail -n 1)
  case "$last" in
    *" passed, 0 failed") ok "DOSTEST.COM ($last)" ;;
    "") fail "DOSTEST.COM" "no closing line" ;;
    *) fail "DOSTEST.COM" "$last" ;;
  esac
fi

out=$(dosfile FAULT.OUT)
case "$B" in *16) ;; *)
  if [ -n "$out" ] && grep -q "CPU exception 00" "$out"; then
    ok "divide fault reported, back to DOS"
  else
    fail "divide fault reported" "$(tr -d '\r' < "${out:-/dev/null}" | tail -n 1)"
  fi ;;
esac

if [ $withzbem -eq 1 ]; then
  i=0
  for s in $SCENES; do
    i=$((i + 1))
    name="ZBEM.COM $(basename "$s") $OPTS"
    o=$(dosfile "S$i.OUT"); [ -n "$o" ] && tr -d '\r' < "$o" | sed 's/^/  /'
    d=$(dosfile "S$i.PCX")
    ./zbem $OPTS -o "$run/h$i.pcx" "$s" > "$run/h$i.out" 2>&1
    hr=$?
    if [ $hr -ne 0 ]; then fail "$name" "hosted ./zbem failed ($hr)"
    elif [ -z "$d" ]; then fail "$name" "no PCX written in DOSBox"
    elif cmp -s "$d" "$run/h$i.pcx"; then ok "$name: PCX bit-identical to hosted"
    else fail "$name" "PCX differs from hosted ($(cmp "$d" "$run/h$i.pcx" | head -n 1))"
    fi
  done
  d=$(dosfile OLD.PCX)
  if [ -n "$d" ] && cmp -s "$d" "$run/h1.pcx"; then ok "ZBEM.COM over an existing file: replaced by the new image"
  else fail "ZBEM.COM over an existing file" "OLD.PCX is not the new image"
  fi
  o=$(dosfile DIR.OUT)
  if grep -q "is a folder" "${o:-/dev/null}" && [ -d "$run/DOSDIR.PCX" ]; then
    ok "ZBEM.COM -o onto a folder: refused ($(tr -d '\r' < "$o" | head -n 1))"
  else fail "ZBEM.COM -o onto a folder refused" "$(tr -d '\r' < "${o:-/dev/null}" | head -n 1)"
  fi
  # SPD: the budget found is the XMS (memsize less 1 MB for conventional
  # memory and the 64 KB HMA; 1 KB of slack), the hosted render with it
  xms=$(( (MEMSIZE - 1) * 1048576 - 65536 - 1024 ))
  k=0
  for p in $SPD; do
    k=$((k + 1))
    n=$(echo $spdnames | cut -d' ' -f$k)
    name="ZBEM.COM $(basename "$p") ($n.NFF) $SPD_OPTS"
    o=$(dosfile "$n.OUT"); d=$(dosfile "$n.PCX")
    [ -n "$o" ] && tr -d '\r' < "$o" | grep -E "^zbem: $n|total|memory" | sed 's/^/  /'
    bud=$(tr -d '\r' < "${o:-/dev/null}" | sed -n 's/.*memory: peak [0-9]* bytes of a budget of \([0-9]*\).*/\1/p')
    if [ -z "$bud" ]; then fail "$name: budget in --stats" "no 'memory: peak ... of a budget of' line"; continue; fi
    if [ "$bud" -ge "$xms" ]; then ok "$name: budget $bud bytes, the XMS found (memsize=$MEMSIZE)"
    else fail "$name: budget the XMS found" "$bud bytes < $xms (memsize=$MEMSIZE)"
    fi
    ./zbem $SPD_OPTS --mem "$bud" --stats -o "$run/hp$k.pcx" "$p" > "$run/hp$k.out" 2>&1
    hr=$?
    grep "memory" "$run/hp$k.out" | sed "s/^ */  hosted ./zbem: /"
    if [ $hr -ne 0 ]; then fail "$name" "hosted ./zbem --mem $bud failed ($hr)"
    elif [ -z "$d" ]; then fail "$name" "no PCX written in DOSBox"
    elif cmp -s "$d" "$run/hp$k.pcx"; then ok "$name: PCX bit-identical to hosted ./zbem --mem $bud"
    else fail "$name" "PCX differs from hosted --mem $bud ($(cmp "$d" "$run/hp$k.pcx" | head -n 1))"
    fi
  done
  if [ $i -gt 0 ]; then
    name="ZBEM.COM /v $(basename "$s")"
    o=$(dosfile V.OUT); d=$(dosfile V.PCX)
    pv=$(tr -d '\r' < "${o:-/dev/null}" | sed -n 's/.*preview: \([0-9]*\) pictures.*/\1/p')
    [ -n "$o" ] && tr -d '\r' < "$o" | grep -E "preview|total" | sed 's/^/  /'
    if [ -z "$d" ]; then fail "$name" "no PCX written"
    elif ! cmp -s "$d" "$run/h$i.pcx"; then fail "$name" "PCX differs from hosted"
    elif [ -z "$pv" ] || [ "$pv" -lt 3 ]; then fail "$name" "pictures shown while rendering: '${pv}' (want >= 3)"
    else ok "$name: $pv pictures while rendering, then back to text; PCX unchanged"
    fi
  fi
fi
if [ $withzbem -eq 1 ]; then
  # progress goes to the screen only: never into a redirected log (a
  # progress line starts with a bare CR; DOS ends lines with CR LF)
  cr=$(printf '\r')
  prog=$(find "$run" -maxdepth 1 -iname '*.OUT' -exec grep -l -e "${cr}zbem" -e '%, about' {} + | sed 's|.*/||' | tr '\n' ' ')
  [ -z "$prog" ] && ok "no progress line in the redirected logs" \
    || fail "no progress line in the redirected logs" "in $prog"
  o=$(dosfile S1.OUT)
  grep -q "zbem: wrote S1.PCX" "${o:-/dev/null}" && ok "ZBEM.COM says where the image went" \
    || fail "ZBEM.COM says where the image went" "$(tr -d '\r' < "${o:-/dev/null}" | head -n 1)"
fi
left=$(find "$run" -maxdepth 1 \( -iname '*.$$$' -o -iname '*.BAK' \) | sed 's|.*/||' | tr '\n' ' ')
[ -z "$left" ] && ok "no temporary or backup file left in the folder" \
  || fail "no temporary or backup file left" "$left"
finish dos
