# Peak memory of a bake with a mesh to .vdb over its 16^3 baseline (issue 13), at the kernel
# (its peak: bricks + tangents + normals): the tangents are 16 B an ACTIVE texel
# (vb_brick_tangent), no longer 16 B a brick slot, as the normals are 12 B one.  The peak
# grows by the bricks, the active texels' tangents and normals, and the little the kernel
# keeps a thread; bound: bricks + half the per-slot tangents (before, 60 MB against a bound
# of 46.4 MB on this 256^3 torus: every slot's tangent of a brick with an active texel was
# written; after, 39 MB).
# Each peak is the smaller of two runs, each its own process tree (wait4: the .vdb read
# helper included).  RSS does not follow the machine's load; an ASan build keeps freed
# blocks in its quarantine: skipped.
set -e
TORUS_RES=256 . "$TOOLS/peak_torus_pair.sh"
PYTHONPATH="$TOOLS" $PY - <<'PY'
from peak_rss import for_test, torus_bakes, within
peak, _, grid = for_test()
slot_tangents = grid.per_slot(16)
full, base = torus_bakes(peak, "vdb")
assert within(full, base, grid.bricks + slot_tangents / 2,
              "bricks %.1f + half the per-slot tangents %.1f" % (grid.bricks, slot_tangents / 2))
PY
