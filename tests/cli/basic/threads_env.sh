# VOLBAKE_THREADS sets the default; an invalid value is ignored with a warning
set -e
$VB synth torus --resolution 16 -q -o t
VOLBAKE_THREADS=abc $VB bake --no-mesh t.vdb -o a.ktx2 2> err.txt
grep -q "warning: VOLBAKE_THREADS='abc'" err.txt
VOLBAKE_THREADS=1 $VB bake --no-mesh t.vdb -o b.ktx2 -q
cmp a.ktx2 b.ktx2
