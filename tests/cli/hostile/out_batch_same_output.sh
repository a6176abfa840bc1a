# issue 10 item 4: two jobs writing one file (an output spelt two ways, a depfile that is
# another job's .raw sidecar) are refused before any job starts (exit 2, both lines named).
set -e
$VB synth torus --resolution 16 -q -o t
$VB synth torus --resolution 16 -q -o u
mkdir out
printf 't.gltf t.vdb -o out/a.ktx2\nu.gltf u.vdb -o ./out/a.ktx2\n' > j1.txt
rc=0; $VB bake --batch j1.txt 2> e1.txt || rc=$?
[ $rc = 2 ] && grep -q 'j1.txt:2: its output ./out/a.ktx2 is the output of j1.txt:1 (out/a.ktx2)' e1.txt || { cat e1.txt; exit 11; }
printf '{"mesh": "t.gltf", "grid": "t.vdb", "output": "out/x.raw"}\nu.gltf u.vdb -o out/y.ktx2 --depfile out/x.json\n' > j2.txt
rc=0; $VB bake --batch j2.txt 2> e2.txt || rc=$?
[ $rc = 2 ] && grep -q "j2.txt:2: its depfile out/x.json is the output's .json of j2.txt:1 (out/x.json)" e2.txt || { cat e2.txt; exit 12; }
[ -z "$(ls -A out)" ]
# the same manifest without the collision runs
printf 't.gltf t.vdb -o out/a.ktx2\nu.gltf u.vdb -o out/b.ktx2\n' > ok.txt
$VB bake --batch ok.txt -q
[ -s out/a.ktx2 ] && [ -s out/b.ktx2 ]
