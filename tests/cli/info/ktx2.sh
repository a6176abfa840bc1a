# info on a .ktx2: header, level index, DFD and keys as written, and texel statistics
set -e
$VB synth torus --resolution 16 -q -o t
$VB bake t.gltf t.vdb -o out.ktx2 --json > bake.json
$VB bake t.gltf t.vdb -o z.ktx2 -f rgba16f --zstd --tangent gradu -q
$VB info out.ktx2 > info.txt
grep -q "^  vkFormat          38 VK_FORMAT_R8G8B8A8_SNORM (typeSize 1)$" info.txt
grep -q "^  KTXorientation = rdi$" info.txt
$VB info out.ktx2 --json > info.json
$VB info z.ktx2 --json=mini > z.json
$PY - <<'PY'
import json, os
b = json.load(open("bake.json")); r = json.load(open("info.json")); z = json.load(open("z.json"))
k = r["ktx2"]
assert r["kind"] == "ktx2" and r["bytes"] == os.path.getsize("out.ktx2")
assert k["vk_format"] == 38 and k["vk_format_name"] == "VK_FORMAT_R8G8B8A8_SNORM" and k["type_size"] == 1, k
assert [k["pixel_width"], k["pixel_height"], k["pixel_depth"]] == b["grid"]["dims"], (k, b["grid"])
assert k["layer_count"] == 0 and k["face_count"] == 1 and k["level_count"] == 1, k
assert k["supercompression"] == 0 and k["supercompression_name"] == "none"
assert k["index"]["dfd_offset"] == 80 + 24 and k["index"]["dfd_length"] == 92, k["index"]
assert k["index"]["kvd_offset"] == 104 + 92 and k["level0"]["offset"] % 4 == 0, k
d = k["dfd"]
assert d["version"] == 2 and d["color_model_name"] == "RGBSDA" and d["transfer_name"] == "linear", d
assert d["bytes_plane"][0] == 4 and d["texel_block"] == [1, 1, 1, 1], d
assert [s["bit_offset"] for s in d["samples"]] == [0, 8, 16, 24], d["samples"]
assert [s["channel"] for s in d["samples"]] == [0, 1, 2, 15] and all(s["qualifiers"] == ["SIGNED"] for s in d["samples"])
assert r["keys"]["KTXorientation"] == "rdi" and r["keys"]["volbake.tangent"] == "dpdu", r["keys"]
assert r["keys"]["volbake.indexMin"] == " ".join(map(str, b["grid"]["index_min"]))
t = r["texels"]
assert t["present"] == b["texels"]["baked"] > 0 and t["total"] == t["present"] + t["empty"], t
assert t["handedness_positive"] + t["handedness_negative"] == t["present"] and t["nonfinite"] == 0, t
assert r["texture"]["dims"] == b["grid"]["dims"] and r["texture"]["index_min"] == b["grid"]["index_min"]
zk = z["ktx2"]
assert zk["supercompression"] == 2 and zk["supercompression_name"] == "zstd" and zk["vk_format"] == 97, zk
assert zk["level0"]["length"] < zk["level0"]["uncompressed_length"], zk["level0"]
assert all(s["qualifiers"] == ["SIGNED", "FLOAT"] for s in zk["dfd"]["samples"])
assert z["texture"]["tangent"] == "gradu" and z["texels"]["present"] == t["present"], z["texture"]
PY
