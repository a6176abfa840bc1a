# A .vdb whose grids share one tree (an instance: io::File's default for a shallow copy)
# is refused with one line naming the file, the instance and its parent, exit 3 (SPEC §6),
# not as a "truncated or corrupt" file; nothing is written.
set -e
$PY - <<'PYEOF'
import pyopenvdb as vdb
uv = vdb.Vec3SGrid()
uv.name = "uv"
a = uv.getAccessor()
a.setValueOn((0, 0, 0), (0.25, 0.5, 0.0))
a.setValueOn((1, 0, 0), (0.5, 0.5, 0.0))
zone = vdb.FloatGrid()
zone.name = "zone"
zone.getAccessor().setValueOn((0, 0, 0), 1.0)
zone.getAccessor().setValueOn((1, 0, 0), 1.0)
copy = zone.copy()  # shares zone's tree: written as an instance of it
copy.name = "zone_copy"
vdb.write("g.vdb", [uv, zone, copy])
PYEOF
for cmd in "info g.vdb" "bake --no-mesh g.vdb -o o.ktx2"; do
  rc=0; $VB $cmd > /dev/null 2> err.txt || rc=$?
  [ "$rc" = 3 ] || { echo "$cmd: exit $rc"; cat err.txt; exit 1; }
  [ "$(wc -l < err.txt)" = 1 ] || { cat err.txt; exit 1; }
  grep -q "error: g.vdb: grid \`zone_copy\` is an instance of grid \`zone\` (the two share one tree)" err.txt ||
    { cat err.txt; exit 1; }
done
[ ! -e o.ktx2 ]
