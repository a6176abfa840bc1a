# The bake's uv origin is read back from its own key (volbake.uvOrigin; a .raw: the
# report's settings.uv_origin), not from the options text (issue 11): the .json's options
# text is changed to say top-left, the key still says bottom-left, and eval --ref uv
# follows the key (handedness agrees on every sample; top-left would flip them all).
set -e
$VB synth torus --resolution 24 -q -o t
$VB bake t.gltf t.vdb -o b.raw -f rgba32f --uv-origin bottom-left -q
$VB bake t.gltf t.vdb -o b.ktx2 -f rgba32f --uv-origin bottom-left -q
$VB info --json b.ktx2 > info.json
$PY - <<'PY'
import json
d = json.load(open("b.json"))
assert d["report"]["settings"]["uv_origin"] == "bottom-left", d["report"]["settings"]
opts = d["report"]["options"]
assert "--uv-origin bottom-left" in opts, opts
d["report"]["options"] = opts.replace("--uv-origin bottom-left", "--uv-origin top-left")
json.dump(d, open("b.json", "w"), indent=2)
keys = json.load(open("info.json"))["keys"]
assert keys["volbake.uvOrigin"] == "bottom-left" and keys["volbake.seamOrder"] == "lsq", keys
PY
$VB info b.raw | grep -qx '  volbake.uvOrigin = bottom-left'
$VB eval t.gltf t.vdb b.raw --ref uv --samples 2000 --json > raw.json
$VB eval t.gltf t.vdb b.ktx2 --ref uv --samples 2000 --json > ktx2.json
$VB eval t.gltf t.vdb b.raw --ref uv --samples 2000 --uv-origin top-left --json > forced.json
$PY - <<'PY'
import json
r, k, f = (json.load(open(n)) for n in ("raw.json", "ktx2.json", "forced.json"))
assert r["handedness_agreement"] == 1.0, r["handedness_agreement"]
assert k["handedness_agreement"] == 1.0, k["handedness_agreement"]
assert f["handedness_agreement"] == 0.0, f["handedness_agreement"]  # the option overrides the key
PY
