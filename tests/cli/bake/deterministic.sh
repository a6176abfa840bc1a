# byte-identical outputs for -j1, -j2, -j8 and across runs, in every container
set -e
$VB synth torus --resolution 32 --zones 3 -q -o t
mkdir j1 j2 j8 again
for ext in ktx2 vdb raw; do
  for j in 1 2 8; do $VB bake t.gltf t.vdb -o j$j/out.$ext -j $j -q; done
  $VB bake t.gltf t.vdb -o again/out.$ext -j 2 -q
  cmp j1/out.$ext j2/out.$ext; cmp j1/out.$ext j8/out.$ext; cmp j1/out.$ext again/out.$ext
done
cmp j1/out.json j2/out.json; cmp j1/out.json j8/out.json; cmp j1/out.json again/out.json
$VB synth torus --resolution 32 --zones 3 -q -o t2
cmp t.vdb t2.vdb; cmp t.bin t2.bin
# the .gltf names its own .bin and normal map: the same bytes but for those names
sed 's/t2\([._]\)/t\1/g' t2.gltf | cmp - t.gltf
