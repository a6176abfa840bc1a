#!/bin/sh
# make demo: bakes every mesh in samples/ that has a grid next to it into build/demo/,
# as KTX2 (rgba8) and OpenVDB, prints each bake's report, `info` on the result and the
# surface error `eval` measures against the sample's exact TANGENT.
#   demo.sh VOLBAKE SAMPLES OUTDIR
set -e
vb=$1; samples=$2; out=$3
mkdir -p "$out"
for mesh in "$samples"/*.gltf "$samples"/*.glb "$samples"/*.obj; do
  [ -f "$mesh" ] || continue
  stem=${mesh%.*}; name=$(basename "$stem")
  [ -f "$stem.vdb" ] || continue
  echo "== $name"
  "$vb" bake "$mesh" "$stem.vdb" -o "$out/$name.ktx2" --json
  "$vb" bake "$mesh" "$stem.vdb" -o "$out/$name.vdb"
  "$vb" info "$out/$name.ktx2"
  "$vb" eval "$mesh" "$stem.vdb" "$out/$name.ktx2" --samples 20000
done
echo "demo outputs in $out/"
