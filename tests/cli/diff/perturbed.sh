# one texel of a .raw turned by 1 degree: exit 1, the JSON names that one texel and its
# angle; a flipped w is a handedness mismatch even with --allow-missing
set -e
# b.json records b.raw's size and CRC-32 (a hand-edited .raw must update them, man: FILES)
fix_json='import json, zlib; j = json.load(open("b.json")); d = open("b.raw", "rb").read(); j["raw_size"] = len(d); j["raw_crc32"] = "%08x" % zlib.crc32(d); json.dump(j, open("b.json", "w"))'
$VB synth torus --resolution 16 -q -o t
$VB bake t.gltf t.vdb -o a.raw -f rgba32f -q
cp a.raw b.raw
cp a.json b.json
$PY - <<'PY'
import json, math, struct
j = json.load(open("b.json"))
nx, ny, nz = j["dims"]
data = bytearray(open("b.raw", "rb").read())
texels = [i for i in range(nx * ny * nz) if struct.unpack_from("<f", data, 16 * i + 12)[0] != 0]
i = texels[len(texels) // 2]
x, y, z, w = struct.unpack_from("<4f", data, 16 * i)
# rotate by 1 degree about an axis orthogonal to t
ax = (-y, x, 0.0) if abs(z) < 0.9 else (0.0, -z, y)
n = math.sqrt(sum(c * c for c in ax)); ax = [c / n for c in ax]
c, s = math.cos(math.radians(1)), math.sin(math.radians(1))
t = (x, y, z)
cr = (ax[1] * t[2] - ax[2] * t[1], ax[2] * t[0] - ax[0] * t[2], ax[0] * t[1] - ax[1] * t[0])
r = [t[k] * c + cr[k] * s for k in range(3)]
struct.pack_into("<4f", data, 16 * i, r[0], r[1], r[2], w)
open("b.raw", "wb").write(data)
imin = j["index_min"]
json.dump({"index": [imin[0] + i % nx, imin[1] + (i // nx) % ny, imin[2] + i // (nx * ny)], "flip": i},
          open("where.json", "w"))
PY
$PY -c "$fix_json"
rc=0; $VB diff a.raw b.raw --json > r.json || rc=$?
[ $rc = 1 ]
rc=0; $VB diff a.raw b.raw --max-angle 1.01 > /dev/null || rc=$?
[ $rc = 0 ]
rc=0; $VB diff a.raw b.raw --max-angle 0.99 > /dev/null || rc=$?
[ $rc = 1 ]
$PY - <<'PY'
import json
r = json.load(open("r.json")); where = json.load(open("where.json"))
t = r["texels"]
assert t["differing"] == 1 and t["identical"] == t["compared"] - 1, t
assert t["only_a"] == t["only_b"] == t["handedness_mismatch"] == 0, t
assert len(r["worst"]) == 1 and r["worst"][0]["index"] == where["index"], (r["worst"], where)
assert abs(r["worst"][0]["angle_deg"] - 1.0) < 1e-3 and abs(r["angle_deg"]["max"] - 1.0) < 1e-3, r["worst"]
assert r["pass"] is False and r["failures"] == ["1 of %d compared texels differ" % t["compared"]], r["failures"]
PY
# flip the handedness of that texel instead
cp a.raw b.raw
$PY - <<'PY'
import json, struct
i = json.load(open("where.json"))["flip"]
data = bytearray(open("b.raw", "rb").read())
w = struct.unpack_from("<f", data, 16 * i + 12)[0]
struct.pack_into("<f", data, 16 * i + 12, -w)
open("b.raw", "wb").write(data)
PY
$PY -c "$fix_json"
rc=0; $VB diff a.raw b.raw --max-angle 180 --allow-missing --json > h.json || rc=$?
[ $rc = 1 ]
$PY -c "import json; r = json.load(open('h.json')); assert r['texels']['handedness_mismatch'] == 1, r['texels']"
