# eval decodes heights from |w| as README tells loaders: only when the texture's
# volbake.wCode is side+height.  An rgba16f texture without the key (baked before it: its
# |w| may hold the side alone) is evaluated without heights, exactly as one whose key says
# side, with one note on stderr (not a warning); with the key, the same texels are
# evaluated with heights, and the near-seam figures differ (synth blob at 32).
set -e
$VB synth blob -q -o blob
$VB encode blob.gltf -o g.vdb --resolution 32 -q
$VB bake blob.gltf g.vdb -o t.raw -f rgba16f -q
e() { $VB eval blob.gltf g.vdb t.raw --ref uv --samples 20000 --json "$@"; }
e > on.json 2> on.err
$PY - <<'PY'
import json
j = json.load(open("t.json"))
assert j["report"]["w_code"] == "side+height", j["report"].get("w_code")
j["report"]["w_code"] = "side"; json.dump(j, open("t.json", "w"))
PY
e > side.json 2> side.err
$PY - <<'PY'
import json
j = json.load(open("t.json")); del j["report"]["w_code"]; json.dump(j, open("t.json", "w"))
PY
e > none.json 2> none.err
$VB info t.raw | grep -q '^  w code            absent'
$PY - <<'PY'
import json
on, side, none = (json.load(open(n + ".json")) for n in ("on", "side", "none"))
fig = lambda j: (j["angle_deg"], j["near_seam"]["angle_deg"], j["handedness_agreement"])
assert fig(none) != fig(on), "a keyless texture must be evaluated without heights"
assert fig(none) == fig(side), (fig(none), fig(side))
assert fig(on)[1]["mean"] < fig(none)[1]["mean"], (fig(on)[1], fig(none)[1])
assert (on["w_code"], on["heights"]) == ("side+height", True), (on["w_code"], on["heights"])
assert (side["w_code"], side["heights"]) == ("side", False), (side["w_code"], side["heights"])
assert (none["w_code"], none["heights"]) == (None, False), (none["w_code"], none["heights"])
assert none["warnings"] == on["warnings"] == side["warnings"], (none["warnings"], on["warnings"])
err = open("none.err").read().splitlines()
notes = [l for l in err if "volbake.wCode" in l]
assert len(notes) == 1 and "note:" in notes[0] and "without heights" in notes[0], err
assert not any("volbake.wCode" in l for l in open("on.err").read().splitlines() + open("side.err").read().splitlines())
PY
echo ok
