# --dry-run reads and validates, reports, and writes nothing
set -e
$VB synth torus --resolution 16 -q -o t
$VB bake t.gltf t.vdb -o out.ktx2 --dry-run --json > r.json
[ ! -e out.ktx2 ]
[ -z "$(ls -a | grep '^\.out')" ]
$PY -c "import json; r = json.load(open('r.json')); assert r['texels']['baked'] > 0 and r['output']['bytes'] > 0"
