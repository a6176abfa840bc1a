# a --mirror torus: handedness is right on every sample of the zone-aware variant (the
# duplicated vertices on the mirror cut included, --samples vertices) and in the interior
# of both; a single trilinear fetch blends the two sides of the cut (measured on vertices:
# 0.9836 overall, max 90 deg; on area samples max 90 deg near seams).  The coherent fetch
# of the README's shader keeps one side, the one the seam side in |w| says (README, "Near
# chart borders"): near-seam mean 0.15 deg against 0.74 for the plain fetch,
# handedness 1.0.  This cut lies exactly on a voxel mid-plane and the mesh has two
# triangles a texel: the seam side must be 0.5 on both sides of the cut.  It was 0.53..0.94
# while triangles that are no texel's closest had no zone (src/core/border.c,
# fill_unvoted): 43 of 100000 samples flipped, max 180 deg.  Measured now: max 2.72 deg
# (the largest trilinear weight, before the side: 2.7), near-seam mean 0.15 deg.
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
vt = v["trilinear"]
assert 0.97 <= vt["handedness_agreement"] < 1.0, vt["handedness_agreement"]
t = r["trilinear"]  # the plain fetch; the top level is the coherent one
assert t["near_seam"]["angle_deg"]["max"] > 45, t["near_seam"]["angle_deg"]
assert t["interior"]["angle_deg"]["max"] <= 0.5
c = r
assert c["angle_deg"]["max"] <= 3.0 and c["handedness_agreement"] == 1.0 and c["nan"] == 0, c
assert c["near_seam"]["angle_deg"]["mean"] < 0.3 * t["near_seam"]["angle_deg"]["mean"]
assert abs(c["interior"]["angle_deg"]["mean"] - t["interior"]["angle_deg"]["mean"]) < 1e-9
PY
