# files that are not what their extension says, or truncated: exit 3, nothing on stdout
$VB synth torus --resolution 16 -q -o t || exit 9
$VB bake t.gltf t.vdb -o out.ktx2 -q || exit 9
$VB bake t.gltf t.vdb -o out.vdb -q || exit 9
echo "not a file of that kind" > junk.txt
for ext in vdb ktx2 gltf glb obj; do cp junk.txt junk.$ext; done
head -c 300 out.ktx2 > short.ktx2
head -c 2000 out.vdb > short.vdb
for f in junk.vdb junk.ktx2 junk.gltf junk.glb short.ktx2 short.vdb; do
  $VB info $f > out.txt 2> err.txt
  rc=$?
  [ $rc = 3 ] || { echo "info $f: exit $rc"; exit 8; }
  [ -s out.txt ] && { echo "info $f: stdout not empty"; exit 7; }
  grep -q "^volbake info: error: $f: " err.txt || { echo "info $f: no error naming it"; cat err.txt; exit 6; }
done
# a .raw whose .json is missing is an I/O error on the .json
cp junk.txt lone.raw
$VB info lone.raw 2> lone.err
[ $? = 4 ] || exit 5
grep -q "lone.json: cannot open" lone.err || exit 4
$VB info junk.vdb
