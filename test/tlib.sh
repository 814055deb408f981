# test/tlib.sh -- what the shell tests share (sourced from the top
# directory: . test/tlib.sh), the counterpart of test/tgroup.h: ok and
# fail count checks, finish LABEL closes with "LABEL: N passed, N failed"
# and the exit status, tmpdir NAME makes $T (removed on exit), field LINE
# KEY reads KEY=value from a machine-readable line.
P=0; F=0
ok()   { echo "$1... ok"; P=$((P + 1)); }
fail() { echo "$1... FAILED: $2"; F=$((F + 1)); }
finish() {
  if [ -n "$1" ]; then echo "$1: $P passed, $F failed"; else echo "$P passed, $F failed"; fi
  [ "$F" -eq 0 ]; exit $?
}
tmpdir() {
  T=$(mktemp -d "${TMPDIR:-/tmp}/$1XXXXXX") || exit 1
  trap 'chmod -R u+w "$T" 2>/dev/null; rm -rf "$T"' EXIT
}
field() { printf '%s\n' "$1" | sed -n "s/.*$2=\([^ ]*\).*/\1/p"; }
