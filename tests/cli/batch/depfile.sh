# --depfile writes the make rule cc -MD would: the output depends on the mesh, every
# external buffer it references and the grid; it is written again when the bake is
# skipped as up to date (ninja reads it after every run)
set -e
mkdir "my assets"
$VB synth torus --resolution 12 --mesh-segments 16 -q -o "my assets/t"
$VB bake "my assets/t.gltf" "my assets/t.vdb" -o out.ktx2 --depfile out.d -q
printf 'out.ktx2: \\\n my\\ assets/t.gltf \\\n my\\ assets/t.bin \\\n my\\ assets/t.vdb\n' > want.d
cmp out.d want.d
rm out.d
$VB bake "my assets/t.gltf" "my assets/t.vdb" -o out.ktx2 --depfile out.d 2> err.txt
grep -q "out.ktx2: up to date" err.txt
cmp out.d want.d
# --no-mesh: the grid only; a depfile is never an input or the output
$VB bake --no-mesh "my assets/t.vdb" -o g.ktx2 --depfile g.d -q
printf 'g.ktx2: \\\n my\\ assets/t.vdb\n' | cmp g.d -
if $VB bake --no-mesh "my assets/t.vdb" -o g.ktx2 --depfile g.ktx2 -q 2> err.txt; then exit 5; fi
grep -q "depfile would overwrite the output" err.txt
