# This file is part of volbake; see vb.h for version/license details
"""A procedural tangent-space normal map for tests/cli/engines/threejs_spot.sh (an asset
without a normal map of its own: a flat one would hide every tangent error).
  python3 threejs_normal_map.py OUT.png [SIZE]
Bumps h = sin(2 pi 13 u) sin(2 pi 11 v) + 0.5 sin(2 pi (7 u + 5 v)), tilting the normal by
up to about 45 degrees in every direction of the tangent plane (glTF's convention, as
three's normalMap reads it), 8-bit RGB, written with zlib alone (no PIL, no pypng)."""
import struct
import sys
import zlib

import numpy


def normal_map(size):
    u, v = numpy.meshgrid((numpy.arange(size) + 0.5) / size, (numpy.arange(size) + 0.5) / size)
    tau = 2 * numpy.pi
    # dh/du, dh/dv of the bumps, scaled to slopes of about 1 at most
    du = tau * 13 * numpy.cos(tau * 13 * u) * numpy.sin(tau * 11 * v) + 0.5 * tau * 7 * numpy.cos(tau * (7 * u + 5 * v))
    dv = tau * 11 * numpy.sin(tau * 13 * u) * numpy.cos(tau * 11 * v) + 0.5 * tau * 5 * numpy.cos(tau * (7 * u + 5 * v))
    k = 1.0 / (tau * 13 * 1.5)
    n = numpy.stack([-du * k, -dv * k, numpy.ones_like(u)], axis=-1)
    n /= numpy.linalg.norm(n, axis=-1, keepdims=True)
    return numpy.clip(numpy.rint((n * 0.5 + 0.5) * 255), 0, 255).astype(numpy.uint8)


def write_png(path, rgb):
    h, w, _ = rgb.shape
    raw = b"".join(b"\0" + rgb[y].tobytes() for y in range(h))  # filter 0 on every row

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


if __name__ == "__main__":
    write_png(sys.argv[1], normal_map(int(sys.argv[2]) if len(sys.argv) > 2 else 512))
