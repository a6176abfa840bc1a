# A manifest line that is not a job is a usage error naming the file and the line; a
# missing manifest is an I/O error; --fail-fast starts nothing after the first failure
set -e
$VB synth torus --resolution 12 --mesh-segments 16 -q -o t
printf 't.gltf t.vdb -o a.ktx2\n\n# comment\nt.gltf -o b.ktx2 "unterminated\n' > bad.txt
if $VB bake --batch bad.txt 2> err.txt; then exit 5; else rc=$?; fi
[ "$rc" = 2 ]
grep -q "bad.txt:4: unterminated quote" err.txt
[ ! -e a.ktx2 ]
printf '{"grid": "t.vdb", "output": "c.ktx2", "colour": "red"}\n' > bad2.txt
if $VB bake --batch bad2.txt 2> err.txt; then exit 5; else rc=$?; fi
[ "$rc" = 2 ] && grep -q "bad2.txt:1: unknown key" err.txt
printf 't.gltf t.vdb -o c.ktx2 -j 4\n' > bad3.txt
if $VB bake --batch bad3.txt 2> err.txt; then exit 5; else rc=$?; fi
[ "$rc" = 2 ] && grep -q "belongs on the command line" err.txt
if $VB bake --batch nothing.txt 2> err.txt; then exit 5; else rc=$?; fi
[ "$rc" = 4 ] && grep -q "nothing.txt: cannot open" err.txt
# fail-fast on one thread: the broken first job stops the second
printf 'missing.gltf t.vdb -o x.ktx2\nt.gltf t.vdb -o y.ktx2\n' > ff.txt
if $VB bake --batch ff.txt -j1 --fail-fast 2> err.txt; then exit 5; else rc=$?; fi
[ "$rc" = 4 ] && [ ! -e y.ktx2 ] && grep -q "not run.*y.ktx2" err.txt
# keep-going (the default): the second still runs; stdin manifests work too
if $VB bake --batch - -j1 < ff.txt 2> err.txt; then exit 5; else rc=$?; fi
[ "$rc" = 4 ] && [ -e y.ktx2 ]
