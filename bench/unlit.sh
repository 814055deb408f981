#!/bin/sh
# bench/unlit.sh -- the cost of a mirror no light sees: instructions of
# bench/scenes/unlit.nff (paper.nff with a screen hiding the mirror from the
# light) with every effect, against the same scene without caustics (the
# mirror's reflected light switched off).  Goal (issue 3): within 2%.
# Instruction counts (callgrind) are deterministic; needs valgrind.
ZBEM=${ZBEM:-./zbem}
command -v valgrind >/dev/null || { echo "unlit: valgrind not installed, skipped"; exit 0; }
count() {
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$ZBEM" --quiet "$@" \
    -o /tmp/zbem-unlit.pcx bench/scenes/unlit.nff 2>&1 | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
a=$(count)
b=$(count --effects shadows,reflections,highlights)
echo "unlit mirror, all effects:     $a instructions"
echo "same, no reflected light:      $b instructions"
awk -v a="$a" -v b="$b" 'BEGIN { printf "ratio %.4f (goal <= 1.02)\n", a / b }'
