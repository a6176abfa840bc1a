# Issue 10 item 12: a FIFO given as MESH, GRID, a .raw (or its .json), a KTX2, or found as a
# folder-mode X.vdb used to block forever in fopen/ifstream.  Inputs are now checked to be
# regular files without blocking: exit 4 naming the file.  So is a manifest, unless it is
# "-" or a path under /dev/ (/dev/stdin).  Every call has a
# timeout, so that a regression fails instead of hanging the suite (timeout exits 124).
set -e
$VB synth torus --resolution 12 --mesh-segments 16 -q -o t
$VB bake t.gltf t.vdb -o r.raw -f rgba32f -q
$VB bake t.gltf t.vdb -o k.ktx2 -q
mkfifo f.gltf f.obj f.vdb f.ktx2 f.raw m.fifo && cp r.json f.json
mkdir raw2 && mkfifo raw2/r.json && cp r.raw raw2/
expect() { # expected-exit file command...
  want=$1; file=$2; shift 2
  if timeout 10 "$@" 2> err.txt; then rc=0; else rc=$?; fi
  [ "$rc" = "$want" ] || { echo "$*: exit $rc, expected $want"; cat err.txt; exit 1; }
  grep -q "$file: not a regular file" err.txt || { echo "$*: message"; cat err.txt; exit 1; }
}
expect 4 f.gltf $VB bake f.gltf t.vdb -o o.ktx2
expect 4 f.obj $VB bake f.obj t.vdb -o o.ktx2
expect 4 f.vdb $VB bake t.gltf f.vdb -o o.ktx2
expect 4 f.vdb $VB bake --no-mesh f.vdb -o o.ktx2
expect 4 f.vdb $VB info f.vdb
expect 4 f.gltf $VB info f.gltf
expect 4 f.ktx2 $VB info f.ktx2
expect 4 f.raw $VB info f.raw
expect 4 raw2/r.json $VB info raw2/r.raw
expect 4 f.gltf $VB encode f.gltf -o g.vdb
expect 4 f.ktx2 $VB diff k.ktx2 f.ktx2
expect 4 f.vdb $VB eval t.gltf f.vdb k.ktx2
[ ! -e o.ktx2 ] && [ ! -e g.vdb ]
# folder mode: a FIFO X.vdb next to X.gltf fails that job only
mkdir in && cp t.gltf t.bin in/ && cp t.gltf in/u.gltf && cp t.bin in/ && cp t.vdb in/u.vdb && mkfifo in/t.vdb
if timeout 20 $VB bake in -o out -q 2> err.txt; then rc=0; else rc=$?; fi
[ "$rc" = 4 ] && grep -q "in/t.vdb: not a regular file" err.txt && [ -s out/u.ktx2 ] && [ ! -e out/t.ktx2 ]
# a manifest FIFO: refused without blocking (streams are read as - or /dev/stdin)
if timeout 10 $VB bake --batch m.fifo 2> err.txt; then rc=0; else rc=$?; fi
[ "$rc" = 4 ] && grep -q "m.fifo: not a regular file" err.txt
printf 't.gltf t.vdb -o p.ktx2\n' | timeout 20 $VB bake --batch /dev/stdin -q
[ -s p.ktx2 ]
