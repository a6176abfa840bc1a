# the report is the same bytes from run to run and for any -j
set -e
$VB synth torus --resolution 16 -q -o t
$VB bake t.gltf t.vdb -o a.vdb -q
$VB bake t.gltf t.vdb -o b.ktx2 -f rgb10a2 -q
$VB diff a.vdb b.ktx2 --json -j 1 > 1.json || [ $? = 1 ]
$VB diff a.vdb b.ktx2 --json -j 8 > 8.json || [ $? = 1 ]
$VB diff a.vdb b.ktx2 --json > again.json || [ $? = 1 ]
cmp 1.json 8.json
cmp 1.json again.json
