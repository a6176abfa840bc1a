# a real engine client: three.js in headless Chromium (Debian's chromium, SwiftShader
# WebGL2, no GPU; three and puppeteer-core pinned in tests/tools) renders normal-mapped
# synth assets with the mesh's own TANGENT and with the tangent fetched per fragment by
# shaders/volbake_tangent.glsl from volbake's outputs (KTX2 through three's own
# KTX2Loader for the packings it takes for 3D textures, rgba8u/rgba16f/rgba32f; rgba8
# and rgb10a2 from .raw as a Data3DTexture: rgb10a2 as WebGL2's RGB10_A2 /
# UNSIGNED_INT_2_10_10_10_REV, decoded by the shader's VOLBAKE_RGB10A2 path, since
# KTX2Loader refuses vkFormat 64, issue 12), and compares the pixels (the perturbed world normal as a
# colour; differences in 1/255 per channel over the object).  Bounds: torus mean <= 1/255
# for every packing (measured 0.14..0.22, max 1); the blob (six charts, one mirrored,
# seams) mean <= 2.5 (measured 1.1); the negative controls (w flipped in the shader; a bake
# with the wrong --uv-origin) at least 5x the bound (measured 66..70).  The loader defines
# VOLBAKE_HEIGHTS from each texture's volbake.wCode (side+height), as README says a loader
# must (threejs_render.mjs; the cases give only the packings' decode).  The part shared
# with threejs_flipbook.sh: tests/tools/threejs_lib.sh and threejs_check.py.
. "$TOOLS/threejs_lib.sh"
threejs_assets
for f in rgba8u rgba16f rgba32f; do $VB bake t.gltf t.vdb -o $f.ktx2 -f $f -q; done
$VB bake t.gltf t.vdb -o rgba8.raw -f rgba8 -q
$VB bake t.gltf t.vdb -o rgb10a2.raw -f rgb10a2 -q
$VB bake t.gltf t.vdb -o wrong_origin10.raw -f rgb10a2 --uv-origin bottom-left -q
$VB bake t.gltf t.vdb -o wrong_origin.ktx2 -f rgba8u --uv-origin bottom-left -q
$VB bake b.gltf b.vdb -o b8u.ktx2 -f rgba8u -q
$VB bake b.gltf b.vdb -o b16.ktx2 -f rgba16f -q
$VB bake b.gltf b.vdb -o b10.raw -f rgb10a2 -q
cat > cases.json <<'JSON'
{"view": [0.6, -1.0, 0.9], "cases": [
 {"name": "torus rgba8u", "gltf": "t.gltf", "tex": "rgba8u.ktx2", "kind": "ktx2", "define": "VOLBAKE_RGBA8U"},
 {"name": "torus rgba16f", "gltf": "t.gltf", "tex": "rgba16f.ktx2", "kind": "ktx2"},
 {"name": "torus rgba32f", "gltf": "t.gltf", "tex": "rgba32f.ktx2", "kind": "ktx2"},
 {"name": "torus rgba8", "gltf": "t.gltf", "tex": "rgba8.raw", "kind": "raw"},
 {"name": "torus rgb10a2", "gltf": "t.gltf", "tex": "rgb10a2.raw", "kind": "raw", "define": "VOLBAKE_RGB10A2"},
 {"name": "torus rgb10a2 control: w flipped", "gltf": "t.gltf", "tex": "rgb10a2.raw", "kind": "raw",
  "define": "VOLBAKE_RGB10A2", "flipW": true},
 {"name": "torus rgb10a2 control: wrong uv origin", "gltf": "t.gltf", "tex": "wrong_origin10.raw", "kind": "raw",
  "define": "VOLBAKE_RGB10A2"},
 {"name": "torus rgb10a2 control: not decoded", "gltf": "t.gltf", "tex": "rgb10a2.raw", "kind": "raw"},
 {"name": "torus control: w flipped", "gltf": "t.gltf", "tex": "rgba8u.ktx2", "kind": "ktx2",
  "define": "VOLBAKE_RGBA8U", "flipW": true},
 {"name": "torus control: wrong uv origin", "gltf": "t.gltf", "tex": "wrong_origin.ktx2", "kind": "ktx2",
  "define": "VOLBAKE_RGBA8U"},
 {"name": "blob rgba8u", "gltf": "b.gltf", "tex": "b8u.ktx2", "kind": "ktx2", "define": "VOLBAKE_RGBA8U"},
 {"name": "blob rgba16f", "gltf": "b.gltf", "tex": "b16.ktx2", "kind": "ktx2"},
 {"name": "blob rgb10a2", "gltf": "b.gltf", "tex": "b10.raw", "kind": "raw", "define": "VOLBAKE_RGB10A2"},
 {"name": "blob control: w flipped", "gltf": "b.gltf", "tex": "b8u.ktx2", "kind": "ktx2",
  "define": "VOLBAKE_RGBA8U", "flipW": true}
]}
JSON
threejs_render cases.json
$PY - "$timing" <<'PY'
import os, sys
sys.path.insert(0, os.environ["TOOLS"])
import threejs_check as tc
o, r = tc.load("out.json", 32)
# three's KTX2Loader gave the texture types of the packings (UnsignedByte, HalfFloat, Float)
assert r["torus rgba8u"]["textureType"] == 1009 and r["torus rgba16f"]["textureType"] == 1016
assert r["torus rgba32f"]["textureType"] == 1015
# the loader defined VOLBAKE_HEIGHTS from volbake.wCode, for rgba16f/rgba32f only
d = o["defines"]
assert d["torus rgba16f"] == d["torus rgba32f"] == d["blob rgba16f"] == "VOLBAKE_HEIGHTS", d
assert d["torus rgba8"] is None and d["torus rgba8u"] == "VOLBAKE_RGBA8U", d
# rgb10a2 went up as packed 2_10_10_10 words, and WebGL accepted every upload and draw
assert r["torus rgb10a2"]["textureType"] == "UNSIGNED_INT_2_10_10_10_REV"
tc.bounds(r)
tc.renderer(o, sys.argv[1])
PY
