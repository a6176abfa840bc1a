# info on a .raw: read through its .json; statistics and the bake's tangent definition
set -e
$VB synth torus --resolution 16 -q -o t
$VB bake t.gltf t.vdb -o out.raw -f rgb10a2 --tangent gradu --json > bake.json
$VB info out.raw > info.txt
grep -q "^texture: rgb10a2 (VK_FORMAT_A2B10G10R10_UNORM_PACK32, 4 bytes a texel)" info.txt
grep -q "^  tangent           gradu$" info.txt
$VB info out.raw --json > info.json
$PY - <<'PY'
import json
b = json.load(open("bake.json")); r = json.load(open("info.json"))
assert r["kind"] == "raw" and r["json_path"] == "out.json", r
assert r["texture"]["format"] == "rgb10a2" and r["texture"]["tangent"] == "gradu", r["texture"]
assert r["texels"]["present"] == b["texels"]["baked"] > 0, r["texels"]
assert r["keys"]["volbake.tangent"] == "gradu" and "--tangent gradu" in r["keys"]["volbake.options"], r["keys"]
PY
