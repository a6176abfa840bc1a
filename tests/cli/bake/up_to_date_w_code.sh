# an output baked before volbake.wCode (the key stripped, volbake.inputs unchanged) is not
# up to date: its |w| may hold another code, so the bake writes it again, with the key
set -e
$VB synth torus --resolution 12 -q -o t
$VB bake t.gltf t.vdb -q -o a.raw
$VB bake t.gltf t.vdb -q -o a.ktx2
$VB bake t.gltf t.vdb --json -o a.ktx2 | grep -q '"up_to_date": *true'
$PY - <<'PY'
import json, struct
j = json.load(open("a.json")); del j["report"]["w_code"]; json.dump(j, open("a.json", "w"))
b = bytearray(open("a.ktx2", "rb").read())  # drop the key/value entry; rgba8 levels align to 4
kvd_o, kvd_l = struct.unpack_from("<2I", b, 56)
pos = kvd_o
while pos < kvd_o + kvd_l:
    n, = struct.unpack_from("<I", b, pos)
    size = 4 + ((n + 3) & ~3)
    if bytes(b[pos + 4:pos + 4 + n]).split(b"\0")[0] == b"volbake.wCode":
        break
    pos += size
else:
    raise SystemExit("no volbake.wCode")
del b[pos:pos + size]
struct.pack_into("<I", b, 60, kvd_l - size)
lo, = struct.unpack_from("<Q", b, 80)
struct.pack_into("<Q", b, 80, lo - size)
open("a.ktx2", "wb").write(b)
PY
$VB info a.ktx2 | grep -q '^  w code            absent'
$VB info a.raw | grep -q '^  w code            absent'
$VB bake t.gltf t.vdb --json -o a.ktx2 | grep -q '"up_to_date": *false'
$VB bake t.gltf t.vdb --json -o a.raw | grep -q '"up_to_date": *false'
$VB info a.ktx2 | grep -q '^  w code            side ('
$VB info a.raw | grep -q '^  w code            side ('
echo ok
