# every packing: the .ktx2 parses with ktx-parse, its header/DFD/keys are right, and its
# level data equals the .raw of the same bake byte for byte
set -e
$VB synth torus --resolution 24 -q -o t
for f in rgba8 rgb10a2 rgba16f rgba32f rgba8u; do
  $VB bake t.gltf t.vdb -o $f.ktx2 -f $f -q
  $VB bake t.gltf t.vdb -o $f.raw -f $f -q
  node "$TOOLS/ktxcheck.mjs" $f.ktx2 --format $f --raw $f.raw > $f.check
  $VB bake t.gltf t.vdb -o z$f.ktx2 -f $f --zstd -q
  node "$TOOLS/ktxcheck.mjs" z$f.ktx2 --format $f --raw $f.raw > z$f.check
done
echo ok
