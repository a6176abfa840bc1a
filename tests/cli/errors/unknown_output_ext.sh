$VB synth torus --resolution 16 -q -o t || exit 9
$VB bake --no-mesh t.vdb -o out.xyz
