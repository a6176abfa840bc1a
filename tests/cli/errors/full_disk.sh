# A full disk (a file-size limit: writes past it fail with EFBIG) is exit 4 with a message,
# for every container, and leaves neither a partial output nor a temporary behind
set -e
$VB synth torus --resolution 32 -q -o t
mkdir out
for o in out/t.ktx2 out/t.vdb out/t.raw; do
  set +e
  (trap '' XFSZ; ulimit -f 8; exec $VB bake t.gltf t.vdb -o $o -f rgba32f) 2> err.txt; rc=$?
  set -e
  [ "$rc" = 4 ] || { echo "$o: exit $rc"; cat err.txt; exit 1; }
  [ "$(wc -l < err.txt)" = 1 ] && grep -q "$o\|out/" err.txt
  [ -z "$(ls -A out)" ] || { echo "$o: left"; ls -A out; exit 1; }
done
