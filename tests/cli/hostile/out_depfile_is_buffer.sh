# issue 10 item 3: --depfile naming the glTF's own .bin buffer is refused (exit 2, both
# paths named) before anything is written; the buffer is unchanged.
$VB synth torus --resolution 16 -q -o t || exit 9
cp t.bin before.bin
$VB bake t.gltf t.vdb -o out.ktx2 --depfile t.bin
rc=$?
cmp -s t.bin before.bin || exit 8
[ ! -e out.ktx2 ] || exit 7
exit $rc
