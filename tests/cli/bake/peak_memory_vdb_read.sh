# Peak memory of a bake's .vdb read helper (issue 13): the helper reads each leaf's values
# when the brick that needs them is filled (io_vdb.cpp, DeferredValues), so it holds the
# bricks and OpenVDB's topology, never the trees' values (uv + zone, 16 B a voxel of each
# leaf).  Before, every tree was read whole first.  Bound: bricks + 3/20 of the trees (on
# this 256^3 torus, bricks 28 MB, trees 37 MB: growth 44 MB before, 30 MB after).
# The helper is run as a bake runs it (src/io/io_vdb_isolate.c: kind veuv-memory, the grid
# on fd 4; fd 3, where the result would go, and fd 5 on /dev/null); its peak is the smaller
# of two runs.  RSS does not follow the machine's load; skipped in an ASan build.
set -e
TORUS_RES=256 . "$TOOLS/peak_torus_pair.sh"
PYTHONPATH="$TOOLS" $PY - <<'PY'
import os
from peak_rss import Grid, peak, within
grid = Grid("info.json")
helper = ["sh", "-c", 'f=$1; shift; exec "$@" __vdb-read veuv-memory "$f" 0 0 0 test 3>/dev/null 4<"$f" 5>/dev/null',
          "sh"]
vb = os.environ["VB"].split()
full, base = peak(helper, "t.vdb", *vb), peak(helper, "b.vdb", *vb)
assert within(full, base, grid.bricks + 0.15 * grid.per_slot(16), what="read helper: peak")
PY
