# The OpenVDB reader's bytes go through memfds (io_vdb_isolate.c); a file-size limit
# (ulimit -f) applies to memfds, so past it both sides fall back to the sockets: the same
# outputs, every reader (the bake's grid from memory, info's describe and tangent read,
# diff's .vdb texture), and no SIGXFSZ.  The result's first way (the parent copies it out
# of the helper, process_vm_readv) is turned off, so the memfd and the socket are used.
set -e
export VOLBAKE_TEST_VDB_NO_PULL=1
$VB synth torus --resolution 24 -q -o t
$VB bake t.gltf t.vdb -o ref.ktx2 -q
$VB bake t.gltf t.vdb -o ref.vdb -q
$VB info ref.vdb > ref_info.txt
# 64 blocks (32 KB): under the grid file and every result, over the outputs' temporaries
# that `ulimit -f` must still let through (written in the unlimited shell below)
[ "$(wc -c < t.vdb)" -gt 32768 ]
(ulimit -f 64; $VB bake t.gltf t.vdb -o lim.ktx2 -q --dry-run; $VB info ref.vdb > lim_info.txt;
 $VB diff ref.ktx2 ref.vdb --max-angle 10 > /dev/null; $VB eval t.gltf t.vdb ref.ktx2 > /dev/null)
cmp ref_info.txt lim_info.txt
$VB bake t.gltf t.vdb -o new.ktx2 -q --force
cmp ref.ktx2 new.ktx2
