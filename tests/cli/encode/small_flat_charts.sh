# issue 14: encode's uv on charts only a few texels wide.  16 flat quads apart in space, each
# a 2-triangle chart with its own turned uv island, tilted out of the grid's planes, 6 texels
# across at 64 (NormalTangentMirrorTest has 40 such charts).  Every stencil near a border
# reaches past the chart's edge: the closest-point uv is clamped there, which bent the baked
# tangent (eval --ref uv mean 2.95, p99 18 degrees, the old default); the default plane rule
# continues each triangle's uv map linearly, so the field of a flat chart is exactly linear
# and central differences give its exact tangent (measured 0.0008 degrees, rgba16f).
set -e
$PY - <<'PY'
import math
V, T, F = [], [], []
for k in range(16):
    i, j = k % 4, k // 4
    cx, cy, cz = 1.6 * i, 1.6 * j, 0.3 * ((i + j) % 2)
    tilt, a, s = 0.35 + 0.1 * k, 0.7 * k, 0.6
    uc, vc = 0.125 + 0.25 * i, 0.125 + 0.25 * j
    b = len(V)
    for (x, y) in ((-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)):
        V.append((cx + s * x, cy + s * y * math.cos(tilt), cz + s * y * math.sin(tilt)))
        T.append((uc + 0.15 * (math.cos(a) * x - math.sin(a) * y), vc + 0.15 * (math.sin(a) * x + math.cos(a) * y)))
    F.append((b, b + 1, b + 2)); F.append((b, b + 2, b + 3))
with open("quads.obj", "w") as f:
    for p in V: f.write("v %.9g %.9g %.9g\n" % p)
    for t in T: f.write("vt %.9g %.9g\n" % t)
    for a, b, c in F: f.write("f %d/%d %d/%d %d/%d\n" % (a + 1, a + 1, b + 1, b + 1, c + 1, c + 1))
PY
$VB encode quads.obj --resolution 64 -o g.vdb --json > enc.json
$VB encode quads.obj --resolution 64 --uv-rule closest -o c.vdb -q
for g in g c; do
  $VB bake quads.obj $g.vdb -o $g.ktx2 -f rgba16f -q
  $VB eval quads.obj $g.vdb $g.ktx2 --ref uv --all-primitives --json > e_$g.json
done
$PY - <<'PY'
import json
r = json.load(open("enc.json"))
assert r["fidelity"]["uv_rule"] == "plane" and r["charts"]["count"] == 16 and r["grid"]["zones"] == 16, r
# the plane rule reproduces the uv of every vertex (the corners of a linear field)
assert r["fidelity"]["max"] < 0.01, r["fidelity"]
e, c = json.load(open("e_g.json")), json.load(open("e_c.json"))
for x in (e, c):
    assert x["nan"] == 0 and x["handedness_agreement"] == 1, x
a = e["angle_deg"]
assert a["mean"] < 0.01 and a["p99"] < 0.05 and a["max"] < 0.1, a
# closest (the rule before) stays available, and bends the tangent near every border
assert c["angle_deg"]["mean"] > 1.0, c["angle_deg"]
PY
