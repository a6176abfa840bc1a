# encode's usage errors (exit 2): no output, an output that is not .vdb, an output that is the input
set -e
$VB synth blob --mesh-segments 32 -q -o b
n=0
for args in "b.gltf" "b.gltf -o g.ktx2" "b.gltf -o b.gltf" "b.gltf --uv-rule nearest -o g.vdb" "b.gltf --band 0.5 -o g.vdb"; do
  if $VB encode $args 2> err.txt; then exit 7; else rc=$?; fi
  [ "$rc" = 2 ] || { cat err.txt; exit 6; }
  [ "$(wc -l < err.txt)" -ge 1 ]
  n=$((n + 1))
done
[ ! -e g.vdb ] && [ ! -e g.ktx2 ]
cmp b.gltf b.gltf
# --dry-run reads and reports, writes nothing
$VB encode b.gltf --dry-run --json > dry.json
[ ! -e g.vdb ]
$PY -c "import json; r = json.load(open('dry.json')); assert r['output']['path'] is None and r['grid']['texels'] > 0, r"
