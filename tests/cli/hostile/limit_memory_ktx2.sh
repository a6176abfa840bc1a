# A small KTX2 can declare a huge texture (issue 10 item 11): its declared size is checked
# against the memory budget before anything is allocated or inflated, so `info` and
# `diff A A` exit 5 at once, naming the file, what it needs and the limit.
set -e
$VB synth torus --resolution 16 -q -o t
$VB bake t.gltf t.vdb -o t.ktx2 --zstd=1 -q
# huge.py IN OUT N: OUT = IN declaring N^3 texels, its level a zstd frame of RLE blocks
# (128 KiB of zeros in 4 bytes each) that really holds N^3 * 4 bytes
cat > huge.py <<'PY'
import struct, sys
src, out, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
d = bytearray(open(src, "rb").read())
raw = n * n * n * 4  # rgba8
frame = bytearray(struct.pack("<IB", 0xFD2FB528, 0xE0) + struct.pack("<Q", raw))
left, block = raw, 128 * 1024
while left:
    size = min(left, block)
    left -= size
    frame += struct.pack("<I", (size << 3) | (1 << 1) | (left == 0))[:3] + b"\0"
off = struct.unpack_from("<Q", d, 80)[0]
struct.pack_into("<3I", d, 20, n, n, n)
struct.pack_into("<I", d, 44, 2)  # zstd
struct.pack_into("<3Q", d, 80, off, len(frame), raw)
open(out, "wb").write(bytes(d[:off]) + bytes(frame))
PY
$PY huge.py t.ktx2 big.ktx2 1024
[ "$(wc -c < big.ktx2)" -lt 200000 ]
for cmd in "info big.ktx2" "diff big.ktx2 big.ktx2"; do
  set +e
  timeout 20 $VB $cmd --max-memory 1G > out.txt 2> err.txt; rc=$?
  set -e
  [ "$rc" = 5 ] || { echo "$cmd: exit $rc"; cat err.txt; exit 1; }
  [ "$(wc -l < err.txt)" = 1 ]
  grep -q "big.ktx2: needs 4.0 GiB of texture memory, over the 1.0 GiB limit (--max-memory)" err.txt
done
# with no --max-memory the default (half of physical memory) holds: 2048^3 = 32 GiB
half=$(awk '/^MemTotal:/ { print int($2 / 2 / 1048576) }' /proc/meminfo)
if [ "$half" -lt 32 ]; then
  $PY huge.py t.ktx2 bigger.ktx2 2048
  set +e
  timeout 20 $VB info bigger.ktx2 > out.txt 2> err.txt; rc=$?
  set -e
  [ "$rc" = 5 ] && grep -q "bigger.ktx2: needs 32.0 GiB of texture memory, over the .* limit (half of physical memory" err.txt
fi
# the real file still reads, with and without a ceiling
$VB info t.ktx2 --max-memory 16M > /dev/null
$VB diff t.ktx2 t.ktx2 | grep -q "^result: identical$"
