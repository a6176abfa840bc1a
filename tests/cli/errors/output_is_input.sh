$VB synth torus --resolution 16 -q -o t || exit 9
cp t.vdb before.vdb
$VB bake --no-mesh t.vdb -o t.vdb
rc=$?; cmp -s t.vdb before.vdb || exit 8; exit $rc
