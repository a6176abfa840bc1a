# a missing input is an I/O error: exit 4, the message names the file
$VB synth torus --resolution 16 -q -o t || exit 9
$VB bake t.gltf t.vdb -o t.ktx2 -q || exit 9
$VB eval t.gltf t.vdb nothere.ktx2
