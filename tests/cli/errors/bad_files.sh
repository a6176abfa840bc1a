# The bad-file corpus: truncated, zero-length, wrong-magic and type-confused files of every
# format.  Each is exit 3 with one stderr line that names the file, and nothing is written.
set -e
$VB synth torus --resolution 12 --mesh-segments 16 -q -o t
$VB bake t.gltf t.vdb -o good.ktx2 -q
$VB bake t.gltf t.vdb -o good.raw -f rgba32f -q
$PY - <<'PY'
import json, struct, os
def w(name, data):
    open(name, "wb").write(data)
g = open("t.gltf", "rb").read(); b = open("t.bin", "rb").read()
v = open("t.vdb", "rb").read(); k = open("good.ktx2", "rb").read()
r = open("good.raw", "rb").read(); rj = open("good.json", "rb").read()
png = open("t_normal.png", "rb").read()
# grids
w("empty.vdb", b""); w("trunc.vdb", v[: len(v) // 3]); w("magic.vdb", b"XXXX" + v[4:]); w("png.vdb", png)
# meshes
w("empty.gltf", b""); w("trunc.gltf", g[: len(g) // 2]); w("png.gltf", png)
doc = json.loads(g); doc["accessors"][0]["count"] = "many"; w("types.gltf", json.dumps(doc).encode())
doc = json.loads(g); doc["accessors"][0]["count"] = 10**9; w("span.gltf", json.dumps(doc).encode())
os.link("t.bin", "span.bin") if not os.path.exists("span.bin") else None
jb = json.dumps(json.loads(g)).encode(); jb += b" " * (-len(jb) % 4)
glb = struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(jb) + 8 + len(b)) + struct.pack("<II", len(jb), 0x4E4F534A) + jb
w("trunc.glb", glb[: len(glb) - 5]); w("magic.glb", b"glTX" + glb[4:]); w("empty.glb", b"")
w("empty.obj", b""); w("index.obj", b"v 0 0 0\nv 1 0 0\nvt 0 0\nf 1/1 2/1 7/1\n"); w("png.obj", png)
# textures
w("empty.ktx2", b""); w("trunc.ktx2", k[:100]); w("magic.ktx2", b"\xabKTX 11\xbb" + k[8:]); w("png.ktx2", png)
w("short.raw", r[:-16]); open("short.json", "wb").write(rj)
w("typed.raw", r); open("typed.json", "wb").write(rj.replace(b'"dims"', b'"dims_"'))
PY
n=0
check() { # command... file: exit 3, one line naming the file, no output written
  file=$1; shift
  set +e
  "$@" 2> err.txt > /dev/null; rc=$?
  set -e
  [ "$rc" = 3 ] || { echo "$file: exit $rc, expected 3"; cat err.txt; exit 1; }
  [ "$(wc -l < err.txt)" = 1 ] || { echo "$file: more than one line"; cat err.txt; exit 1; }
  grep -q "${file%.*}\." err.txt || { echo "$file: not named"; cat err.txt; exit 1; } # (.raw: its .json may be the one named)
  [ ! -e out.ktx2 ] || { echo "$file: an output was written"; exit 1; }
  n=$((n + 1))
}
for f in empty.vdb trunc.vdb magic.vdb png.vdb; do
  check $f $VB bake t.gltf $f -o out.ktx2
  check $f $VB info $f
done
for f in empty.gltf trunc.gltf png.gltf types.gltf span.gltf trunc.glb magic.glb empty.glb empty.obj index.obj png.obj; do
  check $f $VB bake $f t.vdb -o out.ktx2
  check $f $VB encode $f -o out.vdb
done
for f in empty.ktx2 trunc.ktx2 magic.ktx2 png.ktx2 short.raw typed.raw; do
  check $f $VB info $f
  check $f $VB diff good.ktx2 $f
done
[ ! -e out.vdb ]
echo "$n bad-file cases: exit 3, one line each"
