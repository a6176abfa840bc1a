# A bit-flipped volbake output that makes OpenVDB 10 corrupt its heap ("double free or
# corruption", SIGABRT) inside io::unzipFromStream (issue 10 item 8): every reader parses
# in a helper process, so each command ends in exit 3 naming the file, never a signal.
set -e
cp "$ROOT/tests/fuzz/isolated/vdb/tangent_flip_11613_2.vdb" bad.vdb
cp bad.vdb keep.vdb
$VB synth torus --resolution 12 -q -o t
$VB bake t.gltf t.vdb -o good.ktx2 -q
check() { # exit 3 and a one-line message naming bad.vdb
  rc=0; "$@" > out.txt 2> err.txt || rc=$?
  [ "$rc" = 3 ] || { echo "$* exited $rc"; cat err.txt; exit 1; }
  grep -q "error: bad.vdb: corrupt OpenVDB file" err.txt || grep -q "error: bad.vdb: " err.txt || { cat err.txt; exit 1; }
  [ "$(wc -l < err.txt)" = 1 ] || { cat err.txt; exit 1; }
}
check $VB info bad.vdb
check $VB diff bad.vdb good.ktx2
check $VB eval t.gltf t.vdb bad.vdb
check $VB bake t.gltf bad.vdb -o o.ktx2
[ ! -e o.ktx2 ]
check $VB bake --no-mesh bad.vdb -o o.vdb
[ ! -e o.vdb ]
ls -a | grep -q '^\.o\.' && { echo "temporary left"; exit 1; }
cmp bad.vdb keep.vdb
