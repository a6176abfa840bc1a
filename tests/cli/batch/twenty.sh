# A batch of 20 synth assets with one broken grid: 19 outputs, exit 3 (the broken one's
# code), the failure named in the summary; -j1 and -j2 batches write identical files; a
# second run skips every asset; changing one input's bytes rebakes exactly that asset.
set -e
mkdir assets
i=0
while [ $i -lt 20 ]; do
  n=$(printf '%02d' $i)
  $VB synth torus --resolution 12 --mesh-segments 16 --zones $((2 + i % 3)) -q -o assets/a$n
  i=$((i + 1))
done
printf 'not a grid' > assets/a07.vdb
set +e
$VB bake assets -o out1 -j1 2> err1.txt; rc1=$?
$VB bake assets -o out2 -j2 --json > run2.json 2> err2.txt; rc2=$?
set -e
[ "$rc1" = 3 ] && [ "$rc2" = 3 ] || { cat err1.txt err2.txt; exit 7; }
[ "$(ls out1 | wc -l)" = 19 ] && [ ! -e out1/a07.ktx2 ]
grep -q "error: a07: assets/a07.vdb: not an OpenVDB file" err1.txt
grep -q "batch: 20 jobs: 19 baked, 0 up to date, 0 dry run, 1 failed, 0 not run" err1.txt
for f in out1/*.ktx2; do cmp "$f" "out2/$(basename "$f")"; done
$PY - <<'PY'
import json
r = json.load(open("run2.json"))
assert r["schema"] == "volbake.batch/1"
s = r["summary"]
assert s["jobs"] == 20 and s["baked"] == 19 and s["failed"] == 1 and s["exit"] == 3, s
bad = [j for j in r["jobs"] if j["status"] == "failed"]
assert len(bad) == 1 and bad[0]["name"] == "a07" and "not an OpenVDB file" in bad[0]["error"], bad
assert all(j["report"]["texels"]["baked"] > 0 for j in r["jobs"] if j["status"] == "baked")
PY
# a second run: nothing to do
set +e
$VB bake assets -o out1 -j2 --json > again.json 2> /dev/null; rc=$?
set -e
[ "$rc" = 3 ]
# one input's bytes change (a different uv layout): exactly that asset is baked again
$VB synth torus --resolution 12 --mesh-segments 16 --zones 4 --skew 0.25 -q -o assets/a11
cp out1/a11.ktx2 a11.before
set +e
$VB bake assets -o out1 -j2 --json > third.json 2> /dev/null
set -e
$PY - <<'PY'
import json
r = json.load(open("again.json"))
st = {j["name"]: j["status"] for j in r["jobs"]}
assert sum(v == "up_to_date" for v in st.values()) == 19 and st["a07"] == "failed", st
r = json.load(open("third.json"))
st = {j["name"]: j["status"] for j in r["jobs"]}
assert st["a11"] == "baked", st
assert sum(v == "up_to_date" for v in st.values()) == 18, st
PY
! cmp -s a11.before out1/a11.ktx2
