# A stored world->texture matrix that is all zero, projective, singular or not finite
# (the KTX2 key volbake.worldToTexture, the .raw report's "world_to_texture") is an input
# error for every reader (info, diff, eval): exit 3 naming the file, not a texture whose
# samples all fall outside and an eval that "passes" with nothing measured (issue 10 item 15).
set -e
$VB synth torus --resolution 12 -q -o t
$VB bake t.gltf t.vdb -o o.ktx2 -q
$VB bake t.gltf t.vdb -o o.raw -f rgba32f -q
cat > edit.py <<'EOP'
import json, sys
kind, src, dst = sys.argv[1:4]
if src.endswith('.ktx2'):
    b = bytearray(open(src, 'rb').read())
    key = b'volbake.worldToTexture\0'
    i = b.index(key) + len(key)
    j = b.index(b'\0', i)
    toks = bytes(b[i:j]).decode().split(' ')
    if kind == 'zero':
        toks = ['0' * len(t) for t in toks]
    elif kind == 'projective':
        assert toks[3] == '0'
        toks[3] = '1'
    elif kind == 'singular':  # the first column (x's image) zero
        toks[0:3] = ['0' * len(t) for t in toks[0:3]]
    v = ' '.join(toks).encode()
    assert len(v) == j - i
    b[i:j] = v
    open(dst, 'wb').write(b)
else:
    r = json.load(open(src))
    m = r['world_to_texture']
    if kind == 'zero':
        m = [0] * 16
    elif kind == 'projective':
        m[3] = 0.25
    elif kind == 'singular':
        m[0] = m[1] = m[2] = 0
    r['world_to_texture'] = m
    json.dump(r, open(dst, 'w'))
EOP
fail() { # exit 3, one line naming $1
  f=$1; shift
  rc=0; "$@" > /dev/null 2> err.txt || rc=$?
  [ "$rc" = 3 ] || { echo "$*: exit $rc"; cat err.txt; exit 1; }
  grep -q "error: $f: .*orld.*exture.* is " err.txt || { echo "$*"; cat err.txt; exit 1; }
}
for kind in zero projective singular; do
  $PY edit.py $kind o.ktx2 bad.ktx2
  fail bad.ktx2 $VB info bad.ktx2
  fail bad.ktx2 $VB diff bad.ktx2 o.ktx2
  fail bad.ktx2 $VB eval t.gltf t.vdb bad.ktx2
  cp o.raw bad.raw
  $PY edit.py $kind o.json bad.json
  fail bad.json $VB info bad.raw
  fail bad.json $VB diff o.ktx2 bad.raw
  fail bad.json $VB eval t.gltf t.vdb bad.raw
done
# the originals are fine
$VB info o.ktx2 > /dev/null
$VB eval t.gltf t.vdb o.raw > /dev/null
