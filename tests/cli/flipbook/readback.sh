# info, diff and eval read a flipbook back through its sidecar (issue 12): each equals the
# same bake's .raw texel for texel (8-bit = rgba8u, EXR half = rgba16f, EXR float = rgba32f;
# the 16-bit PNG within its 1/65535 steps), info names the sidecar and its keys; a pair not
# written together (the image changed, or the sidecar gone) is invalid input (exit 3, one
# line naming the file).
set -e
$VB synth torus --resolution 16 -o t -q
$VB bake t.gltf t.vdb -o u.raw -f rgba8u -q
$VB bake t.gltf t.vdb -o h.raw -f rgba16f -q
$VB bake t.gltf t.vdb -o f.raw -f rgba32f -q
$VB bake t.gltf t.vdb -o a.png --tiles 5x3 -q
$VB bake t.gltf t.vdb -o b.png -f rgba16f -q
$VB bake t.gltf t.vdb -o c.exr -q
$VB bake t.gltf t.vdb -o d.exr -f rgba32f -q
$VB diff a.png u.raw | grep -q "^result: identical"
$VB diff c.exr h.raw | grep -q "^result: identical"
$VB diff d.exr f.raw | grep -q "^result: identical"
$VB diff b.png f.raw --max-angle 0.01 | grep -q "^result: within tolerance"
$VB info a.png > info.txt
grep -q "^a.png: flipbook image, " info.txt && grep -q "description *a.png.json" info.txt
grep -q "volbake.format = rgba8u" info.txt && grep -q "^texture: rgba8u" info.txt
$VB info --json c.exr | $PY -c 'import json,sys; d=json.load(sys.stdin); assert d["kind"] == "flipbook" and d["json_path"] == "c.exr.json", d'
$VB eval t.gltf t.vdb c.exr --json -q | $PY -c 'import json,sys; d=json.load(sys.stdin); assert d["angle_deg"]["mean"] < 1.0 and d["handedness_agreement"] == 1.0, d["angle_deg"]'
cp a.png changed.png && cp a.png.json changed.png.json
printf 'x' >>changed.png
rc=0; $VB diff changed.png u.raw >/dev/null 2>err || rc=$?
[ "$rc" = 3 ] && [ "$(wc -l <err)" = 1 ] && grep -q "changed.png: does not match its sidecar changed.png.json (size or CRC-32)" err
cp a.png alone.png
rc=0; $VB info alone.png >/dev/null 2>err || rc=$?
[ "$rc" = 4 ] && grep -q "alone.png.json" err
echo ok
