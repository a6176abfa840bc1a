#!/usr/bin/python3
# This file is part of volbake; see vb.h for version/license details
"""Independent reader of .vdb files for the volbake tests (Debian's pyopenvdb + numpy).

usage: vdbcheck.py dump FILE.vdb
       vdbcheck.py compare-raw TANGENT.vdb OUT.raw
       vdbcheck.py seed VEUV.vdb OUT.raw [--tol 1e-5]
       vdbcheck.py compare-veuv A.vdb B.vdb [--wrap]

Exit status: 0 success, 1 mismatch, 2 usage or read error.  Results (JSON) go to
stdout, diagnostics to stderr.

pyopenvdb 10 has no Int32Grid binding.  An Int32 grid is read as a FloatGrid: its
type name in the grid descriptor ("Tree_int32_5_4_3", the same length and value size
as "Tree_float_5_4_3") is swapped in a temporary copy of the file, and the float32
values are reinterpreted as int32 bits (np.view).  OpenVDB decodes both types with the
same code, so the bits come back unchanged (zone ids whose bits are signalling NaNs,
below -2^22 or above 2^31 - 2^22, are the exception: avoid them in tests).
"""
import json
import math
import os
import struct
import sys
import tempfile

import numpy as np
import pyopenvdb as vdb

MAGIC = 0x56444220
TYPE_LABELS = {
    "Tree_float_5_4_3": "FloatGrid",
    "Tree_double_5_4_3": "DoubleGrid",
    "Tree_int32_5_4_3": "Int32Grid",
    "Tree_int64_5_4_3": "Int64Grid",
    "Tree_bool_5_4_3": "BoolGrid",
    "Tree_mask_5_4_3": "MaskGrid",
    "Tree_vec3s_5_4_3": "Vec3SGrid",
    "Tree_vec3d_5_4_3": "Vec3DGrid",
    "Tree_vec3i_5_4_3": "Vec3IGrid",
    "Tree_ptdataidx32_5_4_3": "PointDataGrid",
}
PYTHON_TYPES = ("Tree_float_5_4_3", "Tree_bool_5_4_3", "Tree_vec3s_5_4_3")
INT32 = "Tree_int32_5_4_3"
FLOAT = "Tree_float_5_4_3"


class Fail(Exception):
    """A read or usage error (exit 2)."""


def log(msg):
    print("vdbcheck: " + msg, file=sys.stderr)


# ---------------------------------------------------------------- file layout
class Reader:
    def __init__(self, data, pos=0):
        self.data, self.pos = data, pos

    def take(self, n):
        if n < 0 or self.pos + n > len(self.data):
            raise Fail("truncated file (wanted %d bytes at %d)" % (n, self.pos))
        b = self.data[self.pos:self.pos + n]
        self.pos += n
        return b

    def u32(self):
        return struct.unpack("<I", self.take(4))[0]

    def i32(self):
        return struct.unpack("<i", self.take(4))[0]

    def i64(self):
        return struct.unpack("<q", self.take(8))[0]

    def string(self):
        start = self.pos + 4
        return self.take(self.u32()).decode("utf-8", "replace"), start

    def doubles(self, n):
        return list(struct.unpack("<%dd" % n, self.take(8 * n)))


def read_layout(data):
    """Header, file metadata (raw) and grid descriptors, from the bytes themselves."""
    r = Reader(data)
    if len(data) < 57 or struct.unpack("<q", data[:8])[0] != MAGIC:
        raise Fail("not an OpenVDB file")
    r.pos = 8
    file_version, major, minor = r.u32(), r.u32(), r.u32()
    if file_version < 222:
        raise Fail("file format %d is older than 222: not supported here" % file_version)
    has_offsets = r.take(1) != b"\0"
    uuid = r.take(36).decode("ascii", "replace")
    for _ in range(r.i32()):  # file metadata: name, type, sized value
        r.string(), r.string()
        r.take(r.u32())
    grids = []
    for _ in range(r.i32()):
        unique, _ = r.string()
        gtype, type_pos = r.string()
        parent, _ = r.string()
        grid_pos, block_pos, end_pos = r.i64(), r.i64(), r.i64()
        half = gtype.endswith("_HalfFloat")
        base = gtype[: -len("_HalfFloat")] if half else gtype
        grids.append({"unique": unique, "name": unique.split("\x1e")[0], "type": base, "half": half,
                      "type_pos": type_pos, "grid_pos": grid_pos, "parent": parent})
        if not has_offsets:
            if len(grids) and r.pos < len(data):
                raise Fail("file without grid offsets: only its first grid descriptor can be read")
            break
        r.pos = end_pos
    return {"file_version": file_version, "library_version": [major, minor], "has_grid_offsets": has_offsets,
            "uuid": uuid, "grids": grids}


def read_index_to_world(data, g):
    """The grid's index->world 4x4 (column vectors: world = M @ [i,j,k,1]) from the
    map stored in the file; None for maps that are not affine."""
    r = Reader(data, g["grid_pos"])
    r.u32()  # per-grid compression flags
    for _ in range(r.i32()):  # grid metadata
        r.string(), r.string()
        r.take(r.u32())
    map_type, _ = r.string()
    lin, t = np.eye(3), np.zeros(3)
    if map_type == "AffineMap" or map_type == "UnitaryMap":
        m = np.array(r.doubles(16)).reshape(4, 4)  # row-vector convention
        lin, t = m[:3, :3].T, m[3, :3]
    elif map_type in ("ScaleMap", "UniformScaleMap"):
        lin = np.diag(r.doubles(3))
    elif map_type in ("ScaleTranslateMap", "UniformScaleTranslateMap"):
        t = np.array(r.doubles(3))
        lin = np.diag(r.doubles(3))
    elif map_type == "TranslationMap":
        t = np.array(r.doubles(3))
    else:
        return None, map_type
    m4 = np.eye(4)
    m4[:3, :3], m4[:3, 3] = lin, t
    return m4, map_type


class VdbFile:
    """A .vdb with its layout; Int32 grids are loaded through a retyped temporary copy."""

    def __init__(self, path):
        self.path = path
        try:
            with open(path, "rb") as f:
                self.data = f.read()
        except OSError as e:
            raise Fail("%s: %s" % (path, e.strerror))
        self.layout = read_layout(self.data)
        self.by_name = {}
        for g in self.layout["grids"]:
            self.by_name.setdefault(g["name"], g)
        self._patched = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._patched:
            os.unlink(self._patched)

    def readable_path(self):
        ints = [g for g in self.layout["grids"] if g["type"] == INT32]
        if not ints:
            return self.path
        if not self._patched:
            data = bytearray(self.data)
            for g in ints:
                data[g["type_pos"]:g["type_pos"] + len(INT32)] = FLOAT.encode()
            fd, self._patched = tempfile.mkstemp(suffix=".vdb")
            with os.fdopen(fd, "wb") as f:
                f.write(data)
        return self._patched

    def grid(self, name):
        """(pyopenvdb grid, descriptor) or (None, descriptor) when pyopenvdb cannot load it."""
        g = self.by_name.get(name)
        if g is None:
            return None, None
        if g["type"] not in PYTHON_TYPES and g["type"] != INT32:
            return None, g
        return vdb.read(self.readable_path(), name), g

    def metadata(self):
        try:
            return vdb.readMetadata(self.readable_path())
        except Exception:  # a grid type pyopenvdb cannot read: metadata alone still helps
            return {}


def label(gtype):
    return TYPE_LABELS.get(gtype, gtype)


def jsonable(v):
    if isinstance(v, (tuple, list)):
        return [jsonable(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return repr(v)
    if isinstance(v, (str, int, float, bool)) or v is None:
        return v
    return str(v)


# ---------------------------------------------------------------- values
def nonzero_bbox(grid):
    """Bounding box of every stored non-zero value: all leaves, plus non-zero tiles
    (active or not), since presence counts every stored value (SPEC §3.1)."""
    lo, hi = [], []
    if grid.leafCount() > 0:
        a, b = grid.evalLeafBoundingBox()
        lo.append(a), hi.append(b)
    for it in grid.iterAllValues():
        if it["depth"] < 3 and it["value"] != 0 and it["value"] != (0.0, 0.0, 0.0):
            lo.append(it["min"]), hi.append(it["max"])
    if not lo:
        return None
    return np.min(np.array(lo), axis=0), np.max(np.array(hi), axis=0)


def dense(grid, lo, dims, is_int=False):
    """Values by value (every voxel, tile or background) over [lo, lo + dims)."""
    shape = tuple(int(d) for d in dims)
    vec = grid.valueTypeName.startswith("vec3")
    arr = np.zeros(shape + ((3,) if vec else ()), dtype=np.float32)
    grid.copyToArray(arr, tuple(int(x) for x in lo))
    return arr.view(np.int32) if is_int else arr


def active_coords(grid):
    """Every active voxel (tiles expanded) as an (n, 3) int array."""
    pts = []
    for it in grid.iterOnValues():
        if it["count"] == 1:
            pts.append(it["min"])
        else:
            (x0, y0, z0), (x1, y1, z1) = it["min"], it["max"]
            g = np.mgrid[x0:x1 + 1, y0:y1 + 1, z0:z1 + 1].reshape(3, -1).T
            pts.extend(map(tuple, g))
    return np.array(pts, dtype=np.int64).reshape(-1, 3)


def read_raw(raw_path):
    stem = raw_path[:-4] if raw_path.endswith(".raw") else raw_path
    try:
        with open(stem + ".json") as f:
            meta = json.load(f)
    except (OSError, ValueError) as e:
        raise Fail("%s.json: %s" % (stem, e))
    if meta.get("format") != "rgba32f":
        raise Fail("%s.json: format is %r, this check needs rgba32f" % (stem, meta.get("format")))
    nx, ny, nz = (int(d) for d in meta["dims"])
    lo = np.array(meta["index_min"], dtype=np.int64)
    raw = np.fromfile(raw_path, dtype="<f4")
    if raw.size != nx * ny * nz * 4:
        raise Fail("%s: %d floats, dims %s need %d" % (raw_path, raw.size, meta["dims"], nx * ny * nz * 4))
    # x fastest, then y, then z: index as [x, y, z, c]
    return raw.reshape(nz, ny, nx, 4).transpose(2, 1, 0, 3), lo, meta


# ---------------------------------------------------------------- commands
def cmd_dump(path):
    with VdbFile(path) as f:
        grids, first = [], None
        for g in f.layout["grids"]:
            m4, map_type = read_index_to_world(f.data, g)
            entry = {"name": g["name"], "type": label(g["type"]), "map": map_type,
                     "transform": m4.tolist() if m4 is not None else None,
                     "active_voxels": None, "vector_type": None, "index_bbox": None, "half_float": g["half"]}
            grid, _ = f.grid(g["name"]) if f.by_name[g["name"]] is g else (None, None)
            if grid is not None:
                entry["active_voxels"] = int(grid.activeVoxelCount())
                if grid.valueTypeName.startswith("vec3"):
                    entry["vector_type"] = str(grid.vectorType)
                if grid.activeVoxelCount() > 0:
                    a, b = grid.evalActiveVoxelBoundingBox()
                    entry["index_bbox"] = [list(a), list(b)]
                entry["metadata"] = {k: jsonable(v) for k, v in sorted(grid.metadata.items())}
            grids.append(entry)
            if first is None:
                first = entry["transform"]
        out = {"file_version": f.layout["file_version"], "library_version": f.layout["library_version"],
               "uuid": f.layout["uuid"], "has_grid_offsets": f.layout["has_grid_offsets"],
               "grids": grids, "transform": first,
               "metadata": {k: jsonable(v) for k, v in sorted(f.metadata().items())}}
    print(json.dumps(out, indent=2, sort_keys=True))
    return 0


def cmd_compare_raw(vdb_path, raw_path):
    raw, lo, _ = read_raw(raw_path)
    dims = np.array(raw.shape[:3])
    with VdbFile(vdb_path) as f:
        tangent, td = f.grid("tangent")
        handed, hd = f.grid("handedness")
        if tangent is None or handed is None:
            raise Fail("%s: needs a Vec3SGrid `tangent` and a FloatGrid `handedness`" % vdb_path)
    bad = []
    coords = active_coords(tangent)
    rel = coords - lo
    inside = np.all((rel >= 0) & (rel < dims), axis=1)
    for c in coords[~inside][:5]:
        bad.append("active tangent voxel %s is outside the raw box" % c.tolist())
    n_outside = int((~inside).sum())
    tacc, hacc = tangent.getConstAccessor(), handed.getConstAccessor()
    mismatches = n_outside
    for c, r in zip(coords[inside], rel[inside]):
        ijk = tuple(int(x) for x in c)
        t = tacc.getValue(ijk)
        texel = raw[r[0], r[1], r[2]]
        w = hacc.getValue(ijk)
        if not hacc.isValueOn(ijk) or tuple(np.float32(t)) != tuple(texel[:3]) or np.float32(w) != np.sign(texel[3]):
            mismatches += 1
            if len(bad) < 10:
                bad.append("texel %s: vdb tangent %s handedness %r (%s), raw %s" % (
                    list(ijk), list(t), w, "active" if hacc.isValueOn(ijk) else "inactive", texel.tolist()))
    baked = raw[..., 3] != 0
    if int(baked.sum()) != int(inside.sum()):
        mismatches += 1
        bad.append("raw has %d texels with w != 0, the vdb %d active tangents inside its box" % (
            int(baked.sum()), int(inside.sum())))
    empty = raw[~baked]
    nonzero_empty = int(np.any(empty != 0, axis=1).sum())
    if nonzero_empty:
        mismatches += 1
        bad.append("%d raw texels with w == 0 are not (0,0,0,0)" % nonzero_empty)
    if handed.activeVoxelCount() != tangent.activeVoxelCount():
        mismatches += 1
        bad.append("handedness has %d active voxels, tangent %d" % (handed.activeVoxelCount(), tangent.activeVoxelCount()))
    for b in bad:
        log(b)
    print(json.dumps({"active_tangents": int(len(coords)), "raw_baked": int(baked.sum()),
                      "mismatches": int(mismatches)}, sort_keys=True))
    return 1 if mismatches else 0


def load_veuv(f):
    """(lo, zone, u, v) dense over the present texels' box padded by one empty texel."""
    uv, _ = f.grid("uv")
    if uv is not None and uv.valueTypeName == "vec3s":
        comps = [uv]
    else:
        ug, _ = f.grid("u")
        vg, _ = f.grid("v")
        if ug is None or vg is None:
            raise Fail("%s: no uv grid (Vec3SGrid `uv` or FloatGrids `u` and `v`)" % f.path)
        comps = [ug, vg]
    zg, zd = f.grid("zone")
    if zg is not None:
        box = nonzero_bbox(zg)
        if box is None:
            raise Fail("%s: the zone grid holds no texel" % f.path)
        lo, hi = box[0] - 1, box[1] + 1
        dims = hi - lo + 1
        zone = dense(zg, lo, dims, is_int=zd["type"] == INT32)
        if zd["type"] != INT32:
            if np.any(zone != np.floor(zone)):
                raise Fail("%s: float zone grid with non-integral values" % f.path)
            zone = zone.astype(np.int64)
    else:  # every active uv voxel is a texel of zone 1
        pts = np.concatenate([active_coords(g) for g in comps])
        if len(pts) == 0:
            raise Fail("%s: no active uv voxel" % f.path)
        lo, hi = pts.min(axis=0) - 1, pts.max(axis=0) + 1
        dims = hi - lo + 1
        zone = np.zeros(tuple(dims), dtype=np.int64)
        rel = pts - lo
        zone[rel[:, 0], rel[:, 1], rel[:, 2]] = 1
    if len(comps) == 1:
        d = dense(comps[0], lo, dims)
        u, v = d[..., 0], d[..., 1]
    else:
        u, v = dense(comps[0], lo, dims), dense(comps[1], lo, dims)
    u, v = u.astype(np.float64), v.astype(np.float64)
    zone = np.where(np.isfinite(u) & np.isfinite(v), zone, 0)  # NaN/Inf uv: empty (SPEC §4)
    return lo, zone, u, v, comps[0]


def cmd_seed(veuv_path, raw_path, tol):
    raw, rlo, _ = read_raw(raw_path)
    with VdbFile(veuv_path) as f:
        lo, zone, u, _, ref = load_veuv(f)
        m4, map_type = read_index_to_world(f.data, f.by_name[ref.name])
    if m4 is None:
        raise Fail("%s: map %s is not affine" % (veuv_path, map_type))
    a_inv = np.linalg.inv(m4[:3, :3])

    # the seed: --seam-order 1 --fill none --tangent gradu (SPEC §4)
    c = (slice(1, -1),) * 3
    zc = zone[c]
    d = np.zeros(zc.shape + (3,))
    for axis in range(3):
        fwd = [slice(1, -1)] * 3
        bwd = [slice(1, -1)] * 3
        fwd[axis], bwd[axis] = slice(2, None), slice(0, -2)
        fwd, bwd = tuple(fwd), tuple(bwd)
        fv = (zone[fwd] == zc) & (zc != 0)
        bv = (zone[bwd] == zc) & (zc != 0)
        central = (u[fwd] - u[bwd]) / 2
        d[..., axis] = np.where(fv & bv, central,
                                np.where(fv, u[fwd] - u[c], np.where(bv, u[c] - u[bwd], 0.0)))
    g = d @ a_inv  # g = A^-T d, one row per texel
    norm = np.linalg.norm(g, axis=-1)
    present = zc != 0
    degenerate = present & ~(np.isfinite(norm) & (norm > 0))  # |g_u| == 0: the degenerate fill
    ok = present & ~degenerate
    t = np.zeros_like(g)
    t[ok] = g[ok] / norm[ok][:, None]

    idx = np.argwhere(present) + (lo + 1)  # index coordinates of the present texels
    rel = idx - rlo
    dims = np.array(raw.shape[:3])
    inside = np.all((rel >= 0) & (rel < dims), axis=1)
    bad, mismatches, max_diff, compared = [], int((~inside).sum()), 0.0, 0
    for p in idx[~inside][:5]:
        bad.append("present texel %s is outside the raw box" % p.tolist())
    ok_idx = ok[present]
    got = np.zeros((len(idx), 4))
    got[inside] = raw[rel[inside, 0], rel[inside, 1], rel[inside, 2]]
    want = np.concatenate([t[present], np.ones((len(idx), 1))], axis=1)
    check = inside & ok_idx
    diff = np.abs(got[check] - want[check])
    if diff.size:
        max_diff = float(diff.max())
        compared = int(check.sum())
        wrong = np.any(diff > tol, axis=1)
        mismatches += int(wrong.sum())
        for p, gv, wv in list(zip(idx[check][wrong], got[check][wrong], want[check][wrong]))[:10]:
            bad.append("texel %s: raw %s, expected %s" % (p.tolist(), gv.tolist(), wv.tolist()))
    # texels the seed does not bake must be empty in the raw
    baked = np.zeros(raw.shape[:3], dtype=bool)
    baked[rel[inside, 0], rel[inside, 1], rel[inside, 2]] = True
    extra = int(np.any(raw[~baked] != 0, axis=1).sum())
    if extra:
        mismatches += extra
        bad.append("%d raw texels that are not present texels are not (0,0,0,0)" % extra)
    for b in bad:
        log(b)
    print(json.dumps({"present": int(len(idx)), "compared": compared,
                      "degenerate_skipped": int((present & degenerate).sum()),
                      "mismatches": int(mismatches), "max_abs_diff": max_diff, "tol": tol}, sort_keys=True))
    return 1 if mismatches else 0

def cmd_compare_veuv(a_path, b_path, wrap):
    """uv of two VEUV grids on the texels present in both, in texels of a 2048^2 texture
    (--wrap: differences taken modulo 1, for maps whose u or v wraps around)."""
    with VdbFile(a_path) as fa, VdbFile(b_path) as fb:
        la, za, ua, va, ga = load_veuv(fa)
        lb, zb, ub, vb_, gb = load_veuv(fb)
        # the same lattice, possibly numbered from another origin: B's index of A's texels
        shift = np.rint(np.array(gb.transform.worldToIndex(ga.transform.indexToWorld((0, 0, 0))))).astype(np.int64)
        for probe in [(0, 0, 0), (100, 0, 0), (0, 100, 0), (0, 0, 100)]:
            q = np.array(gb.transform.worldToIndex(ga.transform.indexToWorld(probe)))
            if np.max(np.abs(q - (np.array(probe) + shift))) > 1e-3:
                raise Fail("%s and %s: the grids' lattices differ" % (a_path, b_path))
        la = la + shift
        lo = np.maximum(la, lb)
        hi = np.minimum(la + np.array(za.shape), lb + np.array(zb.shape))
        if np.any(hi <= lo):
            raise Fail("the grids do not overlap")
        sa = tuple(slice(lo[k] - la[k], hi[k] - la[k]) for k in range(3))
        sb = tuple(slice(lo[k] - lb[k], hi[k] - lb[k]) for k in range(3))
        both = (za[sa] != 0) & (zb[sb] != 0)
        du = np.abs(ua[sa] - ub[sb])[both]
        dv = np.abs(va[sa] - vb_[sb])[both]
        if wrap:
            du, dv = np.minimum(du, np.abs(1 - du)), np.minimum(dv, np.abs(1 - dv))
        e = np.hypot(du, dv) * 2048.0
        out = {"present_a": int(np.count_nonzero(za)), "present_b": int(np.count_nonzero(zb)),
               "common": int(e.size), "mean": float(e.mean()) if e.size else None,
               "p50": float(np.percentile(e, 50)) if e.size else None,
               "p99": float(np.percentile(e, 99)) if e.size else None,
               "max": float(e.max()) if e.size else None}
        print(json.dumps(out, sort_keys=True))
        return 0


def main(argv):
    usage = __doc__.split("\n\n")[1]
    try:
        if len(argv) == 3 and argv[1] == "dump":
            return cmd_dump(argv[2])
        if len(argv) == 4 and argv[1] == "compare-raw":
            return cmd_compare_raw(argv[2], argv[3])
        if argv[1:2] == ["compare-veuv"] and len(argv) in (4, 5):
            if len(argv) == 5 and argv[4] != "--wrap":
                raise Fail("unknown option " + argv[4])
            return cmd_compare_veuv(argv[2], argv[3], len(argv) == 5)
        if argv[1:2] == ["seed"] and len(argv) in (4, 6):
            tol = 1e-5
            if len(argv) == 6:
                if argv[4] != "--tol":
                    raise Fail("unknown option " + argv[4])
                tol = float(argv[5])
            return cmd_seed(argv[2], argv[3], tol)
    except Fail as e:
        log(str(e))
        return 2
    except (RuntimeError, KeyError, ValueError, TypeError, IndexError, OSError) as e:
        log("%s: %s" % (type(e).__name__, e))
        return 2
    print(usage, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
