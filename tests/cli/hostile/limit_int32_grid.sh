# Texels at the int32 index limits (issue 10 item 15: UBSan found a signed overflow in the
# tangent kernel's neighbour arithmetic): bake with and without a mesh, into .vdb (sparse),
# ends with exit 0 and no sanitizer report (run under the asan build too).  Its index box
# is 2^32 wide, which no uint32 dim holds: a dense output, and reading the tangents back,
# are refused (exit 5; reading them wrote past the texture's end, a heap corruption).
set -e
$PY - <<'PY'
import pyopenvdb as vdb
g = vdb.Vec3SGrid()
g.name = "uv"
a = g.getAccessor()
for base, d in ((2147483647, -1), (-2147483648, 1)):
    for i in range(10):
        for j in range(10):
            for k in range(10):
                z = (i + 2 * j + 3 * k) % 7
                a.setValueOn((base + d * i, base + d * j, base + d * k), (0.1 * i + 0.02 * j, 0.1 * j + 0.03 * k, 0))
vdb.write("lim.vdb", [g])
PY
$VB synth torus --resolution 16 -q -o t
$VB bake --no-mesh lim.vdb -o a.vdb --pad 2 -q
$VB info lim.vdb | grep -q "2000 voxels"
set +e
$VB info a.vdb > out.txt 2> err.txt; rc=$?
set -e
[ "$rc" = 5 ] && grep -q "a.vdb: grid .tangent. spans 4294967296 texels along x (limit 2^32 - 1)" err.txt
$VB bake t.gltf lim.vdb -o b.vdb --pad 2 -q 2> err.txt
set +e
$VB bake --no-mesh lim.vdb -o c.ktx2 2> err.txt; rc=$?
set -e
[ "$rc" = 5 ] && grep -q "spans 4294967296 texels along x" err.txt && [ ! -e c.ktx2 ]
