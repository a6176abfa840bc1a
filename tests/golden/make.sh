#!/bin/sh
# Golden bake outputs (issue 11): make.sh VOLBAKE OUTDIR writes, with --testrun, one small
# synth torus and its bakes in every container and packing, plus --zstd, --bitangent and
# the seed algorithm, into OUTDIR (created; existing files replaced).  `make golden` runs it
# into tests/golden/files; tests/cli/golden/compare.sh runs it into a scratch folder and
# compares every file with cmp.  A .vdb also gets NAME.vdb.info, `volbake info` without its
# file-size and library lines: the canonical dump compared when the OpenVDB library differs
# from the one that wrote the golden file (its bytes may differ across OpenVDB versions).
set -e
vb=$1
out=$2
[ -n "$vb" ] && [ -n "$out" ] || { echo "usage: make.sh VOLBAKE OUTDIR" >&2; exit 2; }
mkdir -p "$out"
cd "$out"
rm -f ./*.ktx2 ./*.vdb ./*.raw ./*.json ./*.info ./*.txt ./*.gltf ./*.bin ./*.png
run() { "$vb" "$@" --testrun -q -j 2; }
# the inputs: 10 texels across, 16 mesh segments (the files total about 300 KB)
run synth torus --resolution 10 --mesh-segments 16 -o torus
for f in rgba8 rgb10a2 rgba16f rgba32f; do
  run bake torus.gltf torus.vdb -f "$f" -o "bake_$f.ktx2"
  run bake torus.gltf torus.vdb -f "$f" -o "bake_$f.raw"
done
run bake torus.gltf torus.vdb -o bake.vdb
run bake torus.gltf torus.vdb --bitangent -o bake_bitangent.vdb
run bake torus.gltf torus.vdb --zstd -o bake_zstd.ktx2
run bake torus.gltf torus.vdb -f rgba32f --tangent gradu --seam-order 1 --fill none -o bake_seed.ktx2
for v in bake.vdb bake_bitangent.vdb; do
  "$vb" info --testrun "$v" | sed -e '1s/, [0-9]* bytes$//' -e '/written by library/d' > "$v.info"
done
# the OpenVDB library that wrote the .vdb files ("written by library X.Y")
"$vb" info --testrun bake.vdb | sed -n 's/.*written by library \([^,]*\),.*/\1/p' > openvdb_library.txt
# the inputs are made by the test again; only the bakes are golden files
rm -f torus.gltf torus.bin torus.vdb torus_normal.png
