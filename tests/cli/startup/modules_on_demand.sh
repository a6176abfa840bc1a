# Start-up (issue 13, SPEC §7): the volbake binary links neither OpenVDB nor libstdc++; a
# command loads a module only when a file needs it.  --version, info/diff of a .ktx2 and an
# up-to-date bake load no OpenVDB (the ~60 ms of loading it before main); --version and
# info/diff of a .ktx2 load no libstdc++ either.  LD_DEBUG=files lists every object the
# dynamic loader opens in this process (the .vdb helper's stderr is /dev/null).
# OpenImageIO (~0.4 s and 131 MB before main, SPEC §7; issue 12) is loaded by nothing but
# a non-PNG image: not by --version, info/diff of a .ktx2, a bake (which decodes no image),
# synth (writes its PNG with libpng) nor info of a PNG (libpng).
set -e
$VB synth torus --resolution 16 -o t -q
$VB bake t.gltf t.vdb -o t.ktx2 -q
cp t.ktx2 before.ktx2
loads() { # loads LIB CMD...: 0 when the process opens LIB
  lib=$1; shift
  LD_DEBUG=files "$@" 2>&1 >/dev/null | grep -q "file=[^ ]*$lib"
}
for cmd in "--version" "--help" "info t.ktx2" "diff t.ktx2 t.ktx2" "bake t.gltf t.vdb -o t.ktx2 -q"; do
  # shellcheck disable=SC2086
  if loads libopenvdb "$VOLBAKE" $cmd; then echo "volbake $cmd loads OpenVDB"; exit 1; fi
done
# (an ASan/UBSan build's own runtime links libstdc++: there only OpenVDB is checked)
if ! ldd "$VOLBAKE" | grep -q libasan; then
  for cmd in "--version" "info t.ktx2" "diff t.ktx2 t.ktx2"; do
    # shellcheck disable=SC2086
    if loads libstdc++ "$VOLBAKE" $cmd; then echo "volbake $cmd loads libstdc++"; exit 1; fi
  done
fi
for cmd in "--version" "--help" "info t.ktx2" "diff t.ktx2 t.ktx2" "bake t.gltf t.vdb -o t.ktx2 -q" \
  "bake t.gltf t.vdb -o t2.ktx2 -q" "synth torus --resolution 8 -o s -q" "info t_normal.png"; do
  # shellcheck disable=SC2086
  if loads libOpenImageIO "$VOLBAKE" $cmd; then echo "volbake $cmd loads OpenImageIO"; exit 1; fi
done
cmp t.ktx2 before.ktx2 # the bake above was up to date
# what does need OpenVDB loads its module: writing a .vdb, in this process
loads volbake-vdb.so "$VOLBAKE" bake t.gltf t.vdb -o t_tan.vdb -q
loads libopenvdb "$VOLBAKE" bake t.gltf t.vdb -o t_tan.vdb -q --force
# a JPEG (a glTF's normal map, say) loads the OpenImageIO module, in this process
$PY "$TOOLS/make_jpeg.py" n.jpg
LD_DEBUG=files "$VOLBAKE" info n.jpg 2>ld.txt >/dev/null
grep -q "file=[^ ]*volbake-oiio.so" ld.txt
grep -q "file=[^ ]*libOpenImageIO" ld.txt
echo ok
