# info on a .vdb output: tangent grids, and texel statistics like any texture
set -e
$VB synth torus --resolution 16 --mirror -q -o t
$VB bake t.gltf t.vdb -o out.vdb --bitangent --json > bake.json
$VB info out.vdb > info.txt
grep -q "^grid tangent: Vec3SGrid (vec3s), class unknown, vector type covariant normalize$" info.txt
grep -q "^texels: .* present (w +1: [0-9]*, w -1: [0-9]*)" info.txt
$VB info out.vdb --json > info.json
$PY - <<'PY'
import json
b = json.load(open("bake.json")); r = json.load(open("info.json"))
assert r["kind"] == "vdb" and r["content"] == "tangents", r["content"]
g = {x["name"]: x for x in r["vdb"]["grids"]}
assert set(g) == {"tangent", "handedness", "bitangent"}, g.keys()
assert g["tangent"]["vector_type"] == "covariant normalize" and g["handedness"]["vector_type"] is None
t = r["texels"]
assert t["present"] == b["texels"]["baked"] == g["tangent"]["active_voxels"], (t, b["texels"])
assert t["handedness_negative"] == b["texels"]["handedness_negative"] > 0, t
assert t["handedness_positive"] + t["handedness_negative"] == t["present"]
assert t["nonfinite"] == t["zero_vector"] == 0, t
assert abs(t["length_min"] - 1) < 1e-6 and abs(t["length_max"] - 1) < 1e-6, t  # float32: unit length
assert r["texture"]["format"] == "rgba32f" and r["texture"]["tangent"] == "dpdu", r["texture"]
assert r["texture"]["index_min"] == g["tangent"]["index_min"], (r["texture"], g["tangent"])
assert r["keys"]["volbake.tangent"] == "dpdu", r["keys"]
PY
