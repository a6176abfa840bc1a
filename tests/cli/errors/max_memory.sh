# --max-memory is a budget volbake's own accounting checks (bricks, normals, tangents,
# dense outputs): past it, exit 5 with one line naming the grid, the need and the limit,
# and no output; a small bake fits in the least ceiling (16M), whatever the address space
# libraries map (it was an address-space limit, and a 4k-texel bake failed at 64M).  The
# estimate counts 28 bytes a present texel (normals + tangents of the active set, a part of
# them): a 192^3 torus is over 16M, a 128^3 one (263600 present) fits since it stopped counting
# every brick slot.
set -e
$VB synth torus --resolution 16 -q -o s
$VB bake s.gltf s.vdb -o s.ktx2 --max-memory 16M -q
[ -s s.ktx2 ]
$VB synth torus --resolution 192 -q -o t
set +e
$VB bake t.gltf t.vdb -o out.ktx2 --max-memory 16M 2> err.txt; rc=$?
set -e
[ "$rc" = 5 ] || { echo "exit $rc"; cat err.txt; exit 1; }
[ "$(wc -l < err.txt)" = 1 ] && grep -q "t.vdb: needs .* of texel memory.*over the 16.0 MiB limit (--max-memory)" err.txt
[ ! -e out.ktx2 ] && [ -z "$(ls -A | grep '^\.out')" ]
$VB bake t.gltf t.vdb -o out.ktx2 --max-memory 2G -q
[ -s out.ktx2 ]
if $VB bake t.gltf t.vdb -o x.ktx2 --max-memory 12 2> err.txt; then exit 5; else rc=$?; fi
[ "$rc" = 2 ] && grep -q "at least 16M" err.txt
