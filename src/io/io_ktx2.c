/* This file is part of volbake; see vb.h for version/license details */
/* KTX 2.0 container for the tangent texture (SPEC §5).
 *
 * References: KTX File Format Specification 2.0, document revision 4
 * (registry.khronos.org/KTX), sections cited by name as KTX "..."; Khronos Data
 * Format Specification, basic descriptor block, as KDF "...".
 *
 * Layout written, in file order (KTX "File Structure"):
 *   header (80 bytes) | level index (1 level, 24 bytes) | DFD (92 bytes: one basic
 *   block, 4 samples) | KVD (sorted entries) | mipPadding | level 0
 * No supercompression global data (KTX "sgdByteLength": zstd has none).  Without
 * supercompression level 0 starts at a multiple of lcm(texel block size, 4); with
 * zstd (scheme 2) the required alignment is 1 (KTX "levels[p].byteLength":
 * required_alignment; "mipPadding": "only required when supercompressionScheme ==
 * 0"), so it follows the KVD directly, as libktx writes it.  The DFD keeps
 * bytesPlane0 under zstd (KTX "DFD for Supercompressed Data": the current revision
 * preserves it; older ones wrote 0, which the reader accepts). */
#define _GNU_SOURCE /* madvise, MAP_ANONYMOUS, MAP_NORESERVE; sync_file_range */
#include "../vb.h"
#include "io_internal.h"
#include "../core/vb_internal.h" /* vb__advise_huge */

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <pthread.h>
#include <sys/mman.h>
#include <unistd.h>
#include <stdlib.h>
#include <string.h>
#define ZSTD_STATIC_LINKING_ONLY /* ZSTD_decompressBound (exported since zstd 1.4.0) */
#include <zstd.h>

static const uint8_t KTX2_ID[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};

#define HEADER_BYTES 80u
#define LEVEL_INDEX_BYTES 24u
#define DFD_SAMPLES 4u
#define DFD_BYTES (4u + 24u + 16u * DFD_SAMPLES) /* dfdTotalSize (SPEC §5) */
#define SCHEME_NONE 0u
#define SCHEME_ZSTD 2u

/* KDF §5: channel ids (RGBSDA model) and sample qualifiers */
#define CH_R 0u
#define CH_G 1u
#define CH_B 2u
#define CH_A 15u
#define Q_SIGNED 0x40u
#define Q_FLOAT 0x80u

static void put32(uint8_t* p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static void put64(uint8_t* p, uint64_t v)
{
    put32(p, (uint32_t)v);
    put32(p + 4, (uint32_t)(v >> 32));
}

static uint32_t get32(const uint8_t* p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* KTX "typeSize": the component size, or 4 for a PACK32 format */
static uint32_t type_size(vb_format f)
{
    static const uint32_t sizes[VB_FORMAT_COUNT] = {1, 4, 2, 4, 1};
    return sizes[f];
}

/* The basic DFD as libktx writes it for the format (SPEC §5 table; KDF §5).
 * Writes DFD_BYTES bytes. */
static void dfd_build(vb_format f, uint8_t* d)
{
    const vb_format_info* info = vb_format_get(f);
    static const uint32_t channels[4] = {CH_R, CH_G, CH_B, CH_A};
    memset(d, 0, DFD_BYTES);
    put32(d, DFD_BYTES);                                /* dfdTotalSize */
    put32(d + 4, 0);                                    /* vendorId 0 (Khronos), descriptorType 0 (basic) */
    put32(d + 8, 2u | (24u + 16u * DFD_SAMPLES) << 16); /* versionNumber 2, descriptorBlockSize */
    put32(d + 12, 1u | 1u << 8 | 1u << 16); /* colorModel RGBSDA, primaries BT709, transfer linear, flags 0 */
    put32(d + 16, 0);                       /* texelBlockDimension0..3: 1x1x1x1 */
    put32(d + 20, info->bytes);             /* bytesPlane0 = bytes per texel, planes 1..7 = 0 */
    put32(d + 24, 0);
    for (uint32_t s = 0; s < DFD_SAMPLES; ++s) {
        uint8_t* p = d + 28 + 16 * s;
        uint32_t offset, bits, qualifiers, lower, upper;
        switch (f) {
        case VB_FORMAT_RGBA8:
            offset = 8 * s, bits = 8, qualifiers = Q_SIGNED;
            lower = (uint32_t)-127, upper = 127;
            break;
        case VB_FORMAT_RGB10A2: /* A2B10G10R10: R in the low bits */
            offset = 10 * s, bits = s == 3 ? 2 : 10, qualifiers = 0;
            lower = 0, upper = s == 3 ? 3 : 1023;
            break;
        case VB_FORMAT_RGBA16F:
            offset = 16 * s, bits = 16, qualifiers = Q_SIGNED | Q_FLOAT;
            lower = 0xbf800000u, upper = 0x3f800000u; /* -1.0f, 1.0f */
            break;
        case VB_FORMAT_RGBA8U:
            offset = 8 * s, bits = 8, qualifiers = 0;
            lower = 0, upper = 255;
            break;
        default: /* VB_FORMAT_RGBA32F */
            offset = 32 * s, bits = 32, qualifiers = Q_SIGNED | Q_FLOAT;
            lower = 0xbf800000u, upper = 0x3f800000u;
            break;
        }
        put32(p, offset | (bits - 1) << 16 | (channels[s] | qualifiers) << 24);
        put32(p + 4, 0); /* samplePosition0..3 */
        put32(p + 8, lower);
        put32(p + 12, upper);
    }
}

static int cmp_kv(const void* a, const void* b)
{
    /* KTX "Key/Value Data": sorted by the keys' code points; strcmp compares
     * unsigned bytes, and UTF-8 byte order is code point order */
    return strcmp(((const vb_kv*)a)->key, ((const vb_kv*)b)->key);
}

static size_t pad4(size_t n) { return (n + 3u) & ~(size_t)3u; }

static size_t lcm4(size_t texel_bytes) /* lcm(texel block size, 4) for 4, 8, 16 */
{
    return texel_bytes % 4 == 0 ? texel_bytes : texel_bytes * (texel_bytes % 2 == 0 ? 2 : 4);
}

/* Everything before level 0 ("head": header, level index, DFD, KVD, mipPadding) in one
 * vb_malloc'ed buffer.  Level 0's byteLength is written as the uncompressed size: with
 * zstd the writer puts the frame's size at LEVEL_LENGTH_AT once it is known.  tex->data
 * may be NULL (a texture written slab by slab). */
#define LEVEL_LENGTH_AT 88u
static vb_result ktx2_head(const vb_texture* tex, const vb_kv* kv, size_t kv_count, int zstd_level, uint8_t** head_out,
                           size_t* head_size, vb_error* err)
{
    *head_out = NULL;
    const vb_format_info* info = tex ? vb_format_get(tex->format) : NULL;
    if (!info || !tex->dims[0] || !tex->dims[1] || !tex->dims[2])
        return vb_error_set(err, VB_E_USAGE, "ktx2: no texture to write");
    uint64_t texels = (uint64_t)tex->dims[0] * tex->dims[1];
    if (tex->dims[2] > UINT64_MAX / info->bytes / texels ||
        texels * tex->dims[2] * info->bytes != (uint64_t)tex->data_bytes)
        return vb_error_set(err, VB_E_USAGE, "ktx2: texture data size does not match its dims");
    if (zstd_level != 0 && (zstd_level < ZSTD_minCLevel() || zstd_level > ZSTD_maxCLevel()))
        return vb_error_set(err, VB_E_USAGE, "ktx2: zstd level %d out of range [%d, %d]", zstd_level, ZSTD_minCLevel(),
                            ZSTD_maxCLevel());

    /* keys: KTXorientation, KTXwriter (the caller's if given) and the caller's */
    vb_kv* keys = (vb_kv*)vb_malloc((kv_count + 2) * sizeof(vb_kv));
    if (!keys)
        return vb_error_set(err, VB_E_NOMEM, "ktx2: out of memory");
    size_t n = 0;
    int has_writer = 0;
    for (size_t i = 0; i < kv_count; ++i) {
        const char* k = kv[i].key;
        if (!k || !*k) {
            vb_free(keys);
            return vb_error_set(err, VB_E_USAGE, "ktx2: empty metadata key");
        }
        if (!strcmp(k, "KTXwriter"))
            has_writer = 1;
        else if (!strncmp(k, "KTX", 3) || !strncmp(k, "ktx", 3)) { /* KTX "keyAndValue": reserved */
            vb_free(keys);
            return vb_error_set(err, VB_E_USAGE, "ktx2: metadata key %s is reserved", k);
        }
        keys[n].key = k;
        keys[n++].value = kv[i].value ? kv[i].value : "";
    }
    keys[n].key = "KTXorientation"; /* KTX "KTXorientation" for 3D: x right, y down, z in: index order */
    keys[n++].value = "rdi";
    if (!has_writer) {
        keys[n].key = "KTXwriter";
        keys[n++].value = "volbake " VB_VERSION_STRING;
    }
    qsort(keys, n, sizeof(vb_kv), cmp_kv);
    size_t kvd_bytes = 0;
    for (size_t i = 0; i < n; ++i) {
        if (i && !strcmp(keys[i].key, keys[i - 1].key)) {
            vb_error_set(err, VB_E_USAGE, "ktx2: metadata key %s given twice", keys[i].key);
            vb_free(keys);
            return VB_E_USAGE;
        }
        /* KTX "keyAndValueByteLength": key, NUL, value, NUL */
        size_t len = strlen(keys[i].key) + 1 + strlen(keys[i].value) + 1;
        kvd_bytes += 4 + pad4(len); /* + valuePadding to 4 (KTX "valuePadding") */
        if (len > UINT32_MAX / 2 || kvd_bytes > UINT32_MAX / 2) {
            vb_free(keys);
            return vb_error_set(err, VB_E_USAGE, "ktx2: metadata too long (%s)", keys[i].key);
        }
    }

    const size_t dfd_offset = HEADER_BYTES + LEVEL_INDEX_BYTES; /* DFD right after the level index */
    const size_t kvd_offset = dfd_offset + DFD_BYTES;           /* KVD right after the DFD */
    size_t level_offset = kvd_offset + kvd_bytes;
    if (zstd_level == 0) /* KTX "mipPadding": to lcm(texel block size, 4) */
        level_offset = (level_offset + lcm4(info->bytes) - 1) / lcm4(info->bytes) * lcm4(info->bytes);
    uint8_t* head = (uint8_t*)vb_calloc(1, level_offset); /* padding bytes stay zero */
    if (!head) {
        vb_free(keys);
        return vb_error_set(err, VB_E_NOMEM, "ktx2: out of memory");
    }

    /* KTX "File Structure": header */
    memcpy(head, KTX2_ID, sizeof(KTX2_ID));
    put32(head + 12, info->vk_format);
    put32(head + 16, type_size(tex->format));
    put32(head + 20, tex->dims[0]); /* pixelWidth/Height/Depth: a 3D texture (KTX "Texture Type") */
    put32(head + 24, tex->dims[1]);
    put32(head + 28, tex->dims[2]);
    put32(head + 32, 0); /* layerCount: not an array */
    put32(head + 36, 1); /* faceCount */
    put32(head + 40, 1); /* levelCount: the base level only, no mips to generate */
    put32(head + 44, zstd_level ? SCHEME_ZSTD : SCHEME_NONE);
    /* KTX "Index" */
    put32(head + 48, (uint32_t)dfd_offset);
    put32(head + 52, DFD_BYTES);
    put32(head + 56, (uint32_t)kvd_offset);
    put32(head + 60, (uint32_t)kvd_bytes);
    put64(head + 64, 0); /* sgdByteOffset, sgdByteLength */
    put64(head + 72, 0);
    /* KTX "Level Index" */
    put64(head + 80, level_offset);
    put64(head + LEVEL_LENGTH_AT, tex->data_bytes); /* the frame's size under zstd: see above */
    put64(head + 96, tex->data_bytes);              /* uncompressedByteLength */

    dfd_build(tex->format, head + dfd_offset);

    uint8_t* p = head + kvd_offset;
    for (size_t i = 0; i < n; ++i) {
        size_t klen = strlen(keys[i].key), vlen = strlen(keys[i].value);
        put32(p, (uint32_t)(klen + 1 + vlen + 1));
        memcpy(p + 4, keys[i].key, klen + 1);
        memcpy(p + 4 + klen + 1, keys[i].value, vlen + 1);
        p += 4 + pad4(klen + 1 + vlen + 1);
    }
    vb_free(keys);
    *head_out = head;
    *head_size = level_offset;
    return VB_OK;
}

vb_result vb_ktx2_encode(const vb_texture* tex, const vb_kv* kv, size_t kv_count, int zstd_level, uint8_t** out_data,
                         size_t* out_size, vb_error* err)
{
    *out_data = NULL;
    *out_size = 0;
    uint8_t* head;
    size_t head_size;
    if (tex && !tex->data)
        return vb_error_set(err, VB_E_USAGE, "ktx2: no texture to write");
    vb_result r = ktx2_head(tex, kv, kv_count, zstd_level, &head, &head_size, err);
    if (r != VB_OK)
        return r;
    size_t level_max = tex->data_bytes;
    if (zstd_level) {
        level_max = ZSTD_compressBound(tex->data_bytes);
        if (ZSTD_isError(level_max) || level_max > SIZE_MAX - head_size) {
            vb_free(head);
            return vb_error_set(err, VB_E_NOMEM, "ktx2: zstd: out of memory");
        }
    }
    uint8_t* buf = level_max <= SIZE_MAX - head_size ? (uint8_t*)vb_malloc(head_size + level_max) : NULL;
    if (!buf) {
        vb_free(head);
        return vb_error_set(err, VB_E_NOMEM, "ktx2: out of memory for %zu bytes", head_size + level_max);
    }
    memcpy(buf, head, head_size);
    vb_free(head);
    size_t level_size = tex->data_bytes;
    if (zstd_level) {
        level_size = ZSTD_compress(buf + head_size, level_max, tex->data, tex->data_bytes, zstd_level);
        if (ZSTD_isError(level_size)) {
            vb_free(buf);
            return vb_error_set(err, VB_E_INTERNAL, "ktx2: zstd: %s", ZSTD_getErrorName(level_size));
        }
        put64(buf + LEVEL_LENGTH_AT, level_size);
        uint8_t* shrunk = (uint8_t*)vb_realloc(buf, head_size + level_max, head_size + level_size);
        buf = shrunk ? shrunk : buf; /* give back what zstd did not use */
    } else {
        memcpy(buf + head_size, tex->data, tex->data_bytes);
    }
    *out_data = buf;
    *out_size = head_size + level_size;
    return VB_OK;
}

#define SLAB_TARGET_BYTES ((size_t)4 << 20)

int vb__slab_reader_init(vb_slab_reader* s, const vb_texture* tex, vb_texture_slabs* slabs)
{
    memset(s, 0, sizeof(*s));
    s->tex = tex;
    s->slabs = slabs;
    s->slice_bytes = tex->dims[2] ? tex->data_bytes / tex->dims[2] : 0;
    size_t step = SLAB_TARGET_BYTES / (s->slice_bytes ? s->slice_bytes : 1);
    /* one brick layer (8 slices) when it fits the target: each brick is packed once */
    s->step = step >= VB_BRICK_DIM ? VB_BRICK_DIM : step ? (uint32_t)step : 1;
    if (!tex->data && !(s->buf = (uint8_t*)vb_malloc(s->step * s->slice_bytes)))
        return 0;
    return 1;
}

/* The next slab's bytes (*size 0 at the end). */
const uint8_t* vb__slab_reader_next(vb_slab_reader* s, size_t* size)
{
    const uint32_t depth = s->tex->dims[2];
    *size = 0;
    if (s->z >= depth)
        return NULL;
    uint32_t z1 = s->z + s->step;
    if (s->step == VB_BRICK_DIM) { /* end at a brick layer (index z a multiple of 8) */
        int64_t at = (int64_t)s->tex->index_min[2] + s->z;
        int64_t end = (int64_t)((uint64_t)at & ~(uint64_t)(VB_BRICK_DIM - 1)) + VB_BRICK_DIM;
        z1 = (uint32_t)(end - s->tex->index_min[2]);
    }
    if (z1 > depth)
        z1 = depth;
    const uint8_t* p;
    if (s->tex->data) {
        p = s->tex->data + (size_t)s->z * s->slice_bytes;
    } else {
        vb_texture_slabs_pack(s->slabs, s->z, z1, s->buf);
        p = s->buf;
    }
    *size = (size_t)(z1 - s->z) * s->slice_bytes;
    s->z = z1;
    return p;
}

/* vb__slab_reader_drain's one write, on a thread of its own */
typedef struct slab_write {
    vb_slab_sink sink;
    void* user;
    const uint8_t* p;
    size_t n;
    int ok;
    vb_error err; /* the sink's message (errno is the writing thread's) */
} slab_write;

static void* slab_write_run(void* a)
{
    slab_write* w = (slab_write*)a;
    w->err.code = VB_OK, w->err.msg[0] = 0;
    w->ok = w->sink(w->user, w->p, w->n, &w->err);
    return NULL;
}

vb_result vb__slab_reader_drain(vb_slab_reader* s, vb_slab_sink sink, void* user, vb_error* err)
{
    /* packed slabs alternate between two buffers: slab k+1 is packed while a thread writes
     * slab k (issue 13: pack + write at the write's floor).  Without the second buffer or a
     * thread, each slab is written where it was packed. */
    uint8_t* bufs[2] = {s->buf, NULL};
    if (s->buf && s->step < s->tex->dims[2])
        bufs[1] = (uint8_t*)vb_malloc(s->step * s->slice_bytes);
    slab_write w;
    pthread_t tid;
    int running = 0, ok = 1;
    for (unsigned k = 0;; ++k) {
        if (bufs[1])
            s->buf = bufs[k & 1];
        size_t n;
        const uint8_t* p = vb__slab_reader_next(s, &n);
        if (running) {
            pthread_join(tid, NULL);
            running = 0;
            if (!w.ok) {
                ok = 0;
                break;
            }
        }
        if (!p)
            break;
        w.sink = sink, w.user = user, w.p = p, w.n = n;
        if (bufs[1] && pthread_create(&tid, NULL, slab_write_run, &w) == 0) {
            running = 1;
            continue;
        }
        slab_write_run(&w);
        if (!w.ok) {
            ok = 0;
            break;
        }
    }
    s->buf = bufs[0];
    vb_free(bufs[1]);
    if (ok)
        return VB_OK;
    *err = w.err;
    return err->code;
}

int vb__file_sink_write(void* user, const uint8_t* p, size_t n, vb_error* err)
{
    vb_file_sink* fs = (vb_file_sink*)user;
    if (fwrite(p, 1, n, fs->f) != n) {
        vb_error_set(err, VB_E_IO, "%s: cannot write: %s", fs->path, strerror(errno));
        return 0;
    }
    fs->written += n;
#ifdef SYNC_FILE_RANGE_WRITE
    /* write-behind (issue 13): the disk starts on this slab's pages now, while the next slab
     * is packed, so that the commit's fsync waits for the last slab's, not for the whole
     * level's.  It only starts the write-out: an advice, whose failure changes nothing */
    (void)sync_file_range(fileno(fs->f), 0, 0, SYNC_FILE_RANGE_WRITE);
#endif
    return 1;
}

/* Level 0 into f after the head: the bytes slab by slab, or their zstd frame.
 *
 * The zstd frame must be the one ZSTD_compress makes of the whole level (the bytes of
 * every earlier volbake).  zstd's buffered streaming is not: once the level is longer than
 * zstd's window its ring buffer makes other matches.  With ZSTD_c_stableInBuffer zstd reads
 * the caller's contiguous buffer as the one-shot call does (full blocks, the same window),
 * so the level gets an address range of its own (an anonymous mapping: only the pages
 * written are resident), each slab is packed at its place, and the pages the window has
 * left behind are given back (MADV_DONTNEED): resident is the window plus a slab, never the
 * level.  test_ktx2 (slabs_identical) checks the frame against ZSTD_compress.
 * *level_size: the bytes written. */
static vb_result write_level(FILE* f, vb_slab_reader* s, int zstd_level, uint64_t* level_size, const char* path,
                             vb_error* err)
{
    *level_size = 0;
    const uint8_t* p;
    size_t n;
    if (!zstd_level) {
        vb_file_sink fs = {f, path, 0};
        vb_result r = vb__slab_reader_drain(s, vb__file_sink_write, &fs, err);
        *level_size = fs.written;
        return r;
    }
    const size_t total = s->tex->data_bytes;
    uint8_t* base = s->tex->data;
    uint8_t* mapped = NULL;
    if (!base) {
        void* m = mmap(NULL, total, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
        if (m == MAP_FAILED)
            return vb_error_set(err, VB_E_NOMEM, "%s: out of address space for %zu bytes", path, total);
        base = mapped = (uint8_t*)m;
        vb__advise_huge(mapped, total); /* each page of the level is touched once: its faults */
    }
    ZSTD_CCtx* cctx = ZSTD_createCCtx();
    const size_t out_cap = ZSTD_CStreamOutSize();
    uint8_t* out = cctx ? (uint8_t*)vb_malloc(out_cap) : NULL;
    if (!out) {
        ZSTD_freeCCtx(cctx);
        if (mapped)
            munmap(mapped, total);
        return vb_error_set(err, VB_E_NOMEM, "%s: zstd: out of memory", path);
    }
    size_t zr = ZSTD_CCtx_setParameter(cctx, ZSTD_c_compressionLevel, zstd_level);
    if (!ZSTD_isError(zr))
        zr = ZSTD_CCtx_setParameter(cctx, ZSTD_c_stableInBuffer, 1);
    if (!ZSTD_isError(zr))
        zr = ZSTD_CCtx_setPledgedSrcSize(cctx, total);
    /* what zstd may still read behind its position: the window and two blocks */
    const ZSTD_compressionParameters cp = ZSTD_getCParams(zstd_level, total, 0);
    const size_t page = (size_t)sysconf(_SC_PAGESIZE) > 0 ? (size_t)sysconf(_SC_PAGESIZE) : 4096;
    const size_t keep = ((size_t)1 << cp.windowLog) + 2 * (size_t)ZSTD_BLOCKSIZE_MAX + page;
    size_t filled = 0, dropped = 0;
    vb_file_sink fs = {f, path, 0};
    ZSTD_inBuffer in = {base, 0, 0};
    vb_result r = VB_OK;
    int last = 0;
    while (r == VB_OK && !ZSTD_isError(zr) && !last) {
        if (mapped) { /* the next slab at its place */
            p = vb__slab_reader_next(s, &n);
            memcpy(base + filled, p, n);
        } else {
            n = total - filled < SLAB_TARGET_BYTES ? total - filled : SLAB_TARGET_BYTES;
        }
        filled += n;
        in.size = filled;
        last = filled >= total;
        for (;;) {
            ZSTD_outBuffer o = {out, out_cap, 0};
            zr = ZSTD_compressStream2(cctx, &o, &in, last ? ZSTD_e_end : ZSTD_e_continue);
            if (ZSTD_isError(zr))
                break;
            if (o.pos && !vb__file_sink_write(&fs, out, o.pos, err)) {
                r = err->code;
                break;
            }
            if (last ? zr == 0 : in.pos == in.size)
                break;
        }
        if (mapped && in.pos > keep) /* an advice: at worst kept */
            dropped = vb__release_pages(mapped, dropped, in.pos - keep, 0);
    }
    *level_size = fs.written;
    if (r == VB_OK && ZSTD_isError(zr))
        r = vb_error_set(err, VB_E_INTERNAL, "%s: zstd: %s", path, ZSTD_getErrorName(zr));
    vb_free(out);
    ZSTD_freeCCtx(cctx);
    if (mapped)
        munmap(mapped, total);
    return r;
}

static vb_result ktx2_write(const char* path, const vb_texture* tex, vb_texture_slabs* slabs, const vb_kv* kv,
                            size_t kv_count, int zstd_level, vb_error* err)
{
    uint8_t* head;
    size_t head_size;
    vb_error local = {VB_OK, {0}};
    vb_result r = tex && !tex->data && !slabs ? vb_error_set(&local, VB_E_USAGE, "ktx2: no texture to write")
                                              : ktx2_head(tex, kv, kv_count, zstd_level, &head, &head_size, &local);
    if (r != VB_OK) /* "ktx2: what" becomes "<path>: what" */
        return vb_error_set(err, r, "%s: %s", path, strncmp(local.msg, "ktx2: ", 6) ? local.msg : local.msg + 6);
    vb_slab_reader s;
    if (!vb__slab_reader_init(&s, tex, slabs)) {
        vb_free(head);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory for a slab of the texture", path);
    }
    /* atomic (SPEC §5): a temporary next to path, renamed when complete; the level's size
     * under zstd is known at the end, and put into the header before the rename */
    vb_output* o;
    r = vb_output_open(path, &o, err);
    if (r == VB_OK) {
        FILE* f = vb_output_file(o);
        uint64_t level_size = 0;
        if (fwrite(head, 1, head_size, f) != head_size)
            r = vb_error_set(err, VB_E_IO, "%s: cannot write: %s", path, strerror(errno));
        if (r == VB_OK)
            r = write_level(f, &s, zstd_level, &level_size, path, err);
        if (r == VB_OK && zstd_level) {
            uint8_t b[8];
            put64(b, level_size);
            if (fseek(f, LEVEL_LENGTH_AT, SEEK_SET) != 0 || fwrite(b, 1, 8, f) != 8)
                r = vb_error_set(err, VB_E_IO, "%s: cannot write: %s", path, strerror(errno));
        }
        if (r != VB_OK)
            vb_output_abort(o);
        else
            r = vb_output_commit(o, err);
    }
    vb_free(s.buf);
    vb_free(head);
    return r;
}

vb_result vb_ktx2_write(const char* path, const vb_texture* tex, const vb_kv* kv, size_t kv_count, int zstd_level,
                        vb_error* err)
{
    return ktx2_write(path, tex, NULL, kv, kv_count, zstd_level, err);
}

vb_result vb_ktx2_write_slabs(const char* path, const vb_texture* plan, vb_texture_slabs* slabs, const vb_kv* kv,
                              size_t kv_count, int zstd_level, vb_error* err)
{
    return ktx2_write(path, plan, slabs, kv, kv_count, zstd_level, err);
}

/* ------------------------------------------------------------------ decode */

static int in_file(uint64_t offset, uint64_t length, size_t size) { return offset <= size && length <= size - offset; }

/* strnlen without POSIX: the length of s within its first max bytes */
static size_t bounded_len(const char* s, size_t max)
{
    const char* nul = (const char*)memchr(s, 0, max);
    return nul ? (size_t)(nul - s) : max;
}

/* Parses exactly `count` whitespace-separated numbers; returns 0 on anything else. */
static int parse_doubles(const char* s, double* v, int count)
{
    for (int i = 0; i < count; ++i) {
        char* end;
        errno = 0;
        v[i] = strtod(s, &end);
        if (end == s || errno == ERANGE || !isfinite(v[i]))
            return 0;
        s = end;
    }
    while (*s == ' ' || *s == '\t')
        ++s;
    return *s == 0;
}

static int parse_ints(const char* s, int32_t* v, int count)
{
    for (int i = 0; i < count; ++i) {
        char* end;
        errno = 0;
        long x = strtol(s, &end, 10);
        if (end == s || errno == ERANGE || x < INT32_MIN || x > INT32_MAX)
            return 0;
        v[i] = (int32_t)x;
        s = end;
    }
    while (*s == ' ' || *s == '\t')
        ++s;
    return *s == 0;
}

/* index->world from M = S * T(-imin + 0.5) * (world->index) (SPEC §5):
 * world->index = T(imin - 0.5) * S^-1 * M, then inverted. */
static int index_to_world_from(const double m[16], const int32_t imin[3], const uint32_t dims[3], vb_affine* out)
{
    vb_affine w2i;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            w2i.a[3 * r + c] = m[4 * c + r] * (double)dims[r];
        w2i.b[r] = m[12 + r] * (double)dims[r] + (double)imin[r] - 0.5;
    }
    return vb_affine_invert(&w2i, out);
}

/* Calls visit for every key/value entry of a KVD block after checking its bounds;
 * visit returns VB_OK or an error it has set. */
typedef vb_result (*kv_visit)(void* ctx, const char* key, size_t klen, const char* val, size_t vlen);

static vb_result kvd_scan(const uint8_t* kvd, size_t kvd_len, const char* name, kv_visit visit, void* ctx,
                          vb_error* err)
{
    for (size_t pos = 0; pos < kvd_len;) {
        if (kvd_len - pos < 4)
            return vb_error_set(err, VB_E_INPUT, "%s: truncated key/value data", name);
        uint32_t len = get32(kvd + pos);
        if (len < 2 || len > kvd_len - pos - 4)
            return vb_error_set(err, VB_E_INPUT, "%s: bad key/value entry length %u", name, len);
        const char* key = (const char*)(kvd + pos + 4);
        size_t klen = bounded_len(key, len);
        if (klen == 0 || klen == len)
            return vb_error_set(err, VB_E_INPUT, "%s: key/value entry without a NUL-terminated key", name);
        const char* val = key + klen + 1;
        size_t vlen = bounded_len(val, len - klen - 1); /* text up to its NUL (KTX: may be absent) */
        vb_result r = visit(ctx, key, klen, val, vlen);
        if (r != VB_OK)
            return r;
        pos += 4 + pad4(len);
    }
    return VB_OK;
}

typedef struct kv_collect {
    const char* name;
    vb_error* err;
    size_t text_bytes, t;
    char* text;
    int32_t imin[3];
    double m[16];
    int have_m;
} kv_collect;

/* pass 1: validate volbake's own keys and measure the "key=value\n" text */
static vb_result kv_measure(void* p, const char* key, size_t klen, const char* val, size_t vlen)
{
    kv_collect* c = p;
    c->text_bytes += klen + 1 + vlen + 1;
    char buf[1024];
    int is_imin = !strcmp(key, "volbake.indexMin"), is_m = !strcmp(key, "volbake.worldToTexture");
    if (!is_imin && !is_m)
        return VB_OK;
    if (vlen >= sizeof(buf))
        return vb_error_set(c->err, VB_E_INPUT, "%s: %s too long", c->name, key);
    memcpy(buf, val, vlen);
    buf[vlen] = 0;
    if (is_imin && !parse_ints(buf, c->imin, 3))
        return vb_error_set(c->err, VB_E_INPUT, "%s: volbake.indexMin is not 3 integers", c->name);
    if (is_m && !(c->have_m = parse_doubles(buf, c->m, 16)))
        return vb_error_set(c->err, VB_E_INPUT, "%s: volbake.worldToTexture is not 16 numbers", c->name);
    const char* bad_m = is_m ? vb_world_to_texture_problem(c->m) : NULL;
    if (bad_m) /* else eval would measure nothing and diff compare other places */
        return vb_error_set(c->err, VB_E_INPUT, "%s: volbake.worldToTexture %s", c->name, bad_m);
    return VB_OK;
}

/* pass 2: copy out, one line an entry */
static vb_result kv_copy(void* p, const char* key, size_t klen, const char* val, size_t vlen)
{
    kv_collect* c = p;
    memcpy(c->text + c->t, key, klen);
    c->text[c->t + klen] = '=';
    for (size_t i = 0; i < vlen; ++i)
        c->text[c->t + klen + 1 + i] = (val[i] == '\n' || val[i] == '\r') ? ' ' : val[i];
    c->t += klen + 1 + vlen;
    c->text[c->t++] = '\n';
    return VB_OK;
}

typedef struct kv_find {
    const char* key;
    char* buf;
    size_t size;
    int found;
} kv_find;

static vb_result kv_match(void* p, const char* key, size_t klen, const char* val, size_t vlen)
{
    kv_find* f = p;
    (void)klen;
    if (!f->found && !strcmp(key, f->key)) {
        size_t n = vlen < f->size - 1 ? vlen : f->size - 1;
        memcpy(f->buf, val, n);
        f->buf[n] = 0;
        f->found = 1;
    }
    return VB_OK;
}

vb_result vb_ktx2_lookup_key(const void* data, size_t size, const char* name, const char* key, char* buf,
                             size_t buf_size, int* found, vb_error* err)
{
    *found = 0;
    vb_ktx2_header h;
    vb_result r = vb_ktx2_parse_header(data, size, name, &h, err);
    if (r != VB_OK)
        return r;
    if (!in_file(h.kvd_offset, h.kvd_length, size))
        return vb_error_set(err, VB_E_INPUT, "%s: key/value data outside the file", name);
    kv_find f = {key, buf, buf_size, 0};
    if (!buf_size)
        return vb_error_set(err, VB_E_USAGE, "%s: no room for the value of %s", name, key);
    r = kvd_scan((const uint8_t*)data + h.kvd_offset, h.kvd_length, name, kv_match, &f, err);
    *found = f.found;
    return r;
}

vb_result vb_ktx2_decode(const void* data, size_t size, const char* name, vb_texture** out, char** kv_out,
                         vb_error* err)
{
    *out = NULL;
    if (kv_out)
        *kv_out = NULL;
    const uint8_t* d = (const uint8_t*)data;
    if (!name)
        name = "<memory>";
    /* the header and level index are read in one place (io_texture.c), the one info prints */
    vb_ktx2_header h;
    vb_result hr = vb_ktx2_parse_header(data, size, name, &h, err);
    if (hr != VB_OK)
        return hr;
    const uint32_t vk = h.vk_format, tsize = h.type_size;
    const uint32_t dims[3] = {h.pixel_width, h.pixel_height, h.pixel_depth};
    const uint32_t layers = h.layer_count, faces = h.face_count, levels = h.level_count, scheme = h.supercompression;
    const uint32_t dfd_off = h.dfd_offset, dfd_len = h.dfd_length, kvd_off = h.kvd_offset, kvd_len = h.kvd_length;
    const uint64_t sgd_off = h.sgd_offset, sgd_len = h.sgd_length;

    vb_format f = VB_FORMAT_COUNT;
    for (int i = 0; i < VB_FORMAT_COUNT; ++i)
        if (vb_format_get((vb_format)i)->vk_format == vk)
            f = (vb_format)i;
    if (f == VB_FORMAT_COUNT)
        return vb_error_set(err, VB_E_INPUT, "%s: vkFormat %u is not a volbake packing (38, 64, 97, 109 or 37)", name,
                            vk);
    const vb_format_info* info = vb_format_get(f);
    if (tsize != type_size(f))
        return vb_error_set(err, VB_E_INPUT, "%s: typeSize %u, expected %u for %s", name, tsize, type_size(f),
                            info->vk_name);
    if (!dims[0] || !dims[1] || !dims[2])
        return vb_error_set(err, VB_E_INPUT, "%s: not a 3D texture (%u x %u x %u)", name, dims[0], dims[1], dims[2]);
    if (layers != 0 || faces != 1)
        return vb_error_set(err, VB_E_UNSUPPORTED, "%s: array or cube map textures are not supported", name);
    if (levels > 1)
        return vb_error_set(err, VB_E_UNSUPPORTED, "%s: %u mip levels (volbake reads one)", name, levels);
    if (scheme != SCHEME_NONE && scheme != SCHEME_ZSTD)
        return vb_error_set(err, VB_E_UNSUPPORTED, "%s: supercompression scheme %u (volbake reads none or zstd)", name,
                            scheme);
    if (!in_file(sgd_off, sgd_len, size))
        return vb_error_set(err, VB_E_INPUT, "%s: supercompression global data outside the file", name);

    /* DFD: the basic block volbake (and libktx) write for this format */
    if (!in_file(dfd_off, dfd_len, size) || dfd_len < 4 || get32(d + dfd_off) != dfd_len)
        return vb_error_set(err, VB_E_INPUT, "%s: bad DFD (offset %u, length %u)", name, dfd_off, dfd_len);
    uint8_t want[DFD_BYTES];
    dfd_build(f, want);
    const uint8_t* dfd = d + dfd_off;
    int dfd_ok = dfd_len == DFD_BYTES && !memcmp(dfd, want, 12) /* size, vendor/type, version/block size */
                 && dfd[12] == 1 /* colorModel RGBSDA */ && (dfd[14] == 1 || dfd[14] == 0) /* linear */
                 && get32(dfd + 16) == 0                                                   /* texel block 1x1x1 */
                 && (get32(dfd + 20) == info->bytes || (scheme != SCHEME_NONE && get32(dfd + 20) == 0)) &&
                 get32(dfd + 24) == 0 && !memcmp(dfd + 28, want + 28, 16 * DFD_SAMPLES);
    if (!dfd_ok)
        return vb_error_set(err, VB_E_INPUT, "%s: the DFD does not describe %s", name, info->vk_name);

    /* level 0 */
    const uint64_t lvl_off = h.level_offset, lvl_len = h.level_length, lvl_raw = h.level_uncompressed;
    uint64_t texels = (uint64_t)dims[0] * dims[1];
    if (dims[2] > UINT64_MAX / info->bytes / texels || texels * dims[2] * info->bytes > SIZE_MAX)
        return vb_error_set(err, VB_E_INPUT, "%s: texture too large (%u x %u x %u)", name, dims[0], dims[1], dims[2]);
    size_t raw_bytes = (size_t)(texels * dims[2] * info->bytes);
    if (!in_file(lvl_off, lvl_len, size))
        return vb_error_set(err, VB_E_INPUT, "%s: truncated: level 0 needs %llu bytes at offset %llu, file has %zu",
                            name, (unsigned long long)lvl_len, (unsigned long long)lvl_off, size);
    if (lvl_raw != raw_bytes || (scheme == SCHEME_NONE && lvl_len != raw_bytes))
        return vb_error_set(err, VB_E_INPUT, "%s: level 0 holds %llu bytes, %u x %u x %u %s needs %zu", name,
                            (unsigned long long)(scheme == SCHEME_NONE ? lvl_len : lvl_raw), dims[0], dims[1], dims[2],
                            info->name, raw_bytes);

    /* KVD: every entry inside kvdByteLength (KTX "Key/Value Data") */
    if (!in_file(kvd_off, kvd_len, size))
        return vb_error_set(err, VB_E_INPUT, "%s: key/value data outside the file", name);
    kv_collect kc;
    memset(&kc, 0, sizeof(kc));
    kc.name = name;
    kc.err = err;
    kc.text_bytes = 1;
    vb_result kr = kvd_scan(d + kvd_off, kvd_len, name, kv_measure, &kc, err);
    if (kr == VB_OK && kv_out) {
        if (!(kc.text = (char*)vb_malloc(kc.text_bytes)))
            return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", name);
        kr = kvd_scan(d + kvd_off, kvd_len, name, kv_copy, &kc, err);
        kc.text[kc.t] = 0;
        *kv_out = kc.text;
    }
    if (kr != VB_OK) {
        if (kv_out) {
            vb_free(*kv_out);
            *kv_out = NULL;
        }
        return kr;
    }
    int32_t imin[3] = {kc.imin[0], kc.imin[1], kc.imin[2]};
    double m[16];
    memcpy(m, kc.m, sizeof(m));
    int have_m = kc.have_m;

    const uint8_t* level = d + lvl_off;
    const char* bad = NULL;
    if (scheme == SCHEME_ZSTD) {
        /* the frame's size before allocating: the header's, else the most its blocks can
         * hold, so that the dims of a small file cannot ask for gigabytes */
        unsigned long long content = ZSTD_getFrameContentSize(level, (size_t)lvl_len);
        int known = content != ZSTD_CONTENTSIZE_UNKNOWN;
        if (!known)
            content = ZSTD_decompressBound(level, (size_t)lvl_len);
        if (content == ZSTD_CONTENTSIZE_ERROR)
            bad = "not a zstd frame";
        else if (known ? content != raw_bytes : content < raw_bytes)
            bad = "wrong decompressed size";
    }
    /* the declared size against the memory budget before allocating or inflating: a small
     * zstd file can declare gigabytes (SPEC §6 exit 5) */
    vb_result rb = bad ? VB_OK : vb_budget_check(raw_bytes, name, "texture memory", err);
    if (rb != VB_OK) {
        if (kv_out) {
            vb_free(*kv_out);
            *kv_out = NULL;
        }
        return rb;
    }
    vb_texture* tex = bad ? NULL : (vb_texture*)vb_calloc(1, sizeof(vb_texture));
    uint8_t* pixels = bad ? NULL : (uint8_t*)vb_malloc(raw_bytes);
    if (!bad && (!tex || !pixels)) {
        vb_free(tex);
        vb_free(pixels);
        if (kv_out) {
            vb_free(*kv_out);
            *kv_out = NULL;
        }
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory for %zu bytes", name, raw_bytes);
    }
    if (!bad && scheme == SCHEME_ZSTD) {
        size_t got = ZSTD_decompress(pixels, raw_bytes, level, (size_t)lvl_len);
        if (ZSTD_isError(got))
            bad = ZSTD_getErrorName(got);
        else if (got != raw_bytes)
            bad = "wrong decompressed size";
    } else if (!bad) {
        memcpy(pixels, level, raw_bytes);
    }
    if (bad) {
        vb_free(tex);
        vb_free(pixels);
        if (kv_out) {
            vb_free(*kv_out);
            *kv_out = NULL;
        }
        return vb_error_set(err, VB_E_INPUT, "%s: level 0: zstd: %s", name, bad);
    }

    tex->format = f;
    memcpy(tex->dims, dims, sizeof(dims));
    memcpy(tex->index_min, imin, sizeof(imin));
    tex->data = pixels;
    tex->data_bytes = raw_bytes;
    if (have_m && index_to_world_from(m, imin, dims, &tex->index_to_world)) {
        memcpy(tex->world_to_texture, m, sizeof(m));
    } else { /* no (usable) transform: index space is world space */
        memset(&tex->index_to_world, 0, sizeof(tex->index_to_world));
        tex->index_to_world.a[0] = tex->index_to_world.a[4] = tex->index_to_world.a[8] = 1.0;
        vb_world_to_texture(&tex->index_to_world, imin, dims, tex->world_to_texture);
    }
    *out = tex;
    return VB_OK;
}

vb_result vb_ktx2_read(const char* path, vb_texture** out, char** kv_out, vb_error* err)
{
    *out = NULL;
    if (kv_out)
        *kv_out = NULL;
    uint8_t* data;
    size_t size;
    vb_result r = vb_file_read_all(path, 0, &data, &size, err);
    if (r != VB_OK)
        return r;
    r = vb_ktx2_decode(data, size, path, out, kv_out, err);
    vb_free(data);
    return r;
}

/* The key/value data of a volbake KTX2 is a few hundred bytes; more than this is not read
 * just to look up one key (the caller treats "not found" as "bake again"). */
#define KEY_READ_MAX ((size_t)1 << 20)

vb_result vb_ktx2_read_key(const char* path, const char* key, char* buf, size_t buf_size, int* found, vb_error* err)
{
    *found = 0;
    FILE* f = NULL;
    vb_result r = vb_file_open_regular(path, &f, err); /* never blocks on a FIFO */
    if (r != VB_OK)
        return r;
    uint8_t head[HEADER_BYTES + LEVEL_INDEX_BYTES];
    vb_ktx2_header h;
    r = vb_ktx2_parse_header(head, fread(head, 1, sizeof(head), f), path, &h, err);
    const uint64_t need = (uint64_t)h.kvd_offset + h.kvd_length; /* the KVD is read from the file's start */
    if (r == VB_OK && need > KEY_READ_MAX)
        r = vb_error_set(err, VB_E_LIMIT, "%s: key/value data ends past %zu bytes", path, KEY_READ_MAX);
    uint8_t* data = r == VB_OK ? (uint8_t*)vb_malloc(need ? (size_t)need : 1) : NULL;
    if (r == VB_OK && !data)
        r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    size_t got = 0;
    if (r == VB_OK) {
        rewind(f);
        got = fread(data, 1, (size_t)need, f);
        if (ferror(f))
            r = vb_error_set(err, VB_E_IO, "%s: read error", path);
    }
    fclose(f);
    if (r == VB_OK)
        r = vb_ktx2_lookup_key(data, got, path, key, buf, buf_size, found, err);
    vb_free(data);
    return r;
}
