# The .vdb writer builds its leaves on the -j threads, a block of 64 bricks a task
# (io_vdb.cpp): on a grid of some 1200 bricks (19 blocks), the file is the same bytes for
# -j1, -j2 and -j3, with and without the bitangent grid, with and without a mesh, and its
# values are the .raw of the same bake as an independent reader sees them.
set -e
$VB synth torus --resolution 128 -q -o t
for j in 1 2 3; do
  $VB bake t.gltf t.vdb -o m$j.vdb -j $j -q
  $VB bake t.gltf t.vdb -o b$j.vdb -j $j -q --bitangent
  $VB bake --no-mesh t.vdb -o n$j.vdb -j $j -q
done
for k in m b n; do cmp ${k}1.vdb ${k}2.vdb; cmp ${k}1.vdb ${k}3.vdb; done
$VB bake --no-mesh t.vdb -o n.raw -f rgba32f -j 2 -q
$PY "$TOOLS/vdbcheck.py" compare-raw n2.vdb n.raw > cmp.json
$PY -c 'import json; r = json.load(open("cmp.json")); assert r["mismatches"] == 0 and r["active_tangents"] == r["raw_baked"] > 200000, r'
