# Whatever signal kills the OpenVDB reader (VOLBAKE_TEST_VDB_READER_SIGNAL makes the
# helper raise it first) ends in exit 3 naming the file, in every reader: info (describe
# and the tangent read), the bake's grid, eval's grid, diff's .vdb texture.
set -e
$VB synth torus --resolution 12 -q -o t
$VB bake t.gltf t.vdb -o o.vdb -q
$VB bake t.gltf t.vdb -o o.ktx2 -q
for sig in 11 6 7; do
  for cmd in "info o.vdb" "bake t.gltf t.vdb -o n.ktx2" "eval t.gltf t.vdb o.ktx2" "diff o.ktx2 o.vdb"; do
    rc=0; VOLBAKE_TEST_VDB_READER_SIGNAL=$sig $VB $cmd > /dev/null 2> err.txt || rc=$?
    [ "$rc" = 3 ] || { echo "$cmd: signal $sig: exit $rc"; cat err.txt; exit 1; }
    grep -q "\.vdb: corrupt OpenVDB file (the reader crashed: signal $sig, " err.txt || { cat err.txt; exit 1; }
  done
done
[ ! -e n.ktx2 ]
# the same commands without the fault succeed
$VB info o.vdb > /dev/null
$VB diff o.ktx2 o.vdb --max-angle 10 > /dev/null
