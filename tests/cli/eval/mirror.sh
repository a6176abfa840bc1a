# a --mirror torus: handedness is right on every sample of the zone-aware variant (the
# duplicated vertices on the mirror cut included, --samples vertices) and in the interior
# of both; a single trilinear fetch blends the two sides of the cut (measured on vertices:
# 0.9836 overall, max 90 deg; on area samples max 90 deg near seams).  The coherent fetch
# of the README's shader keeps one side, the one the seam side in |w| says (README, "Near
# chart borders"): measured near-seam mean 0.43 deg against 0.74 for the plain fetch,
# handedness 0.99957.  (The largest trilinear weight, before the side, had max 2.7 deg
# here because this cut lies exactly on a voxel mid-plane; the side's estimate is off the
# cut by a few hundredths of a texel on this curved tube, and the samples in that sliver
# are flipped: 43 of 100000.)
set -e
$VB synth torus --resolution 32 --mirror -q -o m
$VB bake m.gltf m.vdb -o m.ktx2 -f rgba32f -q
$VB eval m.gltf m.vdb m.ktx2 --json > r.json
$VB eval m.gltf m.vdb m.ktx2 --samples vertices --json > v.json
$PY - <<'PY'
import json
r, v = json.load(open("r.json")), json.load(open("v.json"))
z = v["zone_aware"]
assert z["handedness_agreement"] == 1.0, z
assert z["interior"]["handedness_agreement"] == 1.0 and v["interior"]["handedness_agreement"] == 1.0
assert z["angle_deg"]["max"] <= 4.1 and z["nan"] == 0, z["angle_deg"]
assert 0.97 <= v["handedness_agreement"] < 1.0, v["handedness_agreement"]
assert r["near_seam"]["angle_deg"]["max"] > 45, r["near_seam"]["angle_deg"]
assert r["interior"]["angle_deg"]["max"] <= 0.5
c = r["coherent"]
assert c["angle_deg"]["p99"] <= 1.5 and c["handedness_agreement"] >= 0.999 and c["nan"] == 0, c
assert c["near_seam"]["angle_deg"]["mean"] < 0.7 * r["near_seam"]["angle_deg"]["mean"]
assert abs(c["interior"]["angle_deg"]["mean"] - r["interior"]["angle_deg"]["mean"]) < 1e-9
PY
