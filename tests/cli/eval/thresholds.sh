# --max-mean / --max-p99: exit 1 past a threshold (a line on stderr says which), 0 within.
# They measure the fetch the README ships (the coherent one, the first table row): on a
# mirrored torus the plain trilinear fetch blends both sides of the cut (measured mean
# 0.29 deg, max 90) and the coherent one keeps one side (mean 0.12, max 2.7).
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
[ "$(sed -n 5p ok.txt | awk '{print $1, $2}')" = "coherent all" ] || exit 2
grep -q "^trilinear  *all" ok.txt || exit 2
$VB synth torus --resolution 32 --mirror -q -o m || exit 9
$VB bake m.gltf m.vdb -o m.ktx2 -f rgba32f -q || exit 9
$VB eval m.gltf m.vdb m.ktx2 --max-mean 0.2 --max-p99 1.5 -q > m.txt || exit 10
exit 0
