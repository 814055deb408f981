#!/bin/sh
# test/gallery.sh -- doc/gallery/NAME.png, one picture of each scene in
# scenes/ (issue 17 item 10), is current: rendered again with the options
# below it is the same file, byte for byte; there is none without a scene,
# and README.txt's Gallery section names each.  'sh test/gallery.sh
# --update' (make gallery) writes them instead.  The pictures: the
# scene's own view and size (200x200), antialiased (aa 2 x 2), PNG.
GALLERY_OPTS=${GALLERY_OPTS:-"-q aa=2 --quiet"}
ZBEM=${ZBEM:-./zbem}
. test/tlib.sh
tmpdir gallery
mkdir -p doc/gallery
for s in scenes/*.nff; do
  n=$(basename "$s" .nff)
  g=doc/gallery/$n.png
  # shellcheck disable=SC2086
  if ! $ZBEM $GALLERY_OPTS -o "$T/$n.png" "$s"; then
    fail "gallery $n" "zbem exited non-zero"; continue
  fi
  if [ "$1" = "--update" ]; then
    cp "$T/$n.png" "$g"; ok "gallery $n: $g written"
  elif [ ! -f "$g" ]; then
    fail "gallery $n" "no $g (run make gallery)"
  elif cmp -s "$T/$n.png" "$g"; then
    ok "gallery $n: $g is current"
  else
    fail "gallery $n" "$g is not what $s renders now (run make gallery; $(cmp "$T/$n.png" "$g" | head -n 1))"
  fi
  if [ "$1" != "--update" ]; then
    if grep -q "^ *$g" README.txt; then ok "README.txt's gallery names $g"
    else fail "README.txt's gallery names $g" "no line starting with it"; fi
  fi
done
for g in doc/gallery/*.png; do
  [ -f "$g" ] || continue
  n=$(basename "$g" .png)
  if [ ! -f "scenes/$n.nff" ]; then fail "gallery $n" "$g has no scenes/$n.nff (remove it)"; fi
done
finish gallery
