# encode the synth torus from its own TEXCOORD: the grid's uv against synth's analytic grid
# (an independent numpy comparison on the texels both hold), then encode -> bake -> eval
# --ref uv for both uv rules, with bounds; the report says which rule was used.
set -e
$VB synth torus --resolution 64 -q -o t
$VB encode t.gltf --resolution 64 --uv-rule closest -o e.vdb --json > enc.json
$VB encode t.gltf --resolution 64 --uv-rule plane -o p.vdb -q
$PY "$TOOLS/vdbcheck.py" compare-veuv e.vdb t.vdb --wrap > cmp.json
for g in e p; do
  $VB bake t.gltf $g.vdb -o $g.ktx2 --format rgba32f -q
  $VB eval t.gltf $g.vdb $g.ktx2 --ref uv --json > eval_$g.json
done
$VB bake t.gltf t.vdb -o s.ktx2 --format rgba32f -q
$VB eval t.gltf t.vdb s.ktx2 --ref uv --json > eval_s.json
$PY - <<'PY'
import json
r = json.load(open("enc.json"))
# one chart (uv is continuous across synth's sectors) meeting itself at the u and v wraps:
# cut into 2 x 2 cells, so no zone spans a wrap
assert r["charts"]["count"] == 1 and r["charts"]["split"] == 1 and r["grid"]["zones"] == 4, r["charts"]
assert r["charts"]["list"][0]["self_seam"] is True
assert r["voxels"]["gap"] == 0
c = json.load(open("cmp.json"))
# measured: mean 1.22, p99 7.8 texels of 2048^2 (the mesh's facets)
assert c["common"] == r["grid"]["texels"] and c["mean"] < 1.8 and c["p99"] < 12, c
e, p, s = (json.load(open("eval_%s.json" % k)) for k in "eps")
mean = lambda r: r["interior"]["angle_deg"]["mean"]
# measured: interior mean 0.406 (closest), 0.411 (plane), 0.375 (synth's analytic grid)
assert mean(e) < 0.5 and mean(p) < 0.5, (mean(e), mean(p))
assert mean(e) < 1.2 * mean(s), (mean(e), mean(s))
assert e["handedness_agreement"] == 1 and e["nan"] == 0
PY
