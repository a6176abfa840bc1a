# every value check is a usage error (exit 2) with one line naming the option
n=0
for args in "--seam-order 3" "--fill some" "--tangent bitan" "--pad -1" "--uv-origin middle" "--zstd=99" "-j 0" "--max-texels 0"; do
  $VB bake $args --no-mesh g.vdb -o o.ktx2 2>err.txt
  rc=$?
  [ "$rc" = 2 ] || { echo "$args: exit $rc"; exit 1; }
  head -n1 err.txt | grep -q "^volbake bake: error: " || { echo "$args: bad message"; cat err.txt; exit 1; }
  n=$((n + 1))
done
$VB synth torus --resolution 2 -o x 2>/dev/null; [ $? = 2 ] || exit 1
$VB synth donut -o x 2>/dev/null; [ $? = 2 ] || exit 1
echo "$n checked"
