# eval on an analytic torus (32 texels across) against its exact TANGENT, rgba32f: bounds
# about 1.5x the measured figures (measured: interior mean 0.110 / p99 0.320 / max 0.331 deg,
# near seam 0.071 / 0.251 / 0.277, zone-aware near seam 0.166 / 2.08 / 2.74)
set -e
$VB synth torus --resolution 32 -q -o t
$VB bake t.gltf t.vdb -o t.ktx2 -f rgba32f -q
$VB eval t.gltf t.vdb t.ktx2 --json > r.json
$PY - <<'PY'
import json
r = json.load(open("r.json"))
def check(name, s, mean, p99, mx):
    a = s["angle_deg"]
    assert a["mean"] <= mean and a["p99"] <= p99 and a["max"] <= mx, (name, a)
    assert a["p50"] <= a["p95"] <= a["p99"] <= a["max"], (name, a)
    assert s["handedness_agreement"] == 1 and s["nan"] == 0 and s["measured"] == s["samples"], (name, s)
assert r["outside"] == 0 and r["samples"] == r["area_samples"] + r["vertex_samples"]
assert r["area_samples"] == 100000
assert r["interior"]["samples"] > 2 * r["near_seam"]["samples"] > 0
check("interior", r["interior"], 0.17, 0.48, 0.50)
check("near_seam", r["near_seam"], 0.11, 0.38, 0.42)
z = r["zone_aware"]
check("zone_aware.near_seam", z["near_seam"], 0.25, 3.1, 4.1)
# all 8 texels of one zone: both variants are the same computation
assert abs(z["interior"]["angle_deg"]["mean"] - r["interior"]["angle_deg"]["mean"]) < 1e-9
PY
