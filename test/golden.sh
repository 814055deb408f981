#!/bin/sh
# test/golden.sh -- every scene in scenes/ rendered small and compared bit
# for bit with test/golden/NAME.pcx.  'sh test/golden.sh --update' (make
# golden) writes the references instead.  Options of the golden renders:
GOLDEN_OPTS=${GOLDEN_OPTS:-"-s 96x96 --quiet"}
ZBEM=${ZBEM:-./zbem}
mkdir -p build/golden test/golden
pass=0; fail=0
for s in scenes/*.nff; do
  n=$(basename "$s" .nff)
  out=build/golden/$n.pcx
  if ! $ZBEM $GOLDEN_OPTS -o "$out" "$s"; then
    echo "golden $n... FAILED: zbem exited non-zero"; fail=$((fail + 1)); continue
  fi
  if [ "$1" = "--update" ]; then
    cp "$out" "test/golden/$n.pcx"; echo "golden $n... written"; pass=$((pass + 1))
  elif [ ! -f "test/golden/$n.pcx" ]; then
    echo "golden $n... FAILED: no test/golden/$n.pcx (run make golden)"; fail=$((fail + 1))
  elif cmp -s "$out" "test/golden/$n.pcx"; then
    echo "golden $n... ok"; pass=$((pass + 1))
  else
    echo "golden $n... FAILED: differs from test/golden/$n.pcx ($(cmp "$out" "test/golden/$n.pcx" | head -n 1))"
    fail=$((fail + 1))
  fi
done
echo "golden: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
