# The zone-aware fetch never reports a NaN for a tangent it did fetch (issue 14: DamagedHelmet
# at 256 had 2).  Two charts meet at a hard 90-degree edge (the floor's u across the edge, the
# wall's along it, the wall's uvs mirrored): near the edge the zone-aware fetch takes the floor's
# texels for wall samples, whose tangent (along x) is the wall's normal.  That is a wrong
# tangent, not a missing one: it is scored 90 deg and measured (src/pipeline/eval_fetch.c).
# Before: 785 of 100000 zone-aware samples were "nan"; the coherent fetch is exact either way.
set -e
$PY - <<'PY'
def uv_floor(x, y, z): return (0.5 + 0.2 * x + 0.1 * y, 0.1 + 0.2 * y)
def uv_wall(x, y, z): return (0.5 + 0.1 * y, 0.1 + 0.2 * y + 0.2 * z)
floor = [(-2, 0, 0), (0, 0, 0), (0, 2, 0), (-2, 2, 0)]
wall = [(0, 0, 0), (0, 0, 2), (0, 2, 2), (0, 2, 0)]
V, T, N, F = [], [], [], []
for quad, uv, n in ((floor, uv_floor, (0, 0, 1)), (wall, uv_wall, (-1, 0, 0))):
    b = len(V)
    for p in quad:
        V.append(p); T.append(uv(*p)); N.append(n)
    F += [(b, b + 1, b + 2), (b, b + 2, b + 3)]
with open("fold.obj", "w") as f:
    f.writelines("v %g %g %g\n" % v for v in V)
    f.writelines("vt %g %g\n" % t for t in T)
    f.writelines("vn %g %g %g\n" % n for n in N)
    f.writelines("f %d/%d/%d %d/%d/%d %d/%d/%d\n" % tuple(j + 1 for j in t for _ in range(3)) for t in F)
PY
$VB encode fold.obj -o g.vdb --resolution 64 -q --json > enc.json
$VB bake fold.obj g.vdb -o t.raw -f rgba16f -q
$VB eval fold.obj g.vdb t.raw --ref uv --json -q > e.json
$VB eval fold.obj g.vdb t.raw --ref uv -q > e.txt
$PY - <<'PY'
import json, math
e, v = json.load(open("enc.json")), json.load(open("e.json"))
z = v["zone_aware"]
assert e["charts"]["count"] == 2, e["charts"]  # the wall's uvs are mirrored: a chart of its own
assert z["nan"] == 0 and z["near_seam"]["nan"] == 0, z  # before: 785
assert z["measured"] == z["samples"] and z["near_seam"]["measured"] == z["near_seam"]["samples"], z
assert z["near_seam"]["angle_deg"]["max"] == 90.0, z["near_seam"]["angle_deg"]  # the scored ones
assert all(math.isfinite(z["near_seam"]["angle_deg"][k]) for k in ("mean", "p50", "p95", "p99", "max")), z
assert v["angle_deg"]["max"] < 0.01, v["angle_deg"]  # the coherent fetch
for line in open("e.txt"):
    assert "nan " not in line.lower().replace("nan\n", ""), line  # no NaN figure in the table
PY
