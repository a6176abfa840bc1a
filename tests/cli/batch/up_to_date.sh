# Every output records its inputs' hash: a second bake does no work and says so, --force
# bakes anyway (the same bytes), a changed option bakes again; .vdb and .raw too
set -e
$VB synth torus --resolution 16 --mesh-segments 24 -q -o t
for out in o.ktx2 o.vdb o.raw; do
  $VB bake t.gltf t.vdb -o $out --json > first.json
  cp $out keep
  $VB bake t.gltf t.vdb -o $out --json > second.json 2> err.txt
  grep -q "$out: up to date" err.txt
  $PY -c "
import json
a, b = json.load(open('first.json')), json.load(open('second.json'))
assert a['up_to_date'] is False and b['up_to_date'] is True, (a['up_to_date'], b['up_to_date'])
assert a['inputs'] == b['inputs'] and len(a['inputs']) == 16
"
  $VB bake t.gltf t.vdb -o $out --force 2> err.txt
  ! grep -q "up to date" err.txt
  cmp $out keep
done
$VB bake t.gltf t.vdb -o o.ktx2 --format rgb10a2 2> err.txt
! grep -q "up to date" err.txt
$VB info o.ktx2 | grep -q "R10G10B10\|A2B10G10R10"
