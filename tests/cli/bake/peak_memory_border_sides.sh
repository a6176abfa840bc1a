# Peak memory of a .ktx2 bake over its 16^3 baseline (issue 13), at the seam sides (its
# peak in rgba16f: bricks + tangents + side, height and closest triangle, 4 B a brick slot
# each, src/core/border.c).  Those three arrays cover only the bricks up to the last with an
# active texel (vb_border_slots: the bricks without one come last, and have no side to
# find), no longer every brick: on this 256^3 torus, a quarter of its bricks.
# Bound: bricks + tangents (16 B a slot of every brick) less half of one 4 B-a-slot array,
# between the two states with room for noise either side (before, 63.5 MB of growth against
# a bound of 60.2 MB; after, 56.0 MB).  Each peak is the smaller of two runs, each its own
# process tree (wait4: the .vdb read helper included).  RSS does not follow the machine's
# load; an ASan build keeps freed blocks in its quarantine: skipped.
set -e
TORUS_RES=256 . "$TOOLS/peak_torus_pair.sh"
PYTHONPATH="$TOOLS" $PY - <<'PY'
from peak_rss import for_test, torus_bakes, within
peak, _, grid = for_test()
held = grid.bricks + grid.per_slot(16)  # bricks, tangents
slot_array = grid.per_slot(4)
# the sides alone: the fit is measured apart (bake/peak_memory_seam_fit.sh)
full, base = torus_bakes(peak, "ktx2", "--format", "rgba16f", "--seam-fit", "off")
assert within(full, base, held - 0.5 * slot_array,
              "bricks + tangents %.1f less half a 4 B-a-slot array %.1f" % (held, slot_array / 2))
PY
