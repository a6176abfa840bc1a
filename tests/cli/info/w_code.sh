# info shows volbake.wCode (text and --json), and says when a file has none (baked before
# the key: its |w| may hold any code)
set -e
$VB synth torus --resolution 12 -q -o t
$VB bake t.gltf t.vdb -f rgba16f -q -o h.ktx2
$VB bake t.gltf t.vdb -f rgba8 -q -o s.raw
$VB bake t.gltf t.vdb -q -o v.vdb
$VB info h.ktx2 | grep -q '^  w code            side+height (|w| = 0.5 + (32 sc + hc) / 2048: .*VOLBAKE_HEIGHTS)$'
$VB info s.raw | grep -q '^  w code            side (|w| = 0.5 + s / 4: the seam side)$'
$VB info v.vdb | grep -q '^  w code            sign (|w| = 1: the handedness alone)$'
# an older .raw: its .json without "w_code" (the pair check is over the .raw's bytes)
cp s.raw old.raw
$PY -c 'import json; j = json.load(open("s.json")); del j["report"]["w_code"]; json.dump(j, open("old.json", "w"))'
$VB info old.raw | grep -q '^  w code            absent (no volbake.wCode: baked before the key, .*only sign(w) is safe, bake again)$'
for f in h.ktx2 s.raw v.vdb old.raw; do $VB info --json $f > $f.info.json; done
$PY - <<'PY'
import json
for f, code in {"h.ktx2": "side+height", "s.raw": "side", "v.vdb": "sign", "old.raw": None}.items():
    t = json.load(open(f + ".info.json"))["texture"]
    assert t["w_code"] == code, (f, t["w_code"], code)
PY
echo ok
