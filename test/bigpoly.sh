#!/bin/sh
# test/bigpoly.sh -- the 100,000-vertex polygon of test/bigpoly.py renders
# (exit 0, all its triangles) within a generous 300 s; the time is printed,
# not judged (shared machines): test_tess counts the triangulation's work.
# It needs about 21 MB (the scene's vertices, the mesh, the ear clipping):
# more than the default budget of 16 MB, hence --mem 64M.
. test/tlib.sh
command -v python3 >/dev/null || { echo "bigpoly... skipped (no python3)"; finish bigpoly; }
tmpdir bigpoly
python3 test/bigpoly.py 100000 > "$T/big.nff" || fail "bigpoly generator" "python3 failed"
t0=$(date +%s)
if out=$(timeout 300 ./zbem --mem 64M --stats -o "$T/big.pcx" "$T/big.nff" 2>&1); then
  case "$out" in
    *"99995 triangles (3 degenerate dropped)"*) ok "bigpoly: 100,000 vertices render, $(($(date +%s) - t0)) s" ;;
    *) fail "bigpoly" "unexpected triangles: $(printf '%s\n' "$out" | head -n 1)" ;;
  esac
else
  fail "bigpoly" "zbem failed or timed out: $(printf '%s\n' "$out" | tail -n 1)"
fi
finish bigpoly
