# Issue 10 items 7 and 15: manifest lines.  Exactly 128 words used to write one pointer
# past a stack array (ASan: stack-buffer-overflow); 129 words, a line over 64 KiB, a JSON
# key given twice or with a value of the wrong type are usage errors (exit 2) naming the
# line and what is wrong; a manifest that is not a regular file (/dev/stdin, a pipe)
# resolves relative paths against the current folder, as "-" does.
set -e
mkdir sub
$VB synth torus --resolution 12 --mesh-segments 16 -q -o t
# 128 words: MESH GRID -o OUT and 124 more: --pad 0 repeated (a valid job)
$PY -c "print('t.gltf t.vdb -o w128.ktx2 ' + ' '.join(['--pad 0'] * 62))" > w128.txt
[ "$($PY -c "print(len(open('w128.txt').read().split()))")" = 128 ]
$VB bake --batch w128.txt -q
[ -s w128.ktx2 ]
$PY -c "print('t.gltf t.vdb -o w129.ktx2 --force ' + ' '.join(['--pad 0'] * 62))" > w129.txt
if $VB bake --batch w129.txt 2> err.txt; then exit 1; else rc=$?; fi
[ "$rc" = 2 ] && grep -q "w129.txt:1: more than 128 words" err.txt && [ ! -e w129.ktx2 ]
# a line over 65536 bytes (a path of 70,000 characters)
$PY -c "print('t.gltf t.vdb -o ' + 'x' * 70000 + '.ktx2')" > long.txt
if $VB bake --batch long.txt 2> err.txt; then exit 1; else rc=$?; fi
[ "$rc" = 2 ] && grep -q "long.txt:1: line longer than 65536 bytes" err.txt
# JSON lines: a wrong type names the key; a key given twice is an error, not "last wins"
printf '{"mesh": "t.gltf", "grid": "t.vdb", "output": 5}\n' > type.txt
if $VB bake --batch type.txt 2> err.txt; then exit 1; else rc=$?; fi
[ "$rc" = 2 ] && grep -q 'type.txt:1: key "output" must be a string' err.txt
printf '{"mesh": "t.gltf", "grid": "t.vdb", "output": "a.ktx2", "force": "yes"}\n' > type2.txt
if $VB bake --batch type2.txt 2> err.txt; then exit 1; else rc=$?; fi
[ "$rc" = 2 ] && grep -q 'type2.txt:1: key "force" must be true or false' err.txt
printf '{"mesh": "t.gltf", "grid": "t.vdb", "output": "a.ktx2", "output": "b.ktx2"}\n' > dup.txt
if $VB bake --batch dup.txt 2> err.txt; then exit 1; else rc=$?; fi
[ "$rc" = 2 ] && grep -q 'dup.txt:1: key "output" is given twice' err.txt
[ ! -e a.ktx2 ] && [ ! -e b.ktx2 ]
# /dev/stdin and a pipe: relative to the current folder (like "-"), not to /dev
printf 't.gltf t.vdb -o s1.ktx2\n' > sub/m.txt
$VB bake --batch /dev/stdin -q < sub/m.txt
[ -s s1.ktx2 ]
printf 't.gltf t.vdb -o s2.ktx2\n' | $VB bake --batch /dev/stdin -q
[ -s s2.ktx2 ]
# a regular manifest still resolves against its own folder
cp t.gltf t.bin t.vdb sub/
$VB bake --batch sub/m.txt -q
[ -s sub/s1.ktx2 ]
