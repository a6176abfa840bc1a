# a real engine on a real asset: three.js (headless Chromium, SwiftShader WebGL2; the
# harness of threejs.sh) renders Keenan Crane's spot (tests/assets, CC0; 14 uv charts, 2
# mirrored; MikkTSpace TANGENT) with a procedural normal map (tests/tools/threejs_normal_map.py:
# the asset has none, and a flat one hides tangent errors), once with the mesh's TANGENT and
# once with the tangent fetched per fragment by shaders/volbake_tangent.glsl from a bake at
# 256 (defaults: seam fit on), and compares the pixels (1/255 per channel, over the object;
# and split: within 2 pixels of a jump of the rendered uv, i.e. chart borders and occlusion
# edges, against elsewhere), the question of issue 14's "thin lines along every chart border".
# Bounds (figures measured on this render below; each bound the figure + a stated margin):
#   rgba16f  border mean <= 2.6, p99 <= 20, max <= 90   measured 2.28, 16, 67 (3622 px)
#            border pixels over 32/255 (lines) <= 6     measured 2
#            elsewhere mean <= 1.8, p99 <= 17             measured 1.55, 14 (max 42)
#   rgba8u   border mean <= 3.0, p99 <= 24; elsewhere as rgba16f   measured 2.62, 20 (max 140)
# Margins: about 15 % on the means, 3..4 levels on the p99s, 1/3 on the max.  "Elsewhere" is
# mostly the TANGENT reference's own error (per-vertex MikkTSpace is 3.0 degrees from the
# exact tangent on spot, volbake 1.0: eval/spot_targets), so it bounds little but a breakage.
# Negative controls, each past the rgba16f border bounds: the plain trilinear fetch in the
# shader in place of the coherent one (issue 14's lines), the same rgba16f texture: border
# mean 3.06, p99 27, max 138, 26 pixels over 32 (elsewhere 1.50, p99 13: the plain fetch
# differs only at borders); w flipped (the rgba8u texture): mean 46.9, 45.4 at borders.
# The seed's bake (--tangent gradu --seam-order 1 --fill none) fails every bound (border mean
# 12.5, p99 57; elsewhere 6.7); --seam-fit off passes (border 2.21, p99 16, 2 over 32).  The
# render is deterministic (SwiftShader): the same figures run after run.  About 50 s on two
# loaded cores (encode + two bakes 13 s, the browser 35..45 s: the 80 MB textures' upload).
set -e
. "$TOOLS/threejs_lib.sh"
a="$ROOT/tests/assets/spot_mikk.glb"
cp "$a" spot.glb
$PY "$TOOLS/threejs_normal_map.py" nm.png 512
$VB encode spot.glb -o g.vdb --resolution 256 -q
$VB bake spot.glb g.vdb -o s16.ktx2 -f rgba16f --all-primitives -q -j 2
$VB bake spot.glb g.vdb -o s8u.ktx2 -f rgba8u --all-primitives -q -j 2
cat > cases.json <<'JSON'
{"view": [0.9, 0.35, 1.0], "normalMap": "nm.png", "border": {"jump": 8, "radius": 2}, "cases": [
 {"name": "spot rgba16f", "gltf": "spot.glb", "tex": "s16.ktx2", "kind": "ktx2"},
 {"name": "spot rgba8u", "gltf": "spot.glb", "tex": "s8u.ktx2", "kind": "ktx2", "define": "VOLBAKE_RGBA8U"},
 {"name": "spot control: plain fetch", "gltf": "spot.glb", "tex": "s16.ktx2", "kind": "ktx2", "fetch": "plain"},
 {"name": "spot control: w flipped", "gltf": "spot.glb", "tex": "s8u.ktx2", "kind": "ktx2", "define": "VOLBAKE_RGBA8U",
  "flipW": true}
]}
JSON
threejs_render cases.json
$PY - "$timing" <<'PY'
import os, sys
sys.path.insert(0, os.environ["TOOLS"])
import threejs_check as tc
o, r = tc.load("out.json", 26)
for name, x in r.items():
    b, e = x["border"], x["elsewhere"]
    print("%-26s p99 %3d | border: %d px mean %.2f p99 %d max %d, %d over 32 | elsewhere: %d px mean %.2f p99 %d max %d, %d over 32"
          % (name, x["p99"], b["pixels"], b["mean"], b["p99"], b["max"], b["over32"],
             e["pixels"], e["mean"], e["p99"], e["max"], e["over32"]))
B16 = {"border": (2.6, 20, 90), "elsewhere": (1.8, 17, 255)}
LINES = 6  # rgba16f border pixels over 32/255 (the lines): measured 2; the plain fetch 26
B8U = {"border": (3.0, 24, 255), "elsewhere": (1.8, 17, 255)}
def within(x, b):
    return [(part, x[part]) for part, (mean, p99, mx) in b.items()
            if not (x[part]["mean"] <= mean and x[part]["p99"] <= p99 and x[part]["max"] <= mx)]
for name, x in r.items():
    assert x["pixels"] > 15000 and x["flagged"] == 0 and x["border"]["pixels"] > 2000, (name, x)
assert not within(r["spot rgba16f"], B16), within(r["spot rgba16f"], B16)
assert r["spot rgba16f"]["border"]["over32"] <= LINES, r["spot rgba16f"]["border"]
assert not within(r["spot rgba8u"], B8U), within(r["spot rgba8u"], B8U)
# the controls fail every rgba16f border bound (the plain fetch: only there)
for name in ("spot control: plain fetch", "spot control: w flipped"):
    b, bound = r[name]["border"], B16["border"]
    assert b["mean"] > bound[0] and b["p99"] > bound[1] and b["max"] > bound[2] and b["over32"] > LINES, (name, b)
plain = r["spot control: plain fetch"]["elsewhere"]
assert plain["mean"] <= B16["elsewhere"][0] and plain["p99"] <= B16["elsewhere"][1], plain
tc.renderer(o, sys.argv[1])
PY
