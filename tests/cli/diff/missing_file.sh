# a file that does not exist: exit 4, the message names it
$VB synth torus --resolution 16 -q -o t || exit 9
$VB bake t.gltf t.vdb -o a.ktx2 -q || exit 9
$VB diff a.ktx2 missing.ktx2
