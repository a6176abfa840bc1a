#!/bin/sh
# Run time against error on real assets (issue 14): for each mesh and resolution, encode,
# bake (rgba16f) and eval --ref uv, and print a markdown table: seconds, zones / charts,
# volbake's mean (plain trilinear and the coherent fetch of shaders/volbake_tangent.glsl), the
# mesh's own per-vertex TANGENT against the same reference when it has one, handedness (the
# plain fetch / the coherent one), and the near-seam share and mean.  Needs python3; outputs go to a temporary folder.
#   usage: scripts/bench-assets.sh [-b VOLBAKE] [-r "64 128 256"] [-x "BAKE OPTIONS"] MESH...
#   (-x: extra bake options, e.g. -x "--border-tangents grid" for the differences alone)
#   (a mesh whose name contains "spot" or an .obj is evaluated with --all-primitives)
#   (the TANGENT column needs a mesh with TANGENT; a MikkTSpace one, as the _mikk assets:
#   glTF-Transform's `unweld`, then `tangents`, which uses the mikktspace package)
set -e
VB=${VOLBAKE:-build/volbake}
RES="64 128 256"
XOPT=""
while getopts b:r:x: o; do
  case $o in b) VB=$OPTARG ;; r) RES=$OPTARG ;; x) XOPT=$OPTARG ;; *) exit 2 ;; esac
done
shift $((OPTIND - 1))
[ $# -gt 0 ] || { echo "usage: $0 [-b VOLBAKE] [-r RESOLUTIONS] [-x BAKE_OPTIONS] MESH..." >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
now() { python3 -c 'import time; print(time.monotonic())'; }
echo "| asset | res | encode s | bake s | zones / charts | volbake mean | coherent mean | TANGENT mean | handedness trilinear / coherent | near-seam share | near-seam mean | coherent near-seam mean | interior mean |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for m in "$@"; do
  all=""
  case $m in *spot*|*.obj) all=--all-primitives ;; esac
  for r in $RES; do
    t0=$(now)
    "$VB" encode "$m" --resolution "$r" -o "$tmp/g.vdb" -q --json > "$tmp/enc.json"
    t1=$(now)
    # shellcheck disable=SC2086 # XOPT is a list of words
    "$VB" bake "$m" "$tmp/g.vdb" $all $XOPT -o "$tmp/t.ktx2" -f rgba16f -q
    t2=$(now)
    "$VB" eval "$m" "$tmp/g.vdb" "$tmp/t.ktx2" $all --ref uv --json -q > "$tmp/eval.json"
    python3 - "$m" "$r" "$t0" "$t1" "$t2" "$tmp/enc.json" "$tmp/eval.json" <<'PY'
import json, os, sys
m, r, t0, t1, t2, enc, ev = sys.argv[1:]
e, v = json.load(open(enc)), json.load(open(ev))
def find(d, key):
    if isinstance(d, dict):
        if key in d and isinstance(d[key], (int, float)):
            return d[key]
        for x in d.values():
            f = find(x, key)
            if f is not None:
                return f
    return None
zones = find(e, "zones")
charts = e.get("charts", {}).get("count")
b = v.get("baseline")
p = v["trilinear"]  # eval/2: the top level is the coherent fetch, the plain one here
n = v["interior"]["samples"] + v["near_seam"]["samples"]
print("| %s | %s | %.2f | %.2f | %s / %s | %.2f° | %.2f° | %s | %.3f / %.3f | %.0f %% | %.1f° | %.1f° | %.2f° |" % (
    os.path.basename(m), r, float(t1) - float(t0), float(t2) - float(t1), zones if zones is not None else "?",
    charts if charts is not None else "?", p["angle_deg"]["mean"], v["angle_deg"]["mean"],
    "%.2f°" % b["angle_deg"]["mean"] if b else "-", p["handedness_agreement"], v["handedness_agreement"],
    100.0 * v["near_seam"]["samples"] / max(n, 1), p["near_seam"]["angle_deg"]["mean"],
    v["near_seam"]["angle_deg"]["mean"], v["interior"]["angle_deg"]["mean"]))
PY
  done
done
