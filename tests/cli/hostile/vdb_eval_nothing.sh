# eval with no sample measured (every triangle outside the texture: here a texture whose
# valid world->texture matrix puts it 1000 units away) is an error, exit 3 naming the
# texture and why, not a silent pass (issue 10 item 15).
set -e
$VB synth torus --resolution 12 -q -o t
$VB bake t.gltf t.vdb -o o.raw -f rgba32f -q
cp o.raw far.raw
$PY -c "
import json
r = json.load(open('o.json'))
m = r['world_to_texture']
for i in range(3):  # texture = M * world: move the texture box far from the mesh
    m[12 + i] += 1000.0
r['world_to_texture'] = m
json.dump(r, open('far.json', 'w'))
"
rc=0; $VB eval t.gltf t.vdb far.raw > out.txt 2> err.txt || rc=$?
[ "$rc" = 3 ] || { echo "eval exited $rc"; cat out.txt err.txt; exit 1; }
# the texture's box misses every triangle (eval samples only what overlaps the box)
grep -q "error: far.raw: none of [0-9]* triangles of t.gltf reaches the texture's box: nothing measured (is it baked from t.vdb?)" err.txt
$VB eval t.gltf t.vdb o.raw > /dev/null
