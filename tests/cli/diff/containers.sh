# the same bake in .vdb, .ktx2 and .raw (rgba32f): exactly equal, although the .vdb's box
# (its baked texels) is smaller than the others' (the present texels)
set -e
$VB synth torus --resolution 16 --rotate -q -o t
$VB bake t.gltf t.vdb -o out.vdb -q
$VB bake t.gltf t.vdb -o out.ktx2 -f rgba32f -q
$VB bake t.gltf t.vdb -o out.raw -f rgba32f -q
$VB diff out.vdb out.ktx2 --json > vk.json
$VB diff out.ktx2 out.raw > kr.txt
grep -q "^result: identical$" kr.txt
$PY - <<'PY'
import json
r = json.load(open("vk.json"))
assert r["schema"] == "volbake.diff/1" and r["generator"].startswith("volbake"), r
assert r["identical"] is True and r["pass"] is True, r
assert r["angle_deg"]["max"] == 0 and r["texels"]["compared"] > 0, r
assert r["boxes_differ"] is True and r["transforms_differ"] is False, r
assert r["a"]["format"] == "rgba32f" and r["a"]["tangent"] == r["b"]["tangent"] == "dpdu", r
assert r["texels"]["only_a"] == r["texels"]["only_b"] == 0
PY
