# usage errors exit 2: argument count, bad thresholds, unknown options, unknown extension
$VB synth torus --resolution 16 -q -o t || exit 9
$VB bake t.gltf t.vdb -o a.ktx2 -q || exit 9
for args in "a.ktx2" "a.ktx2 a.ktx2 a.ktx2" "--max-angle x a.ktx2 a.ktx2" "--max-angle -1 a.ktx2 a.ktx2" \
            "--mean-angle 181 a.ktx2 a.ktx2" "--bogus a.ktx2 a.ktx2" "--max-angle" "a.ktx2 t.gltf"; do
  $VB diff $args > out.txt 2> err.txt
  rc=$?
  [ $rc = 2 ] || { echo "diff $args: exit $rc"; exit 8; }
  [ -s out.txt ] && { echo "diff $args: stdout not empty"; exit 7; }
  grep -q "^volbake diff: error: " err.txt || { echo "diff $args: no error line"; exit 6; }
done
$VB diff --help | grep -q "^usage: volbake diff" || exit 5
$VB help diff | grep -q -- "--max-angle DEG" || exit 4
$VB diff --mean-angle nan a.ktx2 a.ktx2
