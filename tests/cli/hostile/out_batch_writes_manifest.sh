# A manifest is an input too: a line whose depfile is the manifest, or whose .raw's .json is
# the manifest (jobs.json with -o jobs.raw), used to overwrite it after the run.  Refused
# before any job starts (exit 2, the line and the manifest named); the manifest unchanged.
set -e
$VB synth torus --resolution 16 -q -o t
printf 't.gltf t.vdb -o a.ktx2 --depfile ./jobs.txt\n' > jobs.txt
cp jobs.txt keep.txt
rc=0; $VB bake --batch jobs.txt 2> e1.txt || rc=$?
[ $rc = 2 ] && grep -q 'jobs.txt:1: its depfile ./jobs.txt is the manifest (jobs.txt): not overwritten' e1.txt ||
  { cat e1.txt; exit 11; }
cmp jobs.txt keep.txt; [ ! -e a.ktx2 ]
printf '{"mesh": "t.gltf", "grid": "t.vdb", "output": "jobs.raw"}\n' > jobs.json
cp jobs.json keep.json
rc=0; $VB bake --batch jobs.json 2> e2.txt || rc=$?
[ $rc = 2 ] && grep -q "jobs.json:1: its output's .json jobs.json is the manifest (jobs.json)" e2.txt ||
  { cat e2.txt; exit 12; }
cmp jobs.json keep.json; [ ! -e jobs.raw ]
