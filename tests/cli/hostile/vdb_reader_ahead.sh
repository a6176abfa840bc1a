# The bake starts its OpenVDB reader before it reads its inputs (io_vdb_isolate.c,
# vb_vdb_reader_start, issue 13): the helper loads OpenVDB while the mesh is read, then
# takes its go.  Its timeline (VOLBAKE_DEBUG_VDB_TIMES) shows it; the outputs are those of
# an in-process read; a bake that fails before its read leaves no reader behind (killed
# and reaped before the exit: no process, no file), with the error it reports without one.
set -e
$VB synth torus --resolution 24 -q -o t
VOLBAKE_DEBUG_VDB_TIMES=$PWD/times.txt $VB bake t.gltf t.vdb -o a.ktx2 -q
grep -q '^helper [0-9]* preloaded ' times.txt
grep -q '^helper [0-9]* go ' times.txt
grep -q '^parent [0-9]* go ' times.txt
! grep -q '^parent [0-9]* spawn ' times.txt # the reader started ahead was used
VOLBAKE_VDB_IN_PROCESS=1 $VB bake t.gltf t.vdb -o b.ktx2 -q
cmp a.ktx2 b.ktx2
VOLBAKE_DEBUG_VDB_TIMES=$PWD/times2.txt $VB bake t.gltf t.vdb -o a.vdb -q
VOLBAKE_VDB_IN_PROCESS=1 $VB bake t.gltf t.vdb -o b.vdb -q
cmp a.vdb b.vdb
# failures before the read: a mesh that is not glTF, one with no triangles, a missing one
printf 'not a gltf' > bad.gltf
sed 's/"TRIANGLES"/"LINES"/; s/"mode" *: *4/"mode": 1/' t.gltf > lines.gltf
for mesh in bad.gltf lines.gltf missing.gltf; do
    rc=0
    VOLBAKE_DEBUG_VDB_TIMES=$PWD/times3.txt $VB bake $mesh "$PWD/t.vdb" -o c.ktx2 -q 2> err.txt || rc=$?
    [ "$rc" != 0 ] || { echo "$mesh: exit 0"; exit 1; }
    rc2=0
    VOLBAKE_VDB_IN_PROCESS=1 $VB bake $mesh "$PWD/t.vdb" -o c.ktx2 -q 2> err2.txt || rc2=$?
    [ "$rc" = "$rc2" ] && cmp err.txt err2.txt
    grep -q '^parent [0-9]* prestart ' times3.txt # a reader was started, killed and reaped
    grep -q '^parent [0-9]* reaped ' times3.txt
    rm times3.txt
    for c in /proc/[0-9]*/cmdline; do
        ! tr '\0' ' ' < "$c" 2>/dev/null | grep -q -- "__vdb-read prestart $PWD/t.vdb" || { echo "$mesh: a reader is left"; exit 1; }
    done
    [ ! -e c.ktx2 ]
done
