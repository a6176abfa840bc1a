# Issue 10 item 10: SPEC §3.2 confines a mesh's files to its directory, but a symlink inside
# the folder (to a file or to a directory) led bake, info and encode outside it, and the
# depfile then named the outside file.  Now a buffer or .mtl whose real path leaves the
# asset's real directory is refused (glTF buffer: exit 3 naming it; .mtl: not read, as a
# refused .mtl always was); --follow-symlinks allows it, for Bazel-style staged sandboxes
# where every input is a symlink into a cache.  Links that stay inside are always fine.
set -e
mkdir asset outside outside/dir cache
$VB synth torus --resolution 12 --mesh-segments 16 -q -o asset/t
mv asset/t.bin outside/secret.bin
cp outside/secret.bin outside/dir/t.bin
ln -s ../outside/secret.bin asset/t.bin            # a file symlink
cp asset/t.gltf asset/d.gltf
sed 's|"t.bin"|"sub/t.bin"|' asset/t.gltf > asset/d.gltf
ln -s ../outside/dir asset/sub                      # a directory symlink
for m in t d; do
  for cmd in "bake asset/$m.gltf asset/t.vdb -o $m.ktx2 --depfile $m.d" "info asset/$m.gltf" "encode asset/$m.gltf -o $m.vdb"; do
    if $VB $cmd -q 2> err.txt; then echo "$cmd: exit 0"; exit 1; else rc=$?; fi
    [ "$rc" = 3 ] || { echo "$cmd: exit $rc"; cat err.txt; exit 1; }
    grep -q "a symlink leads outside the asset's directory" err.txt
    grep -q "asset/t.bin: \|asset/sub/t.bin: " err.txt
  done
  [ ! -e $m.ktx2 ] && [ ! -e $m.d ] && [ ! -e $m.vdb ]
  # --follow-symlinks: read, and the depfile names the path as referenced
  $VB bake asset/$m.gltf asset/t.vdb -o $m.ktx2 --depfile $m.d -q --follow-symlinks
  [ -s $m.ktx2 ]
  $VB info asset/$m.gltf -q --follow-symlinks > /dev/null
done
grep -q "asset/t.bin" t.d && grep -q "asset/sub/t.bin" d.d
# a batch takes it on its command line (it applies to every job), not in a line
printf 'asset/t.gltf asset/t.vdb -o b.ktx2\n' > m.txt
if $VB bake --batch m.txt -q 2> err.txt; then exit 1; fi
grep -q "a symlink leads outside" err.txt && [ ! -e b.ktx2 ]
$VB bake --batch m.txt -q --follow-symlinks && [ -s b.ktx2 ]
# a symlink that stays inside the folder is fine without the flag
rm asset/t.bin && cp outside/secret.bin asset/real.bin && ln -s real.bin asset/t.bin
$VB bake asset/t.gltf asset/t.vdb -o in.ktx2 -q
# a staged sandbox: the mesh itself is a symlink, its buffer a symlink into another folder
mkdir stage && cp asset/t.gltf cache/t.gltf && cp asset/real.bin cache/t.bin
ln -s ../cache/t.gltf stage/t.gltf && mkdir cache2 && mv cache/t.bin cache2/ && ln -s ../cache2/t.bin stage/t.bin
if $VB bake stage/t.gltf asset/t.vdb -o s.ktx2 -q 2> err.txt; then exit 1; fi
$VB bake stage/t.gltf asset/t.vdb -o s.ktx2 -q --follow-symlinks && [ -s s.ktx2 ]
# OBJ: an .mtl reached through a symlink out of the folder is not read (not in the depfile)
$PY - <<'PY'
open('asset/m.obj', 'w').write('mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n')
open('outside/m.mtl', 'w').write('newmtl a\nKd 1 1 1\n')
PY
ln -s ../outside/m.mtl asset/m.mtl
$VB encode asset/m.obj -o m.vdb -q --resolution 8
$VB bake asset/m.obj m.vdb -o m.ktx2 --depfile m.d -q
if grep -q "m.mtl" m.d; then exit 1; fi
$VB bake asset/m.obj m.vdb -o m2.ktx2 --depfile m2.d -q --follow-symlinks
grep -q "asset/m.mtl" m2.d
