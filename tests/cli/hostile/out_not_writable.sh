# SPEC §5: every file a bake writes is checked before any work.  A depfile that cannot be
# written (its folder missing, a folder's name, a FIFO) used to fail only after the output
# was in place (exit 4 with a new output left); and rename() replaced a FIFO or device node
# itself (as root, --depfile /dev/full replaced /dev/full with a regular file).  Now: exit 4
# naming the file, no output, the node kept; eval's heatmap and encode's grid alike.
set -e
$VB synth torus --resolution 16 -q -o t
rc=0; $VB bake t.gltf t.vdb -o a.ktx2 --depfile nodir/a.d 2> e1.txt || rc=$?
[ $rc = 4 ] && grep -q 'nodir/a.d: cannot create a file in its folder' e1.txt || { cat e1.txt; exit 11; }
[ ! -e a.ktx2 ] || exit 12
mkdir d
rc=0; $VB bake t.gltf t.vdb -o b.ktx2 --depfile d/ 2> e2.txt || rc=$?
[ $rc = 4 ] && grep -q 'd/: names a folder, not a file' e2.txt || { cat e2.txt; exit 13; }
[ ! -e b.ktx2 ] || exit 14
mkfifo p.d
rc=0; $VB bake t.gltf t.vdb -o c.ktx2 --depfile p.d 2> e3.txt || rc=$?
[ $rc = 4 ] && grep -q 'p.d: exists and is not a regular file (a device, FIFO or socket): not replaced' e3.txt ||
  { cat e3.txt; exit 15; }
[ -p p.d ] && [ ! -e c.ktx2 ] || exit 16
# a .raw output whose .json sidecar is a folder: refused before the .raw is written
mkdir r.json
rc=0; $VB bake t.gltf t.vdb -o r.raw 2> e4.txt || rc=$?
[ $rc = 4 ] && grep -q 'r.json: exists and is not a regular file (a directory)' e4.txt || { cat e4.txt; exit 17; }
[ ! -e r.raw ] || exit 18
# eval's heatmap and encode's grid: a FIFO is not replaced
$VB bake t.gltf t.vdb -o t.ktx2 -q
mkfifo h.png g.vdb
rc=0; $VB eval t.gltf t.vdb t.ktx2 -q --heatmap h.png 2> e5.txt || rc=$?
[ $rc = 4 ] && [ -p h.png ] || { cat e5.txt; exit 19; }
rc=0; $VB encode t.gltf -o g.vdb -q --resolution 16 2> e6.txt || rc=$?
[ $rc = 4 ] && [ -p g.vdb ] || { cat e6.txt; exit 20; }
# a batch line with a depfile in a missing folder fails alone; the other line runs
printf 't.gltf t.vdb -o x.ktx2 --depfile nodir/x.d\nt.gltf t.vdb -o y.ktx2\n' > jobs.txt
rc=0; $VB bake --batch jobs.txt -q 2> e7.txt || rc=$?
[ $rc = 4 ] && [ ! -e x.ktx2 ] && [ -s y.ktx2 ] || { cat e7.txt; exit 21; }
[ -z "$(ls -A d)" ]
