# The seam side in |w| (src/core/border.c) on a real UV atlas: synth blob (6 charts, one
# mirrored) encoded at 48.  The bake writes |w| in [0.5, 1): rgba32f (as rgba16f) carries the
# side (its code sc < 31 within 2 texels of a chart border) and the height over the texel's
# own plane (|w| = 0.5 + (32 sc + hc) / 2048, src/core/border.h), and the coherent fetch of shaders/volbake_tangent.glsl then keeps the
# fragment's own chart next to the borders: near-seam mean within 3x the interior mean
# (before the side: the largest-weight choice, ~10x) and under half of the plain
# trilinear fetch's.  The seed's options (--seam-order 1 --fill none) keep w = +-1.
set -e
$VB synth blob -q -o blob
$VB encode blob.gltf -o g.vdb --resolution 48 -q
$VB bake blob.gltf g.vdb -o t.raw -f rgba32f -q
$VB bake blob.gltf g.vdb -o seed.raw -f rgba32f -q --tangent gradu --seam-order 1 --fill none
$VB eval blob.gltf g.vdb t.raw --ref uv --json -q > e.json
$PY - <<'PY'
import json, struct
def w_of(path):
    d = open(path, "rb").read()
    return [abs(struct.unpack_from("<f", d, 16 * i + 12)[0]) for i in range(len(d) // 16)]
w = [x for x in w_of("t.raw") if x != 0.0]
assert min(w) >= 0.5 and max(w) < 1.0, (min(w), max(w))
code = [round((x - 0.5) * 2048) for x in w]
assert all(abs((x - 0.5) * 2048 - c) < 1e-3 for x, c in zip(w, code))  # whole codes
assert 0.02 < sum(1 for c in code if c >> 5 < 31) / len(w) < 0.6
assert len(set(c & 31 for c in code)) > 10  # heights: many codes
assert all(x in (0.0, 1.0) for x in w_of("seed.raw"))
v = json.load(open("e.json"))
c = v  # the top level: the coherent fetch
near, inner = c["near_seam"]["angle_deg"]["mean"], c["interior"]["angle_deg"]["mean"]
assert near <= 3.0 * inner, (near, inner)
plain = v["trilinear"]["near_seam"]["angle_deg"]["mean"]
assert near <= 0.5 * plain, (near, plain)
assert c["handedness_agreement"] >= 0.999 and c["nan"] == 0, c
PY
