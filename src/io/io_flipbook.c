/* This file is part of volbake; see vb.h for version/license details */
/* Flipbook outputs (issue 12, SPEC §5; see io_flipbook.h): the layout, the pixels, the
 * PNG encoder (libpng) and the sidecar.
 *
 * The engines' conventions, read at their sources:
 * - Unreal (Engine/Source/Runtime/Engine/Private/VolumeTexture.cpp,
 *   UVolumeTexture::UpdateSourceFromSourceTexture): slice z is the tile at
 *   ((z % NumTilesX) * TileSizeX, (z / NumTilesX) * TileSizeY), rows copied top to bottom
 *   (no flip); depth = min(NumTilesX * NumTilesY, MAX_VOLUME_TEXTURE_DEPTH = 512).
 * - Godot (editor/import/resource_importer_layered_texture.cpp, 3d_texture importer):
 *   slices/horizontal and slices/vertical, each 1..256; slice i*h + j is the region at
 *   (j * w, i * h), no flip; every tile is a slice (depth = cols * rows).
 * - Unity (TextureImporterShape.Texture3D, flipbookColumns/flipbookRows; manual "Create a
 *   3D texture": at most 2048 x 2048 x 2048): one slice per cell, cells numbered from the
 *   top-left row by row, and, as for every Unity texture, texel row 0 is the image's
 *   bottom row: y runs up inside a tile.
 * So the image is written once, y down inside each tile (Unreal, Godot, three.js), and
 * the sidecar gives each engine its own world->texture matrix: depth = the slices the
 * engine imports (the grid's cols * rows, past the baked ones: empty texels), and for
 * Unity y -> 1 - y.  No tile is ever flipped in the file. */
#include "io_flipbook.h"
#include "io_internal.h"
#include "json_read.h"

#include <math.h>
#include <png.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#pragma weak vb_image_write_oiio

#define EXR_MAX_SIDE 0x7fffffffu /* EXR: the data window is int32 */
#define ENGINE_MAX_IMAGE 16384u  /* Unity's and Unreal's largest 2D texture, Godot's GPU limit */
#define UNITY_MAX_3D 2048u
#define UNREAL_MAX_DEPTH 512u
#define GODOT_MAX_TILES 256u

vb_flipbook_kind vb_flipbook_kind_of(const char* path)
{
    char ext[16];
    vb_path_ext(path, ext, sizeof(ext));
    if (!strcmp(ext, "png"))
        return VB_FLIPBOOK_PNG;
    if (!strcmp(ext, "exr"))
        return VB_FLIPBOOK_EXR;
    /* lossless formats only (a lossy .jpg would change the tangents) */
    if (vb_image_write_oiio && (!strcmp(ext, "tif") || !strcmp(ext, "tiff") || !strcmp(ext, "tga")))
        return VB_FLIPBOOK_OIIO;
    return VB_FLIPBOOK_NONE;
}

const char* vb_flipbook_extensions(void)
{
    return vb_image_write_oiio ? ".png, .exr, .tif, .tiff, .tga" : ".png, .exr";
}

/* The bits a container stores for -f FORMAT (0: refused).  PNG and OIIO: rgba8/rgba8u ->
 * 8 (rgba8u's encoding), rgba16f -> 16 (unsigned, t*0.5+0.5); EXR: rgba8/rgba16f -> half,
 * rgba32f -> float; OIIO: rgba32f -> float too (e.g. a float TIFF). */
static int flipbook_bits(vb_flipbook_kind kind, vb_format format)
{
    int eight = format == VB_FORMAT_RGBA8 || format == VB_FORMAT_RGBA8U;
    switch (kind) {
    case VB_FLIPBOOK_PNG: return eight ? 8 : format == VB_FORMAT_RGBA16F ? 16 : 0;
    case VB_FLIPBOOK_OIIO: return eight ? 8 : format == VB_FORMAT_RGBA16F ? 16 : format == VB_FORMAT_RGBA32F ? 32 : 0;
    case VB_FLIPBOOK_EXR:
        return format == VB_FORMAT_RGBA8 || format == VB_FORMAT_RGBA16F ? 16 : format == VB_FORMAT_RGBA32F ? 32 : 0;
    default: return 0;
    }
}

/* The near-square default: the grid whose image has the shortest longest side (what the
 * engines' and formats' limits bound), then the fewest empty slices, then fewest columns. */
static void default_grid(const uint32_t dims[3], uint32_t* cols, uint32_t* rows)
{
    uint64_t best_side = UINT64_MAX, best_waste = UINT64_MAX;
    uint32_t nz = dims[2] ? dims[2] : 1;
    *cols = 1, *rows = nz;
    for (uint32_t c = 1; c <= nz; ++c) {
        uint32_t r = (nz + c - 1) / c;
        uint64_t w = (uint64_t)c * dims[0], h = (uint64_t)r * dims[1];
        uint64_t side = w > h ? w : h, waste = (uint64_t)c * r - nz;
        if (side < best_side || (side == best_side && waste < best_waste)) {
            best_side = side, best_waste = waste;
            *cols = c, *rows = r;
        }
    }
}

vb_result vb_flipbook_plan(const char* path, const uint32_t dims[3], vb_format format, uint64_t tiles,
                           vb_flipbook_plan_t* out, vb_error* err)
{
    memset(out, 0, sizeof(*out));
    out->kind = vb_flipbook_kind_of(path);
    if (out->kind == VB_FLIPBOOK_NONE)
        return vb_error_set(err, VB_E_USAGE, "%s: not an image extension", path);
    const vb_format_info* fi = vb_format_get(format);
    out->bits = flipbook_bits(out->kind, format);
    if (!out->bits) {
        const char* stores = out->kind == VB_FLIPBOOK_PNG ? "8 bits (-f rgba8u, also for the default rgba8) or 16 bits "
                                                            "(-f rgba16f); rgba32f needs .exr"
                             : out->kind == VB_FLIPBOOK_EXR
                                 ? "half (-f rgba16f, also for the default rgba8) or float (-f rgba32f)"
                                 : "8 bits (-f rgba8u), 16 bits (-f rgba16f) or float (-f rgba32f)";
        return vb_error_set(err, VB_E_USAGE, "%s: a flipbook of this type cannot store -f %s: it stores %s", path,
                            fi ? fi->name : "?", stores);
    }
    out->is_signed = out->kind == VB_FLIPBOOK_EXR || out->bits == 32;
    /* 8 bits: rgba8u's bytes as packed; half: rgba16f's bits; 16-bit unsigned and float
     * from the exact floats */
    out->packing = out->bits == 8                      ? VB_FORMAT_RGBA8U
                   : out->bits == 16 && out->is_signed ? VB_FORMAT_RGBA16F
                                                       : VB_FORMAT_RGBA32F;
    out->encoding = out->bits == 8 ? "rgba8u" : out->bits == 16 ? (out->is_signed ? "rgba16f" : "rgba16u") : "rgba32f";
    memcpy(out->dims, dims, sizeof(out->dims));
    if (tiles) {
        out->cols = (uint32_t)(tiles >> 32), out->rows = (uint32_t)(tiles & 0xffffffffu);
        if ((uint64_t)out->cols * out->rows < dims[2])
            return vb_error_set(err, VB_E_USAGE, "%s: --tiles %ux%u holds %llu slices, the texture has %u", path,
                                out->cols, out->rows, (unsigned long long)out->cols * out->rows, dims[2]);
    } else {
        default_grid(dims, &out->cols, &out->rows);
    }
    uint64_t depth = (uint64_t)out->cols * out->rows;
    out->width = (uint64_t)out->cols * dims[0];
    out->height = (uint64_t)out->rows * dims[1];
    uint64_t max_side = out->kind == VB_FLIPBOOK_EXR   ? EXR_MAX_SIDE
                        : out->kind == VB_FLIPBOOK_PNG ? VB_PNG_MAX_SIDE
                                                       : 0x7fffffffu;
    if (out->width > max_side || out->height > max_side || depth > 0xffffffffu)
        return vb_error_set(err, VB_E_LIMIT,
                            "%s: a %ux%u tile grid of %ux%u slices is a %llux%llu image, past the %s maximum of %llu "
                            "pixels a side (--tiles)",
                            path, out->cols, out->rows, dims[0], dims[1], (unsigned long long)out->width,
                            (unsigned long long)out->height,
                            out->kind == VB_FLIPBOOK_EXR   ? "EXR"
                            : out->kind == VB_FLIPBOOK_PNG ? "PNG"
                                                           : "image",
                            (unsigned long long)max_side);
    out->depth = (uint32_t)depth;
    return VB_OK;
}

/* ------------------------------------------------------------------ engines */

typedef struct engine_note {
    char text[4][200];
    int count;
} engine_note;

static void note(engine_note* n, const char* fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static void note(engine_note* n, const char* fmt, ...)
{
    if (n->count >= 4)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(n->text[n->count++], sizeof(n->text[0]), fmt, ap);
    va_end(ap);
}

static void image_note(engine_note* n, const vb_flipbook_plan_t* p)
{
    if (p->width > ENGINE_MAX_IMAGE || p->height > ENGINE_MAX_IMAGE)
        note(n, "the %llux%llu image is past its largest 2D texture (%u a side)", (unsigned long long)p->width,
             (unsigned long long)p->height, ENGINE_MAX_IMAGE);
}

static void unity_notes(const vb_flipbook_plan_t* p, engine_note* n)
{
    memset(n, 0, sizeof(*n));
    if (p->dims[0] > UNITY_MAX_3D || p->dims[1] > UNITY_MAX_3D || p->depth > UNITY_MAX_3D)
        note(n, "a %ux%ux%u texture is past its 3D limit of %u a side", p->dims[0], p->dims[1], p->depth, UNITY_MAX_3D);
    image_note(n, p);
}

static uint32_t unreal_depth(const vb_flipbook_plan_t* p)
{
    return p->depth < UNREAL_MAX_DEPTH ? p->depth : UNREAL_MAX_DEPTH;
}

static void unreal_notes(const vb_flipbook_plan_t* p, engine_note* n)
{
    memset(n, 0, sizeof(*n));
    if (p->dims[2] > UNREAL_MAX_DEPTH)
        note(n, "%u slices are past its %u (it drops slices %u..%u)", p->dims[2], UNREAL_MAX_DEPTH, UNREAL_MAX_DEPTH,
             p->dims[2] - 1);
    image_note(n, p);
}

static void godot_notes(const vb_flipbook_plan_t* p, engine_note* n)
{
    memset(n, 0, sizeof(*n));
    if (p->cols > GODOT_MAX_TILES || p->rows > GODOT_MAX_TILES)
        note(n, "a %ux%u tile grid is past its %u tiles a side (--tiles)", p->cols, p->rows, GODOT_MAX_TILES);
    image_note(n, p);
}

int vb_flipbook_engine_warnings(const vb_flipbook_plan_t* plan, char* buf, size_t buf_size)
{
    static const char* const names[3] = {"Unity", "Unreal", "Godot"};
    void (*const fns[3])(const vb_flipbook_plan_t*, engine_note*) = {unity_notes, unreal_notes, godot_notes};
    size_t len = 0;
    int count = 0;
    if (buf_size)
        buf[0] = 0;
    for (int e = 0; e < 3; ++e) {
        engine_note n;
        fns[e](plan, &n);
        for (int i = 0; i < n.count; ++i, ++count)
            if (len < buf_size)
                len += (size_t)snprintf(buf + len, buf_size - len, "%s%s cannot import it: %s", len ? "\n" : "",
                                        names[e], n.text[i]);
    }
    return count;
}

void vb_flipbook_sidecar_path(const char* path, char* buf, size_t buf_size)
{
    snprintf(buf, buf_size, "%s.json", path);
}

/* ------------------------------------------------------------------ pixels */

static uint32_t get32(const uint8_t* p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static float texel_float(const uint8_t* p)
{
    uint32_t u = get32(p);
    float f;
    memcpy(&f, &u, sizeof(f));
    return f;
}

/* t*0.5+0.5 at 16 bits, round to nearest; w's magnitude (the seam side, 0.5..1) kept */
static uint16_t unorm16(float v)
{
    double c = floor(((double)v * 0.5 + 0.5) * 65535.0 + 0.5);
    return (uint16_t)(c < 0.0 ? 0.0 : c > 65535.0 ? 65535.0 : c);
}

/* The image: bytes per pixel 4 (8 bits), 8 (16 bits: uint16 host order or half bits) or
 * 16 (float); every pixel outside the baked slices is the empty texel (SPEC §5: 128 or
 * 32768 in all four channels when unsigned, so a bilinear blend gains almost nothing and
 * never flips w's sign; 0 when signed). */
static uint8_t* build_pixels(const vb_flipbook_plan_t* p, const vb_texture* tex, size_t* bpp_out)
{
    const int half = p->kind == VB_FLIPBOOK_EXR && p->bits == 16;
    const size_t bpp = p->bits == 8 ? 4 : p->bits == 16 ? 8 : 16;
    const size_t tb = vb_format_get(tex->format)->bytes;
    const size_t w = (size_t)p->width, h = (size_t)p->height;
    if (h && w > SIZE_MAX / h / bpp)
        return NULL;
    uint8_t* img = (uint8_t*)vb_malloc(w * h * bpp);
    if (!img)
        return NULL;
    /* the empty texel */
    uint8_t empty[16];
    memset(empty, 0, sizeof(empty));
    if (p->bits == 8) {
        memset(empty, 128, 4);
    } else if (p->bits == 16 && !half) {
        uint16_t e = 32768;
        for (int c = 0; c < 4; ++c)
            memcpy(empty + 2 * c, &e, 2);
    }
    for (size_t i = 0; i < w * h; ++i)
        memcpy(img + i * bpp, empty, bpp);
    const uint32_t nx = p->dims[0], ny = p->dims[1];
    for (uint32_t z = 0; z < p->dims[2]; ++z) {
        size_t ox = (size_t)(z % p->cols) * nx, oy = (size_t)(z / p->cols) * ny;
        for (uint32_t y = 0; y < ny; ++y) {
            const uint8_t* src = tex->data + (((size_t)z * ny + y) * nx) * tb;
            uint8_t* dst = img + ((oy + y) * w + ox) * bpp;
            if (p->bits != 16 || half) { /* rgba8u bytes, half bits, floats: as packed */
                memcpy(dst, src, (size_t)nx * bpp);
                continue;
            }
            for (uint32_t x = 0; x < nx; ++x) { /* 16-bit unsigned from the floats */
                const uint8_t* t = src + (size_t)x * tb;
                uint16_t c[4];
                if (texel_float(t + 12) == 0.0f) {
                    c[0] = c[1] = c[2] = c[3] = 32768;
                } else {
                    for (int k = 0; k < 4; ++k)
                        c[k] = unorm16(texel_float(t + 4 * k));
                }
                memcpy(dst + (size_t)x * 8, c, 8);
            }
        }
    }
    *bpp_out = bpp;
    return img;
}

/* ------------------------------------------------------------------ sidecar */

static void json_matrix(vb_sb* sb, const char* key, const double m[16])
{
    vb_json_begin(sb, key, '[');
    for (int i = 0; i < 16; ++i)
        vb_json_num(sb, NULL, m[i]);
    vb_json_end(sb, ']');
}

/* M for an engine that imports `depth` slices, y down or (Unity) up: the texture's M with
 * its z row scaled by nz / depth, and for y up the y row mirrored (y -> 1 - y). */
static void engine_matrix(const vb_texture* tex, uint32_t depth, int y_up, double m[16])
{
    memcpy(m, tex->world_to_texture, sizeof(double) * 16);
    double s = (double)tex->dims[2] / (double)depth;
    for (int c = 0; c < 4; ++c)
        m[4 * c + 2] *= s;
    if (y_up) {
        for (int c = 0; c < 4; ++c)
            m[4 * c + 1] = -m[4 * c + 1];
        m[13] += 1.0;
    }
}

static void json_notes(vb_sb* sb, const engine_note* n)
{
    vb_json_bool(sb, "importable", n->count == 0);
    vb_json_begin(sb, "warnings", '[');
    for (int i = 0; i < n->count; ++i)
        vb_json_str(sb, NULL, n->text[i]);
    vb_json_end(sb, ']');
}

static char* sidecar_json(const char* path, const vb_flipbook_plan_t* p, const vb_texture* tex, const vb_kv* kv,
                          size_t kv_count, uint64_t image_bytes, uint32_t image_crc)
{
    vb_sb sb;
    memset(&sb, 0, sizeof(sb));
    const char* base = strrchr(path, '/');
    base = base ? base + 1 : path;
    const int unsigned_ = !p->is_signed;
    const char* container = p->kind == VB_FLIPBOOK_PNG ? "png" : p->kind == VB_FLIPBOOK_EXR ? "exr" : "image";
    const char* sample = p->bits == 8 ? "uint8" : p->bits == 16 ? (p->is_signed ? "half" : "uint16") : "float";
    double m[16];
    char crc[16];
    snprintf(crc, sizeof(crc), "%08x", (unsigned)image_crc);
    vb_json_begin(&sb, NULL, '{');
    vb_json_str(&sb, "schema", "volbake.flipbook/1");
    vb_json_str(&sb, "image", base);
    vb_json_str(&sb, "container", container);
    vb_json_u64(&sb, "image_bytes", image_bytes);
    vb_json_str(&sb, "image_crc32", crc);
    vb_json_u64(&sb, "width", p->width);
    vb_json_u64(&sb, "height", p->height);
    vb_json_u64(&sb, "channels", 4);
    vb_json_str(&sb, "sample", sample);
    vb_json_u64(&sb, "bits", (uint64_t)p->bits);
    vb_json_str(&sb, "encoding", p->encoding);
    vb_json_str(&sb, "decode", unsigned_ ? "tw = c * 2 - 1 (c in 0..1)" : "tw = c");
    vb_json_begin(&sb, "empty", '[');
    for (int c = 0; c < 4; ++c)
        vb_json_u64(&sb, NULL, p->bits == 8 ? 128 : unsigned_ ? 32768 : 0);
    vb_json_end(&sb, ']');
    const char* wc = VB_W_CODE_SIGN; /* the magnitude as the bake's VB_W_CODE_KEY says */
    for (size_t i = 0; i < kv_count; ++i)
        if (!strcmp(kv[i].key, VB_W_CODE_KEY) && kv[i].value)
            wc = kv[i].value;
    char w[160];
    snprintf(w, sizeof(w), "%ssign = handedness, %s, 0 = empty", unsigned_ ? "alpha*2-1: " : "",
             !strcmp(wc, VB_W_CODE_SIDE_HEIGHT) ? "|w| = 0.5 + (32 sc + hc) / 2048 (volbake.wCode side+height)"
             : !strcmp(wc, VB_W_CODE_SIDE)      ? "|w| = 0.5 + side/4 (volbake.wCode side)"
                                                : "|w| = 1 (volbake.wCode sign)");
    vb_json_str(&sb, "w", p->bits == 8 ? "alpha: 255 = +1, 0 = -1, 128 = empty" : w);
    vb_json_begin(&sb, "dims", '[');
    for (int c = 0; c < 3; ++c)
        vb_json_u64(&sb, NULL, p->dims[c]);
    vb_json_end(&sb, ']');
    vb_json_u64(&sb, "depth", p->depth);
    vb_json_begin(&sb, "tiles", '{');
    vb_json_u64(&sb, "cols", p->cols);
    vb_json_u64(&sb, "rows", p->rows);
    vb_json_u64(&sb, "tile_width", p->dims[0]);
    vb_json_u64(&sb, "tile_height", p->dims[1]);
    vb_json_str(&sb, "order", "row-major from the top-left: slice z at column z % cols, row z / cols");
    vb_json_str(&sb, "y", "down: texel row y of a slice is image row (z / cols) * tile_height + y");
    vb_json_end(&sb, '}');
    vb_json_begin(&sb, "index_min", '[');
    for (int c = 0; c < 3; ++c)
        vb_json_i64(&sb, NULL, tex->index_min[c]);
    vb_json_end(&sb, ']');
    engine_matrix(tex, p->depth, 0, m);
    json_matrix(&sb, "world_to_texture", m);
    vb_affine_to_mat4(&tex->index_to_world, m);
    json_matrix(&sb, "index_to_world", m);

    engine_note n;
    vb_json_begin(&sb, "engines", '{');
    vb_json_begin(&sb, "unity", '{');
    unity_notes(p, &n);
    json_notes(&sb, &n);
    vb_json_str(&sb, "texture_shape", "3D");
    vb_json_u64(&sb, "columns", p->cols);
    vb_json_u64(&sb, "rows", p->rows);
    vb_json_u64(&sb, "depth", p->depth);
    vb_json_bool(&sb, "srgb", 0);
    vb_json_bool(&sb, "generate_mipmaps", 0);
    vb_json_str(&sb, "compression", "None");
    vb_json_str(&sb, "filter_mode", "Bilinear");
    vb_json_str(&sb, "wrap_mode", "Clamp");
    vb_json_str(&sb, "shader", "shaders/volbake_tangent.hlsl; y runs up in a Unity texture: use this world_to_texture");
    engine_matrix(tex, p->depth, 1, m);
    json_matrix(&sb, "world_to_texture", m);
    vb_json_end(&sb, '}');
    vb_json_begin(&sb, "unreal", '{');
    unreal_notes(p, &n);
    json_notes(&sb, &n);
    vb_json_str(&sb, "create", "Create Volume Texture from the imported 2D texture");
    vb_json_u64(&sb, "tile_size_x", p->dims[0]);
    vb_json_u64(&sb, "tile_size_y", p->dims[1]);
    vb_json_u64(&sb, "depth", unreal_depth(p));
    vb_json_bool(&sb, "srgb", 0);
    vb_json_str(&sb, "compression_settings",
                p->is_signed || p->bits == 16 ? "HDR (RGBA16F) or TC_Default with no compression"
                                              : "VectorDisplacementmap (RGBA8, uncompressed)");
    vb_json_str(&sb, "mip_gen_settings", "NoMipmaps");
    vb_json_str(&sb, "address_mode", "Clamp");
    vb_json_str(&sb, "shader", "shaders/volbake_tangent.hlsl in a Custom node");
    engine_matrix(tex, unreal_depth(p), 0, m);
    json_matrix(&sb, "world_to_texture", m);
    vb_json_end(&sb, '}');
    vb_json_begin(&sb, "godot", '{');
    godot_notes(p, &n);
    json_notes(&sb, &n);
    vb_json_str(&sb, "importer", "3d_texture");
    vb_json_u64(&sb, "slices/horizontal", p->cols);
    vb_json_u64(&sb, "slices/vertical", p->rows);
    vb_json_u64(&sb, "depth", p->depth);
    vb_json_str(&sb, "compress/mode", "Lossless");
    vb_json_bool(&sb, "mipmaps/generate", 0);
    vb_json_str(&sb, "shader",
                "shaders/volbake_tangent.gdshaderinc: uniform sampler3D with filter_linear, repeat_disable and no "
                "source_color hint");
    engine_matrix(tex, p->depth, 0, m);
    json_matrix(&sb, "world_to_texture", m);
    vb_json_end(&sb, '}');
    vb_json_end(&sb, '}');

    vb_json_begin(&sb, "metadata", '{');
    for (size_t i = 0; i < kv_count; ++i) {
        const char* v = kv[i].value;
        if (!strcmp(kv[i].key, "volbake.format"))
            v = p->encoding; /* what the image holds (the default rgba8 is stored as rgba8u or half) */
        vb_json_str(&sb, kv[i].key, v);
    }
    vb_json_end(&sb, '}');
    vb_json_end(&sb, '}');
    vb_sb_printf(&sb, "\n");
    if (sb.failed) {
        vb_sb_free(&sb);
        return NULL;
    }
    return sb.data;
}

static uint32_t crc32_of(const uint8_t* data, size_t size);

/* ------------------------------------------------------------------ write */

vb_result vb_flipbook_write(const char* path, const vb_flipbook_plan_t* plan, const vb_texture* tex, const vb_kv* kv,
                            size_t kv_count, vb_error* err)
{
    if (tex->format != plan->packing || memcmp(tex->dims, plan->dims, sizeof(plan->dims)))
        return vb_error_set(err, VB_E_INTERNAL, "%s: the texture does not match the flipbook's plan", path);
    size_t bpp = 0;
    uint8_t* img = build_pixels(plan, tex, &bpp);
    if (!img)
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory for a %llux%llu image", path,
                            (unsigned long long)plan->width, (unsigned long long)plan->height);
    uint8_t* data = NULL;
    size_t size = 0;
    vb_result r;
    if (plan->kind == VB_FLIPBOOK_PNG)
        r = vb_png_write_rgba(path, (uint32_t)plan->width, (uint32_t)plan->height, plan->bits, img, &data, &size, err);
    else if (plan->kind == VB_FLIPBOOK_EXR)
        r = vb_exr_write_rgba(path, (uint32_t)plan->width, (uint32_t)plan->height, plan->bits, img, &data, &size, err);
    else if (vb_image_write_oiio)
        r = vb_image_write_oiio(path, (int)plan->width, (int)plan->height, 4, plan->bits, img, err);
    else
        r = vb_error_set(err, VB_E_USAGE, "%s: this volbake has no OpenImageIO module", path);
    vb_free(img);
    if (r == VB_OK && data) {
        r = vb_file_write_atomic(path, data, size, err);
    } else if (r == VB_OK) { /* written by the module: its bytes, for the sidecar's check */
        r = vb_file_read_all(path, 0, &data, &size, err);
    }
    if (r != VB_OK) {
        vb_free(data);
        return r;
    }
    uint32_t crc = crc32_of(data, size);
    vb_free(data);
    char* json = sidecar_json(path, plan, tex, kv, kv_count, size, crc);
    if (!json)
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory for the sidecar", path);
    char side[4096 + 8];
    vb_flipbook_sidecar_path(path, side, sizeof(side));
    r = vb_file_write_atomic(side, json, strlen(json), err);
    vb_free(json);
    return r;
}

/* ------------------------------------------------------------------ replacing */

static uint32_t crc32_of(const uint8_t* data, size_t size)
{
    uint32_t crc = 0;
    for (size_t off = 0; off < size;) { /* zlib's crc32 takes a uInt length */
        uInt n = (uInt)(size - off > 0x40000000u ? 0x40000000u : size - off);
        crc = (uint32_t)crc32(crc, data + off, n);
        off += n;
    }
    return crc;
}

/* The sidecar's "schema", "image_bytes" and "image_crc32" (top level): 1 if all three are
 * there and the schema is volbake.flipbook/1. */
static int sidecar_record(const uint8_t* json, size_t size, uint64_t* bytes, uint32_t* crc)
{
    vb_json_reader sc;
    vb__json_init(&sc, json, size);
    int have = 0, ok = vb__json_eat(&sc, '{');
    while (ok && !vb__json_eat(&sc, '}')) {
        char key[64], text[64];
        double v;
        ok = vb__json_string(&sc, key, sizeof(key), NULL) && vb__json_eat(&sc, ':');
        if (ok && !strcmp(key, "schema")) {
            ok = vb__json_string(&sc, text, sizeof(text), NULL) && !strcmp(text, "volbake.flipbook/1");
            have |= ok ? 1 : 0;
        } else if (ok && !strcmp(key, "image_bytes")) {
            ok = vb__json_number(&sc, &v) && v >= 0 && v == floor(v) && v < 18446744073709551616.0;
            *bytes = ok ? (uint64_t)v : 0;
            have |= ok ? 2 : 0;
        } else if (ok && !strcmp(key, "image_crc32")) {
            char* end = NULL;
            ok = vb__json_string(&sc, text, sizeof(text), NULL) && strlen(text) == 8;
            unsigned long c = ok ? strtoul(text, &end, 16) : 0;
            ok = ok && end && !*end;
            *crc = (uint32_t)c;
            have |= ok ? 4 : 0;
        } else if (ok) {
            ok = vb__json_skip(&sc);
        }
        if (ok && !vb__json_eat(&sc, ',') && vb__json_peek(&sc) != '}')
            ok = 0;
    }
    return ok && have == 7;
}

vb_result vb_flipbook_check_replace(const char* path, vb_error* err)
{
    FILE* f = fopen(path, "rb");
    if (!f)
        return VB_OK; /* nothing to replace (or the write will say why not) */
    fclose(f);
    char side[4096 + 8];
    vb_flipbook_sidecar_path(path, side, sizeof(side));
    uint8_t *json = NULL, *data = NULL;
    size_t jsize = 0, size = 0;
    uint64_t bytes = 0;
    uint32_t crc = 0;
    int ours = vb_file_read_all(side, (size_t)1 << 20, &json, &jsize, NULL) == VB_OK &&
               sidecar_record(json, jsize, &bytes, &crc) && vb_file_read_all(path, 0, &data, &size, NULL) == VB_OK &&
               size == bytes && crc32_of(data, size) == crc;
    vb_free(json);
    vb_free(data);
    if (ours)
        return VB_OK;
    /* an image next to a mesh is likely one of its textures (a glTF's normal map is not read
     * by the bake, so the input check cannot see it): only a flipbook volbake wrote, as its
     * sidecar records it, is replaced (SPEC §5: an output never replaces an input) */
    return vb_error_set(err, VB_E_USAGE,
                        "%s: exists and is not a flipbook volbake wrote (%s does not record it): not replaced; "
                        "remove it first",
                        path, side);
}

/* ------------------------------------------------------------------ reading (info, diff, eval) */

typedef struct png_source {
    const uint8_t* data;
    size_t size, pos;
    int nomem;
    char msg[200];
} png_source;

static void source_read(png_structp png, png_bytep out, png_size_t n)
{
    png_source* s = (png_source*)png_get_io_ptr(png);
    if (n > s->size - s->pos)
        png_error(png, "truncated");
    memcpy(out, s->data + s->pos, n);
    s->pos += n;
}

static void on_read_error(png_structp png, png_const_charp msg)
{
    png_source* s = (png_source*)png_get_error_ptr(png);
    snprintf(s->msg, sizeof(s->msg), "%s", msg);
    png_longjmp(png, 1);
}

/* The PNG's RGBA rows into pixels (width * height * 4 samples, 16 bits in host order); the
 * image must be the sidecar's: its size, RGBA, `bits`, not interlaced. */
static void on_read_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

static vb_result png_read_rgba(const char* path, const uint8_t* data, size_t size, uint32_t width, uint32_t height,
                               int bits, uint8_t* pixels, vb_error* err)
{
    png_source src;
    memset(&src, 0, sizeof(src));
    src.data = data, src.size = size;
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &src, on_read_error, on_read_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!png || !info) {
        png_destroy_read_struct(&png, NULL, NULL);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, NULL);
        return vb_error_set(err, VB_E_INPUT, "%s: not a readable PNG: %s", path, src.msg);
    }
    png_set_read_fn(png, &src, source_read);
    png_set_user_limits(png, width, height); /* no larger than the sidecar says */
    png_read_info(png, info);
    if (png_get_image_width(png, info) != width || png_get_image_height(png, info) != height ||
        png_get_color_type(png, info) != PNG_COLOR_TYPE_RGB_ALPHA || png_get_bit_depth(png, info) != bits ||
        png_get_interlace_type(png, info) != PNG_INTERLACE_NONE) {
        png_destroy_read_struct(&png, &info, NULL);
        return vb_error_set(err, VB_E_INPUT, "%s: is not the sidecar's image (%ux%u RGBA, %d bits)", path, width,
                            height, bits);
    }
    const uint16_t one = 1;
    uint8_t little;
    memcpy(&little, &one, 1);
    if (bits == 16 && little)
        png_set_swap(png);
    const size_t row = (size_t)width * (bits == 16 ? 8 : 4);
    for (uint32_t y = 0; y < height; ++y)
        png_read_row(png, pixels + (size_t)y * row, NULL);
    png_destroy_read_struct(&png, &info, NULL);
    return VB_OK;
}

/* What the reader needs from a sidecar (the top level; "engines" and the rest skipped). */
typedef struct sidecar_t {
    uint64_t image_bytes, width, height, bits, cols, rows;
    uint32_t crc;
    char encoding[16];
    double dims[3], index_min[3], i2w[16];
    char* kv; /* "key=value\n" lines of "metadata" */
    int have;
} sidecar_t;

enum {
    HAVE_SCHEMA = 1,
    HAVE_BYTES = 2,
    HAVE_CRC = 4,
    HAVE_SIZE = 8,
    HAVE_BITS = 16,
    HAVE_ENC = 32,
    HAVE_DIMS = 64,
    HAVE_TILES = 128,
    HAVE_IMIN = 256,
    HAVE_I2W = 512,
    HAVE_ALL = 1023
};

static int json_uint(vb_json_reader* r, uint64_t* out)
{
    double v;
    if (!vb__json_number(r, &v) || v < 0 || v != floor(v) || v > 9007199254740992.0)
        return 0;
    *out = (uint64_t)v;
    return 1;
}

static int sidecar_parse(const uint8_t* json, size_t size, sidecar_t* s)
{
    vb_json_reader sc;
    vb__json_init(&sc, json, size);
    memset(s, 0, sizeof(*s));
    vb_sb kv;
    memset(&kv, 0, sizeof(kv));
    int ok = vb__json_eat(&sc, '{');
    while (ok && !vb__json_eat(&sc, '}')) {
        char key[64], text[64];
        uint64_t w = 0, h = 0;
        ok = vb__json_string(&sc, key, sizeof(key), NULL) && vb__json_eat(&sc, ':');
        if (!ok)
            break;
        if (!strcmp(key, "schema")) {
            ok = vb__json_string(&sc, text, sizeof(text), NULL) && !strcmp(text, "volbake.flipbook/1");
            s->have |= HAVE_SCHEMA;
        } else if (!strcmp(key, "image_bytes")) {
            ok = json_uint(&sc, &s->image_bytes), s->have |= HAVE_BYTES;
        } else if (!strcmp(key, "image_crc32")) {
            char* end = NULL;
            ok = vb__json_string(&sc, text, sizeof(text), NULL) && strlen(text) == 8;
            s->crc = ok ? (uint32_t)strtoul(text, &end, 16) : 0;
            ok = ok && end && !*end, s->have |= HAVE_CRC;
        } else if (!strcmp(key, "width") || !strcmp(key, "height")) {
            ok = json_uint(&sc, key[0] == 'w' ? &s->width : &s->height) &&
                 (key[0] == 'w' ? s->width : s->height) <= 0x7fffffffu;
            s->have |= HAVE_SIZE * (key[0] == 'h');
        } else if (!strcmp(key, "bits")) {
            ok = json_uint(&sc, &s->bits), s->have |= HAVE_BITS;
        } else if (!strcmp(key, "encoding")) {
            ok = vb__json_string(&sc, s->encoding, sizeof(s->encoding), NULL), s->have |= HAVE_ENC;
        } else if (!strcmp(key, "dims")) {
            ok = vb__json_numbers(&sc, s->dims, 3), s->have |= HAVE_DIMS;
        } else if (!strcmp(key, "index_min")) {
            ok = vb__json_numbers(&sc, s->index_min, 3), s->have |= HAVE_IMIN;
        } else if (!strcmp(key, "index_to_world")) {
            ok = vb__json_numbers(&sc, s->i2w, 16), s->have |= HAVE_I2W;
        } else if (!strcmp(key, "tiles")) {
            ok = vb__json_eat(&sc, '{');
            while (ok && !vb__json_eat(&sc, '}')) {
                ok = vb__json_string(&sc, text, sizeof(text), NULL) && vb__json_eat(&sc, ':');
                if (ok && (!strcmp(text, "cols") || !strcmp(text, "rows")))
                    ok = json_uint(&sc, text[0] == 'c' ? &w : &h);
                else if (ok)
                    ok = vb__json_skip(&sc);
                if (ok && !vb__json_eat(&sc, ',') && vb__json_peek(&sc) != '}')
                    ok = 0;
            }
            s->cols = w, s->rows = h, s->have |= HAVE_TILES;
        } else if (!strcmp(key, "metadata")) {
            ok = vb__json_eat(&sc, '{');
            while (ok && !vb__json_eat(&sc, '}')) {
                char* k = vb__json_string_new(&sc);
                char* v = k && vb__json_eat(&sc, ':') ? vb__json_string_new(&sc) : NULL;
                ok = k && v && !strchr(k, '\n') && !strchr(k, '=') && !strchr(v, '\n');
                if (ok)
                    vb_sb_printf(&kv, "%s=%s\n", k, v);
                free(k);
                free(v);
                if (ok && !vb__json_eat(&sc, ',') && vb__json_peek(&sc) != '}')
                    ok = 0;
            }
        } else {
            ok = vb__json_skip(&sc);
        }
        if (ok && !vb__json_eat(&sc, ',') && vb__json_peek(&sc) != '}')
            ok = 0;
    }
    if (!ok || kv.failed) {
        vb_sb_free(&kv);
        return 0;
    }
    s->kv = kv.data;
    return 1;
}

vb_result vb_flipbook_read(const char* path, vb_texture** out, char** kv_out, vb_error* err)
{
    *out = NULL;
    if (kv_out)
        *kv_out = NULL;
    char side[4096 + 8];
    vb_flipbook_sidecar_path(path, side, sizeof(side));
    uint8_t *json = NULL, *data = NULL;
    size_t jsize = 0, size = 0;
    vb_result r = vb_file_read_all(side, (size_t)1 << 20, &json, &jsize, err);
    if (r != VB_OK)
        return r;
    sidecar_t s;
    int parsed = sidecar_parse(json, jsize, &s);
    vb_free(json);
    int eight = !strcmp(s.encoding, "rgba8u"), u16 = !strcmp(s.encoding, "rgba16u"),
        h16 = !strcmp(s.encoding, "rgba16f"), f32 = !strcmp(s.encoding, "rgba32f");
    const vb_flipbook_kind kind = vb_flipbook_kind_of(path);
    int bad = !parsed || (s.have & HAVE_ALL) != HAVE_ALL || !(eight || u16 || h16 || f32) ||
              s.bits != (uint64_t)(eight        ? 8
                                   : u16 || h16 ? 16
                                                : 32) ||
              (kind == VB_FLIPBOOK_PNG && (h16 || f32)) || (kind == VB_FLIPBOOK_EXR && (eight || u16)) ||
              kind == VB_FLIPBOOK_NONE || kind == VB_FLIPBOOK_OIIO;
    uint64_t d[3] = {0, 0, 0};
    for (int a = 0; a < 3 && !bad; ++a) {
        bad = !(s.dims[a] >= 1 && s.dims[a] <= 0xffffffffu && s.dims[a] == floor(s.dims[a])) ||
              !(fabs(s.index_min[a]) <= 2147483647.0 && s.index_min[a] == floor(s.index_min[a]));
        d[a] = bad ? 0 : (uint64_t)s.dims[a];
    }
    bad = bad || !s.cols || !s.rows || s.cols * s.rows < d[2] || s.cols * d[0] != s.width || s.rows * d[1] != s.height;
    if (bad) {
        vb_free(s.kv);
        return vb_error_set(err, VB_E_INPUT,
                            "%s: not a volbake flipbook sidecar (volbake.flipbook/1 with its image's "
                            "size, CRC-32, encoding, dims and tiles)",
                            side);
    }
    const size_t bpp = eight ? 4 : u16 || h16 ? 8 : 16;
    if ((r = vb_budget_check((double)s.width * (double)s.height * (double)bpp * 2.0 >= 1.8e19
                                 ? UINT64_MAX
                                 : s.width * s.height * bpp * 2,
                             path, "image memory", err)) != VB_OK) {
        vb_free(s.kv);
        return r;
    }
    r = vb_file_read_all(path, (size_t)s.image_bytes + 1, &data, &size, err);
    if (r == VB_OK && (size != s.image_bytes || crc32_of(data, size) != s.crc))
        r = vb_error_set(err, VB_E_INPUT,
                         "%s: does not match its sidecar %s (size or CRC-32): the pair was not written "
                         "together",
                         path, side);
    uint8_t* img = r == VB_OK ? (uint8_t*)vb_calloc((size_t)(s.width * s.height), bpp) : NULL;
    if (r == VB_OK && !img)
        r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    if (r == VB_OK)
        r = kind == VB_FLIPBOOK_PNG
                ? png_read_rgba(path, data, size, (uint32_t)s.width, (uint32_t)s.height, (int)s.bits, img, err)
                : vb_exr_read_rgba(path, data, size, (uint32_t)s.width, (uint32_t)s.height, (int)s.bits, img, err);
    vb_free(data);
    vb_texture* tex = r == VB_OK ? (vb_texture*)vb_calloc(1, sizeof(vb_texture)) : NULL;
    if (r == VB_OK && !tex)
        r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    if (r == VB_OK) {
        tex->format = eight ? VB_FORMAT_RGBA8U : h16 ? VB_FORMAT_RGBA16F : VB_FORMAT_RGBA32F;
        for (int a = 0; a < 3; ++a) {
            tex->dims[a] = (uint32_t)d[a];
            tex->index_min[a] = (int32_t)s.index_min[a];
        }
        for (int row = 0; row < 3; ++row) {
            for (int c = 0; c < 3; ++c)
                tex->index_to_world.a[3 * row + c] = s.i2w[4 * c + row];
            tex->index_to_world.b[row] = s.i2w[12 + row];
        }
        if (!vb_world_to_texture(&tex->index_to_world, tex->index_min, tex->dims, tex->world_to_texture))
            r = vb_error_set(err, VB_E_INPUT, "%s: \"index_to_world\" is not invertible", side);
    }
    const size_t tb = tex ? vb_format_get(tex->format)->bytes : 0, texels = (size_t)(d[0] * d[1] * d[2]);
    if (r == VB_OK && !(tex->data = (uint8_t*)vb_malloc(texels * tb)))
        r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    if (r == VB_OK) {
        tex->data_bytes = texels * tb;
        for (uint64_t z = 0; z < d[2]; ++z)
            for (uint64_t y = 0; y < d[1]; ++y) {
                const uint8_t* src = img + (((z / s.cols) * d[1] + y) * s.width + (z % s.cols) * d[0]) * bpp;
                uint8_t* dst = tex->data + ((z * d[1] + y) * d[0]) * tb;
                if (!u16) {
                    memcpy(dst, src, (size_t)d[0] * bpp);
                    continue;
                }
                for (uint64_t x = 0; x < d[0]; ++x) { /* 16-bit unsigned: c*2-1; all four 32768: empty */
                    uint16_t c[4];
                    float t[4] = {0, 0, 0, 0};
                    memcpy(c, src + x * 8, 8);
                    if (!(c[0] == 32768 && c[1] == 32768 && c[2] == 32768 && c[3] == 32768))
                        for (int k = 0; k < 4; ++k)
                            t[k] = (float)((double)c[k] / 65535.0 * 2.0 - 1.0);
                    memcpy(dst + x * 16, t, 16); /* the texture's floats are little-endian, as the host */
                }
            }
    }
    vb_free(img);
    if (r != VB_OK) {
        vb_texture_free(tex);
        vb_free(s.kv);
        return r;
    }
    *out = tex;
    if (kv_out)
        *kv_out = s.kv; /* NULL without metadata: vb_texture_read makes it "" */
    else
        vb_free(s.kv);
    return VB_OK;
}
