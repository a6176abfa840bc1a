# Peak memory of the .vdb path over its 16^3 baseline (issue 13), where the .vdb read
# helper and the .vdb writer are each the peak of their process:
# - `volbake info` of a VEUV file: the read helper holds OpenVDB's trees (uv + zone, 16 B a
#   voxel of each leaf) and the input's bytes, and frees each leaf once its brick is made;
#   the parent holds the bricks.  Before, the helper held trees and bricks whole at once.
#   Bound: trees + input + half the bricks (before, 66 MB against 57 MB on this 256^3
#   torus; after, 42 MB).
# - a --no-mesh bake to .vdb: the writer's trees (tangent + handedness, 16 B a voxel) take
#   the pages of the tangents and of the bricks it has read (vb_vdb_tangent_options.consume),
#   and the encoded file is held once, so the write needs less than the kernel (bricks +
#   tangents): the peak is the larger of the two, not their sum.  Bound: bricks + tangents +
#   1/10 of the trees (before, 129 MB against 93 MB; then 78 MB with the tangents' pages
#   given back; 62 MB with the bricks' too, against 69 MB).  Then the encoded file went
#   straight to the output (it was built whole in memory, with each grid's compressed leaf
#   blocks, beside the trees): bound bricks + tangents less the output's bytes, the file
#   never in memory (63 MB before against 56 MB; now 46 MB).
# Each peak is the smaller of two runs, each its own process tree (wait4: the helper
# included).  RSS does not follow the machine's load; an ASan build keeps freed blocks in
# its quarantine: skipped.
set -e
TORUS_RES=256 . "$TOOLS/peak_torus_pair.sh"
PYTHONPATH="$TOOLS" $PY - <<'PY'
import os
from peak_rss import MB, for_test, within
peak, _, grid = for_test()
trees = grid.per_slot(16)  # uv + zone read, or tangent + handedness written (--no-mesh: every texel)
tangents = grid.per_slot(16)
failed = []
for what, full_args, base_args, bound in [
        ("info (read helper)", ["info", "t.vdb"], ["info", "b.vdb"], trees + os.path.getsize("t.vdb") / MB + 0.5 * grid.bricks),
        ("--no-mesh bake to .vdb (writer)", ["bake", "--no-mesh", "t.vdb", "-o", "t.out.vdb", "-q", "-j", "2", "--force"],
         ["bake", "--no-mesh", "b.vdb", "-o", "b.out.vdb", "-q", "-j", "2", "--force"], None)]:
    full = peak(*full_args)
    if bound is None:  # the output's size, once written
        bound = grid.bricks + tangents - os.path.getsize("t.out.vdb") / MB
    if not within(full, peak(*base_args), bound, what=what + ": peak"):
        failed.append(what)
assert not failed, failed
PY
