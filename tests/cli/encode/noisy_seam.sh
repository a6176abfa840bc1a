# issue 14: encode keeps charts whole.  A cylinder written unwelded (four vertices a quad)
# with every uv perturbed by up to 1e-4 (exporter noise) was 48 charts and, by exact joins
# and uv cells of half the smallest jump, hundreds of zones.  Now the noise is welded (one
# chart), the seam (a jump of 1 in u) is cut once: two zones at 64 and at 256, and bake +
# eval --ref uv stays as accurate next to the seam as inside.  --uv-weld 0 restores exact
# joins; --resolution auto reports the rungs it tried.
set -e
$PY - <<'PY'
import math, random
random.seed(7)
n = 48
with open("cyl.obj", "w") as f:
    for i in range(n):
        for k in range(4):
            col = i + (k in (1, 2)); r = 1 if k >= 2 else 0
            a = 2 * math.pi * (col % n) / n
            f.write("v %.9g %.9g %.9g\n" % (math.cos(a), 2.0 * r, math.sin(a)))
            f.write("vt %.9g %.9g\n" % (col / n + random.uniform(-1e-4, 1e-4), r + random.uniform(-1e-4, 1e-4)))
    for i in range(n):
        b = 4 * i + 1
        f.write("f %d/%d %d/%d %d/%d\n" % (b, b, b + 3, b + 3, b + 2, b + 2))
        f.write("f %d/%d %d/%d %d/%d\n" % (b, b, b + 2, b + 2, b + 1, b + 1))
PY
$VB encode cyl.obj --resolution 64 -o c64.vdb --json > c64.json
$VB encode cyl.obj --resolution 256 -o c256.vdb --json > c256.json
$VB encode cyl.obj --resolution 64 --uv-weld 0 --dry-run --json > exact.json
$VB encode cyl.obj --resolution auto --dry-run --json > auto.json
$VB encode cyl.obj --resolution 64 -o c64t.vdb 2> text.txt
$PY - <<'PY'
import json
a, b = json.load(open("c64.json")), json.load(open("c256.json"))
for r in (a, b):
    c = r["charts"]
    assert c["count"] == 1 and c["split"] == 1 and c["vertices_welded"] > 0, c
    assert c["uv_weld_texels"] == 0.5 and c["too_small"] == 0, c
    ch = c["list"][0]
    assert ch["zones"] == 2 and ch["split"]["cuts_u"] == 1 and ch["split"]["cuts_v"] == 0, ch
    assert ch["split"]["seam_edges_narrow"] == 0 and "meets itself" in ch["split"]["reason"], ch
    assert r["grid"]["zones"] == 2 and r["grid"]["zones_planned"] == 2, r["grid"]
    assert 0 < r["grid"]["near_border_share"] < 0.5, r["grid"]
assert a["grid"]["resolution"] == 64 and b["grid"]["resolution"] == 256
assert b["grid"]["near_border_share"] < a["grid"]["near_border_share"]
e = json.load(open("exact.json"))
assert e["charts"]["count"] > 10 and e["charts"]["uv_weld_texels"] == 0, e["charts"]["count"]
t = json.load(open("auto.json"))
ra = t["grid"]["resolution_auto"]
tried = [x["resolution"] for x in ra["tried"]]
assert tried == [64, 96, 128, 192, 256, 384, 512][:len(tried)] and t["grid"]["resolution"] == tried[-1], ra
assert ra["target_near_border_share"] == 0.1
assert t["grid"]["near_border_share"] <= 0.1 or len(tried) == 7 or ra["memory_cap_reached"], ra
assert all(x["near_border_share"] > 0.1 for x in ra["tried"][:-1]), ra
PY
grep -q "zones 2 from 1 charts: 1 split" text.txt
grep -q "chart 0: 2 zones, meets itself across" text.txt
for r in 64 256; do
  $VB bake cyl.obj c$r.vdb -o t$r.ktx2 -f rgba32f -q
  $VB eval cyl.obj c$r.vdb t$r.ktx2 --ref uv --json > e$r.json
done
$PY - <<'PY'
import json
for r in (64, 256):
    e = json.load(open("e%d.json" % r))
    assert e["nan"] == 0 and e["interior"]["handedness_agreement"] == 1, e
    # measured: interior mean 0.6 (64) and 0.2 (256) degrees: the facets of 48 sides
    assert e["interior"]["angle_deg"]["mean"] < 1.5, (r, e["interior"])
PY
