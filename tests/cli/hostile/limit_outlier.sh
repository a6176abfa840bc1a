# Work follows what overlaps the grid, never a triangle's size (issue 10 item 2): a
# triangle with an outlier vertex, a node scaled by 1e30 and vertices near FLT_MAX
# finish fast (timeout 20: a regression fails, not hangs) with no NaN; the first two
# leave the texels of a sane run (they lie off the grid).  (The FLT_MAX triangle's plane
# misses the grid too, but at 3e38 doubles cannot place it to a texel.)
set -e
# every number in a JSON report finite, every "nan" count 0
finite() { $PY -c '
import json, math, sys
def walk(x, k=""):
    if isinstance(x, dict): [walk(v, kk) for kk, v in x.items()]
    elif isinstance(x, list): [walk(v, k) for v in x]
    elif isinstance(x, float): assert math.isfinite(x), (k, x)
    elif k == "nan" and isinstance(x, int): assert x == 0, k
walk(json.load(open(sys.argv[1])))' "$1"; }
$VB synth torus --resolution 32 -q -o t
$VB bake t.gltf t.vdb -o sane.ktx2 -q
$VB eval t.gltf t.vdb sane.ktx2 -q --json=mini > sane.eval.json
# add.py IN OUT MODE: OUT.gltf/.bin = IN with one more triangle (MODE far, flt) in the
# same primitive, or (MODE scale) a second node of the mesh scaled by 1e30
cat > add.py <<'PY'
import json, struct, sys
src, out, mode = sys.argv[1:4]
g = json.load(open(src + ".gltf"))
data = open(src + ".bin", "rb").read()
acc, views = g["accessors"], g["bufferViews"]
if mode == "scale":
    g["nodes"].append({"mesh": 0, "scale": [1e30, 1e30, 1e30]})
    g["scenes"][0]["nodes"].append(1)
else:
    far = {"far": [(5, 5, 5), (5, 6, 5), (1000, 1000, 1000)],
           "flt": [(3.0e38, -3.0e38, 10), (-3.0e38, 3.0e38, 10), (3.0e38, 3.0e38, -3.0e38)]}[mode]
    prim = g["meshes"][0]["primitives"][0]
    n = acc[prim["attributes"]["POSITION"]]["count"]
    extra = {"POSITION": b"".join(struct.pack("<3f", *p) for p in far),
             "NORMAL": struct.pack("<3f", 0, 0, 1) * 3, "TEXCOORD_0": struct.pack("<2f", 0, 0) * 3,
             "TANGENT": struct.pack("<4f", 1, 0, 0, 1) * 3}
    blob = b""
    for a in range(len(acc)):
        v = views[acc[a]["bufferView"]]
        chunk = data[v["byteOffset"]:v["byteOffset"] + v["byteLength"]]
        if a == prim["indices"]:
            chunk += struct.pack("<3I", n, n + 1, n + 2)
            acc[a]["count"] += 3
        else:
            name = [k for k, i in prim["attributes"].items() if i == a][0]
            chunk += extra[name]
            acc[a]["count"] += 3
            acc[a].pop("min", None), acc[a].pop("max", None)
        v["byteOffset"], v["byteLength"] = len(blob), len(chunk)
        blob += chunk
    data = blob
    g["buffers"][0]["byteLength"] = len(data)
g["buffers"][0]["uri"] = out + ".bin"
json.dump(g, open(out + ".gltf", "w"))
open(out + ".bin", "wb").write(data)
PY
for mode in far flt scale; do
  $PY add.py t $mode $mode
  start=$(date +%s)
  timeout 20 $VB bake $mode.gltf t.vdb -o $mode.ktx2 -q --json=mini > $mode.json
  [ $(( $(date +%s) - start )) -lt 20 ]
  [ $mode = flt ] || $VB diff sane.ktx2 $mode.ktx2 | grep -q "^result: identical$"
  finite $mode.json
  timeout 20 $VB eval $mode.gltf t.vdb $mode.ktx2 -q --json=mini > $mode.eval.json
  finite $mode.eval.json
  # eval samples by area: a triangle wholly off the texture must not draw the samples
  [ $mode = flt ] || $PY -c '
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
for k in ("samples", "outside", "measured", "triangles", "angle_deg"):
    assert a[k] == b[k], (k, a[k], b[k])' sane.eval.json $mode.eval.json
done
# one vertex of the torus itself moved far away: its triangles cross the grid, so the
# texels change, but the bake ends fast and every figure is finite
$PY - <<'PY'
import json, struct
g = json.load(open("t.gltf"))
b = bytearray(open("t.bin", "rb").read())
v = g["bufferViews"][g["accessors"][0]["bufferView"]]
struct.pack_into("<3f", b, v["byteOffset"], 1000.0, 1000.0, 1000.0)
g["buffers"][0]["uri"] = "m.bin"
g["accessors"][0].pop("min"), g["accessors"][0].pop("max")
json.dump(g, open("m.gltf", "w"))
open("m.bin", "wb").write(b)
PY
timeout 20 $VB bake m.gltf t.vdb -o m.ktx2 -q --json=mini > m.json
finite m.json
timeout 20 $VB eval m.gltf t.vdb m.ktx2 -q --json=mini > m.eval.json
finite m.eval.json
