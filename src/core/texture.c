/* This file is part of volbake; see vb.h for version/license details */
/* The dense packed texture of SPEC §5: the index box [index_min, index_max] laid out
 * like the uv grid, x fastest, then y, then z.
 *
 * Two parallel passes, each writing only bytes no other item writes, so the bytes
 * never depend on the thread count: every z slice is first filled with the packed
 * empty texel (not necessarily zero bytes: see rgb10a2 in pack.c; a zero one comes from
 * calloc, with no pass), then every brick packs its own texels inside the box.  Work and reads follow the bricks; only the
 * output itself is box-sized, which is what --max-texels bounds. */
#include "vb_internal.h"

#include <string.h>

typedef struct pack_ctx {
    const vb_volume* vol;
    const float* tangents;
    vb_format format;
    uint32_t bytes;       /* per texel */
    int32_t lo[3], hi[3]; /* the box, inclusive */
    uint32_t dims[3];
    uint8_t* data;
    uint8_t empty[16]; /* the packed empty texel */
} pack_ctx;

static void fill_slice(void* p, size_t z, int thread)
{
    (void)thread;
    const pack_ctx* c = (const pack_ctx*)p;
    size_t slice_texels = (size_t)c->dims[0] * c->dims[1];
    uint8_t* dst = c->data + z * slice_texels * c->bytes;
    for (size_t i = 0; i < slice_texels; ++i)
        memcpy(dst + i * c->bytes, c->empty, c->bytes);
}

static int32_t max_i32(int32_t a, int32_t b) { return a > b ? a : b; }
static int32_t min_i32(int32_t a, int32_t b) { return a < b ? a : b; }

static void pack_brick(void* p, size_t bi, int thread)
{
    (void)thread;
    const pack_ctx* c = (const pack_ctx*)p;
    const vb_brick* b = vb_volume_brick_const(c->vol, bi);
    /* the part of the brick inside the box, in brick coordinates [from, to) */
    int from[3], to[3];
    for (int a = 0; a < 3; ++a) {
        int32_t o = b->origin[a];
        if (o > c->hi[a] || o + VB_BRICK_DIM - 1 < c->lo[a])
            return;
        from[a] = max_i32(o, c->lo[a]) - o;
        to[a] = min_i32(o + VB_BRICK_DIM - 1, c->hi[a]) - o + 1;
    }
    const float* tb = c->tangents + (size_t)4 * VB_BRICK_TEXELS * bi;
    for (int z = from[2]; z < to[2]; ++z)
        for (int y = from[1]; y < to[1]; ++y) {
            size_t row = ((size_t)(b->origin[2] + z - c->lo[2]) * c->dims[1] + (size_t)(b->origin[1] + y - c->lo[1])) *
                             c->dims[0] +
                         (size_t)(b->origin[0] - c->lo[0]);
            for (int x = from[0]; x < to[0]; ++x) {
                const float* t = tb + 4 * VB_SLOT(x, y, z);
                if (t[0] == 0.0f && t[1] == 0.0f && t[2] == 0.0f && t[3] == 0.0f)
                    continue; /* already the empty texel */
                vb_pack_texel(c->format, t, c->data + (row + (size_t)x) * c->bytes);
            }
        }
}

vb_result vb_texture_pack(const vb_volume* vol, const float* tangents, vb_format f, const int32_t index_min[3],
                          const int32_t index_max[3], uint64_t max_texels, int threads, vb_texture** out, vb_error* err)
{
    *out = NULL;
    const vb_format_info* info = vb_format_get(f);
    if (!vol || !tangents || !info)
        return vb_error_set(err, VB_E_USAGE, "texture: missing volume, tangents or packing");

    pack_ctx c;
    memset(&c, 0, sizeof(c));
    uint64_t texels = 1;
    for (int a = 0; a < 3; ++a) {
        int64_t n = (int64_t)index_max[a] - (int64_t)index_min[a] + 1;
        if (n < 1)
            return vb_error_set(err, VB_E_USAGE, "texture: empty index box (%d > %d on axis %c)", (int)index_min[a],
                                (int)index_max[a], "xyz"[a]);
        if (n > (int64_t)UINT32_MAX) /* 2^32 across the whole int32 range: no uint32 dim */
            return vb_error_set(err, VB_E_LIMIT, "texture: the index box spans %lld texels along %c (limit 2^32 - 1)",
                                (long long)n, "xyz"[a]);
        c.dims[a] = (uint32_t)n;
        c.lo[a] = index_min[a];
        c.hi[a] = index_max[a];
        /* SPEC §6 exit 5: the product first, with an overflow check at each axis */
        if (texels > UINT64_MAX / (uint64_t)n) {
            texels = UINT64_MAX;
        } else {
            texels *= (uint64_t)n;
        }
    }
    if (max_texels && texels > max_texels)
        return vb_error_set(err, VB_E_LIMIT,
                            "texture: %u x %u x %u = %llu texels exceeds the limit of %llu "
                            "(--max-texels)",
                            c.dims[0], c.dims[1], c.dims[2], (unsigned long long)texels,
                            (unsigned long long)max_texels);
    if (texels > SIZE_MAX / info->bytes)
        return vb_error_set(err, VB_E_LIMIT, "texture: %u x %u x %u texels do not fit in memory", c.dims[0], c.dims[1],
                            c.dims[2]);

    vb_result rb = vb_budget_check(texels * info->bytes, "texture", "memory for the dense texture", err);
    if (rb != VB_OK)
        return rb; /* the memory budget (SPEC §6 exit 5) */
    vb_texture* tex = (vb_texture*)vb_calloc(1, sizeof(vb_texture));
    if (!tex)
        return vb_error_set(err, VB_E_NOMEM, "texture: out of memory");
    tex->format = f;
    memcpy(tex->dims, c.dims, sizeof(tex->dims));
    memcpy(tex->index_min, index_min, sizeof(tex->index_min));
    tex->index_to_world = *vb_volume_transform(vol);
    if (!vb_world_to_texture(&tex->index_to_world, tex->index_min, tex->dims, tex->world_to_texture)) {
        vb_texture_free(tex);
        return vb_error_set(err, VB_E_INPUT, "texture: the grid transform is not invertible");
    }
    tex->data_bytes = (size_t)texels * info->bytes;
    c.bytes = info->bytes;
    const float empty[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    vb_pack_texel(f, empty, c.empty);
    int zero = 1;
    for (uint32_t i = 0; i < c.bytes; ++i)
        zero &= c.empty[i] == 0;
    /* a zero empty texel: calloc's pages are zero already, and untouched ones stay unmapped
     * until read (the box of a narrow band is mostly empty): no fill pass */
    tex->data = (uint8_t*)(zero ? vb_calloc(tex->data_bytes, 1) : vb_malloc(tex->data_bytes));
    if (!tex->data) {
        size_t bytes = tex->data_bytes;
        vb_texture_free(tex);
        return vb_error_set(err, VB_E_NOMEM, "texture: out of memory allocating %llu bytes", (unsigned long long)bytes);
    }

    c.vol = vol;
    c.tangents = tangents;
    c.format = f;
    c.data = tex->data;
    if (!zero)
        vb_parallel_for(c.dims[2], threads, fill_slice, &c);
    vb_parallel_for(vb_volume_brick_count(vol), threads, pack_brick, &c);
    *out = tex;
    return VB_OK;
}

void vb_texture_free(vb_texture* tex)
{
    if (!tex)
        return;
    vb_free(tex->data);
    vb_free(tex);
}
