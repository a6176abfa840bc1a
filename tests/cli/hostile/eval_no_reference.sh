# eval --ref uv of a mesh whose uv map is degenerate everywhere (every TEXCOORD equal: no
# triangle has a reference tangent) is exit 3 naming the mesh, the file at fault; the message
# named the tangent texture, which is fine.
set -e
$VB synth blob --mesh-segments 64 --obj -q -o b
$VB encode b.obj -o b.vdb --resolution 32 -q
$VB bake b.obj b.vdb -o b.ktx2 -q
sed 's/^vt .*/vt 0.25 0.25/' b.obj > flat.obj
if $VB eval flat.obj b.vdb b.ktx2 --ref uv -q 2> err.txt; then exit 5; else rc=$?; fi
[ "$rc" = 3 ]
[ "$(wc -l < err.txt)" = 1 ]
grep -q "^volbake eval: error: flat.obj: no sample could be measured (.* without a reference tangent)$" err.txt
