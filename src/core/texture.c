/* This file is part of volbake; see vb.h for version/license details */
/* The dense packed texture of SPEC §5: the index box [index_min, index_max] laid out
 * like the uv grid, x fastest, then y, then z.
 *
 * Two parallel passes, each writing only bytes no other item writes, so the bytes
 * never depend on the thread count: every z slice is first filled with the packed
 * empty texel (not necessarily zero bytes: see rgb10a2 in pack.c), then every brick
 * packs its own texels inside the box.  Work and reads follow the bricks; only the
 * output itself is box-sized, which is what --max-texels bounds. */
#define _DEFAULT_SOURCE /* madvise */
#include "vb_internal.h"

#include <stdint.h>
#include <string.h>
#ifdef __linux__
#include <sys/mman.h>
#include <unistd.h>
#endif
#ifdef __GLIBC__
#include <malloc.h> /* malloc_trim */
#include <pthread.h>
#endif

#ifdef __GLIBC__
static void heap_give_back_first(void) { malloc_trim(0); }
#endif

void vb__heap_give_back(void)
{
#ifdef __GLIBC__
    /* The first call on its own: glibc's malloc_trim initialises its arenas when malloc never
     * did (an interposed allocator: ASan, jemalloc), and two threads doing that at once read
     * half-made bins (a batch's jobs crashed in mtrim under ASan). Later calls take the
     * arenas' locks. */
    static pthread_once_t once = PTHREAD_ONCE_INIT;
    pthread_once(&once, heap_give_back_first);
    malloc_trim(0);
#endif
}

size_t vb__release_pages(void* p, size_t from, size_t to, size_t min_bytes)
{
#ifdef __linux__
    const uintptr_t page = (uintptr_t)sysconf(_SC_PAGESIZE);
    const uintptr_t lo = ((uintptr_t)p + from + page - 1) & ~(page - 1);
    const uintptr_t hi = ((uintptr_t)p + to) & ~(page - 1);
    if (p && hi > lo && hi - lo >= min_bytes && madvise((void*)lo, hi - lo, MADV_DONTNEED) == 0)
        return (size_t)(hi - (uintptr_t)p);
#else
    (void)p, (void)to, (void)min_bytes;
#endif
    return from;
}

void vb__advise_huge(void* p, size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const uintptr_t huge = (uintptr_t)2 << 20;
    const uintptr_t lo = ((uintptr_t)p + huge - 1) & ~(huge - 1);
    const uintptr_t hi = ((uintptr_t)p + bytes) & ~(huge - 1);
    if (p && hi > lo)
        (void)madvise((void*)lo, hi - lo, MADV_HUGEPAGE); /* an advice: at worst 4 KB pages */
#else
    (void)p, (void)bytes;
#endif
}

typedef struct pack_ctx {
    const vb_volume* vol;
    const float* tangents;
    vb_format format;
    uint32_t bytes;       /* per texel */
    int32_t lo[3], hi[3]; /* the box, inclusive */
    uint32_t dims[3];
    uint8_t* data;
    uint8_t empty[16]; /* the packed empty texel */
    vb__pack_fn pack;  /* vb_pack_texel's ISA variant, picked once (issue 13) */
} pack_ctx;

static void fill_slice(void* p, size_t z, int thread)
{
    (void)thread;
    const pack_ctx* c = (const pack_ctx*)p;
    size_t slice_texels = (size_t)c->dims[0] * c->dims[1];
    uint8_t* dst = c->data + z * slice_texels * c->bytes;
    int zero = 1;
    for (uint32_t i = 0; i < c->bytes; ++i)
        zero &= c->empty[i] == 0;
    if (zero) {
        memset(dst, 0, slice_texels * c->bytes);
        return;
    }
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
    for (int z = from[2]; z < to[2]; ++z)
        for (int y = from[1]; y < to[1]; ++y) {
            float tr[4 * VB_BRICK_DIM];
            const float* trow = vb_brick_row_tangents(c->tangents, b, VB_SLOT(0, y, z), tr);
            if (!trow)
                continue; /* no active texel: the empty texels */
            size_t row = ((size_t)(b->origin[2] + z - c->lo[2]) * c->dims[1] + (size_t)(b->origin[1] + y - c->lo[1])) *
                             c->dims[0] +
                         (size_t)(b->origin[0] - c->lo[0]);
            for (int x = from[0]; x < to[0]; ++x) {
                const float* t = trow + 4 * x;
                if (t[0] == 0.0f && t[1] == 0.0f && t[2] == 0.0f && t[3] == 0.0f)
                    continue; /* already the empty texel */
                c->pack(c->format, t, c->data + (row + (size_t)x) * c->bytes);
            }
        }
}

/* The texture's header for [index_min, index_max]: everything but its bytes (data NULL,
 * data_bytes set), with the checks of the box, --max-texels and the transform. */
vb_result vb_texture_plan(const vb_volume* vol, vb_format f, const int32_t index_min[3], const int32_t index_max[3],
                          uint64_t max_texels, vb_texture* tex, vb_error* err)
{
    memset(tex, 0, sizeof(*tex));
    const vb_format_info* info = vb_format_get(f);
    if (!vol || !info)
        return vb_error_set(err, VB_E_USAGE, "texture: missing volume, tangents or packing");
    uint64_t texels = 1;
    for (int a = 0; a < 3; ++a) {
        int64_t n = (int64_t)index_max[a] - (int64_t)index_min[a] + 1;
        if (n < 1)
            return vb_error_set(err, VB_E_USAGE, "texture: empty index box (%d > %d on axis %c)", (int)index_min[a],
                                (int)index_max[a], "xyz"[a]);
        if (n > (int64_t)UINT32_MAX) /* 2^32 across the whole int32 range: no uint32 dim */
            return vb_error_set(err, VB_E_LIMIT, "texture: the index box spans %lld texels along %c (limit 2^32 - 1)",
                                (long long)n, "xyz"[a]);
        tex->dims[a] = (uint32_t)n;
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
                            tex->dims[0], tex->dims[1], tex->dims[2], (unsigned long long)texels,
                            (unsigned long long)max_texels);
    if (texels > SIZE_MAX / info->bytes)
        return vb_error_set(err, VB_E_LIMIT, "texture: %u x %u x %u texels do not fit in memory", tex->dims[0],
                            tex->dims[1], tex->dims[2]);
    tex->format = f;
    memcpy(tex->index_min, index_min, sizeof(tex->index_min));
    tex->index_to_world = *vb_volume_transform(vol);
    if (!vb_world_to_texture(&tex->index_to_world, tex->index_min, tex->dims, tex->world_to_texture))
        return vb_error_set(err, VB_E_INPUT, "texture: the grid transform is not invertible");
    tex->data_bytes = (size_t)texels * info->bytes;
    return VB_OK;
}

/* The bricks of each brick layer (origin z = floor8(lo z) + 8 * layer), so that a slab of
 * z slices visits only the bricks that reach it. */
struct vb_texture_slabs {
    pack_ctx c;
    int threads;
    int32_t z_base;      /* floor8 of the box's lowest z */
    size_t layers;       /* brick layers across the box */
    size_t* layer_start; /* layers + 1 offsets into order */
    size_t* order;       /* brick indices by layer, in brick order within a layer */
    pack_ctx slab;       /* the slab being packed, as a box of its own */
    size_t from;         /* its bricks: order[from ..] */
};

static void pack_slab_brick(void* p, size_t i, int thread)
{
    vb_texture_slabs* s = (vb_texture_slabs*)p;
    pack_brick(&s->slab, s->order[s->from + i], thread);
}

vb_result vb_texture_slabs_create(const vb_volume* vol, const float* tangents, const vb_texture* plan, int threads,
                                  vb_texture_slabs** out, vb_error* err)
{
    *out = NULL;
    const vb_format_info* info = vb_format_get(plan->format);
    if (!vol || !tangents || !info)
        return vb_error_set(err, VB_E_USAGE, "texture: missing volume, tangents or packing");
    vb_texture_slabs* s = (vb_texture_slabs*)vb_calloc(1, sizeof(vb_texture_slabs));
    if (!s)
        return vb_error_set(err, VB_E_NOMEM, "texture: out of memory");
    pack_ctx* c = &s->c;
    c->vol = vol;
    c->tangents = tangents;
    c->format = plan->format;
    c->bytes = info->bytes;
    for (int a = 0; a < 3; ++a) {
        c->dims[a] = plan->dims[a];
        c->lo[a] = plan->index_min[a];
        c->hi[a] = (int32_t)((int64_t)plan->index_min[a] + plan->dims[a] - 1);
    }
    const float empty[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    vb_pack_texel(plan->format, empty, c->empty);
    c->pack = vb__pack_texel_best();
    s->threads = threads;
    s->z_base = vb__brick_floor(c->lo[2]);
    s->layers = (size_t)(((int64_t)c->hi[2] - s->z_base) / VB_BRICK_DIM + 1);
    const size_t bricks = vb_volume_brick_count(vol);
    s->layer_start = (size_t*)vb_calloc(s->layers + 2, sizeof(size_t));
    s->order = (size_t*)vb_malloc((bricks ? bricks : 1) * sizeof(size_t));
    if (!s->layer_start || !s->order) {
        vb_texture_slabs_free(s);
        return vb_error_set(err, VB_E_NOMEM, "texture: out of memory for the brick layers");
    }
    /* counting sort by layer; bricks outside the box's z range are left out */
    for (size_t b = 0; b < bricks; ++b) {
        int64_t oz = vb_volume_brick_const(vol, b)->origin[2];
        if (oz >= s->z_base && oz <= c->hi[2])
            s->layer_start[(size_t)((oz - s->z_base) / VB_BRICK_DIM) + 2]++;
    }
    for (size_t l = 2; l < s->layers + 2; ++l)
        s->layer_start[l] += s->layer_start[l - 1];
    for (size_t b = 0; b < bricks; ++b) {
        int64_t oz = vb_volume_brick_const(vol, b)->origin[2];
        if (oz >= s->z_base && oz <= c->hi[2])
            s->order[s->layer_start[(size_t)((oz - s->z_base) / VB_BRICK_DIM) + 1]++] = b;
    }
    *out = s; /* layer_start[l] .. layer_start[l + 1]: layer l */
    return VB_OK;
}

/* Slices [z0, z1) of the box into dst: the bytes vb_texture_pack puts there.  Each
 * item writes only its own bytes (as in vb_texture_pack), whatever the thread count. */
void vb_texture_slabs_pack(vb_texture_slabs* s, uint32_t z0, uint32_t z1, uint8_t* dst)
{
    const pack_ctx* c = &s->c;
    if (z1 <= z0 || z1 > c->dims[2])
        return;
    /* the slab as a box of its own: the same packing, clipped to its slices */
    pack_ctx* slab = &s->slab;
    *slab = *c;
    slab->lo[2] = (int32_t)((int64_t)c->lo[2] + z0);
    slab->hi[2] = (int32_t)((int64_t)c->lo[2] + z1 - 1);
    slab->dims[2] = z1 - z0;
    slab->data = dst;
    vb_parallel_for(z1 - z0, s->threads, fill_slice, slab);
    const size_t l0 = (size_t)(((int64_t)slab->lo[2] - s->z_base) / VB_BRICK_DIM);
    const size_t l1 = (size_t)(((int64_t)slab->hi[2] - s->z_base) / VB_BRICK_DIM);
    s->from = s->layer_start[l0];
    vb_parallel_for(s->layer_start[l1 + 1] - s->from, s->threads, pack_slab_brick, s);
}

void vb_texture_slabs_free(vb_texture_slabs* s)
{
    if (!s)
        return;
    vb_free(s->layer_start);
    vb_free(s->order);
    vb_free(s);
}

vb_result vb_texture_pack(const vb_volume* vol, const float* tangents, vb_format f, const int32_t index_min[3],
                          const int32_t index_max[3], uint64_t max_texels, int threads, vb_texture** out, vb_error* err)
{
    *out = NULL;
    if (!vol || !tangents || !vb_format_get(f))
        return vb_error_set(err, VB_E_USAGE, "texture: missing volume, tangents or packing");
    vb_texture plan;
    vb_result r = vb_texture_plan(vol, f, index_min, index_max, max_texels, &plan, err);
    if (r != VB_OK)
        return r;
    vb_result rb = vb_budget_check(plan.data_bytes, "texture", "memory for the dense texture", err);
    if (rb != VB_OK)
        return rb; /* the memory budget (SPEC §6 exit 5) */
    vb_texture_slabs* s = NULL;
    if ((r = vb_texture_slabs_create(vol, tangents, &plan, threads, &s, err)) != VB_OK)
        return r;
    vb_texture* tex = (vb_texture*)vb_calloc(1, sizeof(vb_texture));
    if (tex) {
        *tex = plan;
        tex->data = (uint8_t*)vb_malloc(tex->data_bytes);
        vb__advise_huge(tex->data, tex->data_bytes); /* the box is written once: its faults */
    }
    if (!tex || !tex->data) {
        vb_texture_slabs_free(s);
        vb_texture_free(tex);
        return vb_error_set(err, VB_E_NOMEM, "texture: out of memory allocating %llu bytes",
                            (unsigned long long)plan.data_bytes);
    }
    vb_texture_slabs_pack(s, 0, tex->dims[2], tex->data);
    vb_texture_slabs_free(s);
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
