# A hard edge joined by a strip narrower than a texel (issue 14: the bevels of button.glb
# and a controller): a crenellated sheet (up 1, across 1, down 1, across 1; 7 x 2 x 1 at 64
# texels, 0.11 a texel) whose 12 corners are quarter arcs of radius 0.03 (0.43 texel, 4
# segments, smooth vertex normals), each flat face with the arc after it its own uv
# island (u along the profile and skewed by y, so the tangent leaves the profile's plane).
# At an arc's fragment the normal turns about 3.6 rad a texel: the coherent fetch's plane
# test (kappa rho^2, src/pipeline/eval_fetch.c) must keep the faces' corners.  With kappa
# capped at 1/4 (before) it dropped them: near-seam mean 0.089 deg, max 180; now 3e-6
# (the plain trilinear fetch: 0.53).
set -e
$PY - <<'PY'
import math
r, Y = 0.03, 2.0
P = [(0.0, 0.0)]
for d in [(1, 0), (0, 1), (1, 0), (0, -1)] * 3 + [(1, 0)]:
    P.append((P[-1][0] + d[0], P[-1][1] + d[1]))
pts, ns, cuts = [P[0]], [(0.0, 1.0)], [0]
def left(d):  # the normal: left of the direction of travel
    return (-d[1], d[0])
for i in range(1, len(P) - 1):
    d0 = (P[i][0] - P[i - 1][0], P[i][1] - P[i - 1][1])
    d1 = (P[i + 1][0] - P[i][0], P[i + 1][1] - P[i][1])
    turn = d0[0] * d1[1] - d0[1] * d1[0]  # +1 left, -1 right
    n0 = left(d0)
    c = (P[i][0] - r * d0[0] + turn * r * n0[0], P[i][1] - r * d0[1] + turn * r * n0[1])  # inside the turn
    a0 = math.atan2(-turn * n0[1], -turn * n0[0])  # from c to where the arc leaves the face
    for s in range(5):
        a = a0 + turn * s * math.pi / 8
        pts.append((c[0] + r * math.cos(a), c[1] + r * math.sin(a)))
        ns.append((turn * -math.cos(a), turn * -math.sin(a)))
    cuts.append(len(pts) - 1)
pts.append(P[-1])
ns.append((0.0, 1.0))
cuts.append(len(pts) - 1)
arc = [0.0]
for i in range(1, len(pts)):
    arc.append(arc[-1] + math.dist(pts[i - 1], pts[i]))
V, T, N, F = [], [], [], []
for k in range(len(cuts) - 1):
    base = len(V)
    for i in range(cuts[k], cuts[k + 1] + 1):
        u = 0.02 + 0.02 * k + (0.66 - 0.02 * (len(cuts) - 2)) * arc[i] / arc[-1]
        for y, v in ((0.0, 0.05), (Y, 0.95)):
            V.append((pts[i][0], y, pts[i][1]))
            T.append((u + 0.3 * y / Y, v))
            N.append((ns[i][0], 0.0, ns[i][1]))
    for i in range(cuts[k + 1] - cuts[k]):
        p = base + 2 * i + 1
        F += [(p, p + 2, p + 3), (p, p + 3, p + 1)]
with open("strip.obj", "w") as f:
    f.writelines("v %.6f %.6f %.6f\n" % v for v in V)
    f.writelines("vt %.6f %.6f\n" % t for t in T)
    f.writelines("vn %.6f %.6f %.6f\n" % n for n in N)
    f.writelines("f %d/%d/%d %d/%d/%d %d/%d/%d\n" % tuple(j for j in t for _ in range(3)) for t in F)
PY
$VB encode strip.obj -o g.vdb --resolution 64 -q
$VB bake strip.obj g.vdb -o t.raw -f rgba16f -q
$VB eval strip.obj g.vdb t.raw --ref uv --json -q > e.json
$PY - <<'PY'
import json
v = json.load(open("e.json"))
near = v["near_seam"]["angle_deg"]["mean"]
assert v["near_seam"]["samples"] > 1000 and v["nan"] == 0, v
assert near < 0.01, near  # before: 0.089 (every corner kept, the wall's chart)
assert v["angle_deg"]["max"] < 0.01, v["angle_deg"]
PY
