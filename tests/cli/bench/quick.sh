# bench --quick runs the same code as make bench on small sizes: the files are produced
# and well-formed (timings are not judged here: the machine is noisy)
set -e
$VB bench --quick -o out > stdout.md 2> err.txt
cmp stdout.md out/bench.md
for t in "## 1. Kernel" "## 2. Scene" "## 3. Run time against error" "## 4. Quantization" "## 5. Encode" "## 6. Batch" "## 7. Start-up" "## 8. Stages"; do
  grep -q "^$t" out/bench.md
done
# table 7's up-to-date bake of a 1.1 MB glTF (issue 13), with its <= 3x target
grep -q '^| `bake` up to date (1.1 MB glTF) | .* | <= 3x ' out/bench.md
grep -q "Targets: [0-9]* PASS, [0-9]* MISS" out/bench.md
grep -q "bench: [0-9]* targets PASS" err.txt
$PY - <<'PY'
import csv, math
rows = list(csv.DictReader(open("out/bench.csv")))
assert rows and set(rows[0]) == {"table", "case", "metric", "value"}
tables = {r["table"] for r in rows}
assert tables == {"kernel", "scene", "error", "quantization", "encode", "batch", "startup", "stages"}, tables
for r in rows:
    assert math.isfinite(float(r["value"])), r
# the zone-unaware baseline must be far worse near seams than the zone-aware default
e = {(r["case"], r["metric"]): float(r["value"]) for r in rows if r["table"] == "error"}
aware = e[("torus/32/default (rgba8 dpdu lsq ortho fill)", "seam_max_deg")]
unaware = e[("torus/32/zone-unaware (baseline)", "seam_max_deg")]
assert unaware > 10 * aware, (aware, unaware)
# the previous default beside it, and the coherent fetch's columns
assert ("torus/32/--seam-order 2 (rgba32f)", "seam_max_deg") in e
assert ("torus/32/rgba32f", "coherent_seam_mean_deg") in e
# table 8: each whole bake has its stages, its floors and a peak RSS (the real asset is
# not here: skipped, and said so)
s = {(r["case"], r["metric"]): float(r["value"]) for r in rows if r["table"] == "stages"}
for scene in ("torus32", "torus48"):
    for ext in ("ktx2", "vdb"):
        assert s[(scene + "_" + ext, "peak_rss_mb")] > 0, s
        # and its process baseline (the same bake of a 16^3 grid), with the growth over it
        assert 0 < s[(scene + "_" + ext, "rss_baseline_mb")] <= s[(scene + "_" + ext, "peak_rss_mb")] + 2, s
        assert s[(scene + "_" + ext, "rss_growth_mb")] > -2, s
        for stage in ("start", "read", "kernel", "pack + write", "whole bake"):
            assert s[(scene + "_" + ext + "_" + stage, "floor_s")] > 0, (scene, ext, stage)
    # the seam sides are a stage of their own, apart from the kernel (issue 13): a .ktx2's
    # bake has them, a .vdb's none
    assert s[(scene + "_ktx2_border sides", "seconds")] > 0, s
    assert s[(scene + "_vdb_border sides", "seconds")] == 0, s
# each run's own peak RSS (issue 13): a .ktx2 bake of a 32^3 torus (OpenVDB only in its read
# helper) peaks below the .vdb bake of the same grid (OpenVDB in the parent too, for the
# write: 39 against 49 MB).  Not against the bench's own size, as before: at --quick's sizes
# the bench holds 38-40 MB, as much as the .ktx2 bake's helper, and the margin was 0.4 MB
# (a clean clone's CI failed at 40.4 against 38.4 MB).  The inherited-maxrss bug it guards
# (every run reporting the bench's 1975 MB) shows at full sizes, in make bench's table 8.
# Table 2's per scene, not the running maximum (sphere32 after torus64)
sc = {(r["case"], r["metric"]): float(r["value"]) for r in rows if r["table"] == "scene"}
assert 0 < s[("torus32_ktx2", "peak_rss_mb")] < s[("torus32_vdb", "peak_rss_mb")] - 4, s
for name in ("torus32", "torus64", "sphere32", "sphere64"):
    assert sc[(name, "peak_rss_mb")] >= sc[(name, "rss_start_mb")] > 0, sc
PY
grep -q "no real asset: --asset MESH adds one" out/bench.md
grep -q '^| torus48 | ktx2 | peak RSS over baseline | .* MB of a 16^3 bake) | ' out/bench.md
[ -s out/error.dat ]
