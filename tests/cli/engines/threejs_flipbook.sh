# a real engine client for the flipbooks (issue 12): three.js in headless Chromium (as
# engines/threejs.sh: Debian's chromium, SwiftShader WebGL2, three and puppeteer-core
# pinned in tests/tools) renders normal-mapped synth assets with the mesh's own TANGENT and
# with the tangent fetched per fragment by shaders/volbake_tangent.glsl from volbake's
# flipbooks, loaded the way an engine imports them: the EXR through three's own EXRLoader
# (a half-float DataTexture, the shader's float path), the 8-bit PNG through the browser's
# image decoder without premultiplication (the shader's VOLBAKE_RGBA8U path); the 2D image
# is re-sliced into a Data3DTexture as the sidecar's tiles say (slice z at column z % cols,
# row z / cols, from the top-left).  Bounds as threejs.sh: torus mean <= 1/255 and max <=
# 4/255, blob mean <= 2.5/255; the negative controls (the transposed tile order: slice z at
# column z / rows, row z % rows; a tile's rows read bottom-up; w flipped in the shader) at
# least 5x the bound.  The transposed order fails mostly through holes (slices moved onto
# empty ones: the torus's tangents hardly change along z), so the output also gives the
# mean over the pixels that kept a tangent.  The part shared with threejs.sh:
# tests/tools/threejs_lib.sh and threejs_check.py.
. "$TOOLS/threejs_lib.sh"
threejs_assets
$VB bake t.gltf t.vdb -o t.png -q
$VB bake t.gltf t.vdb -o t.exr -q
$VB bake b.gltf b.vdb -o b.png -q
$VB bake b.gltf b.vdb -o b.exr -q
cat > cases.json <<'JSON'
{"view": [0.6, -1.0, 0.9], "page": "threejs_flipbook_page.mjs", "cases": [
 {"name": "torus png", "gltf": "t.gltf", "tex": "t.png", "kind": "png", "define": "VOLBAKE_RGBA8U"},
 {"name": "torus exr", "gltf": "t.gltf", "tex": "t.exr", "kind": "exr"},
 {"name": "torus png control: transposed tiles", "gltf": "t.gltf", "tex": "t.png", "kind": "png",
  "define": "VOLBAKE_RGBA8U", "transposed": true},
 {"name": "torus exr control: transposed tiles", "gltf": "t.gltf", "tex": "t.exr", "kind": "exr",
  "transposed": true},
 {"name": "torus png control: tile rows bottom-up", "gltf": "t.gltf", "tex": "t.png", "kind": "png",
  "define": "VOLBAKE_RGBA8U", "yUp": true},
 {"name": "torus png control: w flipped", "gltf": "t.gltf", "tex": "t.png", "kind": "png",
  "define": "VOLBAKE_RGBA8U", "flipW": true},
 {"name": "torus exr control: w flipped", "gltf": "t.gltf", "tex": "t.exr", "kind": "exr", "flipW": true},
 {"name": "blob png", "gltf": "b.gltf", "tex": "b.png", "kind": "png", "define": "VOLBAKE_RGBA8U"},
 {"name": "blob exr", "gltf": "b.gltf", "tex": "b.exr", "kind": "exr"},
 {"name": "blob png control: transposed tiles", "gltf": "b.gltf", "tex": "b.png", "kind": "png",
  "define": "VOLBAKE_RGBA8U", "transposed": true},
 {"name": "blob exr control: w flipped", "gltf": "b.gltf", "tex": "b.exr", "kind": "exr", "flipW": true}
]}
JSON
# the sidecars say what the page assumes: rgba8u PNG, half EXR, a grid that is not square
# (so a transposed order is a different one)
$PY - <<'PY'
import json
for f, enc in (("t.png", "rgba8u"), ("b.png", "rgba8u"), ("t.exr", "rgba16f"), ("b.exr", "rgba16f")):
    s = json.load(open(f + ".json"))
    assert s["encoding"] == enc and s["tiles"]["cols"] != s["tiles"]["rows"], (f, s["encoding"], s["tiles"])
PY
threejs_render cases.json
$PY - "$timing" <<'PY'
import os, sys
sys.path.insert(0, os.environ["TOOLS"])
import threejs_check as tc
o, r = tc.load("out.json", 39)
# the PNG went up as bytes (decoded by the browser), the EXR as EXRLoader's half floats
assert r["torus png"]["textureType"] == 1009 and r["torus exr"]["textureType"] == 1016
# the loader defined VOLBAKE_HEIGHTS from the sidecar's volbake.wCode: the half EXR has heights
assert o["defines"]["torus exr"] == "VOLBAKE_HEIGHTS" and o["defines"]["torus png"] == "VOLBAKE_RGBA8U", o["defines"]
# the browser decoded the PNGs byte for byte as an independent decoder does: nothing
# premultiplied (b.png has alpha-0 texels, w = -1, whose RGB must stay)
import flipbook_read as fr
for name, f in (("torus png", "t.png"), ("blob png", "b.png")):
    h = 0x811c9dc5
    for row in fr.read(f)["px"]:
        for p in row:
            for v in p:
                h = ((h ^ v) * 0x01000193) & 0xffffffff
    assert r[name]["decoded"] == h, (name, r[name]["decoded"], h)
assert any(p[3] == 0 and any(p[:3]) for row in fr.read("b.png")["px"] for p in row)
tc.bounds(r, controls_may_have_holes=True)  # the transposed tiles fail mostly through holes
tc.renderer(o, sys.argv[1])
PY
