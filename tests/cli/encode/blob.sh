# encode a UV atlas (synth blob: 6 charts, one mirrored, one turned): the .gltf and the .obj
# of the same mesh give byte-identical grids, for any thread count; the grid reads back
# with an independent reader; bake + eval --ref uv / --ref tangents stay within bounds and
# the mirrored chart bakes to w = -1.
set -e
$VB synth blob --obj -q -o blob
$VB encode blob.gltf --resolution 64 -o g.vdb --json > enc.json -j2
$VB encode blob.obj --resolution 64 -o o.vdb -q -j1
cmp g.vdb o.vdb
$VB encode blob.gltf --resolution 64 -o g8.vdb -q -j8
cmp g.vdb g8.vdb
$PY "$TOOLS/vdbcheck.py" dump g.vdb > dump.json
$PY - <<'PY'
import json
r = json.load(open("enc.json"))
assert r["schema"] == "volbake.encode/1", r
c = r["charts"]
assert c["count"] == 6 and c["mirrored"] == 1 and c["split"] == 0, c
assert [x["mirrored"] for x in c["list"]] == [False, True, False, False, False, False], c["list"]
assert all(x["triangles"] == 1152 for x in c["list"])
g = r["grid"]
assert g["zones"] == 6 and g["band"] == 3 and g["texels"] > 40000, g
assert r["voxels"]["gap"] == 0 and r["voxels"]["surface"] > 10000, r["voxels"]
f = r["fidelity"]
assert f["uv_rule"] == "plane" and r["fidelity_alternative"]["uv_rule"] == "closest"
assert f["vertices"] == r["mesh"]["vertices"] == 6 * 25 * 25 and f["unreconstructed"] == 0, f
# measured at 64: mean 1.75, p99 17.6, max 23.6 texels of 2048^2 (one grid texel is ~19 of them)
assert f["mean"] < 2.5 and f["p99"] < 25 and f["max"] < 40, f
d = json.load(open("dump.json"))
grids = {x["name"]: x for x in d["grids"]}
assert grids["uv"]["type"] == "Vec3SGrid" and grids["zone"]["type"] == "Int32Grid", grids.keys()
assert grids["uv"]["active_voxels"] == grids["zone"]["active_voxels"] == g["texels"]
m = d["metadata"]
assert m["volbake.encode.charts"] == "6" and m["volbake.encode.uv_rule"] == "plane", m
assert m["volbake.encode.mesh_hash"] == r["mesh"]["hash"], m
PY
$VB bake blob.gltf g.vdb -o t.ktx2 --format rgba32f --json > bake.json
$VB eval blob.gltf g.vdb t.ktx2 --ref uv --json > uv.json
$VB eval blob.gltf g.vdb t.ktx2 --json > tan.json
$PY - <<'PY'
import json
b = json.load(open("bake.json"))
assert b["texels"]["baked"] > 10000
neg = b["texels"]["handedness_negative"]
assert 0.1 * b["texels"]["baked"] < neg < 0.25 * b["texels"]["baked"], b
for name, bound in [("uv.json", 0.65), ("tan.json", 0.25)]:
    e = json.load(open(name))
    i = e["interior"]
    # measured at 64: interior mean 0.50 (uv) and 0.14 (tangents) degrees
    assert i["angle_deg"]["mean"] < bound and i["handedness_agreement"] == 1, (name, i)
    assert e["nan"] == 0
PY
