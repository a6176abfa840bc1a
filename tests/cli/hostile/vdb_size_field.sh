# A flipped bit in a chunk length makes OpenVDB ask for terabytes (tests/fuzz/README.md K2):
# that is a corrupt file, exit 3 naming it, not "out of memory" (exit 5); a real memory
# limit (--max-memory) is still exit 5.
set -e
cp "$ROOT/tests/fuzz/isolated/vdb/grid_flip_9191_2_huge_chunk.vdb" g.vdb
cp "$ROOT/tests/fuzz/isolated/vdb/tangent_flip_9285_0_huge_chunk.vdb" t.vdb
for cmd in "info g.vdb" "bake --no-mesh g.vdb -o o.ktx2" "info t.vdb"; do
  rc=0; $VB $cmd > /dev/null 2> err.txt || rc=$?
  [ "$rc" = 3 ] || { echo "$cmd: exit $rc"; cat err.txt; exit 1; }
  case "$VOLBAKE" in
    */asan/*) # ASan's operator new aborts on such a size instead of throwing bad_alloc: the
              # helper dies, which is the same exit 3 naming the file
      grep -q "error: [gt].vdb: corrupt \(OpenVDB\|VDB\) file" err.txt || { cat err.txt; exit 1; } ;;
    *) grep -q "error: [gt].vdb: corrupt VDB file (a stored size asks for more memory than any valid file needs)" err.txt ||
         { cat err.txt; exit 1; } ;;
  esac
done
[ ! -e o.ktx2 ]
