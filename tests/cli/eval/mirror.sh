# a --mirror torus: handedness is right on every sample of the zone-aware variant (the
# duplicated vertices on the mirror cut included) and in the interior of both; a single
# trilinear fetch blends the two sides of the cut, so its own figure there is below 1
# (measured 0.99224 near seams, 0.99779 overall, max 90 deg)
set -e
$VB synth torus --resolution 32 --mirror -q -o m
$VB bake m.gltf m.vdb -o m.ktx2 -f rgba32f -q
$VB eval m.gltf m.vdb m.ktx2 --json > r.json
$PY - <<'PY'
import json
r = json.load(open("r.json"))
z = r["zone_aware"]
assert z["handedness_agreement"] == 1.0, z
assert z["interior"]["handedness_agreement"] == 1.0 and r["interior"]["handedness_agreement"] == 1.0
assert z["angle_deg"]["max"] <= 4.1 and z["nan"] == 0, z["angle_deg"]
assert 0.99 <= r["handedness_agreement"] < 1.0, r["handedness_agreement"]
assert r["near_seam"]["angle_deg"]["max"] > 45, r["near_seam"]["angle_deg"]
assert r["interior"]["angle_deg"]["max"] <= 0.5
PY
