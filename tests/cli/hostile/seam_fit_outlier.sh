# The seam fit's samples follow what lies near the grid's chart borders, not a triangle's
# size: a triangle's lattice is up to MAX_SUBDIV^2 = 65536 samples (src/core/seam_fit.c), and
# each sample far off the grid was looked up in the volume, in each of the fit's four passes.
# A mesh whose faces have twins reaching one vertex far off the grid (a broken export's
# outlier: 2304 twins here) cost 19.4 s CPU with the fit against 0.5 s with --seam-fit off
# (base11, -j1).  Now a sample off the border bricks' box is out before any lookup (the same
# samples are kept: the same bytes): 4.2 s.  The limit is CPU time (ulimit -t), not wall
# time, so the machine's load does not change the verdict; ASan's build runs ~4x slower.
set -e
$VB synth blob --mesh-segments 64 --obj -q -o b
$VB encode b.obj -o b.vdb --resolution 32 -q
# far.obj: b.obj, and three twins of each face (each edge to the far vertex)
nv=$(grep -c '^v ' b.obj); nt=$(grep -c '^vt ' b.obj); nn=$(grep -c '^vn ' b.obj)
{ cat b.obj; echo "v 1000 1000 1000"; echo "vt 0.5 0.5"; echo "vn 0 0 1"
  awk -v f="$((nv + 1))/$((nt + 1))/$((nn + 1))" \
    '/^f / { print "f", $2, $3, f; print "f", $3, $4, f; print "f", $4, $2, f }' b.obj; } > far.obj
cpu=12
if ldd "$VOLBAKE" 2>/dev/null | grep -q libasan; then cpu=48; fi
(ulimit -t $cpu && exec $VB bake far.obj b.vdb -o far.ktx2 -j1 -q --json=mini > far.json)
$PY -c '
import json, math
r = json.load(open("far.json"))
assert r["seam_fit"]["samples"] > 0 and r["mesh"]["triangles"] == 4 * 768, (r["seam_fit"], r["mesh"])
def walk(x):
    if isinstance(x, dict): [walk(v) for v in x.values()]
    elif isinstance(x, list): [walk(v) for v in x]
    elif isinstance(x, float): assert math.isfinite(x), x
walk(r)'
