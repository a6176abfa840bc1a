# A 3e-6-wide mesh gives a voxel too small for OpenVDB's transforms (its "nearly singular
# matrix" named the output): encode checks the voxel size first and names the mesh, exit 3,
# no output; the same mesh scaled up encodes.
$VB synth torus --resolution 16 -q -o t
$PY -c "
import json
g = json.load(open('t.gltf'))
g['nodes'][0]['scale'] = [1e-6] * 3
json.dump(g, open('tiny.gltf', 'w'))"
$VB encode t.gltf -o ok.vdb -q || exit 1
$VB encode tiny.gltf -o tiny.vdb
rc=$?
[ ! -e tiny.vdb ] || exit 1
exit $rc
