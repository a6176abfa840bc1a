# one bake in two packings: within --max-angle 0.5 (exit 0), not within 0.0001 (exit 1),
# and without a threshold the decoded values differ (exit 1)
$VB synth torus --resolution 16 -q -o t || exit 9
$VB bake t.gltf t.vdb -o f32.ktx2 -f rgba32f -q || exit 9
$VB bake t.gltf t.vdb -o s8.ktx2 -f rgba8 -q || exit 9
$VB diff f32.ktx2 s8.ktx2 --max-angle 0.5 > loose.txt || exit 8
grep -q "^result: within tolerance$" loose.txt || exit 7
$VB diff f32.ktx2 s8.ktx2 --max-angle 0.0001 > tight.txt
[ $? = 1 ] || exit 6
grep -q "^result: different: max angle" tight.txt || exit 5
$VB diff f32.ktx2 s8.ktx2 --mean-angle 0.0001 > /dev/null
[ $? = 1 ] || exit 4
$VB diff f32.ktx2 s8.ktx2 > /dev/null
[ $? = 1 ] || exit 3
# the figures: rgba8 quantization stays far below half a degree (SPEC §7: max <= 0.32)
$VB diff f32.ktx2 s8.ktx2 --max-angle 0.5 --json > r.json || exit 2
$PY - <<'PY' || exit 1
import json
r = json.load(open("r.json"))
a = r["angle_deg"]
assert 0 < a["mean"] <= a["p50"] * 3 and a["p50"] <= a["p95"] <= a["p99"] <= a["max"] <= 0.32, a
assert r["texels"]["compared"] == r["a"]["present"] == r["b"]["present"] > 0, r["texels"]
assert r["pass"] is True and r["identical"] is False and r["failures"] == []
PY
