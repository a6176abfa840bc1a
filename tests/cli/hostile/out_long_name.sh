# issue 10 item 15: an output name of 255 bytes (NAME_MAX) works: the temporary's name is
# short and fixed (.volbake-XXXXXX), not the output's name plus 8 characters.  A .raw of
# 254 bytes, whose .json is 255, too.  Nothing else is left in the folder.
set -e
$VB synth torus --resolution 16 -q -o t
mkdir out
n250=$($PY -c "print('n' * 250)")
$VB bake t.gltf t.vdb -o "out/$n250.ktx2" -q
$VB bake t.gltf t.vdb -o "out/${n250}x.vdb" -q
$VB bake t.gltf t.vdb -o "out/$n250.raw" -q
$VB info "out/$n250.ktx2" -q > /dev/null
[ "$(ls -A out | wc -l)" = 4 ] || { ls -A out; exit 1; }
