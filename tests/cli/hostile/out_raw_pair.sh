# issue 10 item 5: the .json records the .raw's size and CRC-32; an interruption between the
# two renames (simulated: a new .raw next to the old .json), a truncated or a flipped .raw
# is invalid input for info, diff and eval (exit 3, naming both files), and the up-to-date
# check bakes such a pair again instead of calling it up to date.
set -e
$VB synth torus --resolution 16 -q -o t
$VB bake t.gltf t.vdb -o o.raw -q
$PY -c "
import json, zlib
j = json.load(open('o.json')); d = open('o.raw', 'rb').read()
assert j['raw_size'] == len(d) and j['raw_crc32'] == '%08x' % zlib.crc32(d), j"
cp o.json old.json; cp o.raw good.raw
$VB bake t.gltf t.vdb -o o.raw -q --pad 1   # same dims and size, other texels
cp old.json o.json                          # the .json's rename never happened
for cmd in "info o.raw" "diff o.raw good.raw" "eval t.gltf t.vdb o.raw"; do
  rc=0; $VB $cmd > out.txt 2> e.txt || rc=$?
  [ $rc = 3 ] && grep -q 'o.raw: does not belong with o.json' e.txt || { echo "$cmd: $rc"; cat e.txt; exit 11; }
done
# the up-to-date check: the recorded inputs match this bake, the texels do not
$VB bake t.gltf t.vdb -o o.raw > b.txt 2>&1
grep -q 'texels baked' b.txt || { cat b.txt; exit 12; }
cmp o.raw good.raw
$VB info o.raw -q > /dev/null
# one flipped byte (same size), then a truncated .raw
$PY -c "
d = bytearray(open('o.raw', 'rb').read()); d[len(d) // 2] ^= 0x40; open('o.raw', 'wb').write(d)"
rc=0; $VB info o.raw > out.txt 2> e.txt || rc=$?
[ $rc = 3 ] && grep -q 'o.raw: does not belong with o.json' e.txt || { cat e.txt; exit 13; }
head -c 1000 good.raw > o.raw
rc=0; $VB info o.raw > out.txt 2> e.txt || rc=$?
[ $rc = 3 ] && grep -q 'o.raw.*o.json' e.txt || { cat e.txt; exit 14; }
