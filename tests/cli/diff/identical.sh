# the same texture, and two runs of the same bake, are identical: exit 0, said on stdout
set -e
$VB synth torus --resolution 16 -q -o t
$VB bake t.gltf t.vdb -o a.ktx2 -q
$VB bake t.gltf t.vdb -o b.ktx2 -q
$VB diff a.ktx2 a.ktx2 > self.txt
$VB diff a.ktx2 b.ktx2 > two.txt
grep -q "^result: identical$" self.txt
grep -q "^result: identical$" two.txt
grep -q "0 only in A, 0 only in B, 0 handedness mismatches" two.txt
