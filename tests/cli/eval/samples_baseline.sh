# eval samples the surface area-uniformly by default (no vertex samples: an unwelded mesh
# would weight corners over area), one sample a vertex with --samples vertices; with --ref uv
# and a mesh TANGENT, the baseline row: that per-vertex TANGENT interpolated across each
# triangle against the same reference ("no worse than MikkTSpace" in one command)
set -e
$VB synth torus --resolution 24 --obj -q -o t
$VB bake t.gltf t.vdb -o t.ktx2 -f rgba32f -q
$VB eval t.gltf t.vdb t.ktx2 --ref uv --samples 20000 --json > a.json
$VB eval t.gltf t.vdb t.ktx2 --ref uv --samples vertices --json > v.json
$VB eval t.obj t.vdb t.ktx2 --ref uv --samples 20000 --json > o.json
$VB eval t.gltf t.vdb t.ktx2 --ref uv --samples 20000 > a.txt
grep -q '^TANGENT ' a.txt
$PY - <<'PY'
import json
a, v, o = (json.load(open(f)) for f in ("a.json", "v.json", "o.json"))
assert a["sample_mode"] == "area" and a["area_samples"] == 20000 and a["vertex_samples"] == 0, a
assert a["samples"] == 20000
assert v["sample_mode"] == "vertices" and v["area_samples"] == 0 and v["vertex_samples"] > 1000, v
assert v["samples"] == v["vertex_samples"]
b = a["baseline"]
for s in (b, b["interior"], b["near_seam"]):
    assert s["measured"] > 0 and s["nan"] == 0
# the synth TANGENT is the exact smooth field: against the faceted per-triangle reference
# it is off by at most the facet angle (192 segments: 0.94 deg)
assert b["angle_deg"]["max"] < 1.0 and b["handedness_agreement"] == 1.0, b
assert b["samples"] == a["samples"]
# the OBJ has no TANGENT: no baseline
assert o["baseline"] is None
PY
