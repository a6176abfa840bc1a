# Issue 10 item 1: JSON nested 20,000 deep (a 41 KB glTF) used to overflow the stack inside
# tinygltf's recursive JSON conversion (SIGSEGV in bake, info, encode) and, in a batch, to
# kill every job.  The depth pre-scan (src/io/json_depth.c) refuses it before any parser
# runs: exit 3 naming the file, for .gltf, the GLB JSON chunk, .raw sidecars and manifest
# lines; in a batch only that job fails and the summary lists it.
set -e
$VB synth torus --resolution 12 --mesh-segments 16 -q -o t
$PY - <<'PY'
import json, struct
d = json.load(open('t.gltf'))
text = json.dumps(d)
deep = '[' * 20000 + ']' * 20000
text = text.replace('"asset": {', '"asset": {"extras": %s, ' % deep, 1)
open('deep.gltf', 'w').write(text)
# 64 levels are allowed (the limit), 65 are not
open('ok64.gltf', 'w').write(json.dumps(d).replace('"asset": {', '"asset": {"extras": %s, ' % ('[' * 62 + ']' * 62), 1))
open('no65.gltf', 'w').write(json.dumps(d).replace('"asset": {', '"asset": {"extras": %s, ' % ('[' * 63 + ']' * 63), 1))
# a GLB whose JSON chunk is the deep text (BIN: t.bin)
b = open('t.bin', 'rb').read()
g = json.loads(json.dumps(d)); del g['buffers'][0]['uri']; g['images'] = []; del g['materials'][0]; g['materials']=[]; g['textures']=[]; g['samplers']=[]
del g['meshes'][0]['primitives'][0]['material']
j = json.dumps(g).replace('"asset": {', '"asset": {"extras": %s, ' % deep, 1).encode()
j += b' ' * (-len(j) % 4)
body = struct.pack('<II', len(j), 0x4E4F534A) + j + struct.pack('<II', len(b), 0x004E4942) + b
open('deep.glb', 'wb').write(struct.pack('<III', 0x46546C67, 2, 12 + len(body)) + body)
PY
for cmd in "bake deep.gltf t.vdb -o o.ktx2" "info deep.gltf" "encode deep.gltf -o g.vdb" "bake deep.glb t.vdb -o o2.ktx2" "info no65.gltf"; do
  if timeout 60 $VB $cmd -q 2> err.txt; then echo "$cmd: exit 0"; exit 1; else rc=$?; fi
  [ "$rc" = 3 ] || { echo "$cmd: exit $rc"; cat err.txt; exit 1; }
  grep -q "JSON nested deeper than 64 levels" err.txt
  grep -q "deep.gl.*: JSON\|no65.gltf: JSON" err.txt
done
[ ! -e o.ktx2 ] && [ ! -e g.vdb ] && [ ! -e o2.ktx2 ]
$VB info ok64.gltf -q > /dev/null
# a batch: the deep job fails (exit 3, in the summary), the good jobs still bake
printf 't.gltf t.vdb -o a.ktx2\ndeep.gltf t.vdb -o b.ktx2\n{"mesh": "t.gltf", "grid": "t.vdb", "output": "c.ktx2"}\n' > m.txt
if timeout 120 $VB bake --batch m.txt -j2 --json=mini > sum.json 2> err.txt; then exit 1; else rc=$?; fi
[ "$rc" = 3 ]
[ -s a.ktx2 ] && [ -s c.ktx2 ] && [ ! -e b.ktx2 ]
$PY -c "
import json; s = json.load(open('sum.json'))
assert s['summary']['baked'] == 2 and s['summary']['failed'] == 1, s['summary']
bad = [j for j in s['jobs'] if j['status'] == 'failed']
assert bad[0]['output'].endswith('b.ktx2') and bad[0]['exit'] == 3 and 'nested deeper' in bad[0]['error'], bad
"
# a manifest JSON line nested deeply is a usage error naming the line
$PY -c "print('{\"mesh\": \"t.gltf\", \"grid\": \"t.vdb\", \"output\": \"d.ktx2\", \"options\": ' + '[' * 20000 + ']' * 20000 + '}')" > deep.txt
if timeout 60 $VB bake --batch deep.txt 2> err.txt; then exit 1; else rc=$?; fi
[ "$rc" = 2 ] && grep -q "deep.txt:1: JSON nested deeper than 64 levels" err.txt
# a .raw sidecar nested deeply: exit 3 naming the .json
$VB bake t.gltf t.vdb -o r.raw -f rgba32f -q
$PY - <<'PY'
import json
t = open('r.json').read().rstrip()
assert t.endswith('}')
open('r.json', 'w').write(t[:-1] + ', "x": ' + '[' * 20000 + ']' * 20000 + '}\n')
PY
if timeout 60 $VB info r.raw -q 2> err.txt; then exit 1; else rc=$?; fi
[ "$rc" = 3 ] && grep -q "r.json: JSON nested deeper than 64 levels" err.txt
