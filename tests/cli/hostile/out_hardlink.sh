# issue 10 item 3: an output that is a hard link to an input (the grid, a glTF buffer) is
# the same file under another name: refused (exit 2) by identity, the input unchanged.
set -e
$VB synth torus --resolution 16 -q -o t
cp t.vdb keep.vdb; cp t.bin keep.bin
ln t.vdb out.vdb; ln t.bin dep.d
rc=0; $VB bake t.gltf t.vdb -o out.vdb 2> e1.txt || rc=$?
[ $rc = 2 ] && grep -q 'out.vdb: the output would overwrite an input (t.vdb)' e1.txt || { cat e1.txt; exit 11; }
rc=0; $VB bake t.gltf t.vdb -o o.ktx2 --depfile dep.d 2> e2.txt || rc=$?
[ $rc = 2 ] && grep -q 'dep.d: the depfile would overwrite an input (.*t.bin)' e2.txt || { cat e2.txt; exit 12; }
cmp t.vdb keep.vdb; cmp t.bin keep.bin; [ ! -e o.ktx2 ]
