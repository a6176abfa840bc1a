#!/bin/sh
# make demo: bakes every mesh in samples/ into build/demo/, as KTX2 (rgba8) and OpenVDB,
# prints each bake's report, `info` on the result and the surface error `eval` measures
# against the sample's exact TANGENT.  A .gltf without a grid next to it (blob) first gets
# one from its own uvs with `volbake encode` (into OUTDIR), and eval also checks it
# against the uvs (--ref uv).
#   demo.sh VOLBAKE SAMPLES OUTDIR
set -e
vb=$1; samples=$2; out=$3
mkdir -p "$out"
for mesh in "$samples"/*.gltf "$samples"/*.glb "$samples"/*.obj; do
  [ -f "$mesh" ] || continue
  stem=${mesh%.*}; name=$(basename "$stem")
  grid=$stem.vdb
  if [ ! -f "$grid" ]; then
    echo "== $name: encode"
    grid=$out/${name}_grid.vdb
    "$vb" encode "$mesh" -o "$grid" --resolution 96
  fi
  echo "== $name"
  "$vb" bake "$mesh" "$grid" -o "$out/$name.ktx2" --json
  "$vb" bake "$mesh" "$grid" -o "$out/$name.vdb"
  "$vb" info "$out/$name.ktx2"
  "$vb" eval "$mesh" "$grid" "$out/$name.ktx2" --samples 20000
  [ "$grid" = "$stem.vdb" ] || "$vb" eval "$mesh" "$grid" "$out/$name.ktx2" --samples 20000 --ref uv
done
echo "demo outputs in $out/"
