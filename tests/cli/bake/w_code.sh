# volbake.wCode (what |w| holds) in every container, read with independent readers
# (ktx-parse, Debian's pyopenvdb, json), and consistent with the texels: side+height
# (rgba16f, rgba32f with a mesh), side (rgba8), sign (w = +-1: rgb10a2, rgba8u, .vdb, the
# seed's options, --no-mesh)
set -e
$VB synth torus --resolution 16 -q -o t
k() { $VB bake t.gltf t.vdb -q "$@"; }
for f in rgba8 rgb10a2 rgba16f rgba32f rgba8u; do
  k -f $f -o $f.ktx2
  node "$TOOLS/ktxcheck.mjs" $f.ktx2 --format $f > $f.check
done
k -f rgba16f --seam-order 1 --fill none -o seed.ktx2
node "$TOOLS/ktxcheck.mjs" seed.ktx2 --format rgba16f > seed.check
$VB bake --no-mesh -f rgba32f -q t.vdb -o nomesh.ktx2
node "$TOOLS/ktxcheck.mjs" nomesh.ktx2 --format rgba32f > nomesh.check
for f in rgba8 rgba32f; do k -f $f -o $f.raw; done
$VB bake --no-mesh -f rgba32f -q t.vdb -o nomesh.raw
k -o out.vdb
$PY "$TOOLS/vdbcheck.py" dump out.vdb > out.dump
k -f rgba16f -o half.png
k -o def.png
k -f rgba32f -o float.exr
$PY - <<'PY'
import json, struct
want = {"rgba8": "side", "rgb10a2": "sign", "rgba16f": "side+height", "rgba32f": "side+height",
        "rgba8u": "sign", "seed": "sign", "nomesh": "sign"}
for name, code in want.items():
    keys = json.load(open(name + ".check"))["keys"]  # ktx-parse's key/value data
    assert keys.get("volbake.wCode") == code, (name, keys.get("volbake.wCode"), code)
meta = json.load(open("out.dump"))["metadata"]  # pyopenvdb: the file metadata
assert meta.get("volbake.wCode") == "sign", meta.get("volbake.wCode")
for name, code in {"half.png": "side+height", "def.png": "sign", "float.exr": "side+height"}.items():
    side = json.load(open(name + ".json"))
    assert side["metadata"].get("volbake.wCode") == code, (name, side["metadata"].get("volbake.wCode"), code)
    assert side["bits"] == 8 or "volbake.wCode " + code in side["w"], (name, side["w"])
def ws(raw):  # |w| of the present texels
    j = json.load(open(raw[:-4] + ".json"))
    data = open(raw, "rb").read()
    if j["format"] == "rgba32f":
        w = [abs(x) for x in struct.unpack("<%df" % (len(data) // 4), data)[3::4]]
    else:
        w = [abs(x) / 127.0 for x in struct.unpack("%db" % len(data), data)[3::4]]
    return j["report"].get("w_code"), [x for x in w if x != 0.0]
code, w = ws("rgba32f.raw")
assert code == "side+height", code
assert all(0.5 <= x <= 1.0 and abs(x * 2048 - round(x * 2048)) < 1e-4 for x in w)
assert any(x != 1.0 for x in w)
code, w = ws("rgba8.raw")
assert code == "side" and any(x < 0.99 for x in w) and all(x >= 0.49 for x in w), code
code, w = ws("nomesh.raw")
assert code == "sign" and w and all(x == 1.0 for x in w), code
PY
echo ok
