# SPEC §4: results do not depend on the voxel size (any size the input format can express).
# Two world quantities were kept as floats and overflowed past FLT_MAX at voxels over ~1e19:
# the bake's search for each texel's closest triangle (a distance squared: every one inf, so
# the last triangle in range gave the shading normal: 6.8 deg mean off the scale-1 bake at
# 2^80) and the seam fit's sample areas (every weight inf, the fit a silent no-op).  Both are
# now scaled by a power of two near 1 / voxel^2 (exact: the same bytes at every scale).  The
# same mesh and grid at scale 1, 2^80 and 2^100 bake to the same texels, fit on and off.
set -e
$VB synth blob --mesh-segments 64 --obj -q -o b
# s0.obj, s80.obj, s100.obj: b.obj's float32 positions, written exactly, times 2^e
$PY - <<'PY'
import struct
lines = open("b.obj").read().splitlines()
for e in (0, 80, 100):
    with open("s%d.obj" % e, "w") as f:
        for ln in lines:
            if ln.startswith("v "):
                xyz = [struct.unpack("<f", struct.pack("<f", float(x)))[0] * 2.0 ** e for x in ln.split()[1:4]]
                ln = "v %r %r %r" % tuple(xyz)
            f.write(ln + "\n")
PY
for s in s0 s80 s100; do
  $VB encode $s.obj -o $s.vdb --resolution 32 -q
  $VB bake $s.obj $s.vdb -o $s.raw -f rgba32f -q --json=mini > $s.report
  $VB bake $s.obj $s.vdb -o $s.off.raw -f rgba32f -q --seam-fit off
done
$PY -c '
import json
f = [json.load(open(s + ".report"))["seam_fit"] for s in ("s0", "s80", "s100")]
assert f[0]["texels"] > 0 and f[0] == f[1] == f[2], f'
for s in s80 s100; do
  cmp s0.off.raw $s.off.raw
  cmp s0.raw $s.raw
done
