#!/bin/sh
# make demo: bakes every mesh in samples/ that has a grid next to it into build/demo/,
# as KTX2 (rgba8) and OpenVDB, and prints each bake's report.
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
done
echo "demo outputs in $out/"
