#!/usr/bin/python3
# This file is part of volbake; see vb.h for version/license details
"""Regenerates the seed corpora of tests/fuzz/corpus/<target>/ (tests/fuzz/README.md).

usage: /usr/bin/python3 tests/fuzz/make_seeds.py VOLBAKE WORKDIR [OUTDIR]

VOLBAKE is a built volbake (build/volbake); WORKDIR a scratch directory (e.g.
build/fuzz/seedgen); OUTDIR defaults to tests/fuzz/corpus.  Needs pyopenvdb (Debian's
python3-openvdb: run with /usr/bin/python3) for the small VDB cases.  The seeds are
small valid files made by volbake itself (synth, bake), the same assets repackaged
(GLB, embedded data: URIs), hand-made files for the code paths the synthetic assets
do not reach (sparse, strips, quantization, node trees, ...), and a few near-valid
(truncated) ones.  The gltf/obj seeds start with the options byte of their target;
the raw seeds are a 4-byte .json length, the .json, then the .raw.
"""
import base64
import json
import os
import shutil
import struct
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def run(*args):
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL)


def read(path):
    with open(path, "rb") as f:
        return f.read()


class Out:
    def __init__(self, root):
        self.root = root
        for t in ("ktx2", "raw", "gltf", "obj", "vdb", "coherent"):
            d = os.path.join(root, t)
            if os.path.isdir(d):
                for name in os.listdir(d):
                    os.remove(os.path.join(d, name))
            os.makedirs(d, exist_ok=True)

    def put(self, target, name, data):
        with open(os.path.join(self.root, target, name), "wb") as f:
            f.write(data)


# ---------------------------------------------------------------- glTF helpers

def pad4(b, fill=b"\0"):
    return b + fill * (-len(b) % 4)


def glb(doc, bin_data):
    """A GLB of a glTF document (no buffer uri) and its binary chunk."""
    js = pad4(json.dumps(doc, separators=(",", ":")).encode(), b" ")
    chunks = struct.pack("<II", len(js), 0x4E4F534A) + js
    if bin_data is not None:
        b = pad4(bin_data)
        chunks += struct.pack("<II", len(b), 0x004E4942) + b
    return struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks


def data_uri(b):
    return "data:application/octet-stream;base64," + base64.b64encode(b).decode()


def embedded(gltf_path):
    """A .gltf whose buffers are data: URIs and whose images are dropped (from memory
    no external file is read)."""
    doc = json.loads(read(gltf_path))
    base = os.path.dirname(gltf_path)
    bins = []
    for buf in doc["buffers"]:
        data = read(os.path.join(base, buf["uri"]))
        bins.append(data)
        buf["uri"] = data_uri(data)
    for img in doc.get("images", []):
        img.pop("uri", None)
        img["mimeType"] = "image/png"
        img["bufferView"] = 0  # never decoded (SPEC §3.2), only a valid reference
    return doc, bins


def as_glb(gltf_path):
    doc, bins = embedded(gltf_path)
    assert len(bins) == 1
    del doc["buffers"][0]["uri"]
    return glb(doc, bins[0])


def handmade_gltf():
    """Small documents for the reader's other paths; (name, options byte, bytes)."""
    out = []
    f32 = lambda *v: struct.pack("<%df" % len(v), *v)  # noqa: E731
    tri_pos = f32(0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0)
    tri_uv = f32(0, 0, 1, 0, 0, 1, 1, 1)
    tri_nrm = f32(*([0, 0, 1] * 4))
    tri_tan = f32(*([1, 0, 0, 1] * 4))

    # strips, fans, points and lines; ubyte indices; a node tree with TRS and matrix;
    # a mirroring scale; a material whose normal map comes from an extension
    idx = bytes([0, 1, 2, 3])
    buf = tri_pos + tri_uv + tri_nrm + tri_tan + idx
    o_uv, o_nrm, o_tan, o_idx = 48, 80, 128, 192
    doc = {
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_materials_clearcoat", "KHR_texture_transform"],
        "extensionsRequired": ["KHR_texture_transform"],
        "scene": 0,
        "scenes": [{"nodes": [0, 3]}],
        "nodes": [
            {"children": [1, 2], "translation": [1, 2, 3], "rotation": [0, 0, 0.7071068, 0.7071068],
             "scale": [2, 2, 2]},
            {"mesh": 0, "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1]},
            {"mesh": 1, "scale": [-1, 1, 1]},
            {"mesh": 1},
        ],
        "meshes": [
            {"primitives": [
                {"attributes": {"POSITION": 0, "NORMAL": 2, "TEXCOORD_0": 1, "TANGENT": 3}, "indices": 4,
                 "mode": 5, "material": 0},
                {"attributes": {"POSITION": 0, "TEXCOORD_1": 1, "TANGENT": 3}, "mode": 6, "material": 1},
            ]},
            {"primitives": [
                {"attributes": {"POSITION": 0}, "mode": 0},
                {"attributes": {"POSITION": 0}, "mode": 1, "material": 0},
                {"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "TEXCOORD_1": 1, "TANGENT": 3}, "mode": 4,
                 "indices": 5, "material": 1},
            ]},
        ],
        "materials": [
            {"normalTexture": {"index": 0, "texCoord": 0,
                               "extensions": {"KHR_texture_transform": {"texCoord": 0, "scale": [2, 2]}}}},
            {"extensions": {"KHR_materials_clearcoat": {"clearcoatNormalTexture": {"index": 0, "texCoord": 1}}}},
        ],
        "textures": [{"source": 0}],
        "images": [{"bufferView": 0, "mimeType": "image/png"}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC4"},
            {"bufferView": 4, "componentType": 5121, "count": 4, "type": "SCALAR"},
            {"bufferView": 4, "componentType": 5121, "count": 3, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": o_uv, "byteLength": 32},
            {"buffer": 0, "byteOffset": o_nrm, "byteLength": 48},
            {"buffer": 0, "byteOffset": o_tan, "byteLength": 64},
            {"buffer": 0, "byteOffset": o_idx, "byteLength": 4},
        ],
        "buffers": [{"byteLength": len(buf), "uri": data_uri(buf)}],
    }
    out.append(("tree_strip_fan.gltf", 0x0B, json.dumps(doc, indent=1).encode()))

    # KHR_mesh_quantization: short positions, normalized byte normals/tangents, ushort uvs,
    # interleaved in one bufferView (byteStride), ushort indices; no scene: root nodes
    vert = b""
    for (x, y, u, v) in ((0, 0, 0, 0), (1000, 0, 65535, 0), (0, 1000, 0, 65535)):
        vert += struct.pack("<hhhh", x, y, 0, 0)        # POSITION (8, padded)
        vert += struct.pack("<bbbb", 0, 0, 127, 0)      # NORMAL (4, padded)
        vert += struct.pack("<bbbb", 127, 0, 0, -127)   # TANGENT (4)
        vert += struct.pack("<HH", u, v)                # TEXCOORD_0 (4)
    stride = 20
    idx = struct.pack("<HHH", 0, 1, 2)
    buf = vert + pad4(idx)
    doc = {
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_mesh_quantization"],
        "extensionsRequired": ["KHR_mesh_quantization"],
        "nodes": [{"mesh": 0, "scale": [0.001, 0.001, 0.001], "children": [1]}, {"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TANGENT": 2, "TEXCOORD_0": 3},
                                    "indices": 4, "material": 0}]}],
        "materials": [{"normalTexture": {"index": 0}}],
        "textures": [{}],
        "accessors": [
            {"bufferView": 0, "byteOffset": 0, "componentType": 5122, "count": 3, "type": "VEC3"},
            {"bufferView": 0, "byteOffset": 8, "componentType": 5120, "normalized": True, "count": 3, "type": "VEC3"},
            {"bufferView": 0, "byteOffset": 12, "componentType": 5120, "normalized": True, "count": 3,
             "type": "VEC4"},
            {"bufferView": 0, "byteOffset": 16, "componentType": 5123, "normalized": True, "count": 3,
             "type": "VEC2"},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(vert), "byteStride": stride},
            {"buffer": 0, "byteOffset": len(vert), "byteLength": 6},
        ],
        "buffers": [{"byteLength": len(buf)}],
    }
    out.append(("quantized.glb", 0x07, glb(doc, buf)))

    # sparse: positions without a bufferView (zeros) with sparse substitutes; uint32
    # sparse indices; a normal-mapped primitive without TANGENT (for want_tangents)
    sp_idx = struct.pack("<III", 0, 1, 2)
    sp_val = f32(0, 0, 0, 1, 0, 0, 0, 1, 0)
    buf = sp_idx + sp_val + tri_uv[:24]
    doc = {
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 0}]}],
        "materials": [{"normalTexture": {"index": 0}}],
        "accessors": [
            {"componentType": 5126, "count": 3, "type": "VEC3",
             "sparse": {"count": 3, "indices": {"bufferView": 0, "componentType": 5125},
                        "values": {"bufferView": 1}}},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 12},
            {"buffer": 0, "byteOffset": 12, "byteLength": 36},
            {"buffer": 0, "byteOffset": 48, "byteLength": 24},
        ],
        "buffers": [{"byteLength": len(buf), "uri": data_uri(buf)}],
    }
    out.append(("sparse.gltf", 0x01, json.dumps(doc).encode()))

    # refused before tinygltf: compressed geometry, an escaping uri, a view past its buffer
    doc = {"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_draco_mesh_compression"],
           "extensionsRequired": ["KHR_draco_mesh_compression"], "meshes": [], "buffers": []}
    out.append(("draco_required.gltf", 0x00, json.dumps(doc).encode()))
    doc = {"asset": {"version": "2.0"}, "buffers": [{"byteLength": 4, "uri": "..%2fsecret.bin"}]}
    out.append(("uri_escape.gltf", 0x00, json.dumps(doc).encode()))
    doc = {"asset": {"version": "2.0"},
           "bufferViews": [{"buffer": 0, "byteOffset": 2, "byteLength": 4}],
           "buffers": [{"byteLength": 4, "uri": data_uri(b"\0\0\0\0")}],
           "extensions": {"EXT_meshopt_compression": {}}}
    out.append(("view_past_buffer.gltf", 0x00, json.dumps(doc).encode()))
    return out


# ---------------------------------------------------------------- OBJ

HANDMADE_OBJ = {
    # polygons (triangulated by tinyobjloader), negative indices, v//vn, groups
    "polygons.obj": (0x01, b"""# quads, a pentagon, negative indices
mtllib none.mtl
o shape
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0.5 1.5 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vt 0.5 1
vn 0 0 1
g quad
usemtl m
s 1
f 1/1/1 2/2/1 3/3/1 4/4/1
g penta
f -5/-5/-1 -4/-4/-1 -3/-3/-1 -1/-1/-1 -2/-2/-1
"""),
    "no_normals.obj": (0x00, b"""v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
f 1 2 3
f 1 3 4
f 2 4 3
l 1 2 3
p 4
"""),
    "vertex_colors.obj": (0x05, b"""v 0 0 0 1 0 0
v 1 0 0 0 1 0
v 0 1 0 0 0 1
vt 0 0 0
vt 1 0 0
vt 0 1 0
vn 0 0 1
vp 0.5 0.5
f 1/1/1 2/2/1 3/3/1\r
# continued line \\
f 3/3/1 2/2/1 1/1/1
"""),
    "bad_index.obj": (0x00, b"v 0 0 0\nv 1 0 0\nf 1 2 3\n"),
    "non_finite.obj": (0x00, b"v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n"),
}


# ---------------------------------------------------------------- structure-aware cases
# What random mutation rarely builds (issue 10): deep nesting (just under, at and far past
# the 64-level JSON limit, in .gltf, GLB and .raw JSON), deep node chains (the 1024-level
# scene-graph limit), many primitives, huge or non-finite coordinates, out-of-range
# integers tinygltf would truncate, a GLB chunk past the end, '+' and bad % in URIs.

def triangle_doc():
    """A normal-mapped triangle with data: URI buffers (reads from memory)."""
    f32 = lambda *v: struct.pack("<%df" % len(v), *v)  # noqa: E731
    buf = f32(0, 0, 0, 1, 0, 0, 0, 1, 0) + f32(0, 0, 1, 0, 0, 1) + f32(*([0, 0, 1] * 3)) + f32(*([1, 0, 0, 1] * 3))
    return {
        "asset": {"version": "2.0"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "NORMAL": 2, "TANGENT": 3},
                                    "material": 0}]}],
        "materials": [{"normalTexture": {"index": 0}}], "textures": [{}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC4"},
        ],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24},
                        {"buffer": 0, "byteOffset": 60, "byteLength": 36}, {"buffer": 0, "byteOffset": 96, "byteLength": 48}],
        "buffers": [{"byteLength": len(buf), "uri": data_uri(buf)}],
    }, buf


def with_extras(doc, depth, open_="[", close="]"):
    """doc's JSON text with asset.extras nested `depth` levels deep."""
    text = json.dumps(doc, separators=(",", ":"))
    return text.replace('"asset":{', '"asset":{"extras":%s,' % (open_ * depth + close * depth), 1)


def structure_gltf():
    """(name, options byte, bytes) of the structure-aware glTF seeds."""
    out = []
    doc, buf = triangle_doc()
    copy = lambda: json.loads(json.dumps(doc))  # noqa: E731
    # the whole document nests 1 level, asset 2, extras 3..: 62 more is 64 in all
    for name, depth in (("deep_62.gltf", 62), ("deep_63.gltf", 63), ("deep_20000.gltf", 20000)):
        out.append((name, 0x07, with_extras(doc, depth).encode()))
    out.append(("deep_objects.gltf", 0x07, with_extras(doc, 5000, '{"a":', "}").replace(
        "}" * 5000, "null" + "}" * 5000, 1).encode()))
    g = copy()
    del g["buffers"][0]["uri"]
    js = pad4(with_extras(g, 20000).encode(), b" ")
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(buf), 0x004E4942) + buf
    out.append(("deep_20000.glb", 0x07, struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body))
    js = pad4(json.dumps(g, separators=(",", ":")).encode(), b" ")  # a GLB BIN chunk 4 bytes past the end
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(buf) + 4, 0x004E4942) + buf
    out.append(("bin_past_end.glb", 0x07, struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body))
    for name, depth in (("node_chain_1024.gltf", 1024), ("node_chain_1025.gltf", 1025)):
        n = copy()
        n["nodes"] = [{"children": [i + 1]} for i in range(depth - 1)] + [{"mesh": 0}]
        out.append((name, 0x07, json.dumps(n, separators=(",", ":")).encode()))
    m = copy()  # many primitives and instances of the same accessors
    m["meshes"][0]["primitives"] *= 300
    m["scenes"][0]["nodes"] = list(range(20))
    m["nodes"] = [{"mesh": 0, "translation": [i, 0, 0]} for i in range(20)]
    out.append(("many_primitives.gltf", 0x07, json.dumps(m, separators=(",", ":")).encode()))
    for name, node in (("scale_1e30.gltf", {"mesh": 0, "scale": [1e30, 1e30, 1e30]}),
                       ("translate_1e38.gltf", {"mesh": 0, "translation": [3e38, -3e38, 1e38]})):
        h = copy()
        h["nodes"] = [node]
        out.append((name, 0x07, json.dumps(h).encode()))
    f32 = lambda *v: struct.pack("<%df" % len(v), *v)  # noqa: E731
    big = copy()
    big_buf = f32(0, 0, 0, 3.4e38, 0, 0, 0, -3.4e38, 1e-38) + buf[36:]
    big["buffers"][0]["uri"] = data_uri(big_buf)
    out.append(("coords_huge.gltf", 0x07, json.dumps(big).encode()))
    for name, where, key, value in (("sparse_offset_2e62.gltf", "sparse", "byteOffset", 2 ** 62),
                                    ("view_offset_neg.gltf", "view", "byteOffset", -4),
                                    ("accessor_offset_float.gltf", "accessor", "byteOffset", 1.5),
                                    ("count_2e40.gltf", "accessor", "count", 2 ** 40)):
        b = copy()
        if where == "sparse":
            b["accessors"][0]["sparse"] = {"count": 1, "indices": {"bufferView": 0, "byteOffset": value,
                                                                   "componentType": 5125},
                                           "values": {"bufferView": 0}}
        elif where == "view":
            b["bufferViews"][1][key] = value
        else:
            b["accessors"][1][key] = value
        out.append((name, 0x07, json.dumps(b).encode()))
    for name, uri in (("uri_plus.gltf", "a+b.bin"), ("uri_bad_pct.gltf", "a%zz.bin"), ("uri_nl.gltf", "a%0Ab.bin")):
        u = copy()
        u["buffers"].append({"byteLength": 4, "uri": uri})
        out.append((name, 0x07, json.dumps(u).encode()))
    return out


STRUCTURE_OBJ = {
    "nan.obj": (0x01, b"v nan 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"),
    "inf_vt.obj": (0x01, b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 inf\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"),
    "garbage_number.obj": (0x00, b"v 0 0 0\nv 1x 0 0\nv 0 1 0\nvn 0 0 1e999\nf 1//1 2//1 3//1\n"),
    "coords_huge.obj": (0x00, b"v 3.4e38 0 0\nv -3.4e38 0 0\nv 0 1e-38 1e30\nf 1 2 3\n"),
}


def structure_raw(json_text, raw_bytes):
    """.raw seeds whose .json nests past the limit (a valid .json plus a deep key)."""
    t = json_text.rstrip()
    assert t.endswith(b"}")
    out = []
    for name, depth in (("deep_63.bin", 63), ("deep_20000.bin", 20000)):
        j = t[:-1] + b',"x":' + b"[" * depth + b"]" * depth + b"}\n"
        out.append((name, struct.pack("<I", len(j)) + j + raw_bytes))
    return out


# ---------------------------------------------------------------- raw

def raw_seed(json_path, raw_path):
    j = read(json_path)
    r = read(raw_path) if raw_path and os.path.exists(raw_path) else b""
    return struct.pack("<I", len(j)) + j + r


# ---------------------------------------------------------------- VDB

def tiny_vdbs(work):
    """One-texel and one-tile VEUV grids (pyopenvdb), and the one-texel file's path."""
    import pyopenvdb as vdb
    paths = []
    uv = vdb.Vec3SGrid()
    uv.name = "uv"
    uv.getAccessor().setValueOn((0, 0, 0), (0.25, 0.5, 0.0))
    zone = vdb.FloatGrid()
    zone.name = "zone"
    zone.getAccessor().setValueOn((0, 0, 0), 1.0)
    t = vdb.createLinearTransform(0.5)
    uv.transform = t
    zone.transform = t
    p = os.path.join(work, "one_texel.vdb")
    vdb.write(p, [uv, zone])
    paths.append(p)
    u, v = vdb.FloatGrid(), vdb.FloatGrid()
    u.name, v.name = "u", "v"
    u.fill((0, 0, 0), (7, 7, 7), 0.5)  # one 8^3 tile after pruning
    v.getAccessor().setValueOn((9, 0, 0), 0.25)
    p = os.path.join(work, "uv_pair_tile.vdb")
    vdb.write(p, [u, v])
    paths.append(p)
    return paths


def coherent_record(flags, corners, f, n, len_n, P, N, ax):
    """One input of the coherent target (tests/fuzz/fuzz_coherent.c): flags, then floats."""
    vals = [c for corner in corners for c in corner] + list(f) + list(n) + [len_n]
    vals += [x for m in (P, N, ax) for row in m for x in row]
    return bytes([flags]) + struct.pack("<%df" % len(vals), *vals)


def coherent_seeds():
    """Footprints eval and the seam fit meet: a chart interior, a seam between two charts,
    a mirror cut (opposite w), corners on another sheet (heights), empty corners, and
    non-finite and huge texels."""
    P = ((0, 0, 0), (1, 0, 0), (0, 1, 0))
    N = ((0, 0, 1), (0, 0, 1), (0, 0, 1))
    ax = ((8, 0, 0), (0, 8, 0), (0, 0, 8))
    n = (0, 0, 1)
    f = (0.3, 0.6, 0.5)
    one = [(1, 0, 0, 1)] * 8
    seam = [(1, 0, 0, 1) if k & 1 else (0, 1, 0, 0.75) for k in range(8)]
    mirror = [(1, 0, 0, 1) if k & 2 else (1, 0, 0, -0.9) for k in range(8)]
    sheet = [(1, 0, 0, 0.5 + (16 * 31 + (31 if k & 4 else 15)) / 2048.0) for k in range(8)]
    empty = [(0, 0, 0, 0) if k % 3 else (0.6, 0.8, 0, 1) for k in range(8)]
    bad = [(float("nan"), 0, 0, 1), (float("inf"), 0, 0, 1), (1, 0, 0, float("nan")), (1, 0, 0, float("inf")),
           (3e38, 3e38, 0, -1), (1e-38, 0, 0, 1), (0, 0, 1, 1), (1, 0, 0, -float("inf"))]
    yield "interior", coherent_record(0, one, f, n, 1.0, P, N, ax)
    yield "seam", coherent_record(0, seam, f, n, 1.0, P, N, ax)
    yield "mirror_face_normal", coherent_record(2, mirror, f, n, 1.0, P, N, ax)
    yield "sheet_heights", coherent_record(1, sheet, (0.5, 0.5, 0.5), n, 1.0, P, N, ax)
    yield "empty_no_set", coherent_record(4, empty, (1, 0, 0), n, 1.0, P, N, ax)
    flat = ((0, 0, 0), (0, 0, 0), (0, 0, 0))
    nan_axis = ((float("nan"), 0, 0), (0, 8, 0), (0, 0, 8))
    yield "nonfinite", coherent_record(1, bad, (float("nan"), 2, -1), (0, 1e-30, 1), float("inf"), flat, N, nan_axis)


def put_structure(out, raw_json, raw_bytes):
    for name, opt, data in structure_gltf():
        out.put("gltf", "st_" + name, bytes([opt]) + data)
    for name, (opt, data) in STRUCTURE_OBJ.items():
        out.put("obj", "st_" + name, bytes([opt]) + data)
    for name, data in structure_raw(raw_json, raw_bytes):
        out.put("raw", "st_" + name, data)
    for name, data in coherent_seeds():
        out.put("coherent", name, data)


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    volbake = os.path.abspath(sys.argv[1])
    work = os.path.abspath(sys.argv[2])
    out = Out(sys.argv[3] if len(sys.argv) == 4 else os.path.join(HERE, "corpus"))
    if os.path.isdir(work):
        shutil.rmtree(work)
    os.makedirs(work)
    w = lambda name: os.path.join(work, name)  # noqa: E731
    vb = lambda cmd, *a: run(volbake, cmd, "-q", "--testrun", *a)  # noqa: E731

    # assets: small meshes and grids
    vb("synth", "torus", "--resolution", "8", "--mesh-segments", "8", "--obj", "-o", w("torus"))
    vb("synth", "sphere", "--resolution", "6", "--mesh-segments", "8", "--mirror", "--band", "1", "--obj",
       "-o", w("sphere"))
    vb("synth", "cylinder", "--resolution", "5", "--mesh-segments", "8", "--skew", "0.5", "--rotate", "--band",
       "2", "--zones", "3", "-o", w("cyl"))
    vb("synth", "blob", "--mesh-segments", "16", "--obj", "-o", w("blob"))
    one_texel, uv_pair_tile = tiny_vdbs(work)

    # ktx2: the four packings, zstd or not, a 1x1x1 texture, near-valid truncations
    vb("bake", w("torus.gltf"), w("torus.vdb"), "-o", w("torus_rgba8.ktx2"))
    vb("bake", "-f", "rgb10a2", w("sphere.gltf"), w("sphere.vdb"), "-o", w("sphere_rgb10a2.ktx2"))
    vb("bake", "-f", "rgba16f", "--zstd=3", w("cyl.gltf"), w("cyl.vdb"), "-o", w("cyl_rgba16f_zstd.ktx2"))
    vb("bake", "-f", "rgba32f", "--zstd", w("sphere.gltf"), w("sphere.vdb"), "-o", w("sphere_rgba32f_zstd.ktx2"))
    for f in ("rgba8", "rgb10a2", "rgba16f", "rgba32f"):
        vb("bake", "-f", f, "--no-mesh", one_texel, "-o", w("one_%s.ktx2" % f))
    vb("bake", "-f", "rgba8", "--zstd=1", "--no-mesh", one_texel, "-o", w("one_rgba8_zstd.ktx2"))
    for name in ("torus_rgba8", "sphere_rgb10a2", "cyl_rgba16f_zstd", "sphere_rgba32f_zstd", "one_rgba8",
                 "one_rgb10a2", "one_rgba16f", "one_rgba32f", "one_rgba8_zstd"):
        out.put("ktx2", name + ".ktx2", read(w(name + ".ktx2")))
    k = read(w("one_rgba16f.ktx2"))
    out.put("ktx2", "truncated_level.ktx2", k[:-3])
    out.put("ktx2", "header_only.ktx2", k[:104])

    # raw: .json + .raw of each packing; a .json whose .raw is missing
    vb("bake", "-f", "rgba32f", w("sphere.gltf"), w("sphere.vdb"), "-o", w("sphere_rgba32f.raw"))
    vb("bake", "-f", "rgb10a2", w("torus.obj"), w("torus.vdb"), "-o", w("torus_rgb10a2.raw"))
    vb("bake", "-f", "rgba16f", "--no-mesh", w("sphere.vdb"), "-o", w("sphere_rgba16f.raw"))
    for f in ("rgba8", "rgb10a2", "rgba16f", "rgba32f"):
        vb("bake", "-f", f, "--no-mesh", one_texel, "-o", w("one_%s.raw" % f))
    for name in ("sphere_rgba32f", "torus_rgb10a2", "sphere_rgba16f", "one_rgba8", "one_rgb10a2", "one_rgba16f",
                 "one_rgba32f"):
        out.put("raw", name + ".bin", raw_seed(w(name + ".json"), w(name + ".raw")))
    out.put("raw", "json_only.bin", raw_seed(w("one_rgba8.json"), None))
    out.put("raw", "short_raw.bin", raw_seed(w("one_rgba32f.json"), None) + b"\0" * 15)

    # gltf: options byte + file; .gltf with data: URIs, .glb, hand-made documents
    for name, opt in (("torus", 0x07), ("sphere", 0x03), ("cyl", 0x0D), ("blob", 0x01)):
        doc, _ = embedded(w(name + ".gltf"))
        out.put("gltf", name + ".gltf", bytes([opt]) + json.dumps(doc, indent=1).encode())
    out.put("gltf", "torus.glb", bytes([0x05]) + as_glb(w("torus.gltf")))
    out.put("gltf", "blob.glb", bytes([0x1B]) + as_glb(w("blob.gltf")))
    for name, opt, data in handmade_gltf():
        out.put("gltf", name, bytes([opt]) + data)

    # obj: options byte + file
    for name, opt in (("torus", 0x01), ("sphere", 0x00), ("blob", 0x05)):
        out.put("obj", name + ".obj", bytes([opt]) + read(w(name + ".obj")))
    for name, (opt, data) in HANDMADE_OBJ.items():
        out.put("obj", name, bytes([opt]) + data)
    put_structure(out, read(w("one_rgba8.json")), read(w("one_rgba8.raw")))

    # vdb: VEUV grids (Int32 and float zones, u+v, tiles), a tangent output, truncations
    vb("bake", "--no-mesh", one_texel, "-o", w("one_tangent.vdb"))
    for p in (w("sphere.vdb"), w("cyl.vdb"), one_texel, uv_pair_tile, w("one_tangent.vdb")):
        out.put("vdb", os.path.basename(p), read(p))
    s = read(one_texel)
    out.put("vdb", "truncated.vdb", s[: len(s) * 2 // 3])
    out.put("vdb", "header_only.vdb", s[:64])
    cases = os.path.join(work, "cases")
    run("/usr/bin/python3", os.path.join(HERE, "..", "tools", "make_vdb_cases.py"), cases)
    for name in ("zone_int.vdb", "zone_tile.vdb", "tile_limit.vdb", "uv_tile.vdb", "frustum.vdb"):
        out.put("vdb", "case_" + name, read(os.path.join(cases, name)))


if __name__ == "__main__":
    main()
