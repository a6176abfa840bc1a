# The bake hands the grid's bytes to its OpenVDB reader as soon as it has read them, before
# it parses the mesh (vb_vdb_reader_send, issue 13): the helper parses on the other core
# while the mesh is parsed, and the read only collects.  Its timeline
# (VOLBAKE_DEBUG_VDB_TIMES) shows the go before the read; the outputs are those of an
# in-process read.  A mesh that fails after the go (not glTF, no triangles) still gives
# its own error, and the reader, parsing or done, is killed and reaped: no process left.
set -e
$VB synth torus --resolution 24 -q -o t
for out in a.ktx2 a.vdb; do
  rm -f times.txt
  VOLBAKE_DEBUG_VDB_TIMES=$PWD/times.txt $VB bake t.gltf t.vdb -o $out -q
  VOLBAKE_VDB_IN_PROCESS=1 $VB bake t.gltf t.vdb -o ref.$out -q
  cmp $out ref.$out
  go=$(grep -n '^parent [0-9]* go ' times.txt | cut -d: -f1)
  read=$(grep -n '^parent [0-9]* read ' times.txt | cut -d: -f1)
  [ -n "$go" ] && [ -n "$read" ] && [ "$go" -lt "$read" ] || { echo "$out: no go before the read"; cat times.txt; exit 1; }
  ! grep -q '^parent [0-9]* spawn ' times.txt
done
printf 'not a gltf' > bad.gltf
sed 's/"TRIANGLES"/"LINES"/; s/"mode" *: *4/"mode": 1/' t.gltf > lines.gltf
for mesh in bad.gltf lines.gltf; do
  for crash in 0 11; do # a reader that parses, one that crashes
    rm -f times.txt
    rc=0
    VOLBAKE_TEST_VDB_READER_SIGNAL=$crash VOLBAKE_DEBUG_VDB_TIMES=$PWD/times.txt $VB bake $mesh "$PWD/t.vdb" -o c.ktx2 -q 2> err.txt || rc=$?
    rc2=0
    VOLBAKE_VDB_IN_PROCESS=1 $VB bake $mesh "$PWD/t.vdb" -o c.ktx2 -q 2> err2.txt || rc2=$?
    [ "$rc" != 0 ] && [ "$rc" = "$rc2" ] && cmp err.txt err2.txt
    [ "$crash" != 0 ] || grep -q '^parent [0-9]* go ' times.txt || { echo "$mesh: no go before the mesh"; cat times.txt; exit 1; }
    grep -q '^parent [0-9]* reaped ' times.txt
    ! grep -q '^parent [0-9]* read ' times.txt
    for c in /proc/[0-9]*/cmdline; do
      ! tr '\0' ' ' < "$c" 2>/dev/null | grep -q -- "__vdb-read prestart $PWD/t.vdb" || { echo "$mesh: a reader is left"; exit 1; }
    done
    [ ! -e c.ktx2 ]
  done
done
