# --max-memory turns a bomb into exit 5 with one line naming the file, and no output;
# with room enough the same bake succeeds.  (Not under ASan: its shadow memory needs more
# address space than any ceiling.)
set -e
case "$VOLBAKE" in */asan/*) exit 0 ;; esac
$VB synth torus --resolution 128 -q -o t
set +e
$VB bake t.gltf t.vdb -o out.ktx2 --max-memory 40M 2> err.txt; rc=$?
set -e
[ "$rc" = 5 ] || { echo "exit $rc"; cat err.txt; exit 1; }
[ "$(wc -l < err.txt)" = 1 ] && grep -q "the --max-memory ceiling\|out of memory" err.txt
[ ! -e out.ktx2 ] && [ -z "$(ls -A | grep '^\.out')" ]
$VB bake t.gltf t.vdb -o out.ktx2 --max-memory 2G -q
[ -s out.ktx2 ]
if $VB bake t.gltf t.vdb -o x.ktx2 --max-memory 12 2> err.txt; then exit 5; else rc=$?; fi
[ "$rc" = 2 ] && grep -q "at least 16M" err.txt
