# --seam-order lsq is the default (SPEC §4 as documented in man/volbake.1): the same bytes as
# naming it, recorded in the texture's volbake.options; --seam-order 2 (the previous
# default) differs next to the oblique cuts of a rotated 8-zone torus; the default's bytes
# are the same for any -j; a bad value is a usage error (exit 2)
set -e
$VB synth torus --resolution 24 --zones 4 --rotate -q -o t
$VB bake t.gltf t.vdb -o d.ktx2 -f rgba32f -q -j 1
$VB bake t.gltf t.vdb -o d2.ktx2 -f rgba32f -q -j 2
$VB bake t.gltf t.vdb -o l.ktx2 -f rgba32f -q --seam-order lsq
$VB bake t.gltf t.vdb -o s2.ktx2 -f rgba32f -q --seam-order 2
cmp d.ktx2 d2.ktx2
cmp d.ktx2 l.ktx2
! cmp -s d.ktx2 s2.ktx2
grep -a -q -- '--seam-order lsq' d.ktx2
grep -a -q -- '--seam-order 2' s2.ktx2
rc=0; $VB bake t.gltf t.vdb -o x.ktx2 --seam-order 3 2> err.txt || rc=$?
[ $rc = 2 ] && grep -q "takes 1, 2 or lsq" err.txt && [ ! -e x.ktx2 ]
