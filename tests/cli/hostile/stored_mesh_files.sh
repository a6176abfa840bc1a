# A crafted list of mesh files in an output (issue 13: volbake.meshFiles, here in a .raw's
# .json, read by the same code as the .ktx2 key and .vdb metadata).  The up-to-date check
# only hashes what it lists and compares with the hash stored next to it, and the list can
# make it read nothing a glTF in the mesh's folder could not (man volbake FILES): a path out
# of the folder ("..", absolute, %-encoded "..", a file or folder symlink leading out) is
# refused even when its bytes would give the stored hash; a FIFO, device or directory is
# never opened for reading (no hang); sizes past 4 GiB, over 1024 files, bad numbers or
# escapes are refused before any read.  Each falls back to the full read, whose outcome
# decides (here: up to date after parsing the glTF, or the error of a missing buffer).
set -e
mkdir a outside
$VB synth torus --resolution 12 --mesh-segments 16 -q -o a/t
$VB bake a/t.gltf a/t.vdb -o t.raw -q
cp t.raw t.raw.orig && cp t.json t.json.orig
list=$($PY -c 'import json; print(json.load(open("t.json"))["report"]["mesh_files"])')
set -- $list
head="$1 $2" size=$4
[ "$3 $5" = "1 t.bin" ] || { echo "unexpected list: $list"; exit 1; }
craft() { # craft VALUE: t.json with the list VALUE (the inputs hash kept)
  $PY -c 'import json,sys; d=json.load(open("t.json.orig")); d["report"]["mesh_files"]=sys.argv[1]; json.dump(d,open("t.json","w"),indent=1)' "$1"
}
parsed() { LD_DEBUG=files timeout 60 "$VOLBAKE" bake a/t.gltf a/t.vdb -o t.raw -q "$@" 2>&1 >/dev/null | grep -q "file=[^ ]*volbake-mesh.so"; }
uptodate() { timeout 60 $VB bake a/t.gltf a/t.vdb -o t.raw "$@" 2>err.txt && grep -q "up to date" err.txt; }
# the list as written is used: no parse
if parsed; then echo "the bake's own list was not used"; exit 1; fi
# lists that break a rule: the full read decides (it parses, and finds the output up to date)
mkfifo a/fifo
mkdir a/dir
ln -s /dev/zero a/zero
truncate -s 5G a/big.bin 2>/dev/null || : >a/big.bin
for bad in "$head 1 $size a/../t.bin" "$head 1 0 fifo" "$head 1 0 dir" "$head 1 4096 zero" \
  "$head 1 5368709120 big.bin" "$head 1 $size t.bin $size t.bin" "$head 2 $size t.bin" "$head 1025 $size t.bin" \
  "$head 1 $size t%00.bin" "$head 1 $size t%2.bin" "$head 1 0$size t.bin" "$head 1 -$size t.bin" \
  "$head 1 18446744073709551616 t.bin" "$head 1 $size  t.bin" "$head 1 $size t.bin " "" "x" "$1 $(($1 + 1)) 1 $size t.bin"; do
  craft "$bad"
  for follow in "" --follow-symlinks; do
    if ! parsed $follow; then echo "list '$bad' $follow: used"; exit 1; fi
    uptodate $follow || { echo "list '$bad' $follow: not up to date after the full read"; cat err.txt; exit 1; }
  done
done
# the buffer's very bytes, outside the folder: the list must not reach them; the full read
# then fails as --force does (a/t.bin is gone), and the output is not touched
mv a/t.bin outside/t.bin
ln -s ../outside/t.bin a/link.bin
ln -s ../outside a/out
for bad in "../outside/t.bin" "%2E%2E/outside/t.bin" "..%2Foutside/t.bin" "$(pwd)/outside/t.bin" "link.bin" \
  "out/t.bin" "./../outside/t.bin" "..\\\\outside/t.bin"; do
  craft "$head 1 $size $bad"
  rc=0; timeout 60 $VB bake a/t.gltf a/t.vdb -o t.raw -q 2>err.txt || rc=$?
  [ "$rc" = 4 ] || { echo "list naming $bad: exit $rc, expected 4 (the full read)"; cat err.txt; exit 1; }
  grep -q "a/t.bin: cannot open" err.txt
  cmp t.raw t.raw.orig
done
# --follow-symlinks lets the reader follow a symlink out of the folder, so the list too
# (a glTF naming link.bin could read it): up to date without a parse
craft "$head 1 $size link.bin"
uptodate --follow-symlinks
if parsed --follow-symlinks; then echo "link.bin --follow-symlinks: parsed"; exit 1; fi
echo ok
