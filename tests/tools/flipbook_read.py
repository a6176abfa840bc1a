"""An independent reader of volbake's flipbooks for the tests (issue 12): PNG (colour type 6,
8 or 16 bits, every filter) and EXR (scanline, NO or ZIP/ZIPS compression, HALF or FLOAT)
decoded with Python's zlib and struct only, nothing shared with libpng or OpenEXR.

    import flipbook_read as fr
    img = fr.read(path)      # {'width', 'height', 'bits', 'kind', 'px': [[(r, g, b, a), ...], ...]}
    fr.texel(img, side, x, y, z)   # the (r, g, b, a) of slice texel (x, y, z), by the sidecar's
                                   # tiles (row-major from the top-left, y down)
"""
import json
import struct
import zlib


def _paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    if pa <= pb and pa <= pc:
        return a
    return b if pb <= pc else c


def read_png(path):
    data = open(path, 'rb').read()
    assert data[:8] == b'\x89PNG\r\n\x1a\n', 'not a PNG'
    pos, idat, hdr = 8, b'', None
    chunks = []
    while pos < len(data):
        n, = struct.unpack('>I', data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + n]
        crc, = struct.unpack('>I', data[pos + 8 + n:pos + 12 + n])
        assert zlib.crc32(kind + body) == crc, 'bad chunk CRC'
        chunks.append(kind.decode())
        if kind == b'IHDR':
            hdr = struct.unpack('>IIBBBBB', body)
        elif kind == b'IDAT':
            idat += body
        pos += 12 + n
    w, h, bits, ctype, _, _, interlace = hdr
    assert ctype == 6 and interlace == 0, 'RGBA, not interlaced'
    bpp = 4 * bits // 8
    raw = zlib.decompress(idat)
    stride = w * bpp
    prev = bytearray(stride)
    rows = []
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                line[i] = (line[i] + _paeth(a, b, c)) & 255
            else:
                assert f == 0, 'bad filter'
        if bits == 8:
            px = [tuple(line[4 * x:4 * x + 4]) for x in range(w)]
        else:
            v = struct.unpack('>%dH' % (4 * w), bytes(line))
            px = [tuple(v[4 * x:4 * x + 4]) for x in range(w)]
        rows.append(px)
        prev = line
    return {'kind': 'png', 'width': w, 'height': h, 'bits': bits, 'px': rows, 'chunks': chunks}


def _exr_attr(data, pos):
    def cstr(p):
        e = data.index(b'\0', p)
        return data[p:e].decode(), e + 1
    name, pos = cstr(pos)
    if not name:
        return None, None, None, pos
    typ, pos = cstr(pos)
    n, = struct.unpack('<i', data[pos:pos + 4])
    return name, typ, data[pos + 4:pos + 4 + n], pos + 4 + n


def read_exr(path):
    data = open(path, 'rb').read()
    magic, version = struct.unpack('<iI', data[:8])
    assert magic == 20000630, 'not an EXR'
    assert version & 0xff == 2 and not version & 0x1e00, 'single-part scanline'
    pos, attrs = 8, {}
    while True:
        name, typ, val, pos = _exr_attr(data, pos)
        if name is None:
            break
        attrs[name] = (typ, val)
    chans = []
    v = attrs['channels'][1]
    p = 0
    while v[p] != 0:
        e = v.index(b'\0', p)
        cname = v[p:e].decode()
        ptype, = struct.unpack('<i', v[e + 1:e + 5])
        chans.append((cname, ptype))
        p = e + 1 + 16
    comp = attrs['compression'][1][0]
    assert comp in (0, 2, 3), 'NO, ZIPS or ZIP compression'
    x0, y0, x1, y1 = struct.unpack('<iiii', attrs['dataWindow'][1])
    w, h = x1 - x0 + 1, y1 - y0 + 1
    lines = {0: 1, 2: 1, 3: 16}[comp]
    nchunks = (h + lines - 1) // lines
    offsets = struct.unpack('<%dQ' % nchunks, data[pos:pos + 8 * nchunks])
    size = {1: 2, 2: 4}
    rows = [None] * h
    types = set()
    for off in offsets:
        y, n = struct.unpack('<ii', data[off:off + 8])
        block = data[off + 8:off + 8 + n]
        count = min(lines, y1 + 1 - y)
        expect = count * w * sum(size[t] for _, t in chans)
        if comp and n < expect:
            t = bytearray(zlib.decompress(block))
            for i in range(1, len(t)):  # the predictor
                t[i] = (t[i - 1] + t[i] - 128) & 255
            half = (len(t) + 1) // 2  # the interleave: even bytes first, odd bytes after
            out = bytearray(len(t))
            out[0::2] = t[:half]
            out[1::2] = t[half:]
            block = bytes(out)
        assert len(block) == expect, 'chunk size'
        q = 0
        for ly in range(count):
            vals = {}
            for cname, t in chans:
                fmt = '<%d%s' % (w, 'e' if t == 1 else 'f')
                vals[cname] = struct.unpack(fmt, block[q:q + w * size[t]])
                q += w * size[t]
                types.add(t)
            rows[y - y0 + ly] = [tuple(vals[c][x] for c in 'RGBA') for x in range(w)]
    return {'kind': 'exr', 'width': w, 'height': h, 'bits': 16 if types == {1} else 32, 'px': rows,
            'compression': comp, 'channels': [c for c, _ in chans], 'attrs': sorted(attrs)}


def read(path):
    with open(path, 'rb') as f:
        head = f.read(4)
    return read_png(path) if head == b'\x89PNG' else read_exr(path)


def sidecar(path):
    return json.load(open(path + '.json'))


def texel(img, side, x, y, z):
    t = side['tiles']
    return img['px'][(z // t['cols']) * t['tile_height'] + y][(z % t['cols']) * t['tile_width'] + x]
