# a glTF primitive without TEXCOORD_0: exit 3 naming the file, the primitive and the set
$PY - <<'PY'
import base64, json, struct
pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
uri = "data:application/octet-stream;base64," + base64.b64encode(pos).decode()
doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
       "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
       "buffers": [{"byteLength": 36, "uri": uri}], "bufferViews": [{"buffer": 0, "byteLength": 36}],
       "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                      "min": [0, 0, 0], "max": [1, 1, 0]}]}
json.dump(doc, open("plain.gltf", "w"))
PY
$VB encode plain.gltf -o g.vdb
rc=$?; [ -e g.vdb ] && exit 8; exit $rc
