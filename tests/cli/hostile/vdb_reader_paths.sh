# The isolated OpenVDB reader's result reaches the parent one of three ways
# (io_vdb_isolate.c): copied out of the helper (process_vm_readv, the default), through a
# memfd (VOLBAKE_TEST_VDB_NO_PULL=1; =2: the parent refuses the copy, as a kernel or sandbox
# without process_vm_readv), or through the socket (a memfd past `ulimit -f`).
# Every reader kind gives the same bytes each way: the bake's grid from memory, info's
# describe and tangent read, diff's .vdb texture, eval's grid from a path (the socket way:
# all but the bake's outputs, which `ulimit -f` would stop).
set -e
$VB synth torus --resolution 40 --zones 3 -q -o t
$VB bake t.gltf t.vdb -o ref.ktx2 -q
$VB bake t.gltf t.vdb -o ref.vdb -q
[ "$(wc -c < t.vdb)" -gt 65536 ]
run() { # $1: the name of this way; the rest: env assignments
    name=$1
    shift
    if [ "$name" != socket ]; then # under `ulimit -f` the outputs could not be written
        env "$@" $VB bake t.gltf t.vdb -o "$name.ktx2" -q
        env "$@" $VB bake t.gltf t.vdb -o "$name.vdb" -q
    fi
    env "$@" $VB bake t.gltf t.vdb -o "$name.dry.ktx2" -q --dry-run
    env "$@" $VB info t.vdb > "$name.info_in.txt"
    env "$@" $VB info ref.vdb > "$name.info_out.txt"
    env "$@" $VB diff ref.ktx2 ref.vdb --max-angle 10 > "$name.diff.txt"
    env "$@" $VB eval t.gltf t.vdb ref.ktx2 > "$name.eval.txt"
}
run pull VOLBAKE_TEST_VDB_NO_PULL=0
run memfd VOLBAKE_TEST_VDB_NO_PULL=1
run refused VOLBAKE_TEST_VDB_NO_PULL=2 # the parent says no: the helper uses the memfd
(ulimit -f 64; run socket VOLBAKE_TEST_VDB_NO_PULL=1)
run inproc VOLBAKE_VDB_IN_PROCESS=1
for way in memfd refused socket inproc; do
    if [ "$way" != socket ]; then
        cmp pull.ktx2 "$way.ktx2"
        cmp pull.vdb "$way.vdb"
    fi
    for f in info_in info_out diff; do cmp "pull.$f.txt" "$way.$f.txt"; done
done
cmp ref.ktx2 pull.ktx2
