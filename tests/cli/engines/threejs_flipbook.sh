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
# mean over the pixels that kept a tangent.
set -eu
start=$(date +%s)
[ -d "$TOOLS/node_modules/three" ] && [ -d "$TOOLS/node_modules/puppeteer-core" ] ||
  { echo "no three/puppeteer-core in tests/tools (make deps)"; exit 1; }
$VB synth torus --resolution 32 -q -o t
$VB bake t.gltf t.vdb -o t.png -q
$VB bake t.gltf t.vdb -o t.exr -q
$VB synth blob --resolution 32 -q -o b
$VB encode b.gltf -o b.vdb --resolution 48 -q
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
baked=$(date +%s)
node "$TOOLS/threejs_render.mjs" cases.json out.json
$PY - "$(( baked - start )) s baking, $(( $(date +%s) - baked )) s in the browser" <<'PY'
import json, os, sys
o = json.load(open("out.json"))
r = {x["name"]: x for x in o["results"]}
for name, x in r.items():
    print("%-39s mean %7.3f  max %3d  (1/255; %d pixels, %d without a tangent; mean %.3f over the rest)"
          % (name, x["mean"], x["max"], x["pixels"], x["flagged"], x["meanCovered"]))
# the PNG went up as bytes (decoded by the browser), the EXR as EXRLoader's half floats
assert r["torus png"]["textureType"] == 1009 and r["torus exr"]["textureType"] == 1016
assert all(x["glError"] == 0 for x in r.values()), [(n, x["glError"]) for n, x in r.items()]
# the browser decoded the PNGs byte for byte as an independent decoder does: nothing
# premultiplied (b.png has alpha-0 texels, w = -1, whose RGB must stay)
sys.path.insert(0, os.environ["TOOLS"])
import flipbook_read as fr
for name, f in (("torus png", "t.png"), ("blob png", "b.png")):
    h = 0x811c9dc5
    for row in fr.read(f)["px"]:
        for p in row:
            for v in p:
                h = ((h ^ v) * 0x01000193) & 0xffffffff
    assert r[name]["decoded"] == h, (name, r[name]["decoded"], h)
assert any(p[3] == 0 and any(p[:3]) for row in fr.read("b.png")["px"] for p in row)
bad = [m for m in o["console"] if "404" not in m]  # the page asks for a favicon
assert not bad, bad
TORUS, BLOB = 1.0, 2.5
for name, x in r.items():
    assert x["pixels"] > 5000, (name, x)
    bound = TORUS if name.startswith("torus") else BLOB
    if "control" in name:
        assert x["mean"] >= 5 * bound, (name, x)  # the check tells a wrong layout apart
        continue
    assert x["flagged"] == 0, (name, x)
    if name.startswith("torus"):
        assert x["mean"] <= TORUS and x["max"] <= 4, (name, x)
    else:
        assert x["mean"] <= BLOB, (name, x)
print("renderer: %s; %s" % (o["info"]["version"], sys.argv[1]))
PY
