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
PYTHONPATH="$TOOLS" $PY - <<'PY'
from peak_rss import for_test, torus_bakes, within
peak, _, grid = for_test()
held = grid.bricks + grid.per_slot(16 + 16)  # bricks, tangents, the .vdb's leaves
normals = grid.per_slot(12)
full, base = torus_bakes(peak, "vdb")
assert within(full, base, held + 0.5 * normals, "held %.1f + half the normals %.1f" % (held, normals / 2))
PY
