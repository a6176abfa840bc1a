$VB synth torus --resolution 16 -q -o t || exit 9
$VB bake --no-mesh t.vdb -o out.ktx2 --max-texels 100
rc=$?; ls -a | grep -q 'out.ktx2' && exit 8; exit $rc
