# make samples regenerates the shipped samples byte for byte
set -e
sh "$ROOT/samples/make-samples.sh" "$VOLBAKE" new
for f in "$ROOT"/samples/*.gltf "$ROOT"/samples/*.bin "$ROOT"/samples/*.vdb "$ROOT"/samples/*.png; do
  cmp "$f" "new/$(basename "$f")"
done
