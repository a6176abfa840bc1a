# The stress cases that live in files (the in-memory ones are tests/unit/test_stress.c):
# a uv offset past float32's reach warns with the bits left (--strict: exit 3); NaN/Inf uv
# texels are counted and dropped; an empty grid is exit 3 with a message; a mesh partly
# outside the grid warns with the fraction (--strict: exit 3, nothing written)
set -e
$PY - <<'PY'
import numpy as np, pyopenvdb as vdb
def uv_grid(offset, n=16, nan=False):
    g = vdb.Vec3SGrid()
    g.name = "uv"
    g.transform = vdb.createLinearTransform(voxelSize=0.1)
    a = np.zeros((n, n, n, 3), dtype=np.float32)
    i, j, k = np.meshgrid(np.arange(n), np.arange(n), np.arange(n), indexing="ij")
    a[..., 0] = offset + 0.011 * i + 0.004 * j
    a[..., 1] = offset + 0.009 * j - 0.002 * i
    if nan:
        a[3, 4, 5, 0] = np.nan
        a[6, 6, 6, 1] = np.inf
    g.copyFromArray(a, tolerance=(-1.0, -1.0, -1.0))  # keep every voxel active, whatever its value
    return g
for name, off, nan in [("plain", 0.0, False), ("offset", 1e4, False), ("nan", 0.0, True)]:
    vdb.write(name + ".vdb", grids=[uv_grid(off, nan=nan)])
e = vdb.FloatGrid(); e.name = "u"; f = vdb.FloatGrid(); f.name = "v"
vdb.write("empty.vdb", grids=[e, f])
PY
$VB bake --no-mesh plain.vdb -o plain.ktx2 2> err.txt
! grep -q warning err.txt
$VB bake --no-mesh offset.vdb -o offset.ktx2 --json > off.json 2> err.txt
grep -q "warning: offset.vdb: float32 uv keeps .* bits of the per-texel step (|uv| up to 10000" err.txt
$PY -c "import json; r = json.load(open('off.json')); assert r['grid']['uv_bits'] < 8, r['grid']"
if $VB bake --no-mesh offset.vdb -o strict.ktx2 --strict 2> err.txt; then exit 5; else rc=$?; fi
[ "$rc" = 3 ] && [ ! -e strict.ktx2 ]
$VB bake --no-mesh nan.vdb -o nan.raw -f rgba32f --json > nan_report.json 2> err.txt
grep -q "warning: nan.vdb: 2 texels have a NaN or infinite u or v" err.txt
$PY - <<'PY'
import json, numpy as np
r = json.load(open("nan_report.json"))
assert r["texels"]["invalid"] == 2 and r["texels"]["present"] == 16**3 - 2, r["texels"]
t = np.fromfile("nan.raw", dtype=np.float32)
assert np.all(np.isfinite(t)), "NaN in the output"
PY
if $VB bake --no-mesh empty.vdb -o e.ktx2 2> err.txt; then exit 5; else rc=$?; fi
[ "$rc" = 3 ] && grep -q "empty.vdb: .*no" err.txt && [ ! -e e.ktx2 ]
# partly outside: the torus moved by half its size
$VB synth torus --resolution 16 --mesh-segments 24 -q -o t
$PY - <<'PY'
import json
g = json.load(open("t.gltf"))
g["nodes"][0]["translation"] = [1.4, 0, 0]
json.dump(g, open("moved.gltf", "w"))
PY
$VB bake moved.gltf t.vdb -o moved.ktx2 2> err.txt
grep -q "warning: moved.gltf: [0-9]* of [0-9]* triangles ([0-9.]*%) touch no texel of the grid" err.txt
if $VB bake moved.gltf t.vdb -o strict2.ktx2 --strict 2> err.txt; then exit 5; else rc=$?; fi
[ "$rc" = 3 ] && [ ! -e strict2.ktx2 ]
