#!/usr/bin/env python3
"""Writes a small baseline JPEG normal map without any image library (tests of the image
layer, issue 12: glTF normal maps are often JPEG).  Each 8x8 block is one flat colour (DC
coefficients only, quantization 1), so a decoder returns the colours to within rounding.
    make_jpeg.py OUT.jpg [WIDTH HEIGHT]   (multiples of 8; default 32 16)"""
import math
import struct
import sys


def jpeg(path, w, h, color):  # color(bx, by) -> (r, g, b): one flat colour per 8x8 block
    def seg(m, data): return struct.pack('>BBH', 0xFF, m, len(data) + 2) + data
    out = b'\xff\xd8' + seg(0xE0, b'JFIF\0\x01\x01\0\0\x01\0\x01\0\0')
    out += seg(0xDB, b'\x00' + b'\x01' * 64)  # one quantization table, all ones
    out += seg(0xC0, struct.pack('>BHHB', 8, h, w, 3) + b''.join(bytes([i, 0x11, 0]) for i in (1, 2, 3)))
    dc_bits = [0, 1, 5, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0]  # JPEG Annex K.3 luminance DC
    out += seg(0xC4, b'\x00' + bytes(dc_bits) + bytes(range(12)))
    out += seg(0xC4, b'\x10' + bytes([1] + [0] * 15) + b'\x00')  # AC: only EOB, code '0'
    codes, code, k = {}, 0, 0
    for length, n in enumerate(dc_bits, 1):
        for _ in range(n):
            codes[k] = (code, length); code += 1; k += 1
        code <<= 1
    out += seg(0xDA, bytes([3, 1, 0, 2, 0, 3, 0, 0, 63, 0]))
    bits = []
    def put(v, n): bits.extend((v >> (n - 1 - i)) & 1 for i in range(n))
    pred = [0, 0, 0]
    for by in range((h + 7) // 8):
        for bx in range((w + 7) // 8):
            r, g, b = color(bx, by)
            ycc = (0.299*r + 0.587*g + 0.114*b, 128 - 0.168736*r - 0.331264*g + 0.5*b,
                   128 + 0.5*r - 0.418688*g - 0.081312*b)
            for c in range(3):
                dc = int(round(8 * (ycc[c] - 128)))
                diff = dc - pred[c]; pred[c] = dc
                cat = abs(diff).bit_length()
                put(*codes[cat])
                if cat: put(diff if diff > 0 else diff + (1 << cat) - 1, cat)
                put(0, 1)  # EOB
    bits.extend([1] * (-len(bits) % 8))
    data = bytearray()
    for i in range(0, len(bits), 8):
        byte = int(''.join(map(str, bits[i:i + 8])), 2)
        data.append(byte)
        if byte == 0xFF: data.append(0)
    open(path, 'wb').write(out + bytes(data) + b'\xff\xd9')


def unit(bx, by):  # a unit normal per block, z > 0, as glTF stores it (rgb = n * 0.5 + 0.5)
    a = 0.3 * math.sin(bx)
    b = 0.3 * math.cos(by)
    c = math.sqrt(1 - a * a - b * b)
    return [round((x * 0.5 + 0.5) * 255) for x in (a, b, c)]


if __name__ == "__main__":
    w, h = (int(sys.argv[2]), int(sys.argv[3])) if len(sys.argv) > 3 else (32, 16)
    jpeg(sys.argv[1], w, h, unit)
