# One chart folded over a hard 90-degree edge (issue 14: the rims and bevels of production
# assets): the floor's u runs across the edge, the wall's along it, so the tangent turns by
# 90 deg at the edge though the uvs are continuous there.  Texels within a texel of the edge
# have every second-order stencil, but the stencil reads texels whose uvs come from the other
# face's plane: their differences are off by tens of degrees.  --border-tangents mesh stores
# their chart's nearest triangle's tangent where the differences are more than 20 deg off it
# (src/core/border_tangents.c, "corrected").  Before: coherent mean 0.43 deg, p99 21, max 33;
# now: 0.001, max 0.6.  --border-tangents grid keeps the differences (the max stays > 10).
set -e
$PY "$TOOLS/fold_mesh.py" --wall continuous fold.obj
$VB encode fold.obj -o g.vdb --resolution 64 -q --json > enc.json
$VB bake fold.obj g.vdb -o t.raw -f rgba16f -q --json > bake.json
$VB bake fold.obj g.vdb -o d.raw -f rgba16f -q --border-tangents grid
$VB eval fold.obj g.vdb t.raw --ref uv --json -q > ev_t.json
$VB eval fold.obj g.vdb d.raw --ref uv --json -q > ev_d.json
$PY - <<'PY'
import json
e, b = json.load(open("enc.json")), json.load(open("bake.json"))
v, d = json.load(open("ev_t.json")), json.load(open("ev_d.json"))
assert e["charts"]["count"] == 1, e["charts"]  # the fold is inside one chart
assert b["border_tangents"]["corrected"] > 0, b["border_tangents"]
assert v["nan"] == 0 and v["measured"] == v["samples"], v
assert v["angle_deg"]["mean"] < 0.01 and v["angle_deg"]["max"] < 2.0, v["angle_deg"]  # before: 0.43, 33
assert d["angle_deg"]["max"] > 10.0, d["angle_deg"]  # the differences alone
PY
