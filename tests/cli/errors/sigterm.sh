# SIGTERM and SIGINT while an output is being written (stopped by gdb at the commit, when
# the temporary exists) leave no partial output and no temporary: the process removes it
# and dies of the signal.  For a single bake and for a batch.
set -e
$VB synth torus --resolution 24 -q -o t
printf 't.gltf t.vdb -o out/a.vdb\nt.gltf t.vdb -o out/b.ktx2\n' > jobs.txt
mkdir out
for sig in SIGTERM SIGINT; do
  for args in "bake t.gltf t.vdb -o out/t.vdb" "bake t.gltf t.vdb -o out/t.ktx2" "bake --batch jobs.txt -j1"; do
    gdb -q -batch -nx -ex 'set auto-solib-add off' -ex 'set debuginfod enabled off' -ex "handle $sig nostop noprint pass" -ex 'break vb_output_commit' -ex run \
        -ex 'shell ls -A out > during.txt' -ex "signal $sig" --args $VOLBAKE $args > gdb.txt 2>&1
    grep -q "Program terminated with signal $sig" gdb.txt || { echo "$sig $args:"; cat gdb.txt; exit 1; }
    grep -q '^\.' during.txt || { echo "$sig $args: no temporary seen"; cat during.txt; exit 1; }
    [ -z "$(ls -A out)" ] || { echo "$sig $args: left"; ls -A out; exit 1; }
  done
done
