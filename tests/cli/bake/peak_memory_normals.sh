# Peak memory of a bake with a mesh over its 16^3 baseline (issue 13), at the kernel (its
# peak: bricks + tangents + normals):
# - the texels' shading normals are 12 B an ACTIVE texel (vb_brick_normal), no longer 12 B a
#   brick slot: a narrow band's bricks are partly present, and a quarter active;
# - the bricks without an active texel come last and their tangents (16 B a brick slot, the
#   array's tail, zero from calloc) are never written, so their pages never become resident.
# Bound: bricks + tangents + a quarter of the old per-slot normals (before, 90.3 MB against
# a bound of 71.6 MB on this 256^3 torus; after the normals, 67.7 MB; with the tail, 60 MB).
# Each peak is the smaller of two runs, each its own process tree (wait4: the .vdb read
# helper included).  RSS does not follow the machine's load; an ASan build keeps freed
# blocks in its quarantine: skipped.
set -e
TORUS_RES=256 . "$TOOLS/peak_torus_pair.sh"
PYTHONPATH="$TOOLS" $PY - <<'PY'
from peak_rss import for_test, torus_bakes, within
peak, _, grid = for_test()
held = grid.bricks + grid.per_slot(16)  # bricks, tangents
slot_normals = grid.per_slot(12)
full, base = torus_bakes(peak, "vdb")
assert within(full, base, held + 0.25 * slot_normals,
              "bricks + tangents %.1f + a quarter of the per-slot normals %.1f" % (held, slot_normals / 4))
PY
