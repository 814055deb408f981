#!/bin/sh
# test/hard/hard.sh -- the hard cases of issue 6 (test/hard/*.nff).  Run from
# the top directory by make test (B = build directory, default build).
#
# Every scene is rendered twice:
#   - by the ASan + UBSan build ($B/asan/zbem, every report fatal): it must
#     exit 0 with no sanitizer report (no crash, no undefined behaviour,
#     no leak);
#   - by ./zbem, the shipping build, with --stats and --raw: the figures
#     below come from it (so that they are known even when the sanitized
#     run stopped at its first report).
# and checked for:
#   overflows   the 'overflows: N' of --stats.  Every case here is
#               avoidable (zbem's formats cover each quantity with the
#               scene rescaled into the canonical box): the bound is 0
#               unless a comment at the case says why not.
#   finite      every PFM value finite (pfmtool stat)
#   energy      per reflector, deposited / arriving flux <= Ks + 2^-8 (the
#               light pass never makes light) and, where every reflected
#               ray has a receiver, >= a stated fraction of Ks
#   zref        relative L1 of the linear radiance against the exact
#               reference over one region of zref's masks (R caustic, G
#               direct, B mirror pixels), within the stated tolerance
#   invariants  left-right symmetry, scale and intensity invariance, the
#               focus pixel, uniformity: as stated at each case.
# Sizes are small (64x64 unless said) to keep make test short.
B=${B:-build}
ZS=${ZSAN:-$B/asan/zbem}
Z=${ZBEM:-./zbem}
PT=$B/pfmtool
ZR=$B/zref
ZC=$B/zbem-cmp
H=test/hard
. test/tlib.sh
tmpdir hard
le() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a == a + 0 && b == b + 0 && a + 0 <= b + 0) }'; }
SIZE=64x64

for t in "$ZS" "$Z" "$PT" "$ZR" "$ZC"; do
  if [ ! -x "$t" ]; then echo "hard: $t missing (make $t)"; echo "0 passed, 1 failed"; exit 1; fi
done

# render NAME [zbem options...]: both builds; leaves $T/NAME.pcx .pfm .log
render() {
  n=$1; shift
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
    "$ZS" --stats -s $SIZE -o "$T/$n.san.pcx" "$@" "$H/$n.nff" >"$T/$n.san" 2>&1
  rc=$?
  rep=$(grep -m1 -E 'runtime error|ERROR: AddressSanitizer|ERROR: LeakSanitizer|SUMMARY: ' "$T/$n.san")
  if [ $rc -eq 0 ] && [ -z "$rep" ]; then
    ok "$n: ASan+UBSan render exits 0 with no report"
  else
    fail "$n: ASan+UBSan render exits 0 with no report" "exit $rc: ${rep:-$(tail -n 1 "$T/$n.san")}"
  fi
  "$Z" --stats -s $SIZE -o "$T/$n.pcx" --raw "$T/$n.pfm" "$@" "$H/$n.nff" >"$T/$n.log" 2>&1
  RC=$?
  [ $RC -eq 0 ] || fail "$n: ./zbem renders" "exit $RC: $(tail -n 1 "$T/$n.log")"
}

# overflows NAME BOUND [why]
overflows() {
  o=$(sed -n 's/^  overflows: \([0-9]*\)$/\1/p' "$T/$1.log")
  if [ -n "$o" ] && [ "$o" -le "$2" ]; then ok "$1: overflows $o <= $2${3:+ ($3)}"
  else fail "$1: overflows <= $2" "overflows: ${o:-none printed}"; fi
}

finite() {
  s=$("$PT" stat "$T/$1.pfm")
  [ "$(field "$s" finite)" = 1 ] && ok "$1: radiance finite (max $(field "$s" max))" \
    || fail "$1: radiance finite" "$s"
}

# energy NAME KS [MINFRAC]: every reflector's deposited/arriving <= KS + 2^-8;
# with MINFRAC, the largest one >= MINFRAC * KS
energy() {
  r=$(sed -n 's/.*deposited \/ reaching the mirror = \([0-9.]*\)$/\1/p' "$T/$1.log" | sort -g | tail -n 1)
  [ -n "$r" ] || r=0
  if le "$r" "$(awk -v k="$2" 'BEGIN { print k + 1/256 }')"; then
    ok "$1: deposited / arriving flux $r <= Ks $2 (every reflector)"
  else
    fail "$1: deposited / arriving flux <= Ks $2" "largest ratio $r (line $(grep -B 3 "= $r\$" "$T/$1.log" | sed -n 's/.*reflector [0-9]* (line \([0-9]*\)).*/\1/p' | head -n 1))"
  fi
  if [ -n "$3" ]; then
    lo=$(awk -v k="$2" -v f="$3" 'BEGIN { print k * f }')
    le "$lo" "$r" && ok "$1: deposited / arriving flux $r >= $lo ($3 Ks: the receivers catch it)" \
      || fail "$1: deposited / arriving flux >= $lo ($3 Ks)" "$r"
  fi
}

# zref NAME: the reference at the same size (once per scene)
zref() {
  "$ZR" -r $SIZE -o "$T/$1.ref.pfm" -c "$T/$1.ref" "$H/$1.nff" >/dev/null 2>&1 \
    || fail "$1: zref renders" "exit $?"
}

# against NAME CH TOL what: rel_l1 over mask channel CH <= TOL
against() {
  names="caustic direct mirror"
  rn=$(echo $names | cut -d' ' -f$(($2 + 1)))
  out=$("$ZC" compare "$T/$1.pfm" "$T/$1.ref.pfm" -m "$T/$1.ref_mask.pfm" -mc "$2" 2>&1)
  l=$(field "$out" rel_l1); np=$(field "$out" n)
  if [ -n "$np" ] && [ "$np" -gt 0 ] && le "$l" "$3"; then
    ok "$1: $rn region vs zref rel_l1 $l <= $3 over $np pixels${4:+ ($4)}"
  else
    fail "$1: $rn region vs zref rel_l1 <= $3${4:+ ($4)}" "$out"
  fi
}

# sym NAME TOL: left-right symmetric picture
sym() {
  l=$(field "$("$PT" sym "$T/$1.pfm")" rel_l1)
  le "$l" "$2" && ok "$1: left-right symmetric (rel_l1 $l <= $2)" || fail "$1: left-right symmetric (<= $2)" "rel_l1 $l"
}

# project FROMx FROMy FROMz ATx ATy ATz ANGLE W H Px Py Pz: the pixel of P
# for a camera with up = +z (the convention of README.txt)
project() {
  awk -v fx="$1" -v fy="$2" -v fz="$3" -v ax="$4" -v ay="$5" -v az="$6" -v ang="$7" \
      -v w="$8" -v h="$9" -v px="${10}" -v py="${11}" -v pz="${12}" 'BEGIN {
    dx = ax - fx; dy = ay - fy; dz = az - fz; l = sqrt(dx*dx + dy*dy + dz*dz)
    dx /= l; dy /= l; dz /= l
    rx = dy; ry = -dx; rz = 0; l = sqrt(rx*rx + ry*ry); rx /= l; ry /= l  # fwd x up
    ux = dy*rz - dz*ry; uy = dz*rx - dx*rz; uz = dx*ry - dy*rx            # down = fwd x right
    qx = px - fx; qy = py - fy; qz = pz - fz
    zf = qx*dx + qy*dy + qz*dz; f = h / 2 / (sin(ang*3.14159265358979/360) / cos(ang*3.14159265358979/360))
    printf "%d %d\n", int(w/2 + f * (qx*rx + qy*ry) / zf), int(h/2 + f * (qx*ux + qy*uy + qz*uz) / zf) }'
}

# --- a caustic focus exactly on a receiver ---------------------------------
# zref cannot serve here: every floor point that gets reflected light is
# within the aberration disc of the focus, where its Newton solver finds
# no path (A(d) -> 0), so it shows no reflected light at all.  Invariants:
# the flux is kept (all of it lands on the floor: >= 0.9 Ks) and the
# brightest excess over zref's direct-only picture is the focus pixel.
render focus; overflows focus 0; finite focus; energy focus 0.9 0.9
zref focus
am=$("$PT" argmax "$T/focus.pfm" "$T/focus.ref.pfm")
set -- $(project 0 -7 4 0 0 0.5 50 64 64 0 0 0)
ax=$(field "$am" x); ay=$(field "$am" y)
dx=$((ax - $1)); dy=$((ay - $2))
if [ $((dx * dx + dy * dy)) -le 2 ]; then ok "focus: brightest reflected light at the focus pixel ($ax,$ay; projected $1,$2)"
else fail "focus: brightest reflected light at the focus pixel" "at ($ax,$ay), the focus projects to ($1,$2)"; fi

# --- the light exactly at a paraboloid's focus ------------------------------
# The collimated disc on the ceiling against zref's closed form.  Tolerance
# 0.15: the splats blur the disc's rim over a texel or two (which is also
# why the direct region, which rings the disc, is not compared here).
render parafocus; overflows parafocus 0; finite parafocus; energy parafocus 0.9 0.9
zref parafocus; against parafocus 0 0.15 "collimated disc"

# --- the light exactly at a spherical mirror's centre -----------------------
render centre; overflows centre 0; finite centre; energy centre 0.9 0.9
sym centre 0.01
zref centre; against centre 0 0.15 "Ks I / d^2 from the centre"; against centre 1 0.05

# --- grazing incidence on a flat mirror (86-88 degrees) ---------------------
render grazing; overflows grazing 0; finite grazing; energy grazing 0.9
zref grazing; against grazing 0 0.25 "thin band, 50 pixels"; against grazing 1 0.06

# --- a saddle-shaped pp mirror (negative Gaussian curvature) -------------
# 72 'pp 3' reflectors.  zref treats pp as flat facets (no curvature), so
# the invariants are the symmetry of the scene and energy.
render saddle; overflows saddle 0; finite saddle; energy saddle 0.9
sym saddle 0.01

# --- a flat mirror seen across the cube-face seams and corners --------------
# The reflected eye rays run around the +x+y+z corner of the map: the
# mirror region against zref's exact mirror image.
render seams; overflows seams 0; finite seams; energy seams 0.9
zref seams; against seams 2 0.05 "seams and the corner"; against seams 1 0.03

# --- camera / light inside the reflector's sphere, at the map centre --------
render inside_cam; overflows inside_cam 0; finite inside_cam; energy inside_cam 0.9
zref inside_cam; against inside_cam 0 0.10 "the dome's light on the floor"
# With the light at the map centre every reflected ray passes through the
# centre.  The light sees the dome down to polar angle 120 degrees (the
# floor z = -2 hides the rest): 3 pi sr.  A ray from polar angle t comes
# back through the centre at 180 - t and meets the floor only for t < 60
# (pi sr, a third); the others meet the dome again (mirror to mirror, not
# followed): deposited >= 0.3 Ks (0.9 of that third; the red box catches
# a little more).
render inside_light; overflows inside_light 0; finite inside_light; energy inside_light 0.9 0.3
# Symmetry: the map picks a face for exact ties in a fixed order (x, then
# y, then z), which is not mirror-symmetric; with every ray through the
# centre that shows as about 2% (measured 0.019).
sym inside_light 0.025
zref inside_light; against inside_light 0 0.15 "Ks I / d^2 from the centre"

# --- degenerate and sliver polygons, coincident vertices, tiny radii ----
render degen; overflows degen 0; finite degen; energy degen 0.9
# zero radius: the reader's clean errors; zero radii at both ends of a
# cone with a length: a clean render of nothing
for c in zero_sphere:'sphere of radius 0' zero_len:'cone of zero length' zero_normal:'zero-length normal'; do
  n=${c%%:*}; msg=${c#*:}
  rm -f "$T/$n.pcx"
  "$ZS" -s 16x16 -o "$T/$n.pcx" "$H/$n.nff" >"$T/$n.log" 2>&1; rc=$?
  if [ $rc -eq 2 ] && grep -q "^$H/$n.nff:[0-9]*: $msg" "$T/$n.log" && [ ! -e "$T/$n.pcx" ] &&
     ! grep -q -E 'runtime error|Sanitizer' "$T/$n.log"; then
    ok "$n: clean error, exit 2: $(head -n 1 "$T/$n.log")"
  else
    fail "$n: clean error (exit 2, '$msg', no output)" "exit $rc: $(head -n 1 "$T/$n.log")"
  fi
done
render zero_cone; overflows zero_cone 0; finite zero_cone

# --- light intensities 1e-3 and 1e6 (exposures 1e3 and 1e-6) ---------------
# Linear radiance proportional to intensity: rel_l1 of 1e9 x lo against hi
# <= 0.5% (rounding of the 16.16 internal values at two different
# rad_log2); displayed images within 1 sRGB step (PSNR >= 40 dB).
render int_lo; overflows int_lo 0; finite int_lo
render int_hi; overflows int_hi 0; finite int_hi
l=$(field "$("$PT" cmp "$T/int_lo.pfm" "$T/int_hi.pfm" 1e9)" rel_l1)
le "$l" 0.005 && ok "intensity 1e-3 x 1e9 = intensity 1e6 (rel_l1 $l <= 0.005)" \
  || fail "intensity 1e-3 x 1e9 = intensity 1e6 (rel_l1 <= 0.005)" "rel_l1 $l"
"$ZC" convert "$T/int_lo.pcx" "$T/int_lo8.pfm" -e 1000 -pal6 && "$ZC" convert "$T/int_hi.pcx" "$T/int_hi8.pfm" -e 0.000001 -pal6
p=$(field "$("$ZC" compare "$T/int_lo8.pfm" "$T/int_hi8.pfm" -e 1)" psnr)
[ "$p" = inf ] && p=999
le 40 "$p" && ok "intensity: displayed images alike after exposure (PSNR $p >= 40 dB)" \
  || fail "intensity: displayed images alike after exposure (PSNR >= 40 dB)" "PSNR $p"

# --- a camera a hair from a surface ----------------------------------------
# hair: 0.0005 above the floor looking along it.  The mirror ball seen from
# there reflects the floor at grazing angles from a map centred in the
# ball (parallax of the map: the known limit of README.txt): mirror
# tolerance 0.3.
render hair; overflows hair 0; finite hair; energy hair 0.9
zref hair; against hair 0 0.02 "floor and card"; against hair 2 0.3
# hair_wall: 0.0002 in front of a wall: every pixel is wall, uniformly lit
render hair_wall; overflows hair_wall 0; finite hair_wall
s=$("$PT" stat "$T/hair_wall.pfm")
nz=$(field "$s" nonzero); mx=$(field "$s" max); sm=$(field "$s" sum)
mean=$(awk -v s="$sm" 'BEGIN { print s / (64 * 64 * 3) }')
if [ "$nz" -eq 12288 ] && le "$mx" "$(awk -v m="$mean" 'BEGIN { print m * 1.001 }')"; then
  ok "hair_wall: every pixel lit, uniform within 0.1% (max $mx, mean $mean)"
else
  fail "hair_wall: every pixel lit, uniform within 0.1%" "$((nz / 3)) of 4096 pixels non-zero, max $mx, mean $mean"
fi
zref hair_wall; against hair_wall 1 0.001 "uniform wall"

# --- a hundred mirror spheres over a floor, three lights --------------------
# -q zem=16 tess=8: a hundred 16x16x6 maps (peak memory in the log).
render spheres100 -q zem=16 -q tess=8; overflows spheres100 0; finite spheres100; energy spheres100 0.8
zref spheres100; against spheres100 1 0.05 "direct light between the balls"
echo "  spheres100: $(grep 'memory: peak' "$T/spheres100.log" | sed 's/^ *//')"

# --- scale invariance: 1e-3, 1, 1e3, intensities by the square ---------------
# The canonical rescale is by a power of two, so the three scenes differ in
# their 16.16 rounding only: rel_l1 of the linear radiance <= 0.5%.
for s in scale_m3 scale_0 scale_p3; do render $s; overflows $s 0; finite $s; done
for s in scale_m3 scale_p3; do
  l=$(field "$("$PT" cmp "$T/$s.pfm" "$T/scale_0.pfm")" rel_l1)
  le "$l" 0.005 && ok "$s: radiance = scale 1's (rel_l1 $l <= 0.005)" \
    || fail "$s: radiance = scale 1's (rel_l1 <= 0.005)" "rel_l1 $l"
done
zref scale_0; against scale_0 1 0.1 "direct, 27 pixels"

finish hard
