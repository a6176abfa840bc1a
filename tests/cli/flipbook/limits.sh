# Flipbook limits and refusals (issue 12, SPEC §6 exit codes), each one line naming the file,
# nothing written: a -f the image cannot store (2, before the grid is even read), an unknown
# or lossy image extension (2, naming the supported ones), a --tiles grid too small, malformed
# or for a non-flipbook (2), an image past PNG's 2^31-1 pixels a side (5), an existing image
# volbake did not write, such as the mesh's own normal map (2: it stays as it was).  Past an
# engine's limit the bake warns (stderr, the sidecar's engines.X.warnings) and --strict
# refuses (3): Godot 256 tiles a side, Unity/Unreal/Godot a 16384-pixel image, Unreal 512
# slices.
set -e
$VB synth torus --resolution 16 -o t -q
expect() { # expect CODE PATTERN CMD...: exit CODE, one error line matching PATTERN (usage follows some)
  code=$1 pat=$2; shift 2
  rc=0; "$@" >/dev/null 2>err || rc=$?
  [ "$rc" = "$code" ] || { echo "$*: exit $rc, expected $code"; cat err; exit 1; }
  [ "$(grep -c 'error: ' err)" = 1 ] || { echo "$*: not one error line"; cat err; exit 1; }
  grep -q "$pat" err || { echo "$*: message does not match $pat"; cat err; exit 1; }
}
expect 2 "x.png: a flipbook of this type cannot store -f rgb10a2: it stores 8 bits" $VB bake t.gltf missing.vdb -o x.png -f rgb10a2
expect 2 "x.png: a flipbook of this type cannot store -f rgba32f: .*rgba32f needs .exr" $VB bake t.gltf t.vdb -o x.png -f rgba32f
expect 2 "x.exr: a flipbook of this type cannot store -f rgba8u: it stores half" $VB bake t.gltf t.vdb -o x.exr -f rgba8u
expect 2 "x.jpg: unknown output extension (use .ktx2, .vdb, .raw, or a flipbook: .png, .exr" $VB bake t.gltf t.vdb -o x.jpg
expect 2 "x.png: --tiles 2x2 holds 4 slices, the texture has 12" $VB bake t.gltf t.vdb -o x.png --tiles 2x2
for bad in 4x x3 0x3 3x0 70000x1 -3x4 3x4x1; do
  expect 2 "^volbake bake: error: --tiles takes COLSxROWS, each from 1 to 65535 (got '$bad')" $VB bake t.gltf t.vdb -o x.png --tiles "$bad"
done
expect 2 "x.ktx2: --tiles is for flipbook outputs" $VB bake t.gltf t.vdb -o x.ktx2 --tiles 3x4
[ ! -e x.png ] && [ ! -e x.png.json ] && [ ! -e x.exr ] && [ ! -e x.ktx2 ]
# the mesh's normal map (not read by the bake, so not an input it sees) is not replaced
cp t_normal.png keep.png
expect 2 "t_normal.png: exists and is not a flipbook volbake wrote (t_normal.png.json does not record it): not replaced" \
  $VB bake t.gltf t.vdb -o t_normal.png
cmp t_normal.png keep.png && [ ! -e t_normal.png.json ]
# its own flipbook is replaced; one changed since (the sidecar no longer records it) is not
$VB bake t.gltf t.vdb -o own.png -q
$VB bake t.gltf t.vdb -o own.png -f rgba16f -q
printf 'x' >>own.png
expect 2 "own.png: exists and is not a flipbook volbake wrote" $VB bake t.gltf t.vdb -o own.png
# a grid 40003 texels wide (two blocks of texels far apart): 65535 tiles in a row are a
# 2.6e9-pixel-wide image; a grid 603 slices deep is past Unreal's 512
$PY - <<'PY'
import pyopenvdb as vdb
for name, far in (("wide.vdb", (40000, 0, 0)), ("deep.vdb", (0, 0, 600))):
    g = vdb.Vec3SGrid()
    g.name = "uv"
    a = g.getAccessor()
    for o in ((0, 0, 0), far):
        for i in range(3):
            for j in range(3):
                for k in range(3):
                    a.setValueOn((o[0] + i, o[1] + j, o[2] + k), (0.1 * i + 0.01 * j, 0.1 * j + 0.01 * k, 1))
    vdb.write(name, [g])
PY
expect 5 "w.png: a 65535x1 tile grid of 40003x3 slices is a 2621596605x3 image, past the PNG maximum of 2147483647 pixels a side" \
  $VB bake --no-mesh wide.vdb -o w.png --tiles 65535x1
[ ! -e w.png ] && [ ! -e w.png.json ]
# engines: Godot past 256 tiles a side; a 16800-pixel image past all three; Unreal past 512 slices
$VB bake t.gltf t.vdb -o g.png --tiles 300x1 2>warn.txt
grep -q "g.png: Godot cannot import it: a 300x1 tile grid is past its 256 tiles a side" warn.txt
[ "$(grep -c "cannot import it" warn.txt)" = 1 ]
$VB bake t.gltf t.vdb -o i.exr --tiles 700x1 2>warn.txt
[ "$(grep -c "cannot import it: the 16800x24 image is past its largest 2D texture (16384 a side)" warn.txt)" = 3 ]
$VB bake --no-mesh deep.vdb -o deep.png 2>warn.txt
grep -q "deep.png: Unreal cannot import it: 603 slices are past its 512 (it drops slices 512..602)" warn.txt
expect 3 "g2.png: 1 warning(s) and --strict\|1 warning(s) and --strict" $VB bake t.gltf t.vdb -o g2.png --tiles 300x1 --strict
[ ! -e g2.png ] && [ ! -e g2.png.json ]
$PY - <<'PY'
import json
g = json.load(open("g.png.json"))["engines"]
assert not g["godot"]["importable"] and g["unity"]["importable"] and g["unreal"]["importable"], g
assert g["godot"]["warnings"] == ["a 300x1 tile grid is past its 256 tiles a side (--tiles)"], g["godot"]["warnings"]
i = json.load(open("i.exr.json"))["engines"]
assert not any(i[e]["importable"] for e in ("unity", "unreal", "godot"))
d = json.load(open("deep.png.json"))
assert d["dims"][2] == 603 and not d["engines"]["unreal"]["importable"] and d["engines"]["unity"]["importable"]
assert d["engines"]["unreal"]["depth"] == 512 and d["depth"] >= 603
PY
# an unwritable folder: exit 4, no temporary left
mkdir ro && chmod a-w ro
if [ "$(id -u)" != 0 ]; then
  expect 4 "ro/" $VB bake t.gltf t.vdb -o ro/x.png
  [ -z "$(ls -A ro)" ]
fi
echo ok
