# issue 10 item 3: --depfile equal to a .raw output's .json sidecar is refused (exit 2)
# before anything is written, whether or not the pair exists already.
set -e
$VB synth torus --resolution 16 -q -o t
rc=0; $VB bake t.gltf t.vdb -o o.raw --depfile o.json 2> e1.txt || rc=$?
[ $rc = 2 ] && grep -q "o.json: the depfile would overwrite the output's .json (o.json)" e1.txt || { cat e1.txt; exit 11; }
[ ! -e o.raw ] && [ ! -e o.json ]
$VB bake t.gltf t.vdb -o o.raw -q
cp o.raw keep.raw; cp o.json keep.json
rc=0; $VB bake t.gltf t.vdb -o o.raw --depfile ./o.json --force 2> e2.txt || rc=$?
[ $rc = 2 ] && grep -q "o.json: the depfile would overwrite the output's .json" e2.txt || { cat e2.txt; exit 12; }
cmp o.raw keep.raw; cmp o.json keep.json
