# eval on an analytic torus (32 texels across) against its exact TANGENT, rgba8: bounds
# about 1.5x the measured figures (measured: interior mean 0.113 / p99 0.442 / max 0.461 deg,
# near seam 0.035 / 0.284 / 0.428, zone-aware near seam 0.126 / 2.12 / 2.74).  rgba8 reads
# lower than rgba32f near seams here: the torus's exact tangent has z = 0 and the bake's
# small z error is under the 8-bit quantum, so packing removes it.
set -e
$VB synth torus --resolution 32 -q -o t
$VB bake t.gltf t.vdb -o t.ktx2 -q
$VB eval t.gltf t.vdb t.ktx2 --json > r.json
$PY - <<'PY'
import json
r = json.load(open("r.json"))
assert r["format"] == "rgba8" and r["ref"] == "tangents"
def check(name, s, mean, p99, mx):
    a = s["angle_deg"]
    assert a["mean"] <= mean and a["p99"] <= p99 and a["max"] <= mx, (name, a)
    assert s["handedness_agreement"] == 1 and s["nan"] == 0, (name, s)
assert r["outside"] == 0
check("interior", r["interior"], 0.17, 0.66, 0.70)
check("near_seam", r["near_seam"], 0.053, 0.43, 0.64)
check("zone_aware.near_seam", r["zone_aware"]["near_seam"], 0.19, 3.2, 4.1)
PY
