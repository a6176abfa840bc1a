# .raw + .json: the JSON has the SPEC §5 fields; the raw size matches; texels decode
set -e
$VB synth torus --resolution 16 -q -o t
$VB bake t.gltf t.vdb -o out.raw -f rgba16f -q
$PY - <<'PY'
import json, os, struct, math
j = json.load(open("out.json"))
for k in ["dims", "format", "vk_format", "bytes", "index_min", "world_to_texture", "index_to_world", "report"]:
    assert k in j, k
assert j["format"] == "rgba16f" and j["bytes"] == 8 and j["vk_format"] == 97
nx, ny, nz = j["dims"]
data = open("out.raw", "rb").read()
assert len(data) == nx * ny * nz * 8
assert len(j["world_to_texture"]) == 16 and len(j["index_to_world"]) == 16
n = 0
for i in range(0, len(data), 8):
    x, y, z, w = struct.unpack("<4e", data[i:i + 8])
    assert all(math.isfinite(c) for c in (x, y, z, w))
    if w != 0:
        # the quantizer picks the closest *direction*: the length may differ a little;
        # |w| in [0.5, 1] carries the seam side (README, "Near chart borders")
        assert 0.9 < math.sqrt(x * x + y * y + z * z) < 1.1 and 0.5 <= abs(w) <= 1.0
        n += 1
assert n == j["report"]["texels"]["baked"] > 0, (n, j["report"]["texels"])
PY
