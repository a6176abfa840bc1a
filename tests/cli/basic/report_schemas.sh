# Every report kind (--json and --json=mini) validates against its tests/schema/ file
# (issue 11: one report model, versioned schemas), and a report missing a field fails.
set -e
$VB synth torus --testrun --resolution 16 -o t --json >synth.json
$VB synth torus --testrun --resolution 16 -o t --json=mini >synth_mini.json
$VB encode --testrun --resolution 16 t.gltf -o e.vdb --json >encode.json
$VB encode --testrun --resolution 16 t.gltf --dry-run --json=mini >encode_mini.json
$VB bake --testrun t.gltf t.vdb -o a.ktx2 --json >bake.json
$VB bake --testrun t.gltf t.vdb -o a.ktx2 --json=mini >bake_up_to_date.json
$VB bake --testrun -f rgba32f t.gltf t.vdb -o a.raw --json=mini >bake_raw.json
$VB bake --testrun --no-mesh t.vdb --dry-run --json >bake_dry.json
$VB bake --testrun t.gltf t.vdb -o fb.png -q  # the flipbook's sidecar fb.png.json (volbake.flipbook/1)
mkdir out dir
printf '%s\n' "t.gltf t.vdb -o out/a.ktx2" '{"mesh": null, "grid": "t.vdb", "output": "out/b.vdb"}' \
  "t.gltf missing.vdb -o out/c.ktx2" >m.txt
rc=0; $VB bake --testrun --batch m.txt --json >batch.json 2>/dev/null || rc=$?
[ "$rc" = 4 ] || { echo "batch exit $rc, expected 4"; exit 1; }
cp t.gltf t.bin t_normal.png t.vdb dir/
$VB bake --testrun dir -o outdir --dry-run --json=mini >batch_folder.json
for f in a.ktx2 a.raw t.vdb t.gltf t_normal.png; do $VB info --json "$f" >"info_$f.json"; done
$VB diff --json a.ktx2 a.raw >diff.json || true  # rgba8 against rgba32f: exit 1, different
$VB eval --json --samples 500 t.gltf t.vdb a.ktx2 >eval.json 2>/dev/null
$VB eval --json=mini --samples 500 --ref uv --max-mean 0 t.gltf t.vdb a.raw >eval_uv.json 2>/dev/null || true
$PY "$TOOLS/schema_check.py" "$ROOT/tests/schema" *.json a.json
# the check is not vacuous: a report without a required field, or with a field the schema
# does not list, is refused
$PY -c 'import json; d=json.load(open("bake.json")); del d["texels"]["baked"]; d["extra"]=1; json.dump(d,open("broken.json","w"))'
if $PY "$TOOLS/schema_check.py" "$ROOT/tests/schema" bake.json synth.json encode.json eval.json batch.json \
     diff.json info_t.vdb.json broken.json >neg.txt; then
  echo "a broken report passed"; exit 1
fi
grep -q "broken.json: texels: 'baked' is a required property" neg.txt
grep -q "broken.json: (top): Additional properties are not allowed ('extra'" neg.txt
echo "negative check refused broken.json"
