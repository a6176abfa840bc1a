# An up-to-date bake of a glTF parses no mesh (issue 13): the bake stores the files its
# glTF read (volbake.meshFiles) and the check hashes the mesh, those files and the grid,
# so it loads neither volbake-mesh.so (tinygltf) nor OpenVDB, for every container.  Its
# report (primitive counts) and depfile are those of a full read, and nothing is written.
set -e
$VB synth torus --resolution 16 -o t -q
loads() { # loads LIB CMD...: 0 when the process opens LIB
  lib=$1; shift
  LD_DEBUG=files "$@" 2>&1 >/dev/null | grep -q "file=[^ ]*$lib"
}
field() { # field FILE KEY: the bake report's mesh.KEY or up_to_date
  $PY -c 'import json,sys; r=json.load(open(sys.argv[1])); print(r["mesh"].get(sys.argv[2], r.get(sys.argv[2])))' "$@"
}
for out in t.ktx2 t_tan.vdb t.raw; do
  $VB bake t.gltf t.vdb -o $out --depfile baked.d --json -q >baked.json
  cp $out before
  [ ! -e ${out%.raw}.json ] || cp ${out%.raw}.json before.json
  for lib in volbake-mesh.so libtinygltf libopenvdb volbake-vdb.so; do
    if loads $lib "$VOLBAKE" bake t.gltf t.vdb -o $out -q; then echo "up-to-date bake of $out loads $lib"; exit 1; fi
  done
  $VB bake t.gltf t.vdb -o $out --depfile again.d --json -q >again.json
  [ "$(field again.json up_to_date)" = True ] || { echo "$out: not up to date"; cat again.json; exit 1; }
  for k in primitives primitives_selected; do
    [ "$(field again.json $k)" = "$(field baked.json $k)" ] || { echo "$out: mesh.$k differs"; exit 1; }
  done
  cmp baked.d again.d
  cmp $out before
  [ ! -e ${out%.raw}.json ] || cmp ${out%.raw}.json before.json
done
# the mesh given by another path (the list is relative to the mesh's folder)
mkdir sub && cd sub
if loads volbake-mesh.so "$VOLBAKE" bake ../t.gltf ../t.vdb -o ../t.ktx2 -q; then echo "../t.gltf: parsed"; exit 1; fi
$VB bake ../t.gltf ../t.vdb -o ../t.ktx2 --depfile d -q
grep -q '^ \.\./t\.bin \\$' d || { echo "depfile:"; cat d; exit 1; }
echo ok
