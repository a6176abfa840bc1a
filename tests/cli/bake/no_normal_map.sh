# a mesh whose material has no normal map: nothing selected, a warning; --all-primitives
# bakes it; --strict turns the warning into exit 3 and writes nothing
$VB synth torus --resolution 16 -q -o t || exit 9
$PY - <<'PY' || exit 9
import json
g = json.load(open("t.gltf"))
for m in g.get("materials", []):
    m.pop("normalTexture", None)
json.dump(g, open("plain.gltf", "w"))
PY
$VB bake plain.gltf t.vdb -o a.ktx2 --json > a.json 2> a.err || exit 9
grep -q "warning: plain.gltf: no primitive uses a normal map" a.err || exit 8
$PY -c "import json; r = json.load(open('a.json')); assert r['texels']['baked'] == 0" || exit 7
$VB bake plain.gltf t.vdb -o b.ktx2 --all-primitives --json > b.json -q || exit 6
$PY -c "import json; r = json.load(open('b.json')); assert r['texels']['baked'] > 0" || exit 5
$VB bake plain.gltf t.vdb -o c.ktx2 --strict
rc=$?; [ -e c.ktx2 ] && exit 4; exit $rc
