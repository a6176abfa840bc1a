# Flipbook pixels (issue 12, SPEC §5), read back by readers that share nothing with volbake's
# writers: tests/tools/flipbook_read.py (zlib + struct), Pillow (8-bit PNG) and exrheader.
# Every texel of every slice equals the same bake's .raw: 8-bit PNG = rgba8u's bytes (empty
# 128 in all four), 16-bit PNG (-f rgba16f) = round((t*0.5+0.5)*65535) of the rgba32f floats
# (empty 32768), EXR half = rgba16f's bits, EXR float = rgba32f's floats (empty 0); the
# padding tiles past the last slice are empty texels; the bytes are the same for any -j.
set -e
$VB synth torus --resolution 16 -o t -q
$VB bake t.gltf t.vdb -o u.raw -f rgba8u -q
$VB bake t.gltf t.vdb -o h.raw -f rgba16f -q
$VB bake t.gltf t.vdb -o f.raw -f rgba32f -q
$VB bake t.gltf t.vdb -o a.png -q -j 1            # the default rgba8: 8 bits, rgba8u's encoding
$VB bake t.gltf t.vdb -o b.png -f rgba16f -q -j 1
$VB bake t.gltf t.vdb -o c.exr -q -j 1            # the default rgba8: half
$VB bake t.gltf t.vdb -o d.exr -f rgba32f -q -j 1
$VB bake t.gltf t.vdb -o e.png -f rgba8u --tiles 5x3 -q   # padding: 15 tiles, 12 slices
for f in a.png b.png c.exr d.exr; do
  $VB bake t.gltf t.vdb -o "j2_$f" $( [ $f = b.png ] && echo -f rgba16f ) $( [ $f = d.exr ] && echo -f rgba32f ) -q -j 2
  cmp "$f" "j2_$f"
done
exrheader c.exr > hdr.txt
grep -q "compression (type compression): zip" hdr.txt
grep -q "A, 16-bit floating-point" hdr.txt && grep -q "R, 16-bit floating-point" hdr.txt
exrheader d.exr | grep -q "R, 32-bit floating-point"
$PY - <<'PY'
import json, math, os, struct, sys
sys.path.insert(0, os.environ["TOOLS"])
import flipbook_read as fr
from PIL import Image

def raw(path, b, fmt):
    j = json.load(open(path[:-4] + ".json")); d = open(path, "rb").read()
    nx, ny, nz = j["dims"]
    def get(x, y, z):
        s = d[((z * ny + y) * nx + x) * b:][:b]
        return tuple(s) if fmt is None else struct.unpack(fmt, s)
    return j, get

def u16(v):
    if v[3] == 0:
        return (32768,) * 4
    return tuple(min(65535, max(0, math.floor((c * 0.5 + 0.5) * 65535 + 0.5))) for c in v)

cases = [("a.png", "u.raw", 4, None, lambda v: v, 8, "rgba8u"),
         ("e.png", "u.raw", 4, None, lambda v: v, 8, "rgba8u"),
         ("b.png", "f.raw", 16, "<4f", u16, 16, "rgba16u"),
         ("c.exr", "h.raw", 8, "<4e", lambda v: v, 16, "rgba16f"),
         ("d.exr", "f.raw", 16, "<4f", lambda v: v, 32, "rgba32f")]
for img_path, raw_path, b, fmt, conv, bits, enc in cases:
    img, side = fr.read(img_path), fr.sidecar(img_path)
    j, get = raw(raw_path, b, fmt)
    nx, ny, nz = j["dims"]
    t = side["tiles"]
    assert side["dims"] == [nx, ny, nz] and side["encoding"] == enc and img["bits"] == bits, (img_path, side["encoding"])
    assert img["width"] == side["width"] == t["cols"] * nx and img["height"] == side["height"] == t["rows"] * ny
    assert side["depth"] == t["cols"] * t["rows"] >= nz
    assert side["image_bytes"] == os.path.getsize(img_path)
    empty, seen_empty, bad = tuple(side["empty"]), 0, []
    for z in range(side["depth"]):
        for y in range(ny):
            for x in range(nx):
                got = fr.texel(img, side, x, y, z)
                want = conv(get(x, y, z)) if z < nz else empty
                seen_empty += want == empty
                if got != want:
                    bad.append((x, y, z, got, want))
    assert not bad, (img_path, len(bad), bad[:3])
    assert seen_empty > 0
    print(img_path, enc, "%dx%d" % (t["cols"], t["rows"]), "exact")
assert fr.read("a.png")["chunks"] == ["IHDR", "IDAT", "IEND"]  # no gAMA/sRGB/iCCP: data, not colour
# Pillow reads the 8-bit PNG to the same pixels
im, img = Image.open("a.png"), fr.read("a.png")
assert im.mode == "RGBA" and im.size == (img["width"], img["height"])
assert list(im.getdata()) == [p for row in img["px"] for p in row]
print("pillow agrees")
PY
echo ok
