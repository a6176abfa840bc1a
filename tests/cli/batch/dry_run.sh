# --dry-run reads and validates every asset of a batch and writes nothing
set -e
mkdir a
$VB synth torus --resolution 12 --mesh-segments 16 -q -o a/x
$VB synth sphere --resolution 12 --mesh-segments 16 -q -o a/y
$VB bake a -o out --dry-run --json > r.json
[ -z "$(ls out)" ]
$PY -c "
import json
r = json.load(open('r.json'))
assert r['summary']['dry_run'] == 2 and r['summary']['baked'] == 0, r['summary']
assert all(j['report']['output']['bytes'] > 0 for j in r['jobs'])
"
