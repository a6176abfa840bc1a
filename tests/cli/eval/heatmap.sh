# --heatmap writes a PNG of the error over the uv layout (--heatmap-size, libpng)
set -e
$VB synth torus --resolution 24 -q -o t
$VB bake t.gltf t.vdb -o t.ktx2 -q
$VB eval t.gltf t.vdb t.ktx2 --samples 20000 --heatmap heat.png -q > /dev/null
$VB eval t.gltf t.vdb t.ktx2 --samples 20000 --heatmap small.png --heatmap-size 64 --heatmap-max 0.5 -q > /dev/null
$PY - <<'PY'
import struct
for name, size in (("heat.png", 512), ("small.png", 64)):
    d = open(name, "rb").read()
    assert d[:8] == b"\x89PNG\r\n\x1a\n", name
    length, kind = struct.unpack(">I4s", d[8:16])
    w, h, depth, colour = struct.unpack(">IIBB", d[16:26])
    assert kind == b"IHDR" and (w, h) == (size, size) and depth == 8 and colour == 2, (name, w, h, depth, colour)
PY
# the same bytes for any thread count
$VB eval t.gltf t.vdb t.ktx2 --samples 20000 --heatmap heat1.png -j 1 -q > /dev/null
cmp heat.png heat1.png
