# A module is found next to the binary or in ../lib/volbake from its folder (the installed
# layout); a missing or unloadable one is exit 4 with one line naming it, and what needs
# no module still works (issue 13; man FILES).  The OpenImageIO module too (issue 12): a
# PNG needs none (libpng), a JPEG does.
set -e
$VB synth torus --resolution 16 -o t -q
$PY "$TOOLS/make_jpeg.py" n.jpg
$VB bake t.gltf t.vdb -o t.ktx2 -q
here=$(pwd)
mods=$(dirname "$VOLBAKE")
mkdir alone
cp "$VOLBAKE" alone/volbake
alone/volbake --version >/dev/null
alone/volbake info t.ktx2 >/dev/null
alone/volbake diff t.ktx2 t.ktx2 >/dev/null
alone/volbake info t_normal.png >/dev/null
expect() { # expect CODE PATTERN CMD...: exit CODE, one stderr line matching PATTERN
  code=$1 pat=$2; shift 2
  rc=0; "$@" >/dev/null 2>err || rc=$?
  [ "$rc" = "$code" ] || { echo "$*: exit $rc, expected $code"; cat err; exit 1; }
  [ "$(wc -l <err)" = 1 ] || { echo "$*: not one line"; cat err; exit 1; }
  grep -q "$pat" err || { echo "$*: message does not match $pat"; cat err; exit 1; }
}
# a .vdb parse (in the helper process, the same binary) and a .vdb write
expect 4 "^volbake info: error: $here/alone/volbake-vdb.so: the OpenVDB module is missing" alone/volbake info t.vdb
expect 4 "$here/alone/volbake-vdb.so: the OpenVDB module is missing" alone/volbake synth torus --resolution 8 -o s -q
[ ! -e s.vdb ]
expect 4 "$here/alone/volbake-mesh.so: the glTF/OBJ module is missing" alone/volbake bake t.gltf t.vdb -o u.ktx2
[ ! -e u.ktx2 ]
expect 4 "^volbake info: error: $here/alone/volbake-oiio.so: the OpenImageIO module is missing (nor in $here/alone/../lib/volbake)\$" alone/volbake info n.jpg
# not a shared object
printf 'not an ELF file\n' >alone/volbake-vdb.so
expect 4 "$here/alone/volbake-vdb.so: cannot load the OpenVDB module: " alone/volbake info t.vdb
printf 'not an ELF file\n' >alone/volbake-oiio.so
expect 4 "$here/alone/volbake-oiio.so: cannot load the OpenImageIO module: " alone/volbake info n.jpg
# the installed layout
mkdir -p inst/bin inst/lib/volbake
cp "$VOLBAKE" inst/bin/volbake
cp "$mods/volbake-vdb.so" "$mods/volbake-mesh.so" "$mods/volbake-oiio.so" inst/lib/volbake/
inst/bin/volbake info t.vdb >/dev/null
inst/bin/volbake info n.jpg >/dev/null
inst/bin/volbake bake t.gltf t.vdb -o v.ktx2 -q
cmp v.ktx2 t.ktx2
echo ok
