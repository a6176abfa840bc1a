# In `bake --batch` a reader crash fails only its own job: the others are baked and the
# summary counts the failure (issue 10 item 8, "a batch must survive any one asset").
set -e
cp "$ROOT/tests/fuzz/isolated/vdb/tangent_flip_11613_2.vdb" bad.vdb
$VB synth torus --resolution 12 -q -o t
cat > m.txt <<EOM
t.gltf t.vdb -o a.ktx2
t.gltf bad.vdb -o b.ktx2
--no-mesh bad.vdb -o c.vdb
t.gltf t.vdb -o d.vdb
EOM
rc=0; $VB bake --batch m.txt -j 2 --json > s.json 2> err.txt || rc=$?
[ "$rc" = 3 ] || { echo "batch exited $rc"; cat err.txt; exit 1; }
grep -q "bad.vdb: corrupt OpenVDB file" err.txt
[ -s a.ktx2 ] && [ -s d.vdb ] && [ ! -e b.ktx2 ] && [ ! -e c.vdb ]
$PY -c "
import json
s = json.load(open('s.json'))
txt = json.dumps(s)
assert s['summary']['baked'] == 2 and s['summary']['failed'] == 2, s['summary']
"
$VB info d.vdb > /dev/null
