# --ref uv: each triangle's exact tangent from the mesh's TEXCOORD, in the definition read
# from the texture's metadata.  Per-triangle tangents are faceted (192 segments: up to
# 0.94 deg from the smooth field), so the bounds sit above --ref tangents' (measured
# interior mean 0.421 / p99 1.026 / max 1.145 deg, near seam 0.184 / 0.883 / 1.034).
set -e
$VB synth torus --resolution 32 --skew 0.5 -q -o t
$VB bake t.gltf t.vdb -o d.ktx2 -f rgba32f -q
$VB bake t.gltf t.vdb -o g.raw -f rgba32f --tangent gradu -q
$VB eval t.gltf t.vdb d.ktx2 --ref uv --json > d_eval.json
$VB eval t.gltf t.vdb g.raw --ref uv --json > g_eval.json
$VB eval t.gltf t.vdb g.raw --ref uv --tangent dpdu --json > wrong_eval.json
$PY - <<'PY'
import json
d, g, w = (json.load(open(f)) for f in ("d_eval.json", "g_eval.json", "wrong_eval.json"))
assert d["ref"] == "uv" and d["tangent"] == "dpdu" and d["tangent_source"] == "metadata"
assert g["tangent"] == "gradu" and g["tangent_source"] == "metadata"
assert w["tangent"] == "dpdu" and w["tangent_source"] == "option"
for s, mean, p99, mx in ((d["interior"], 0.63, 1.54, 1.72), (d["near_seam"], 0.28, 1.33, 1.55)):
    a = s["angle_deg"]
    assert a["mean"] <= mean and a["p99"] <= p99 and a["max"] <= mx, a
    assert s["handedness_agreement"] == 1 and s["nan"] == 0
# gradu against its own definition (measured mean 0.387, max 2.05), and against the
# other one: off by the skew (measured mean 52 deg)
assert g["angle_deg"]["mean"] <= 0.6 and g["angle_deg"]["max"] <= 3.1, g["angle_deg"]
assert w["angle_deg"]["mean"] > 30, w["angle_deg"]
PY
