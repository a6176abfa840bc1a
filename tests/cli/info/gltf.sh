# info on a mesh: primitives, triangles, and which need tangents (normal map, TEXCOORD_n)
set -e
$VB synth torus --resolution 16 -q -o t
$VB info t.gltf > info.txt
grep -q "^primitive 0: .* normal map, needs tangents (TEXCOORD_0)$" info.txt
grep -q "^1 of 1 primitives need tangents$" info.txt
$VB info t.gltf --json > info.json
$PY - <<'PY'
import json
r = json.load(open("info.json"))
g = json.load(open("t.gltf"))
m = r["mesh"]
assert r["kind"] == "mesh" and m["primitives_needing_tangents"] == 1, m
p = m["primitives"][0]
assert p["needs_tangents"] is True and p["normal_map"] is True and p["texcoord_set"] == 0, p
n = g["accessors"][g["meshes"][0]["primitives"][0]["indices"]]["count"]
assert m["triangles"] == p["triangles"] == n // 3, (m, n)
for mat in g.get("materials", []):
    mat.pop("normalTexture", None)
json.dump(g, open("plain.gltf", "w"))
PY
$VB info plain.gltf --json > plain.json
$PY -c "
import json; m = json.load(open('plain.json'))['mesh']
assert m['primitives_needing_tangents'] == 0 and m['primitives'][0]['needs_tangents'] is False, m
assert m['primitives'][0]['texcoord_set'] is None"
