# a VEUV grid is no tangent texture: exit 3, the message names the file and what it holds
$VB synth torus --resolution 16 -q -o t || exit 9
$VB bake t.gltf t.vdb -o a.ktx2 -q || exit 9
echo "not a texture" > junk.ktx2
$VB diff a.ktx2 junk.ktx2 2> junk.err
[ $? = 3 ] || exit 8
grep -q "junk.ktx2: not a KTX 2.0 file" junk.err || exit 7
$VB diff t.vdb a.ktx2
