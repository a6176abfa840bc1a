# info on a VEUV input: its grids, transform, zones, and the grid read as bake reads it
set -e
$VB synth torus --resolution 16 --zones 3 -q -o t
$VB info t.vdb > info.txt
grep -q "^grid uv: Vec3SGrid" info.txt
grep -q "^VEUV: [0-9]* present texels in 6 zones" info.txt
$VB info t.vdb --json > info.json
$PY - <<'PY'
import json
r = json.load(open("info.json"))
assert r["schema"] == "volbake.info/1" and r["generator"].startswith("volbake"), r
assert r["kind"] == "vdb" and r["content"] == "veuv", r["content"]
g = {x["name"]: x for x in r["vdb"]["grids"]}
assert g["uv"]["type"] == "Vec3SGrid" and g["zone"]["type"] == "Int32Grid", g
assert g["zone"]["zones"] == 6 and "zones" not in g["uv"], g
assert g["uv"]["linear"] and len(g["uv"]["index_to_world"]) == 16, g["uv"]
v = r["veuv"]
assert v["zones"] == 6 and v["present"] == g["zone"]["active_voxels"] > 0, v
assert v["uv_source"] == "uv" and v["zone_source"] == "Int32Grid", v
assert [v["index_max"][a] - v["index_min"][a] + 1 for a in range(3)] == v["dims"]
assert r["keys"]["volbake.synth.shape"] == "torus", r["keys"]
assert "texture" not in r
PY
