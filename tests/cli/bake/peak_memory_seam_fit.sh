# Peak memory of the seam fit (--seam-fit on, src/core/seam_fit.c; issues 13, 14) on a real
# atlas: spot (tests/assets, 14 charts) at 256, rgba16f, against the same bake with the fit
# off.  The fit keeps the texels' normals (12 B an active texel) through the seam sides, then
# holds its own arrays at their largest (src/core/seam_fit.c): the per-slot variable map (4 B a
# brick slot, at most every slot), 112 B a surface sample (its 8 corners' variables and
# weights, normal, reference, fix, area, error), 108 B a fitted texel (values, prior, normal,
# sums, slot) and 24 B a vertex (at most 3 a triangle); the border texels' normals take the room
# of the volume's, and the samples themselves are never stored.
# Bound: the normals + those arrays, from the bake's report (seam_fit: texels, samples).
# Measured: growth 4.5 MB (the normals, 4.1 MB: the fit's own stage stays 16 MB under the
# kernel's peak) against a bound of 14.9 MB.  When the fit stored its samples (92 B each,
# before ec74113) they were 1.1 MB here (11130 samples): that code, rebuilt, measured the same
# 60.9 MB, so this asset cannot show that change (DamagedHelmet: +62 MB).  What it does catch:
# a fit stage that outgrows the kernel's peak by more than the bound, e.g. the values kept per
# brick slot (9 doubles a slot, tried in a scratch build: growth 92 MB).  The peak is volbake's
# own process (VmHWM, tests/tools/peak_rss.py own_peak): the .vdb read helper's, 85 MB, would
# hide every later stage.  The smaller of two runs each; RSS does not follow the machine's
# load; an ASan build keeps freed blocks in its quarantine: skipped.
set -e
. "$TOOLS/peak_skip_asan.sh"
$VB encode "$ROOT/tests/assets/spot_mikk.glb" -o t.vdb --resolution 256 -q
$VB info t.vdb --json > info.json
PYTHONPATH="$TOOLS" $PY - "$ROOT/tests/assets/spot_mikk.glb" <<'PY'
import json, sys
from peak_rss import MB, for_test, within
_, own_peak, grid = for_test()
args = ("bake", sys.argv[1], "t.vdb", "-o", "t.ktx2", "-f", "rgba16f", "--all-primitives", "-q", "-j", "2", "--force")
on, report = own_peak(*args, "--json")
off, _ = own_peak(*args, "--seam-fit", "off")
rep = json.loads(report)
fit, active = rep["seam_fit"], rep["texels"]["active"]
vertices = 3 * rep["mesh"]["triangles"]  # at most (spot is unwelded: exactly)
assert fit["samples"] > 5000 and fit["texels"] > 5000, fit  # a seam-heavy bake: the fit has work
normals = active * 12 / MB
arrays = grid.per_slot(4) + (fit["samples"] * 112 + fit["texels"] * 108 + vertices * 24) / MB
assert within(on, off, normals + arrays, "the normals %.1f + the fit's arrays %.1f" % (normals, arrays))
PY
