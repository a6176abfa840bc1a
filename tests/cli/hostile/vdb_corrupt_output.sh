# A corrupt existing output does not break the up-to-date check (issue 10 item 8): the
# check reads the recorded inputs hash from volbake's stamped header without OpenVDB, and
# anything it cannot trust (a flipped bit anywhere, truncation, a file that crashes
# OpenVDB, another writer's file) is out of date: rebuilt, exit 0, a valid output.
set -e
$VB synth torus --resolution 12 -q -o t
$VB bake t.gltf t.vdb -o out.vdb -q
cp out.vdb good.vdb
size=$(wc -c < good.vdb)
corrupt() { # $1: how
  cp good.vdb out.vdb
  case $1 in
    flip-tree) $PY -c "
b = bytearray(open('out.vdb','rb').read()); b[len(b) * 2 // 3] ^= 0x10; open('out.vdb','wb').write(b)" ;;
    flip-meta) $PY -c "
b = bytearray(open('out.vdb','rb').read()); i = b.find(b'volbake.inputs'); b[i + 30] ^= 0x01; open('out.vdb','wb').write(b)" ;;
    truncate) head -c $((size / 2)) good.vdb > out.vdb ;;
    crasher) cp "$ROOT/tests/fuzz/isolated/vdb/tangent_flip_11613_2.vdb" out.vdb ;;
    garbage) printf 'not a vdb' > out.vdb ;;
    empty) : > out.vdb ;;
  esac
}
for how in flip-tree flip-meta truncate crasher garbage empty; do
  corrupt $how
  $VB bake t.gltf t.vdb -o out.vdb 2> err.txt || { echo "$how: bake failed"; cat err.txt; exit 1; }
  grep -q "up to date" err.txt && { echo "$how: taken as up to date"; exit 1; }
  cmp out.vdb good.vdb || { echo "$how: not rebuilt"; exit 1; }
  $VB info out.vdb > /dev/null
done
# an intact output is still up to date
$VB bake t.gltf t.vdb -o out.vdb 2> err.txt
grep -q "out.vdb: up to date" err.txt
