/* This file is part of volbake; see vb.h for version/license details */
/* Private helpers shared by the core files (not part of the API). */
#ifndef VB_INTERNAL_H
#define VB_INTERNAL_H

#include "../vb.h"

#define VB_SLOT(x, y, z) ((x) + VB_BRICK_DIM * ((y) + VB_BRICK_DIM * (z)))
#define VB_ACTIVE_GET(b, s) (((b)->active[(s) >> 6] >> ((s)&63)) & 1u)
#define VB_ACTIVE_SET(b, s) ((b)->active[(s) >> 6] |= (uint64_t)1 << ((s)&63))
/* A crease (issue 14): two unit normals whose dot product is below this, 60 deg apart.  encode
 * gives a chart a corner of a cell whose corners all serve triangles across one from it, and
 * the bake gives such a texel its own triangle's normal (encode.c "ownership", active_set.c). */
#define VB_CREASE_COS 0.5

/* 1, or for voxels past 2^+-32 a power of two near 1 / voxel^2 (w2i the world -> index map;
 * affine.c): world squares and areas times it fit a float at any voxel size (SPEC §4). */
double vb__affine_area_unit(const vb_affine* w2i);

static inline int32_t vb__brick_floor(int32_t i) { return (int32_t)((uint32_t)i & ~(uint32_t)(VB_BRICK_DIM - 1)); }

/* vb_hash64 in pieces (src/core/error.c): finish(update(update(start(seed), a), b)) is
 * vb_hash64 of a then b, so a file is hashed without being held in memory. */
uint64_t vb__hash64_start(uint64_t seed);
uint64_t vb__hash64_update(uint64_t h, const void* data, size_t size);
uint64_t vb__hash64_finish(uint64_t h);
/* h[i] = vb_hash64(data, size, seed_i), both chains in one pass over the data, in pieces as
 * above: finish(update(update(start(seeds), a), b)) (the .vdb writer's UUID, io_vdb.cpp, hashes
 * the file it wrote a piece at a time) */
#ifdef __cplusplus
extern "C" {
#endif
void vb__hash64_pair_start(uint64_t seed0, uint64_t seed1, uint64_t h[2]);
void vb__hash64_pair_update(uint64_t h[2], const void* data, size_t size);
void vb__hash64_pair_finish(uint64_t h[2]);
#ifdef __cplusplus
}
#endif

/* Index of the brick containing (i,j,k), or SIZE_MAX when absent. */
size_t vb__volume_find_index(const vb_volume* vol, int32_t i, int32_t j, int32_t k);

/* Room for `bricks` more bricks in one block (a reader that knows its count: fewer, larger
 * allocations, in 2 MB pages where the system has them); 0 on out of memory. */
#ifdef __cplusplus
extern "C" /* the OpenVDB reader (io_vdb.cpp) calls it too */
#endif
    int
    vb__volume_reserve(vb_volume* vol, size_t bricks);

/* Gives every brick with active texels its normals (zeroed, 12 bytes an active texel, at
 * vb_brick_normal): after the active bits are set; returns 0 on out of memory. */
int vb__volume_alloc_normals(vb_volume* vol);
/* Moves the bricks with no active texel after the others, each part in its own order
 * (issue 13: their tangents, the array's tail, are never written: its pages never become
 * resident); brick indices change, pointers do not.  0 on out of memory (unchanged). */
int vb__volume_sort_active_first(vb_volume* vol);
/* Adds the bits grow to brick bi's active ones; its normals (once allocated) move to their
 * new ranks, the new texels' (0,0,0); 0 on out of memory (the brick unchanged). */
int vb__volume_grow_active(vb_volume* vol, size_t bi, const uint64_t grow[VB_BRICK_TEXELS / 64]);
/* Sets every brick's tangent_base and word_rank (vb_brick_tangent) from the active bits in
 * brick order; returns the active texels (vb_tangents_size: 4 floats each). */
uint64_t vb__volume_rank_tangents(vb_volume* vol);
/* The active texels at the last vb__volume_rank_tangents. */
uint64_t vb__volume_rank_count(const vb_volume* vol);
/* 1 when the bricks' tangent ranks still match their active bits and order. */
int vb__volume_tangent_ranks_current(const vb_volume* vol);
/* Frees every brick's normals (the active bits stay): after the last stage that reads them. */
void vb__volume_free_normals(vb_volume* vol);
/* 1 while a brick holds normals (their pointers live in the bricks: a brick released to the
 * system would lose them) */
#ifdef __cplusplus
extern "C" /* the .vdb writer's page release (io_vdb.cpp) */
#endif
    int
    vb__volume_has_normals(const vb_volume* vol);
/* Advises 2 MB pages for the whole 2 MB pages inside [p, p + bytes) (src/core/texture.c; Linux,
 * else nothing): a big buffer written once is a page fault a 4 KB page otherwise (issue 13:
 * ~30-50 us each on this VM, 5.5 s for a fresh 562 MB box against 0.18 s in 2 MB pages). */
void vb__advise_huge(void* p, size_t bytes);
#ifdef __cplusplus
extern "C" { /* the .vdb module's reader and writer (io_vdb.cpp) give memory back too */
#endif
/* Gives the heap's freed pages back to the system (glibc malloc_trim; else nothing): glibc
 * keeps them resident, so a stage's freed blocks would sit beside the next stage's arrays
 * (issue 13, peak memory). */
void vb__heap_give_back(void);
/* Gives back the whole pages of [p + from, p + to) (MADV_DONTNEED: a buffer whose bytes
 * there are consumed) once they are at least min_bytes; returns the offset released up to
 * (a page boundary, <= to), or from when nothing was. */
size_t vb__release_pages(void* p, size_t from, size_t to, size_t min_bytes);
#ifdef __cplusplus
}
#endif

/* Triangles binned to bricks, each list in mesh order (src/core/tri_bins.c). init and add
 * return 0 on out of memory; free is safe after a failed init. */
typedef struct vb_tri_bins {
    uint32_t** tri;
    uint32_t* count;
    uint32_t* cap;
    size_t bricks;
} vb_tri_bins;
int vb__tri_bins_init(vb_tri_bins* bn, size_t bricks);
int vb__tri_bins_add(vb_tri_bins* bn, size_t bi, uint32_t tri);
void vb__tri_bins_free(vb_tri_bins* bn);
/* tri into every brick whose origin lies in [blo, bhi] (brick origins) and that keep accepts
 * (NULL: all): the box's positions are walked when there are fewer of them than bricks, else
 * every brick is tested (a huge triangle).  0 on out of memory. */
int vb__tri_bins_add_box(vb_tri_bins* bn, vb_volume* vol, const int64_t blo[3], const int64_t bhi[3], uint32_t tri,
                         int (*keep)(const vb_brick* b, const void* user), const void* user);
/* tri (corners a, b, c in index space) into the bricks whose origin lies in [floor8(lo), hi]
 * (lo, hi: its box, padded by reach, finite) and that it passes within reach texels of (its
 * closest point to the brick's centre): binning by box alone would hand every brick a huge
 * triangle (a node scaled by 1e30) that crosses the grid's box far from its texels
 * (tests/cli/hostile/limit_outlier.sh).  0 on out of memory. */
int vb__tri_bins_add_near(vb_tri_bins* bn, vb_volume* vol, const double lo[3], const double hi[3], uint32_t tri,
                          const double* a, const double* b, const double* c, double reach);

/* A bin's triangles nearest first (src/core/tri_bins.c): key, a lower bound of the squared
 * distance from any texel of the brick to the triangle, then pos, the triangle's place in the
 * bin (mesh order).  A search that keeps "closer, or as close and earlier in the bin" finds
 * what a search in mesh order that keeps the first of equals finds, in any order, given keys
 * that bound the computed distances from below (up to the rounding of the exact test's
 * closest point, which the box culls of mesh order share); nearest
 * first tightens each texel's best early, and the search ends at the first key past every
 * texel's best (issue 13). */
typedef struct vb_near_item {
    double key;
    uint32_t pos;
} vb_near_item;
void vb__near_sort(vb_near_item* items, uint32_t n);
/* One axis's squared gap between [plo, phi] and [lo, hi] (0 where they overlap): the
 * searches' bounds are ((0 + gx) + gy) + gz of these, which is no more than any point's. */
static inline double vb__gap2(double plo, double phi, double lo, double hi)
{
    double d = phi < lo ? lo - phi : (plo > hi ? plo - hi : 0.0);
    return d * d;
}

/* A triangle's 13 separating axes against unit voxels (Akenine-Moller), set up once for all
 * the voxels it is tested against (src/core/active_set.c): vb__tri_sat_overlap gives exactly
 * vb_triangle_box_overlap's answer for a voxel (centre c, half 0.5), deciding by a margin past
 * any rounding where it can and calling the exact test where it cannot (issue 13: the exact
 * test recomputed the triangle's edges and axes per voxel, the active set's largest cost). */
typedef struct vb_tri_sat {
    const double *v0, *v1, *v2; /* the triangle (index space), for the exact test */
    int axes, usable;           /* usable: every bound finite, else always the exact test */
    double l[13][3];
    double sep_lo[13], sep_hi[13];     /* l.c below sep_lo or above sep_hi: separated */
    double clear_lo[13], clear_hi[13]; /* l.c strictly inside both: not separated along l */
} vb_tri_sat;
void vb__tri_sat_init(vb_tri_sat* t, const double v0[3], const double v1[3], const double v2[3]);
int vb__tri_sat_overlap(const vb_tri_sat* t, const double c[3]);
/* vb__tri_sat_overlap of the voxels x0 .. x0+n-1 (n <= 8) of row (y, z): bit i for x0 + i */
unsigned vb__tri_sat_row(const vb_tri_sat* t, int64_t x0, int n, int64_t y, int64_t z);

/* Closest point of triangle (a,b,c) to p as barycentric weights (src/core/active_set.c). */
void vb__closest_barycentric(const double p[3], const double a[3], const double b[3], const double c[3], double w[3]);

/* vb_tangents_bake into an out that is all zero already (a fresh vb_calloc); the same since
 * the tangents are per active texel (issue 13): every one is written. */
vb_result vb__tangents_bake_zeroed(const vb_volume* vol, const vb_bake_options* opt, float* out, vb_bake_stats* stats,
                                   vb_error* err);
/* vb_tangents_bake with every texel by the general double path, no float fast path
 * (src/core/tangent.c): the tests compare the two paths with it. */
vb_result vb__tangents_bake_general(const vb_volume* vol, const vb_bake_options* opt, float* out, vb_bake_stats* stats,
                                    vb_error* err);

/* vb_border_tangents_bake with each texel's search of its brick's bin in plain mesh order (no
 * nearest-first order, no bounds; src/core/border_tangents.c): the tests compare the two. */
vb_result vb__border_tangents_bake_plain(vb_volume* vol, const vb_mesh* mesh, const vb_bake_options* opt,
                                         int all_primitives, float* tangents, vb_border_tangents_stats* stats,
                                         vb_error* err);
/* Triangle t's exact tangent in the bake's definition (world, not unit: dP/du, or grad u with
 * gradu) and grad v in its plane (the handedness' B), from its TEXCOORD (flip_v: bottom-left
 * origin); ix: the vertices in index space.  0 when its uv map is degenerate
 * (src/core/border_tangents.c). */
int vb__border_tri_tangent(const vb_mesh* mesh, const double* ix, uint32_t t, int flip_v, int gradu, double tu[3],
                           double gv[3]);
/* vb_border_sides with pass 2's search (each texel's own and other distance) a plain loop over
 * its brick's bin in mesh order for every texel (src/core/border.c): the tests compare the two. */
vb_result vb__border_sides_plain(vb_volume* vol, const vb_mesh* mesh, const float* tangents, int all_primitives,
                                 int threads, float* side, float* height, vb_error* err);

/* The kernels of the bake (src/core/tangent.c), every one byte-identical to
 * VB__KERNEL_SCALAR, the reference (issue 13): GENERAL, every texel in double (not
 * identical: vb__tangents_bake_general); SCALAR, the float fast path a texel at a time
 * (bake_row_fast); SIMD, 8-lane vectors for the baseline ISA; AVX2, the same compiled for
 * AVX2; AVX512, the same for AVX-512 with a one-zone brick's rows two a 16-lane vector; BEST,
 * what vb_tangents_bake runs (AVX512, else AVX2, where the CPU has it, else SCALAR). */
enum {
    VB__KERNEL_GENERAL = 0,
    VB__KERNEL_SCALAR,
    VB__KERNEL_SIMD,
    VB__KERNEL_AVX2,
    VB__KERNEL_AVX512,
    VB__KERNEL_BEST
};
int vb__kernel_available(int kernel);   /* 0: not built in or not on this CPU */
const char* vb__kernel_best_name(void); /* what BEST runs here: "avx512", "avx2", "simd" or "scalar" */
/* BEST runs the kernel of that name from now on (tests; call before any bake): 0; -1: not
 * available here (vb__kernel_available), -2: no such name; either way BEST is unchanged. */
int vb__kernel_force(const char* name);
vb_result vb__tangents_bake_kernel(const vb_volume* vol, const vb_bake_options* opt, float* out, vb_bake_stats* stats,
                                   int kernel, vb_error* err);

/* vb_pack_texel by one ISA variant (src/core/pack.c): isa 0, the baseline; 1, AVX2; 2,
 * AVX-512 (F, VL, BW, DQ).  All give the same bytes (test_pack); returns 0, having written
 * nothing, for a variant not built in or not on this CPU. */
int vb__pack_texel_isa(vb_format f, const float t[4], uint8_t* out, int isa);
/* The variant vb_pack_texel runs (the widest this CPU has), for loops that pick it once */
typedef void (*vb__pack_fn)(vb_format f, const float t[4], uint8_t* out);
vb__pack_fn vb__pack_texel_best(void);

#endif
