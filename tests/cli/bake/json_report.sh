# bake --json: one JSON document on stdout with the SPEC §6 fields; the summary on stderr
set -e
$VB synth torus --resolution 24 -q -o t
$VB bake t.gltf t.vdb -o out.ktx2 --json > report.json 2> err.txt
grep -q "out.ktx2: .* texels baked" err.txt
$PY - <<'PY'
import json, os
r = json.load(open("report.json"))
assert r["schema"] == "volbake.bake/1" and r["generator"].startswith("volbake")
t = r["texels"]
for k in ["present", "active", "baked", "one_sided", "filled", "degenerate", "unresolved", "invalid"]:
    assert isinstance(t[k], int), k
assert 0 < t["baked"] == t["active"] < t["present"], t
for k in ["dims", "index_min", "zones"]:
    assert k in r["grid"], k
assert r["grid"]["zones"] == 4
assert r["output"]["path"] == "out.ktx2" and r["output"]["format"] == "rgba8"
assert r["output"]["bytes"] == os.path.getsize("out.ktx2")
for k in ["read", "active_set", "bake", "border_sides", "write", "total"]:
    assert r["seconds"][k] >= 0, k
PY
$VB bake t.gltf t.vdb -o out2.ktx2 --json=mini > mini.json
[ "$(wc -l < mini.json)" = 1 ]
