# Issue 14's targets on a real production asset: Keenan Crane's spot (tests/assets, CC0; 14 uv
# charts, 2 mirrored; no normal map: --all-primitives), encoded at the issue's 256, baked
# rgba16f, measured by `eval --ref uv` (area samples, the README's coherent fetch) against the
# mesh's own per-vertex MikkTSpace TANGENT (the baseline row).  The issue's thresholds, exactly:
#   mean <= 1.5 x the baseline's mean       measured 1.030 against 1.5 x 3.011 = 4.52
#   near-seam mean <= 3 x the interior's    measured 1.851 / 0.988 = 1.87x
#   handedness agreement >= 0.99            measured 0.99998
#   zones <= 1.25 x charts (encode)         measured 14 / 14
#   no NaN (eval's samples, every texel)    0
#   the same .ktx2 bytes at -j1 and -j2
# What fails them (measured on this grid): the seed's algorithm, `--tangent gradu --seam-order 1
# --fill none`, the near-seam ratio (5.19 / 1.19 = 4.35x; its baseline row is against gradu's
# reference, 11.46); `bake --no-mesh` (w = +1 on the mirrored charts) handedness 0.977 and
# 7.0x.  --seam-fit off passes (2.18x).  The mean holds by 4.4x: even a 32^3 grid keeps it
# (3.68 against 4.52).  Zones are 14 / 14 at 32..256 and in every encode since the seed: here
# that target is a guard only.
# 256, not lower: the targets are stated at 256, and lower is no closer to failing (128: mean
# 1.71, 1.79x; 64: 2.63, 2.01x); 256 costs about 25 s on two loaded cores (encode 8 s, two
# bakes 4 s each, eval 4 s).
set -e
a="$ROOT/tests/assets/spot_mikk.glb"
$VB encode "$a" -o g.vdb --resolution 256 --json -q > encode.json
$VB bake "$a" g.vdb -o t.ktx2 -f rgba16f --all-primitives -q -j 2
$VB bake "$a" g.vdb -o t1.ktx2 -f rgba16f --all-primitives -q -j 1
cmp t.ktx2 t1.ktx2
$VB eval "$a" g.vdb t.ktx2 --ref uv --all-primitives --json -q > eval.json
$PY - <<'PY'
import json, struct
import numpy
enc, ev = json.load(open("encode.json")), json.load(open("eval.json"))
base = ev["baseline"]
mean, near, interior = (s["angle_deg"]["mean"] for s in (ev, ev["near_seam"], ev["interior"]))
zones, charts = enc["grid"]["zones"], enc["charts"]["count"]
print("mean %.3f (baseline %.3f: %.2fx), near-seam %.3f / interior %.3f = %.2fx, handedness %.5f, zones %d / charts %d"
      % (mean, base["angle_deg"]["mean"], mean / base["angle_deg"]["mean"], near, interior, near / interior,
         ev["handedness_agreement"], zones, charts))
assert ev["fetch"] == "coherent" and ev["sample_mode"] == "area" and ev["samples"] == ev["measured"], ev
assert base["measured"] == ev["measured"] and base["nan"] == 0, base  # the TANGENT row is there, whole
assert ev["near_seam"]["samples"] > 1000 and ev["interior"]["samples"] > 1000, ev
assert charts == 14  # the asset's layout: a different file would need other figures above
targets = [("mean <= 1.5 x the baseline's", mean <= 1.5 * base["angle_deg"]["mean"]),
           ("near-seam mean <= 3 x the interior's", near <= 3.0 * interior),
           ("handedness >= 0.99", ev["handedness_agreement"] >= 0.99),
           ("zones <= 1.25 x charts", zones <= 1.25 * charts),
           ("no NaN", ev["nan"] == 0 and ev["near_seam"]["nan"] == 0)]
missed = [what for what, held in targets if not held]
assert not missed, missed  # each target named: one run says every miss
# every texel finite (KTX2: the level index's first entry is at byte 80, its offset and length)
data = open("t.ktx2", "rb").read()
offset, length = struct.unpack_from("<QQ", data, 80)
texels = numpy.frombuffer(data, dtype="<f2", count=length // 2, offset=offset)
assert length == 8 * ev["dims"][0] * ev["dims"][1] * ev["dims"][2], (length, ev["dims"])
assert numpy.isfinite(texels).all()
PY
