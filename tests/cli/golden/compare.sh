# The golden bake outputs (tests/golden/make.sh, issue 11): every container and packing,
# --zstd, --bitangent and the seed algorithm, baked again with --testrun and compared
# byte for byte.  A .vdb written by another OpenVDB library than the golden one is
# compared through its canonical dump (NAME.vdb.info) only.  After a deliberate change of
# an output format: `make golden`, and say why in the commit.
set -e
golden="$ROOT/tests/golden/files"
sh "$ROOT/tests/golden/make.sh" "$VOLBAKE" out
(cd "$golden" && ls) > want.txt
(cd out && ls) > got.txt
if ! cmp -s want.txt got.txt; then
  echo "the golden files are not the ones made:" >&2
  diff want.txt got.txt >&2 || true
  exit 1
fi
same_vdb=0
cmp -s out/openvdb_library.txt "$golden/openvdb_library.txt" && same_vdb=1
bad=""
for f in $(cat got.txt); do
  case "$f" in *.vdb) [ "$same_vdb" = 1 ] || continue ;; esac
  cmp -s "out/$f" "$golden/$f" || bad="$bad $f"
done
if [ -n "$bad" ]; then
  echo "differ from tests/golden/files (make golden if the change is deliberate):$bad" >&2
  exit 1
fi
echo "$(wc -l < got.txt) golden files identical"
