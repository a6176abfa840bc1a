# Issue 10 item 15 and "Also do": glTF fields tinygltf accepts silently.  A sparse-indices
# byteOffset of 2^62 (truncated to tinygltf's int), a bufferView byteOffset of -4 (replaced
# by 0), a GLB BIN chunk declaring 4 bytes more than the file has: exit 3 naming the field.
# '+' in a URI is a plus (RFC 3986 decodes only %XX; tinygltf turned it into a space).
# A scene graph deeper than 1024 nodes is refused (exit 3).
set -e
$VB synth torus --resolution 12 --mesh-segments 16 -q -o t
$PY - <<'PY'
import json, struct, shutil
d = json.load(open('t.gltf'))
def save(name, doc):
    open(name, 'w').write(json.dumps(doc))
s = json.loads(json.dumps(d))
s['accessors'][0]['sparse'] = {'count': 1, 'indices': {'bufferView': 4, 'byteOffset': 2**62, 'componentType': 5125},
                               'values': {'bufferView': 0, 'byteOffset': 0}}
save('sparse.gltf', s)
v = json.loads(json.dumps(d)); v['bufferViews'][1]['byteOffset'] = -4; save('view.gltf', v)
f = json.loads(json.dumps(d)); f['accessors'][1]['byteOffset'] = 1.5; save('float.gltf', f)
# GLB: the JSON chunk and the BIN chunk from t.bin; bad.glb's BIN length is 4 bytes too many
b = open('t.bin', 'rb').read()
g = json.loads(json.dumps(d)); del g['buffers'][0]['uri']
j = json.dumps(g).encode(); j += b' ' * (-len(j) % 4)
for name, extra in [('good.glb', 0), ('bad.glb', 4)]:
    body = struct.pack('<II', len(j), 0x4E4F534A) + j + struct.pack('<II', len(b) + extra, 0x004E4942) + b
    open(name, 'wb').write(struct.pack('<III', 0x46546C67, 2, 12 + len(body)) + body)
# '+' is literal: the buffer file is "a+b.bin" (no "a b.bin" exists)
shutil.copy('t.bin', 'a+b.bin')
p = json.loads(json.dumps(d)); p['buffers'][0]['uri'] = 'a+b.bin'; save('plus.gltf', p)
p['buffers'][0]['uri'] = 'a%2Bb.bin'; save('plus2.gltf', p)
p['buffers'][0]['uri'] = 'a%zzb.bin'; save('pct.gltf', p)
# node chains: 1024 deep is allowed, 1025 is not
for name, depth in [('deep1024.gltf', 1024), ('deep1025.gltf', 1025)]:
    n = json.loads(json.dumps(d))
    n['nodes'] = [{'children': [i + 1]} for i in range(depth - 1)] + [{'mesh': 0}]
    save(name, n)
PY
fail3() { # file message
  if $VB bake "$1" t.vdb -o o.ktx2 -q 2> err.txt; then echo "$1: exit 0"; exit 1; else rc=$?; fi
  [ "$rc" = 3 ] || { echo "$1: exit $rc"; cat err.txt; exit 1; }
  grep -q "$1: $2" err.txt || { echo "$1: message"; cat err.txt; exit 1; }
  [ ! -e o.ktx2 ]
}
fail3 sparse.gltf "accessor (sparse indices) 0: byteOffset 4611686018427387904 is not an integer from 0 to 2147483647"
fail3 view.gltf "bufferView 1: byteOffset -4 is not an integer from 0 to 4294967295"
fail3 float.gltf "accessor 1: byteOffset 1.5 is not an integer"
fail3 bad.glb "GLB chunk at byte .* declares .* bytes, past the end of the file"
fail3 pct.gltf "buffer 0 uri \"a%zzb.bin\" has a '%' not followed by two hex digits"
fail3 deep1025.gltf "node 1024: the scene graph is deeper than 1024 levels"
$VB bake good.glb t.vdb -o glb.ktx2 -q
$VB bake plus.gltf t.vdb -o plus.ktx2 -q --depfile plus.d
grep -q "a+b.bin" plus.d
$VB bake plus2.gltf t.vdb -o plus2.ktx2 -q
$VB bake deep1024.gltf t.vdb -o d.ktx2 -q
