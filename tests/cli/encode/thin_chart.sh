# issue 14: a chart smaller than a texel keeps a texel of its own.  A flat 4 x 4 sheet at
# --resolution 64 (texel h = 1/16, texels at x = (i - 1/2) h, the box centre on a voxel corner):
# chart A is the sheet, chart B a 0.6 x 0.6 texel square in it, [0.7h, 1.3h]^2, with its own
# uv island (an inset an artist cut for a decal).  No lattice point projects onto B, so no
# texel's closest triangle is B's: before this B had no texel (1 zone of 2) and the fetch
# shaded it with A's tangent.  A chart left without a texel now takes, in each cell its
# surface passes through, the corner where its surface weighs most (src/core/encode.c,
# "ownership"): 2 zones, B's vertices are reconstructed from texels of their own, and A
# loses only the 2 texels of B's cell nearest B (two sheets of the band's lattice). Same
# bytes for any -j.
set -e
$PY - <<'PY'
h = 4.0 / 64
xs = [-2.0, 0.7 * h, 1.3 * h, 2.0]
V, T, F = [], [], []
def vid(i, j, island):
    x, y = xs[i], xs[j]
    V.append((x, y, 0.0))
    T.append((0.6 + 0.1 * (x - xs[1]) / (xs[2] - xs[1]), 0.6 + 0.1 * (y - xs[1]) / (xs[2] - xs[1])) if island
             else (0.1 + 0.1 * x, 0.1 + 0.1 * y))
    return len(V) - 1
outer = {(i, j): vid(i, j, False) for i in range(4) for j in range(4)}
for i in range(3):
    for j in range(3):
        if (i, j) == (1, 1):
            a, b, c, d = (vid(1, 1, True), vid(2, 1, True), vid(2, 2, True), vid(1, 2, True))
        else:
            a, b, c, d = outer[i, j], outer[i + 1, j], outer[i + 1, j + 1], outer[i, j + 1]
        F.append((a, b, c)); F.append((a, c, d))
with open("sheet.obj", "w") as f:
    for p in V: f.write("v %.9g %.9g %.9g\n" % p)
    for t in T: f.write("vt %.9g %.9g\n" % t)
    for a, b, c in F: f.write("f %d/%d %d/%d %d/%d\n" % (a + 1, a + 1, b + 1, b + 1, c + 1, c + 1))
PY
$VB encode sheet.obj --resolution 64 -o g.vdb --json -j 1 > enc.json
$VB encode sheet.obj --resolution 64 -o g2.vdb -q -j 2
cmp g.vdb g2.vdb
$PY - <<'PY'
import json
r = json.load(open("enc.json"))
assert r["charts"]["count"] == 2, r["charts"]
assert r["grid"]["zones_planned"] == 2 and r["grid"]["zones"] == 2, r["grid"]
b = [c for c in r["charts"]["list"] if c["triangles"] == 2]
assert len(b) == 1 and b[0]["too_small"], b
# every vertex of B finds a texel of B around it (before: all 4 lost)
assert b[0]["fidelity"]["unreconstructed"] == 0 and b[0]["fidelity"]["vertices"] == 4, b[0]["fidelity"]
assert r["fidelity"]["unreconstructed"] == 0, r["fidelity"]
PY
