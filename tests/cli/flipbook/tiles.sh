# Flipbook tile order and matrices (issue 12): slice z at column z % cols, row z / cols from
# the top-left, y down inside a tile, the near-square default (torus at 16: 24x24x12 -> 3x4)
# and --tiles COLSxROWS (non-square 5x3 with 3 empty tiles, 12x1, 1x12).  Every engine
# imports cols*rows slices, so each world_to_texture maps texel (x, y, z)'s centre to
# ((x+.5)/nx, (y+.5)/ny, (z+.5)/depth), and Unity's (its texture rows run up) to y' = 1 - y.
# A transposed (column-major) reading of the 5x3 image does not match: the check can fail.
set -e
$VB synth torus --resolution 16 -o t -q
$VB bake t.gltf t.vdb -o u.raw -f rgba8u -q
$VB bake t.gltf t.vdb -o d.png -q
$VB bake t.gltf t.vdb -o n.png --tiles 5x3 -q
$VB bake t.gltf t.vdb -o r.png --tiles 12x1 -q
$VB bake t.gltf t.vdb -o c.exr --tiles 1x12 -q
$PY - <<'PY'
import json, os, sys
sys.path.insert(0, os.environ["TOOLS"])
import flipbook_read as fr
j = json.load(open("u.json")); d = open("u.raw", "rb").read()
nx, ny, nz = j["dims"]
def rawt(x, y, z):
    return tuple(d[((z * ny + y) * nx + x) * 4:][:4])
def mul(m, p):  # column-major 4x4 times (x, y, z, 1)
    return [sum(m[4 * c + r] * (p + [1.0])[c] for c in range(4)) for r in range(3)]
for name, cols, rows in [("d.png", 3, 4), ("n.png", 5, 3), ("r.png", 12, 1), ("c.exr", 1, 12)]:
    img, side = fr.read(name), fr.sidecar(name)
    t = side["tiles"]
    assert (t["cols"], t["rows"]) == (cols, rows), (name, t)
    assert (img["width"], img["height"]) == (cols * nx, rows * ny)
    D = cols * rows
    eng = side["engines"]
    assert side["depth"] == D and eng["unity"]["depth"] == eng["godot"]["depth"] == eng["unreal"]["depth"] == D
    assert (eng["unity"]["columns"], eng["unity"]["rows"]) == (cols, rows)
    assert (eng["godot"]["slices/horizontal"], eng["godot"]["slices/vertical"]) == (cols, rows)
    assert (eng["unreal"]["tile_size_x"], eng["unreal"]["tile_size_y"]) == (nx, ny)
    for z in range(nz):  # the tile order, texel by texel (8-bit: the rgba8u bytes; EXR: compared in pixels.sh)
        for y in range(ny):
            for x in range(nx):
                if name.endswith(".png"):
                    assert fr.texel(img, side, x, y, z) == rawt(x, y, z), (name, x, y, z)
    i2w = side["index_to_world"]; imin = side["index_min"]
    for (x, y, z) in [(0, 0, 0), (nx - 1, 3, nz - 1), (5, ny - 1, 7)]:
        p = mul(i2w, [imin[0] + x, imin[1] + y, imin[2] + z])
        want = [(x + .5) / nx, (y + .5) / ny, (z + .5) / D]
        for key, m, w in [("top", side["world_to_texture"], want), ("godot", eng["godot"]["world_to_texture"], want),
                          ("unreal", eng["unreal"]["world_to_texture"], want),
                          ("unity", eng["unity"]["world_to_texture"], [want[0], 1 - want[1], want[2]])]:
            got = mul(m, p)
            assert all(abs(a - b) < 1e-9 for a, b in zip(got, w)), (name, key, got, w)
    print(name, "%dx%d" % (cols, rows), "ok")
# negative control: reading n.png column-major (slice z at row z % rows, column z / rows)
img, side = fr.read("n.png"), fr.sidecar("n.png")
mism = sum(img["px"][(z % 3) * ny + y][(z // 3) * nx + x] != rawt(x, y, z)
           for z in range(nz) for y in range(ny) for x in range(nx))
assert mism > 0.2 * nx * ny * nz, mism
print("transposed order refused")
PY
