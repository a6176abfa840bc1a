# This file is part of volbake; see vb.h for version/license details
# The shared part of tests/cli/engines/threejs.sh, threejs_flipbook.sh and threejs_spot.sh,
# sourced by each (so not a test of its own): three and puppeteer-core must be in tests/tools (make deps);
# threejs_assets makes the two synth assets both render (t: the torus at 32; b: the blob
# at 32, encoded at 48); threejs_render CASES.json renders every case with
# tests/tools/threejs_render.mjs into out.json and sets $timing for the report's last line.
# The checks of out.json they share are tests/tools/threejs_check.py.
set -eu
start=$(date +%s)
[ -d "$TOOLS/node_modules/three" ] && [ -d "$TOOLS/node_modules/puppeteer-core" ] ||
  { echo "no three/puppeteer-core in tests/tools (make deps)"; exit 1; }

threejs_assets() {
  $VB synth torus --resolution 32 -q -o t
  $VB synth blob --resolution 32 -q -o b
  $VB encode b.gltf -o b.vdb --resolution 48 -q
}

threejs_render() {
  baked=$(date +%s)
  node "$TOOLS/threejs_render.mjs" "$1" out.json
  timing="$(( baked - start )) s baking, $(( $(date +%s) - baked )) s in the browser"
}
