# usage errors exit 2: argument count, unknown options, unknown extension
$VB synth torus --resolution 16 -q -o t || exit 9
$VB info > /dev/null 2>&1; [ $? = 2 ] || exit 8
$VB info t.vdb t.gltf > /dev/null 2>&1; [ $? = 2 ] || exit 7
$VB info --bogus t.vdb > /dev/null 2>&1; [ $? = 2 ] || exit 6
$VB info --json=fancy t.vdb > /dev/null 2>&1; [ $? = 2 ] || exit 5
$VB info --help | grep -q "^usage: volbake info" || exit 4
$VB info t.bin
