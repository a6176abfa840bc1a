#!/usr/bin/python3
# This file is part of volbake; see vb.h for version/license details
"""Writes the odd VEUV files that tests/unit/test_vdb.c reads (SPEC §3.1), into DIR.

usage: make_vdb_cases.py DIR

The expected values live in test_vdb.c next to each case; keep the two in step.
Int32 zone grids: pyopenvdb 10 has no Int32Grid, so they are written as FloatGrids
holding the int32 bit patterns (denormal floats) and retyped to Tree_int32_5_4_3 in
the grid descriptor afterwards (see vdbcheck.py; the decoding of both is identical).
"""
import os
import struct
import sys

import pyopenvdb as vdb

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vdbcheck  # noqa: E402


def ibits(z):
    """The float32 whose bits are the int32 z."""
    return struct.unpack("<f", struct.pack("<i", z))[0]


def grid(kind, name, xform=None):
    g = kind()
    g.name = name
    if xform is not None:
        g.transform = xform
    return g


def write(path, grids, int32=()):
    vdb.write(path, grids)
    if int32:
        with open(path, "rb") as f:
            data = bytearray(f.read())
        layout = vdbcheck.read_layout(bytes(data))
        for g in layout["grids"]:
            if g["name"] in int32:
                assert g["type"] == vdbcheck.FLOAT
                data[g["type_pos"]:g["type_pos"] + len(vdbcheck.INT32)] = vdbcheck.INT32.encode()
        with open(path, "wb") as f:
            f.write(data)


def main(out):
    os.makedirs(out, exist_ok=True)
    p = lambda name: os.path.join(out, name)  # noqa: E731

    # u/v FloatGrid pair, no zone: present = active in u or v (each pruned on its own)
    t = vdb.createLinearTransform(0.5)
    t.translate((1.0, 2.0, 3.0))
    u, v = grid(vdb.FloatGrid, "u", t), grid(vdb.FloatGrid, "v", t)
    ua, va = u.getAccessor(), v.getAccessor()
    ua.setValueOn((0, 0, 0), 0.25), va.setValueOn((0, 0, 0), 0.75)
    ua.setValueOn((1, 0, 0), 0.5)     # v pruned to 0
    va.setValueOn((2, 0, 0), 0.125)   # u pruned to 0
    write(p("uv_pair.vdb"), [u, v])

    # FloatGrid zone with integral values; a present texel whose uv was never written
    uv, zone = grid(vdb.Vec3SGrid, "uv"), grid(vdb.FloatGrid, "zone")
    a, z = uv.getAccessor(), zone.getAccessor()
    a.setValueOn((0, 0, 0), (0.1, 0.2, 0.0)), z.setValueOn((0, 0, 0), 1.0)
    a.setValueOn((1, 0, 0), (0.3, 0.4, 0.0)), z.setValueOn((1, 0, 0), 2.0)
    a.setValueOn((0, 1, 0), (0.5, 0.6, 0.0))  # zone 0 there: empty
    z.setValueOn((9, 0, 0), -3.0)              # uv (0,0) by value
    write(p("zone_float.vdb"), [uv, zone])

    # FloatGrid zone holding 1.5 at texel (3,4,5)
    uv, zone = grid(vdb.Vec3SGrid, "uv"), grid(vdb.FloatGrid, "zone")
    uv.getAccessor().setValueOn((3, 4, 5), (0.5, 0.5, 0.0))
    zone.getAccessor().setValueOn((2, 4, 5), 1.0)
    zone.getAccessor().setValueOn((3, 4, 5), 1.5)
    write(p("zone_float_bad.vdb"), [uv, zone])

    # Int32 zone: an inactive non-zero voxel, a uv pruned to (0,0), a uv inactive but set
    uv, zone = grid(vdb.Vec3SGrid, "uv"), grid(vdb.FloatGrid, "zone")
    a, z = uv.getAccessor(), zone.getAccessor()
    a.setValueOn((0, 0, 0), (0.1, 0.2, 0.0)), z.setValueOn((0, 0, 0), ibits(1))
    a.setValueOn((1, 0, 0), (0.3, 0.4, 0.0)), z.setValueOn((1, 0, 0), ibits(1))
    a.setValueOn((2, 2, 2), (0.7, 0.8, 0.0)), z.setValueOff((2, 2, 2), ibits(4))
    z.setValueOn((3, 0, 0), ibits(2))                                # uv pruned: (0,0)
    a.setValueOff((4, 0, 0), (0.5, 0.25, 0.0)), z.setValueOn((4, 0, 0), ibits(2))
    a.setValueOn((6, 0, 0), (0.9, 0.9, 0.0))                         # zone 0: empty
    write(p("zone_int.vdb"), [uv, zone], int32={"zone"})

    # Int32 zone tiles: an active tile of zone 2, an inactive tile of zone 5
    uv, zone = grid(vdb.Vec3SGrid, "uv"), grid(vdb.FloatGrid, "zone")
    zone.fill((16, 0, 0), (23, 7, 7), ibits(2), True)
    zone.fill((32, 0, 0), (39, 7, 7), ibits(5), False)
    uv.getAccessor().setValueOn((17, 1, 2), (0.5, 0.5, 0.0))
    uv.fill((32, 0, 0), (39, 7, 7), (0.25, 0.75, 0.0), True)
    write(p("zone_tile.vdb"), [uv, zone], int32={"zone"})

    # no zone, uv with an active tile
    uv = grid(vdb.Vec3SGrid, "uv")
    uv.fill((8, 8, 8), (15, 15, 15), (0.5, 0.25, 0.0), True)
    uv.getAccessor().setValueOn((0, 0, 0), (0.125, 0.375, 0.0))
    write(p("uv_tile.vdb"), [uv])

    # a zone tile of 4096^3 texels: past the 2^31 limit
    uv, zone = grid(vdb.Vec3SGrid, "uv"), grid(vdb.FloatGrid, "zone")
    zone.fill((0, 0, 0), (4095, 4095, 4095), ibits(1), True)
    write(p("tile_limit.vdb"), [uv, zone], int32={"zone"})

    # uv and zone with different transforms
    uv = grid(vdb.Vec3SGrid, "uv", vdb.createLinearTransform(1.0))
    zone = grid(vdb.FloatGrid, "zone", vdb.createLinearTransform(0.5))
    uv.getAccessor().setValueOn((0, 0, 0), (0.5, 0.5, 0.0))
    zone.getAccessor().setValueOn((0, 0, 0), 1.0)
    write(p("xform_differ.vdb"), [uv, zone])

    # a frustum (non-affine) transform
    uv = grid(vdb.Vec3SGrid, "uv", vdb.createFrustumTransform((0, 0, 0), (10, 10, 10), 0.5, 2.0, 1.0))
    uv.getAccessor().setValueOn((1, 1, 1), (0.5, 0.5, 0.0))
    write(p("frustum.vdb"), [uv])

    # no uv at all
    density, zone = grid(vdb.FloatGrid, "density"), grid(vdb.FloatGrid, "zone")
    density.getAccessor().setValueOn((0, 0, 0), 1.0)
    zone.getAccessor().setValueOn((0, 0, 0), 1.0)
    write(p("no_uv.vdb"), [density, zone])

    # uv of the wrong type
    uv = grid(vdb.FloatGrid, "uv")
    uv.getAccessor().setValueOn((0, 0, 0), 1.0)
    write(p("uv_float.vdb"), [uv])

    # two grids named uv
    uv1, uv2 = grid(vdb.Vec3SGrid, "uv"), grid(vdb.Vec3SGrid, "uv")
    uv1.getAccessor().setValueOn((0, 0, 0), (0.5, 0.5, 0.0))
    write(p("dup_uv.vdb"), [uv1, uv2])

    # a zone grid whose background is not 0 (every texel of space would be present)
    uv, zone = grid(vdb.Vec3SGrid, "uv"), vdb.FloatGrid(1.0)
    zone.name = "zone"
    uv.getAccessor().setValueOn((0, 0, 0), (0.5, 0.5, 0.0))
    zone.getAccessor().setValueOn((0, 0, 0), 1.0)
    write(p("zone_background.vdb"), [uv, zone])

    # not a VDB; truncated VDBs
    with open(p("not_vdb.vdb"), "wb") as f:
        f.write(b"this is not an OpenVDB file\n")
    with open(p("zone_int.vdb"), "rb") as f:
        data = f.read()
    with open(p("truncated.vdb"), "wb") as f:
        f.write(data[: len(data) // 2])
    with open(p("truncated_header.vdb"), "wb") as f:
        f.write(data[:40])
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
