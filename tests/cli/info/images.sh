# info IMAGE reads any image as the image layer does (issue 12): PNG through libpng, a
# JPEG normal map (glTFs ship them), TGA, BMP and PNM through OpenImageIO (its module
# loaded then), the codes as stored (alpha never premultiplied), KTX2/Basis refused with
# exit 3 whatever the name, a broken image exit 3, a missing one exit 4, nothing written.
set -e
$VB synth torus --resolution 8 -o t -q
$VB info t_normal.png >png.txt
grep -q "64 x 64, 3 channels of 8-bit (read with libpng)" png.txt
$PY "$TOOLS/make_jpeg.py" n.jpg
$PY - <<'PY'
import struct
w, h = 4, 2
# TGA, uncompressed BGRA, top-left origin: the normal (0, 0, 1) with alpha 0 and 200
px = bytes([255, 128, 128, 0] * 4 + [255, 128, 128, 200] * 4)
open("n.tga", "wb").write(struct.pack("<BBBHHBHHHHBB", 0, 0, 2, 0, 0, 0, 0, 0, w, h, 32, 0x28) + px)
# BMP, 24-bit, bottom-up rows padded to 4 bytes
row = bytes([255, 128, 128] * w)
open("n.bmp", "wb").write(b"BM" + struct.pack("<IHHI", 54 + 2 * len(row), 0, 0, 54) +
                          struct.pack("<IiiHHIIiiII", 40, w, h, 1, 24, 0, 2 * len(row), 2835, 2835, 0, 0) + row * 2)
# PPM, 16-bit, big-endian codes: the unit normal (0.6, 0, 0.8)
v = [round((x * 0.5 + 0.5) * 65535) for x in (0.6, 0.0, 0.8)]
open("n.ppm", "wb").write(b"P6 3 1 65535\n" + struct.pack(">9H", *(v * 3)))
PY
cp n.jpg before.jpg
# (each of these loads OpenImageIO, ~0.5 s of CPU: one --json run per file)
for f in n.jpg n.tga n.bmp n.ppm; do $VB info --json "$f" >"$f.json"; done
cmp n.jpg before.jpg
$PY - <<'PY'
import json
def image(f):
    return json.load(open(f + ".json"))["image"]
for f, size in (("n.jpg", (32, 16, 3, 8)), ("n.tga", (4, 2, 4, 8)), ("n.bmp", (4, 2, 3, 8)), ("n.ppm", (3, 1, 3, 16))):
    j = image(f)
    assert (j["width"], j["height"], j["channels"], j["bits"]) == size and j["reader"] == "OpenImageIO", (f, j)
    assert j["normal_negative_z"] == 0 and abs(j["normal_mean_length"] - 1) < 0.01, (f, j)
# the JPEG's unit normals came back decoded; the TGA's alpha-0 pixels kept their colour
# (premultiplied, half its pixels would decode to length ~1.4)
PY
expect() { # expect CODE PATTERN FILE: exit CODE, one stderr line matching PATTERN
  rc=0; $VB info "$3" >/dev/null 2>err || rc=$?
  [ "$rc" = "$1" ] || { echo "$3: exit $rc, expected $1"; cat err; exit 1; }
  [ "$(wc -l <err)" = 1 ] || { echo "$3: not one line"; cat err; exit 1; }
  grep -q "$2" err || { echo "$3: message does not match $2"; cat err; exit 1; }
}
# a KTX2 image (KHR_texture_basisu) named .png, a .ktx (KTX 1.1), a .basis
printf '\253KTX 20\273\r\n\032\n\0\0\0\0' >basisu.png
printf '\253KTX 11\273\r\n\032\n\0\0\0\0' >old.ktx
printf 'sB\023\000\000\000\000\000\000\000\000\000' >x.basis
expect 3 "basisu.png: KTX/Basis Universal images (KHR_texture_basisu) are not read; decode it to PNG" basisu.png
expect 3 "old.ktx: KTX/Basis Universal images" old.ktx
expect 3 "x.basis: Basis Universal images are not read" x.basis
head -c 40 t_normal.png >cut.png
expect 3 "cut.png: invalid PNG: " cut.png
head -c 100 n.jpg >cut.jpg
expect 3 "cut.jpg: " cut.jpg
printf 'hello' >text.tga
expect 3 "text.tga: not an image OpenImageIO reads" text.tga
expect 4 "missing.jpg: " missing.jpg
expect 2 "x.xyz: unknown extension (info reads .vdb, .ktx2, .raw, .gltf, .glb, .obj and images: .png, .jpg" x.xyz
ls -a | grep -q volbake- && { echo "a temporary was left"; exit 1; }
echo ok
