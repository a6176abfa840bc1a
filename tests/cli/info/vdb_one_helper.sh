# info of a .vdb parses it once, in one OpenVDB helper (vb_vdb_read_whole, issue 13: each
# helper pays ~50 ms of CPU loading OpenVDB, each parse reads the whole file): the
# description, the VEUV grid and the tangents of one file come back together, the same
# report as the in-process reader, by every way the result travels (pulled, memfd,
# socket); a crashing reader is still exit 3.
set -e
$VB synth torus --resolution 16 -q -o t
$VB bake t.gltf t.vdb -o out.vdb -q
$PY - <<'PY'
import pyopenvdb as vdb
# the uv grid of a VEUV file (pyopenvdb has no Int32 grids: no zone) beside a bake's tangents
vdb.write("both.vdb", [vdb.read("t.vdb", "uv"), vdb.read("out.vdb", "tangent"), vdb.read("out.vdb", "handedness")])
PY
for f in t.vdb out.vdb both.vdb; do
  VOLBAKE_VDB_IN_PROCESS=1 $VB info $f --json > ref.json
  for pull in 0 1 2; do
    rm -f times.txt
    VOLBAKE_TEST_VDB_NO_PULL=$pull VOLBAKE_DEBUG_VDB_TIMES=$PWD/times.txt $VB info $f --json > got.json
    cmp ref.json got.json
    [ "$(grep -c '^helper [0-9]* main ' times.txt)" = 1 ] || { echo "$f: not one helper"; cat times.txt; exit 1; }
    [ "$(grep -c '^reader [0-9]* parse ' times.txt)" = 1 ] || { echo "$f: not one parse"; cat times.txt; exit 1; }
  done
done
$PY -c "
import json; r = json.load(open('ref.json'))
assert {g['name'] for g in r['vdb']['grids']} == {'uv', 'tangent', 'handedness'}, r['vdb']['grids']
assert r['content'] == 'veuv+tangents' and r['texels']['present'] > 0, r"
rc=0
VOLBAKE_TEST_VDB_READER_SIGNAL=11 $VB info both.vdb > /dev/null 2> err.txt || rc=$?
[ "$rc" = 3 ] && [ "$(wc -l < err.txt)" = 1 ] && grep -q "both.vdb: corrupt OpenVDB file (the reader crashed: signal 11" err.txt
