# Peak memory of a bake over its own baseline (issue 13).  The baseline is the same bake
# (same mesh, same output kind, so the same modules loaded and the same code touched) of a
# 16^3 grid: what remains is what the grid costs.  A .vdb bake holds at its write the
# bricks and the output's trees (tangent + handedness, 16 B a voxel of each leaf written;
# the tangents' pages, 16 B a brick slot, go back as their leaves are built: this bound
# predates that, bake/peak_memory_vdb.sh is the tighter one), but no longer the texels' normals (12 B a brick slot,
# dead after the bake stage unless --bitangent) nor the mesh: the growth stays under those
# bytes plus half the normals' (before, the normals were held through the write: 32.4 MB
# against a bound of 28 MB on this 128^3 torus; after, 25.5 MB).  Each peak is the smaller
# of two runs, each its own process tree (the .vdb read helper included).  RSS does not
# follow the machine's load; an ASan build keeps freed blocks in its quarantine: skipped.
set -e
TORUS_RES=128 . "$TOOLS/peak_torus_pair.sh"
$PY - "$VB" "$TOOLS" <<'PY'
import os, sys
sys.path.insert(0, sys.argv[2])
from peak_rss import MB, BRICK_BYTES as brick, for_volbake
peak, leaves = for_volbake(sys.argv[1], "info.json")
held = leaves * (brick + 512 * 16 + 512 * 16) / MB  # bricks, tangents, the .vdb's leaves
normals = leaves * 512 * 12 / MB
base = peak("bake", "b.gltf", "b.vdb", "-o", "b.out.vdb", "-q", "-j", "2", "--force")
full = peak("bake", "t.gltf", "t.vdb", "-o", "t.out.vdb", "-q", "-j", "2", "--force")
bound = held + 0.5 * normals
print("peak %.1f MB, baseline %.1f MB: growth %.1f MB, bound %.1f MB (held %.1f + half the normals %.1f)"
      % (full, base, full - base, bound, held, normals / 2))
assert full - base <= bound, (full, base, bound)
PY
