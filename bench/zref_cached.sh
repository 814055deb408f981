# bench/zref_cached.sh -- sourced by bench/aa.sh and bench/planar.sh:
#   zref_cached SCENE BASE ZREF-OPTIONS...
# makes BASE.pfm (and what the options add beside it, e.g. -c BASE) by
# $B/zref unless BASE.pfm is newer than SCENE and than $B/zref; status
# non-zero when zref fails.  zref's own messages are dropped.
zref_cached() {
  zs=$1; zb=$2; shift 2
  [ -f "$zb.pfm" ] && [ ! "$zs" -nt "$zb.pfm" ] && [ ! "$B/zref" -nt "$zb.pfm" ] ||
    "$B/zref" "$@" -o "$zb.pfm" "$zs" >/dev/null 2>&1
}
