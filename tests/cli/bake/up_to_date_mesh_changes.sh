# The up-to-date check by the stored list of the glTF's files (issue 13, volbake.meshFiles)
# decides as a full read does: unchanged, it skips without parsing the glTF; a buffer byte
# changed (same size), a glTF that names another buffer, or a buffer replaced by a FIFO, a
# symlink out of the folder (SPEC §3.2) or nothing each bakes again or fails exactly as
# --force does, without touching the output.
set -e
mkdir a outside
$VB synth torus --resolution 12 --mesh-segments 16 -q -o a/t
cp a/t.bin t.bin.orig
cp a/t.gltf t.gltf.orig
parsed() { # parsed OUT [FLAGS]: 0 when an up-to-date bake of OUT loads the mesh module
  out=$1; shift
  LD_DEBUG=files "$VOLBAKE" bake a/t.gltf a/t.vdb -o "$out" -q "$@" 2>&1 >/dev/null | grep -q "file=[^ ]*volbake-mesh.so"
}
uptodate() { # uptodate OUT [FLAGS]: 0 when the bake says up to date (and so wrote nothing)
  out=$1; shift
  $VB bake a/t.gltf a/t.vdb -o "$out" "$@" 2>err.txt
  grep -q "up to date" err.txt
}
flip() { $PY -c 'import sys; p=sys.argv[1]; b=bytearray(open(p,"rb").read()); b[len(b)//2]^=1; open(p,"wb").write(b)' "$1"; }
for out in t.ktx2 t.vdb t.raw; do
  $VB bake a/t.gltf a/t.vdb -o $out -q
  if parsed $out; then echo "$out: the unchanged glTF was parsed"; exit 1; fi
  uptodate $out
  # one buffer byte changed, same size: baked again, as a fresh bake
  flip a/t.bin
  if uptodate $out; then echo "$out: a changed buffer is up to date"; exit 1; fi
  $VB bake a/t.gltf a/t.vdb -o fresh_$out -q
  cmp $out fresh_$out
  uptodate $out
  cp t.bin.orig a/t.bin
  if uptodate $out; then echo "$out: the restored buffer is up to date"; exit 1; fi
  uptodate $out
done
# the glTF names another buffer (same bytes): its bytes changed, so it is read again
cp a/t.bin a/u.bin
sed 's|"t.bin"|"u.bin"|' t.gltf.orig > a/t.gltf
if uptodate t.ktx2 --depfile t.d; then echo "a new buffer name is up to date"; exit 1; fi
grep -q 'a/u.bin' t.d
uptodate t.ktx2 --depfile t.d
grep -q 'a/u.bin' t.d
cp t.gltf.orig a/t.gltf
rm a/u.bin
$VB bake a/t.gltf a/t.vdb -o t.ktx2 -q
uptodate t.ktx2
cp t.ktx2 before.ktx2
same_failure() { # same_failure CODE: the up-to-date bake fails as --force does, output untouched
  rc=0; timeout 60 $VB bake a/t.gltf a/t.vdb -o t.ktx2 -q 2>err.txt || rc=$?
  frc=0; timeout 60 $VB bake a/t.gltf a/t.vdb -o t.ktx2 -q --force 2>ferr.txt || frc=$?
  [ "$rc" = "$1" ] && [ "$frc" = "$1" ] || { echo "exit $rc, --force $frc, expected $1"; cat err.txt ferr.txt; exit 1; }
  cmp err.txt ferr.txt
  cmp t.ktx2 before.ktx2
}
# the buffer is a FIFO: refused, never waited on
rm a/t.bin && mkfifo a/t.bin
same_failure 4
grep -q "a/t.bin: not a regular file" err.txt
# the buffer is gone
rm a/t.bin
same_failure 4
grep -q "a/t.bin: cannot open" err.txt
# the same bytes through a symlink out of the folder: refused (exit 3), unless
# --follow-symlinks, and then up to date without a parse
cp t.bin.orig outside/t.bin && ln -s ../outside/t.bin a/t.bin
same_failure 3
grep -q "a symlink leads outside the asset's directory" err.txt
uptodate t.ktx2 --follow-symlinks
if parsed t.ktx2 --follow-symlinks; then echo "--follow-symlinks: parsed"; exit 1; fi
echo ok
