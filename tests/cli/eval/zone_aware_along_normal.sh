# The zone-aware fetch never reports a NaN for a tangent it did fetch (issue 14: DamagedHelmet
# at 256 had 2).  Two charts meet at a hard 90-degree edge (the floor's u across the edge, the
# wall's along it, the wall's uvs mirrored): near the edge the zone-aware fetch takes the floor's
# texels for wall samples, whose tangent (along x) is the wall's normal.  That is a wrong
# tangent, not a missing one: it is scored 90 deg and measured (src/pipeline/eval_fetch.c).
# Before: 785 of 100000 zone-aware samples were "nan"; the coherent fetch is exact either way.
set -e
$PY "$TOOLS/fold_mesh.py" --wall mirrored fold.obj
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
