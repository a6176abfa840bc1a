# issue 10 item 4: a manifest where one job's output is another job's input is refused
# before any job starts (exit 2, naming both lines): an existing grid (identity, here a
# hard link), and a grid that a previous line is still to write (path text).
set -e
$VB synth torus --resolution 16 -q -o t
$VB synth torus --resolution 16 -q -o u
cp t.vdb keep.vdb; ln t.vdb alias.vdb
printf 't.gltf t.vdb -o a.ktx2\n\n# the grid of line 1 under another name\nu.gltf u.vdb -o alias.vdb\n' > j1.txt
rc=0; $VB bake --batch j1.txt 2> e1.txt || rc=$?
[ $rc = 2 ] && grep -q 'j1.txt:4: its output alias.vdb is the grid of j1.txt:1 (t.vdb)' e1.txt || { cat e1.txt; exit 11; }
cmp t.vdb keep.vdb; [ ! -e a.ktx2 ]
mkdir out
printf 'u.gltf out/a.vdb -o b.ktx2\nt.gltf t.vdb -o out/../out/a.vdb\n' > j2.txt
rc=0; $VB bake --batch j2.txt -j 1 2> e2.txt || rc=$?
[ $rc = 2 ] && grep -q 'j2.txt:2: its output out/../out/a.vdb is the grid of j2.txt:1 (out/a.vdb)' e2.txt || { cat e2.txt; exit 12; }
[ -z "$(ls -A out)" ] && [ ! -e b.ktx2 ]
# folder mode: an output that is a symlink to another asset's grid
mkdir in o
cp t.gltf t.bin t_normal.png t.vdb in/; cp u.gltf u.bin u_normal.png u.vdb in/
ln -s ../in/u.vdb o/t.vdb
rc=0; $VB bake in -o o --ext vdb 2> e3.txt || rc=$?
[ $rc = 2 ] && grep -q 'u.vdb: its grid in/u.vdb is the output of t.vdb (o/t.vdb)' e3.txt || { cat e3.txt; exit 13; }
cmp in/u.vdb u.vdb; [ -L o/t.vdb ]
