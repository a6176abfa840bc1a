# --max-mean / --max-p99: exit 1 past a threshold (a line on stderr says which), 0 within
$VB synth torus --resolution 24 -q -o t || exit 9
$VB bake t.gltf t.vdb -o t.ktx2 -q || exit 9
$VB eval t.gltf t.vdb t.ktx2 --samples 20000 --max-mean 1 --max-p99 2 -q > ok.txt || exit 8
$VB eval t.gltf t.vdb t.ktx2 --samples 20000 --max-mean 0.01 > mean.txt 2> mean.err
[ $? = 1 ] || exit 7
grep -q "exceeds --max-mean 0.01" mean.err || exit 6
$VB eval t.gltf t.vdb t.ktx2 --samples 20000 --max-p99 0.05 --json > p99.json 2> p99.err
[ $? = 1 ] || exit 5
grep -q "exceeds --max-p99 0.05" p99.err || exit 4
$PY -c "import json; r = json.load(open('p99.json')); assert r['thresholds'] == {'max_mean': None, 'max_p99': 0.05, 'passed': False}, r['thresholds']" || exit 3
grep -q "^gpu  *all" ok.txt || exit 2
exit 0
