# --pad 1 adds texels: present only in A is a difference unless --allow-missing
$VB synth torus --resolution 16 -q -o t || exit 9
$VB bake t.gltf t.vdb -o pad.ktx2 --pad 1 -q || exit 9
$VB bake t.gltf t.vdb -o nopad.ktx2 -q || exit 9
$VB diff pad.ktx2 nopad.ktx2 --max-angle 0.001 --json > r.json
[ $? = 1 ] || exit 8
$PY -c "
import json; r = json.load(open('r.json')); t = r['texels']
assert t['only_a'] > 0 and t['only_b'] == 0, t
assert r['failures'] == ['%d texels only in A' % t['only_a']], r['failures']" || exit 7
$VB diff nopad.ktx2 pad.ktx2 --max-angle 0.001 --allow-missing > /dev/null
