# The bake report counts what --border-tangents mesh did (src/core/border_tangents.c):
# texels without a second-order stencil = replaced + no_triangle + degenerate, in --json
# (border_tangents; null when it did not run) and at -v; a .raw's stored report has no such
# field (its bytes are the texels' bake).  The exact counts on a hand-made sheet are in
# tests/unit/test_border_tangents.c; basic/report_schemas checks the field against the schema.
set -e
$VB synth blob -q -o blob
$VB encode blob.gltf -o g.vdb --resolution 32 -q
$VB bake blob.gltf g.vdb -o t.ktx2 --json -v > mesh.json 2> mesh.err
$VB bake blob.gltf g.vdb -o g.ktx2 --json --border-tangents grid > grid.json
$VB bake --no-mesh g.vdb -o n.ktx2 --json > nomesh.json
$VB bake blob.gltf g.vdb -o t.raw -f rgba32f --json > raw.json
$VB bake blob.gltf g.vdb -o t.ktx2 --json > again.json
$PY - <<'PY'
import json, re
m = json.load(open("mesh.json"))
b = m["border_tangents"]
assert b["texels"] == b["replaced"] + b["no_triangle"] + b["degenerate"], b
assert b["replaced"] > 0 and b["texels"] <= m["texels"]["active"], b
assert json.load(open("raw.json"))["border_tangents"] == b  # the same grid and mesh
for name in ("grid", "nomesh", "again"):  # grid, no mesh, up to date: it did not run
    assert json.load(open(name + ".json"))["border_tangents"] is None, name
assert "border_tangents" not in json.load(open("t.json"))["report"]
line = [l for l in open("mesh.err") if "border tangents:" in l]
assert len(line) == 1, line
g = re.search(r"(\d+) texels without .*, (\d+) given .*, (\d+) without such .*, (\d+) degenerate .*; (\d+) corrected", line[0])
assert [int(x) for x in g.groups()] == [b["texels"], b["replaced"], b["no_triangle"], b["degenerate"], b["corrected"]], (line, b)
PY
echo ok
