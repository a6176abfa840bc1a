# issue 10 item 3: an output that is a symlink to an input, or reached through a symlinked
# folder, is refused (exit 2) by identity; the inputs (and the symlink) are unchanged.
set -e
$VB synth torus --resolution 16 -q -o t
cp t.vdb keep.vdb; cp t.bin keep.bin
ln -s t.bin link.ktx2; ln -s . here
rc=0; $VB bake t.gltf t.vdb -o link.ktx2 2> e1.txt || rc=$?
[ $rc = 2 ] && grep -q 'link.ktx2: the output would overwrite an input (.*t.bin)' e1.txt || { cat e1.txt; exit 11; }
[ -L link.ktx2 ]
rc=0; $VB bake t.gltf t.vdb -o here/t.vdb 2> e2.txt || rc=$?
[ $rc = 2 ] && grep -q 'here/t.vdb: the output would overwrite an input (t.vdb)' e2.txt || { cat e2.txt; exit 12; }
rc=0; $VB bake t.gltf t.vdb -o o.ktx2 --depfile here/o.ktx2 2> e3.txt || rc=$?
[ $rc = 2 ] && grep -q 'here/o.ktx2: the depfile would overwrite the output (o.ktx2)' e3.txt || { cat e3.txt; exit 13; }
cmp t.vdb keep.vdb; cmp t.bin keep.bin; [ ! -e o.ktx2 ]
