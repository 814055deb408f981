#!/bin/sh
# test/harness/cmp.sh -- end-to-end tests of zbem-cmp, zref and ltrace (run
# from the top directory by make test; B = build directory, default build).
B=${B:-build}
. test/tlib.sh
tmpdir cmpsh
# awk test of a condition on numbers: lt A B -> A < B
lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 < b + 0) }'; }

S=test/ref/scenes/flat.nff
if "$B/zref" -r 64x48 -o "$T/ref.pfm" -c "$T/ref" -p "$T/ref.ppm" "$S" 2>/dev/null; then
  ok "zref renders flat.nff"
else
  fail "zref renders flat.nff" "exit status $?"
fi

out=$("$B/zbem-cmp" compare "$T/ref.pfm" "$T/ref.pfm")
if printf '%s\n' "$out" | grep -Eq '^rmse=[^ ]+ rel_l1=[^ ]+ max=[^ ]+ psnr=[^ ]+ n=[0-9]+$'; then
  ok "compare prints one machine-readable line"
else
  fail "compare prints one machine-readable line" "got '$out'"
fi
[ "$out" = "rmse=0 rel_l1=0 max=0 psnr=inf n=3072" ] && ok "identical files compare to zero over 64x48" \
  || fail "identical files compare to zero over 64x48" "got '$out'"

"$B/zbem-cmp" convert "$T/ref.pfm" "$T/ref.exr" && "$B/zbem-cmp" convert "$T/ref.exr" "$T/back.pfm"
out=$("$B/zbem-cmp" compare "$T/back.pfm" "$T/ref.pfm")
[ "$(field "$out" rmse)" = "0" ] && ok "PFM -> EXR -> PFM is lossless" || fail "PFM -> EXR -> PFM is lossless" "$out"

# masks: caustic (R), direct (G), mirror (B) regions are non-empty and disjoint
nc=$(field "$("$B/zbem-cmp" compare "$T/ref.pfm" "$T/ref.pfm" -m "$T/ref_mask.pfm" -mc 0)" n)
nd=$(field "$("$B/zbem-cmp" compare "$T/ref.pfm" "$T/ref.pfm" -m "$T/ref_mask.pfm" -mc 1)" n)
nm=$(field "$("$B/zbem-cmp" compare "$T/ref.pfm" "$T/ref.pfm" -m "$T/ref_mask.pfm" -mc 2)" n)
na=$(field "$("$B/zbem-cmp" compare "$T/ref.pfm" "$T/ref.pfm" -m "$T/ref_mask.pfm")" n)
if [ "$nc" -gt 0 ] && [ "$nd" -gt 0 ] && [ "$nm" -gt 0 ] && [ "$na" -eq $((nc + nd + nm)) ]; then
  ok "zref masks: caustic $nc, direct $nd, mirror $nm pixels, disjoint"
else
  fail "zref masks non-empty and disjoint" "caustic $nc direct $nd mirror $nm any $na"
fi

# the 8-bit preview read back through the inverse display curve: within
# 8-bit quantisation of the reference (half a step of 255 in sRGB is at most
# 0.5/255/12.92*... -> relative L1 well under 1% where nothing clips)
out=$("$B/zbem-cmp" compare "$T/ref.ppm" "$T/ref.pfm" -m "$T/ref_mask.pfm" -mc 1)
l1=$(field "$out" rel_l1)
lt "$l1" 0.01 && ok "8-bit preview inverts to radiance (rel_l1 $l1 < 1%)" || fail "8-bit preview inverts to radiance" "$out"
out=$("$B/zbem-cmp" compare "$T/ref.ppm" "$T/ref.pfm" -e 2 -m "$T/ref_mask.pfm" -mc 1)
l1=$(field "$out" rel_l1)
lt 0.2 "$l1" && ok "exposure is applied when reading 8-bit images (rel_l1 $l1 with the wrong one)" \
  || fail "exposure is applied when reading 8-bit images" "$out"

# clipped pixels: a preview at exposure 8 saturates; -noclip leaves them out
"$B/zref" -r 64x48 -e 8 -p "$T/ref8.ppm" -o "$T/ref8.pfm" "$S" 2>/dev/null
a=$(field "$("$B/zbem-cmp" compare "$T/ref8.ppm" "$T/ref.pfm" -e 8)" rel_l1)
b=$("$B/zbem-cmp" compare "$T/ref8.ppm" "$T/ref.pfm" -e 8 -noclip)
bl=$(field "$b" rel_l1); bn=$(field "$b" n)
if lt 0.05 "$a" && lt "$bl" 0.01 && [ "$bn" -gt 0 ] && [ "$bn" -lt 3072 ]; then
  ok "-noclip drops saturated pixels (rel_l1 $a -> $bl over $bn pixels)"
else
  fail "-noclip drops saturated pixels" "rel_l1 $a -> $bl over $bn pixels"
fi

# the light tracer converges towards zref in the caustic region
"$B/ltrace" -n 20000 -r 64x48 -o "$T/lt1.pfm" "$S" >/dev/null 2>&1
"$B/ltrace" -n 800000 -r 64x48 -o "$T/lt2.pfm" -c "$T/lt2" "$S" >/dev/null 2>&1
e1=$(field "$("$B/zbem-cmp" compare "$T/lt1.pfm" "$T/ref.pfm" -m "$T/ref_mask.pfm" -mc 0 -d "$T/d.ppm")" rel_l1)
e2=$(field "$("$B/zbem-cmp" compare "$T/lt2.pfm" "$T/ref.pfm" -m "$T/ref_mask.pfm" -mc 0)" rel_l1)
if lt 0 "$e2" && lt "$e2" "$e1" && lt "$e2" 0.1; then
  ok "ltrace caustic error falls with photons: $e1 (2e4) -> $e2 (8e5)"
else
  fail "ltrace caustic error falls with photons" "$e1 (2e4) -> $e2 (8e5)"
fi
[ -s "$T/d.ppm" ] && ok "difference image written" || fail "difference image written" "no $T/d.ppm"
ed=$(field "$("$B/zbem-cmp" compare "$T/lt2_direct.pfm" "$T/ref_direct.pfm")" max)
[ "$ed" = "0" ] && ok "ltrace's direct component is zref's" || fail "ltrace's direct component is zref's" "max difference $ed"

"$B/zbem-cmp" compare "$T/ref.pfm" "$T/nonexistent.pfm" >/dev/null 2>&1
[ $? -eq 2 ] && ok "missing file: exit status 2" || fail "missing file: exit status 2" "other status"

finish
