# issue 10 item 13: encode's cost follows the distinct surface.  A 60 KB glTF listing one
# 192-triangle torus primitive 1000 times (coincident faces) took 98 s and 0.98 GB; the
# coincident copies are now left out before the band, the texels and the surface walk
# (reported, not warned: same uvs), so it gives the single primitive's grid in about 1 s.
# A single long sliver at --resolution 1024 walked its whole bounding box (74 s): now the
# rows it crosses only.
set -e
$PY - <<'PY'
import base64, json, math, struct
U, V = 12, 8
pos, uv, idx = [], [], []
for j in range(V + 1):
    for i in range(U + 1):
        a, b = 2 * math.pi * i / U, 2 * math.pi * j / V
        r = 1 + 0.4 * math.cos(b)
        pos += [r * math.cos(a), 0.4 * math.sin(b), r * math.sin(a)]
        uv += [i / U, j / V]
for j in range(V):
    for i in range(U):
        k = j * (U + 1) + i
        idx += [k, k + U + 1, k + 1, k + 1, k + U + 1, k + U + 2]
nv = len(pos) // 3
blob = struct.pack('<%dH' % len(idx), *idx)
po = len(blob); blob += struct.pack('<%df' % len(pos), *pos)
to = len(blob); blob += struct.pack('<%df' % len(uv), *uv)
mn = [min(pos[k::3]) for k in range(3)]; mx = [max(pos[k::3]) for k in range(3)]
def gltf(n):
    return {"asset": {"version": "2.0"},
     "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
     "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 2 * len(idx)},
                     {"buffer": 0, "byteOffset": po, "byteLength": 4 * len(pos)},
                     {"buffer": 0, "byteOffset": to, "byteLength": 4 * len(uv)}],
     "accessors": [{"bufferView": 0, "componentType": 5123, "count": len(idx), "type": "SCALAR"},
                   {"bufferView": 1, "componentType": 5126, "count": nv, "type": "VEC3", "min": mn, "max": mx},
                   {"bufferView": 2, "componentType": 5126, "count": nv, "type": "VEC2"}],
     "meshes": [{"primitives": [{"attributes": {"POSITION": 1, "TEXCOORD_0": 2}, "indices": 0}] * n}],
     "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}
open("dup.gltf", "w").write(json.dumps(gltf(1000), separators=(",", ":")))
open("one.gltf", "w").write(json.dumps(gltf(1), separators=(",", ":")))
PY
cp dup.gltf dup.orig
timeout 30 $VB encode dup.gltf -o dup.vdb --json > dup.json
$VB encode one.gltf -o one.vdb --json > one.json
cmp dup.gltf dup.orig
$PY - <<'PY'
import json
d, o = json.load(open("dup.json")), json.load(open("one.json"))
assert d["mesh"]["triangles"] == 192000 and d["mesh"]["primitives"] == 1000, d["mesh"]
assert d["mesh"]["triangles_coincident"] == 999 * 192 and o["mesh"]["triangles_coincident"] == 0
assert d["warnings"] == 0, d["warnings"]
for k in ("texels", "zones"):
    assert d["grid"][k] == o["grid"][k], (k, d["grid"], o["grid"])
assert d["charts"]["count"] == o["charts"]["count"] == 1
assert d["voxels"] == o["voxels"], (d["voxels"], o["voxels"])
PY
# one sliver from corner to corner of a 1024^3 box
printf 'v 0 0 0\nv 1 1 1\nv 1 1.001 1\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3\n' > sliver.obj
timeout 30 $VB encode sliver.obj --resolution 1024 -o s.vdb --json > s.json
$PY -c 'import json; r = json.load(open("s.json")); assert 3000 < r["voxels"]["surface"] < 6000 and r["voxels"]["gap"] == 0, r["voxels"]'
