# --seam-order 1 --fill none --tangent gradu is the seed's algorithm exactly: pinned
# against an independent numpy implementation (several zones, rotated anisotropic grid)
set -e
$VB synth torus --resolution 24 --zones 3 --rotate -q -o t
$VB bake --no-mesh t.vdb -o seed.raw -f rgba32f --seam-order 1 --fill none --tangent gradu -q
$PY "$TOOLS/vdbcheck.py" seed t.vdb seed.raw --tol 1e-5
