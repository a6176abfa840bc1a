/* This file is part of volbake; see vb.h for version/license details */
/* Any tangent texture, by extension (.ktx2, .raw + .json, .vdb), plus the KTX2 header
 * description `volbake info` prints.
 *
 * Metadata comes back as "key=value\n" lines whatever the container: the KTX2 keys,
 * the .vdb file metadata, or for .raw the bake report's generator/options/tangent
 * under the names the other two use (volbake.generator, volbake.options,
 * volbake.tangent).  Where volbake.tangent is missing (files from before the key) it
 * is taken from `--tangent X` in volbake.options.  Each bake setting has its own key
 * (volbake.uvOrigin, ... from the settings table, src/core/settings.c); vb_texture_setting
 * reads one, falling back to the options text for files written before the keys.
 *
 * References: KTX File Format Specification 2.0 ("File Structure", "Level Index");
 * Khronos Data Format Specification 1.3, basic descriptor block (KDF §5). */
#include "../vb.h"
#include "io_internal.h"
#include "io_flipbook.h"
#include "../core/settings.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------ key=value lines */

int vb_kv_lookup(const char* lines, const char* key, char* buf, size_t buf_size)
{
    size_t klen = strlen(key);
    for (const char* p = lines; p && *p;) {
        const char* eol = strchr(p, '\n');
        size_t len = eol ? (size_t)(eol - p) : strlen(p);
        if (len > klen && !strncmp(p, key, klen) && p[klen] == '=') {
            size_t vlen = len - klen - 1;
            if (buf_size) {
                if (vlen >= buf_size)
                    vlen = buf_size - 1;
                memcpy(buf, p + klen + 1, vlen);
                buf[vlen] = 0;
            }
            return 1;
        }
        p += len + (eol ? 1 : 0);
    }
    return 0;
}

int vb_texture_setting(const char* kv, vb_setting_id id, vb_setting_value* out)
{
    const vb_setting* s = vb_setting_get(id);
    char value[1024];
    *out = s->def;
    if (s->meta_key && vb_kv_lookup(kv, s->meta_key, value, sizeof(value)))
        return vb_setting_parse(s, value, out, NULL, 0) ? 2 : 0;
    /* written before the per-setting keys: the stored options text, read with the table's
     * own tokenizer (word by word, never a substring search) */
    if (vb_kv_lookup(kv, "volbake.options", value, sizeof(value)))
        return vb_setting_from_options(value, id, out);
    return 0;
}

/* Appends "key=value\n" to a vb_malloc'ed text (NULL accepted); returns the new text,
 * or NULL on out of memory (the old one is freed then). */
static char* kv_append(char* text, const char* key, const char* value)
{
    size_t old = text ? strlen(text) : 0, add = strlen(key) + 1 + strlen(value) + 1;
    char* t = (char*)vb_realloc(text, text ? old + 1 : 0, old + add + 1);
    if (!t) {
        vb_free(text);
        return NULL;
    }
    snprintf(t + old, add + 1, "%s=%s\n", key, value);
    return t;
}

/* ------------------------------------------------------------------ world->texture */

const char* vb_world_to_texture_problem(const double m[16])
{
    double scale = 0.0;
    for (int i = 0; i < 16; ++i) {
        if (!isfinite(m[i]))
            return "holds a NaN or infinite number";
        if (i % 4 != 3)
            scale = fmax(scale, fabs(m[i]));
    }
    if (scale == 0.0 && m[15] == 0.0)
        return "is all zero";
    /* SPEC §5: M = S * T * (world->index) is affine; a shader divides by nothing */
    if (fabs(m[3]) + fabs(m[7]) + fabs(m[11]) > 1e-9 * scale || fabs(m[15] - 1.0) > 1e-9)
        return "is projective (its bottom row is not 0 0 0 1)";
    vb_affine a, inv;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            a.a[3 * r + c] = m[4 * c + r];
        a.b[r] = m[12 + r];
    }
    if (!vb_affine_invert(&a, &inv))
        return "is singular (no texel has a world position)";
    return NULL;
}

/* ------------------------------------------------------------------ any texture */

vb_result vb_texture_read(const char* path, vb_texture** out, char** kv_out, vb_error* err)
{
    *out = NULL;
    if (kv_out)
        *kv_out = NULL;
    char ext[16];
    vb_path_ext(path, ext, sizeof(ext));
    char* kv = NULL;
    vb_result r;
    if (!strcmp(ext, "ktx2")) {
        r = vb_ktx2_read(path, out, kv_out ? &kv : NULL, err);
    } else if (!strcmp(ext, "vdb")) {
        r = vb_vdb_read_tangents(path, 0, out, kv_out ? &kv : NULL, err);
    } else if (!strcmp(ext, "raw")) {
        r = vb_raw_read(path, out, err);
        if (r == VB_OK && kv_out && vb_raw_read_keys(path, &kv, NULL) != VB_OK) /* the pair is checked */
            kv = NULL; /* the texels are what matter: a report we cannot read gives no keys */
    } else if (!strcmp(ext, "png") || !strcmp(ext, "exr")) { /* a flipbook, through its sidecar (issue 12) */
        r = vb_flipbook_read(path, out, kv_out ? &kv : NULL, err);
    } else {
        return vb_error_set(err, VB_E_USAGE, "%s: unknown texture extension (use .ktx2, .vdb, .raw, .png or .exr)",
                            path);
    }
    if (r != VB_OK || !kv_out) {
        vb_free(kv);
        return r;
    }
    vb_setting_value tangent;
    if (!vb_kv_lookup(kv, "volbake.tangent", NULL, 0) && vb_texture_setting(kv, VB_SET_TANGENT, &tangent))
        kv = kv_append(kv, "volbake.tangent", vb_setting_name_of(vb_setting_get(VB_SET_TANGENT), tangent.i));
    if (!kv) { /* "" when there are no keys, NULL only for out of memory */
        kv = (char*)vb_calloc(1, 1);
        if (!kv) {
            vb_texture_free(*out);
            *out = NULL;
            return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
        }
    }
    *kv_out = kv;
    return VB_OK;
}

/* ------------------------------------------------------------------ KTX2 header */

static uint32_t get32(const uint8_t* p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static uint64_t get64(const uint8_t* p) { return (uint64_t)get32(p) | (uint64_t)get32(p + 4) << 32; }

vb_result vb_ktx2_parse_header(const void* data, size_t size, const char* name, vb_ktx2_header* out, vb_error* err)
{
    static const uint8_t id[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
    const uint8_t* d = (const uint8_t*)data;
    memset(out, 0, sizeof(*out));
    if (!name)
        name = "<memory>";
    if (size < sizeof(id) || memcmp(d, id, sizeof(id)) != 0)
        return vb_error_set(err, VB_E_INPUT, "%s: not a KTX 2.0 file (no KTX 2.0 identifier)", name);
    if (size < 80 + 24) /* header and one level entry */
        return vb_error_set(err, VB_E_INPUT, "%s: truncated KTX2 header (%zu bytes)", name, size);
    out->vk_format = get32(d + 12);
    out->type_size = get32(d + 16);
    out->pixel_width = get32(d + 20);
    out->pixel_height = get32(d + 24);
    out->pixel_depth = get32(d + 28);
    out->layer_count = get32(d + 32);
    out->face_count = get32(d + 36);
    out->level_count = get32(d + 40);
    out->supercompression = get32(d + 44);
    out->dfd_offset = get32(d + 48);
    out->dfd_length = get32(d + 52);
    out->kvd_offset = get32(d + 56);
    out->kvd_length = get32(d + 60);
    out->sgd_offset = get64(d + 64);
    out->sgd_length = get64(d + 72);
    out->level_offset = get64(d + 80);
    out->level_length = get64(d + 88);
    out->level_uncompressed = get64(d + 96);

    /* the DFD's first block, if it is a basic one (KDF §5: vendor 0, type 0) */
    uint64_t off = out->dfd_offset, len = out->dfd_length;
    if (off > size || len > size - off || len < 4 + 24)
        return VB_OK;
    const uint8_t* dfd = d + off;
    out->dfd_total = get32(dfd);
    const uint8_t* b = dfd + 4;
    uint32_t w0 = get32(b), w1 = get32(b + 4);
    out->dfd_vendor = w0 & 0x1ffffu;
    out->dfd_type = w0 >> 17;
    out->dfd_version = w1 & 0xffffu;
    out->dfd_block_size = w1 >> 16;
    if (out->dfd_vendor != 0 || out->dfd_type != 0 || out->dfd_block_size < 24 || out->dfd_block_size > len - 4)
        return VB_OK;
    out->has_dfd = 1;
    out->color_model = b[8];
    out->primaries = b[9];
    out->transfer = b[10];
    out->flags = b[11];
    for (int i = 0; i < 4; ++i)
        out->texel_block[i] = (uint32_t)b[12 + i] + 1;
    for (int i = 0; i < 8; ++i)
        out->bytes_plane[i] = b[16 + i];
    out->sample_count = (out->dfd_block_size - 24) / 16;
    for (uint32_t s = 0; s < out->sample_count && s < VB_KTX2_MAX_SAMPLES; ++s) {
        const uint8_t* p = b + 24 + 16 * s;
        uint32_t s0 = get32(p);
        vb_ktx2_sample* o = &out->samples[s];
        o->bit_offset = s0 & 0xffffu;
        o->bit_length = ((s0 >> 16) & 0xffu) + 1;
        o->channel = (s0 >> 24) & 0x0fu;
        o->qualifiers = (s0 >> 24) & 0xf0u;
        o->position = get32(p + 4);
        o->lower = get32(p + 8);
        o->upper = get32(p + 12);
    }
    return VB_OK;
}

typedef struct named {
    uint32_t value;
    const char* name;
} named;

/* VkFormat values (Vulkan 1.0 core), volbake's four first */
static const named g_vk[] = {
    {38, "VK_FORMAT_R8G8B8A8_SNORM"},
    {64, "VK_FORMAT_A2B10G10R10_UNORM_PACK32"},
    {97, "VK_FORMAT_R16G16B16A16_SFLOAT"},
    {109, "VK_FORMAT_R32G32B32A32_SFLOAT"},
    {0, "VK_FORMAT_UNDEFINED"},
    {9, "VK_FORMAT_R8_UNORM"},
    {16, "VK_FORMAT_R8G8_UNORM"},
    {37, "VK_FORMAT_R8G8B8A8_UNORM"},
    {43, "VK_FORMAT_R8G8B8A8_SRGB"},
    {58, "VK_FORMAT_A2R10G10B10_UNORM_PACK32"},
    {65, "VK_FORMAT_A2B10G10R10_SNORM_PACK32"},
    {76, "VK_FORMAT_R16_SFLOAT"},
    {83, "VK_FORMAT_R16G16_SFLOAT"},
    {100, "VK_FORMAT_R32_SFLOAT"},
    {103, "VK_FORMAT_R32G32_SFLOAT"},
    {106, "VK_FORMAT_R32G32B32_SFLOAT"},
};
static const named g_scheme[] = {{0, "none"}, {1, "BasisLZ"}, {2, "zstd"}, {3, "zlib"}};
static const named g_model[] = {{0, "unspecified"}, {1, "RGBSDA"}, {2, "YUVSDA"}, {163, "ETC1S"}, {166, "UASTC"}};
static const named g_primaries[] = {{0, "unspecified"}, {1, "BT709"},  {2, "BT601_EBU"},  {3, "BT601_SMPTE"},
                                    {4, "BT2020"},      {5, "CIEXYZ"}, {6, "ACES"},       {7, "ACESCC"},
                                    {8, "NTSC1953"},    {9, "PAL525"}, {10, "DISPLAYP3"}, {11, "ADOBERGB"}};
static const named g_transfer[] = {{0, "unspecified"}, {1, "linear"}, {2, "sRGB"}, {3, "ITU"}, {4, "NTSC"}};

const char* vb_ktx2_value_name(vb_ktx2_field field, uint32_t value, char* buf, size_t buf_size)
{
    const named* t = NULL;
    size_t n = 0;
    switch (field) {
    case VB_KTX2_VK_FORMAT: t = g_vk, n = sizeof(g_vk) / sizeof(g_vk[0]); break;
    case VB_KTX2_SCHEME: t = g_scheme, n = sizeof(g_scheme) / sizeof(g_scheme[0]); break;
    case VB_KTX2_COLOR_MODEL: t = g_model, n = sizeof(g_model) / sizeof(g_model[0]); break;
    case VB_KTX2_PRIMARIES: t = g_primaries, n = sizeof(g_primaries) / sizeof(g_primaries[0]); break;
    case VB_KTX2_TRANSFER: t = g_transfer, n = sizeof(g_transfer) / sizeof(g_transfer[0]); break;
    }
    for (size_t i = 0; i < n; ++i)
        if (t[i].value == value)
            return t[i].name;
    snprintf(buf, buf_size, field == VB_KTX2_VK_FORMAT ? "VK_FORMAT_%u" : "%u", value);
    return buf;
}
