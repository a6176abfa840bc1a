# A NaN zone value in a FloatGrid zone is an input error like Inf or 1.5 (SPEC §3.1:
# non-integral zone values), wherever it is stored: an active or inactive leaf voxel, a
# tile, the background; exit 3 naming the file and the texel (issue 10 item 15).
set -e
cat > mk.py <<'EOP'
import sys
import pyopenvdb as vdb
path, where, value = sys.argv[1], sys.argv[2], float(sys.argv[3])
uv = vdb.Vec3SGrid(); uv.name = 'uv'
z = vdb.FloatGrid(background=value if where == 'background' else 0.0); z.name = 'zone'
a, b = uv.getAccessor(), z.getAccessor()
for i in range(4):
    a.setValueOn((i, 0, 0), (0.1 * i, 0.2, 0)); b.setValueOn((i, 0, 0), 1.0)
if where == 'voxel': b.setValueOn((2, 0, 0), value)
if where == 'inactive': b.setValueOff((2, 0, 0), value)
if where == 'tile': z.fill((8, 0, 0), (15, 7, 7), value)
vdb.write(path, grids=[uv, z])
EOP
for v in nan -nan inf; do
  for where in voxel inactive tile background; do
    $PY mk.py z.vdb $where $v
    for cmd in "info z.vdb" "bake --no-mesh z.vdb -o o.ktx2"; do
      rc=0; $VB $cmd > /dev/null 2> err.txt || rc=$?
      [ "$rc" = 3 ] || { echo "$v $where $cmd: exit $rc"; cat err.txt; exit 1; }
      case $where in
        background) grep -q "error: z.vdb: grid \`zone\`: background -*$v is not 0" err.txt ;;
        tile) grep -q "error: z.vdb: grid \`zone\`: zone value -*$v is not an integer at texel (8,0,0) (a tile of 512 texels)" err.txt ;;
        *) grep -q "error: z.vdb: grid \`zone\`: zone value -*$v is not an integer at texel (2,0,0)" err.txt ;;
      esac || { echo "$v $where"; cat err.txt; exit 1; }
    done
  done
done
[ ! -e o.ktx2 ]
