/* This file is part of volbake; see vb.h for version/license details */
/*
 * volbake: bakes the tangent directions of a volume-encoded UV map (VEUV) into a
 * packed 3D tangent texture laid out like the UV grid.
 *
 * Version: see VB_VERSION_STRING.  License: MIT.
 *
 * This is the only public header.  C11, usable from C++ (extern "C").
 * Layers: cli -> pipeline -> io -> core.  The core (volume, active set, tangent
 * kernel, packing) does no I/O; io adapters read and write files; pipeline jobs
 * glue them; only the cli prints.
 *
 * Conventions: a call that can fail returns vb_result and writes *out only on
 * VB_OK (otherwise *out = NULL); details go to the caller-owned vb_error (may be
 * NULL).  Every _create/_read has a _free that accepts NULL.  In options structs
 * all-zero means the defaults.
 */
#ifndef VB_H
#define VB_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define VB_VERSION_MAJOR 0
#define VB_VERSION_MINOR 1
#define VB_VERSION_PATCH 0
#define VB_VERSION_STRING "0.1.0"

/* ------------------------------------------------------------------ errors */

typedef enum vb_result {
    VB_OK = 0,        /* success */
    VB_E_USAGE,       /* the call itself is wrong (bad option, bad argument) */
    VB_E_IO,          /* open/read/write/rename failed */
    VB_E_INPUT,       /* the input is invalid (bad file contents) */
    VB_E_INTERNAL,    /* a bug or an unexpected library exception */
    VB_E_UNSUPPORTED, /* valid input using a feature volbake does not support */
    VB_E_NOMEM,       /* out of memory */
    VB_E_LIMIT,       /* a resource limit was exceeded (--max-texels) */
    VB_RESULT_COUNT
} vb_result;

typedef struct vb_error {
    vb_result code;
    char msg[512]; /* "<file>: <what>", no prefix, no trailing newline */
} vb_error;

/* Sets err (if non-NULL and not already set: the first error wins) and returns code. */
vb_result vb_error_set(vb_error* err, vb_result code, const char* fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* Short name of a result code ("input error", ...). */
const char* vb_result_str(vb_result r);
/* The process exit code of SPEC §6 for a result (0, 2, 3, 4, 5). */
int vb_result_exit_code(vb_result r);

/* Allocation: every allocation in volbake goes through these; tests may replace them. */
typedef struct vb_allocator {
    void* (*alloc)(size_t size, void* user);
    void (*free)(void* ptr, void* user);
    void* user;
} vb_allocator;
/* Installs an allocator (NULL restores malloc/free).  Not thread-safe: call before any work. */
void vb_set_allocator(const vb_allocator* a);
/* Allocation through the installed allocator (NULL on failure; vb_free accepts NULL). */
void* vb_malloc(size_t size);
void* vb_calloc(size_t count, size_t size);
void* vb_realloc(void* ptr, size_t old_size, size_t new_size);
void vb_free(void* ptr);

/* The memory budget (src/core/budget.c, SPEC §6 exit 5): one process-wide ceiling
 * (0 = none; source names it in messages, e.g. "--max-memory") on the bytes of the big
 * allocations volbake counts (bricks, normals, dense textures, mesh arrays). */
void vb_budget_set_limit(uint64_t bytes, const char* source);
uint64_t vb_budget_limit(void);
const char* vb_budget_source(void); /* the source given with the limit ("" if none) */
uint64_t vb_budget_used(void);
void vb_budget_add(uint64_t bytes);
void vb_budget_sub(uint64_t bytes);
/* VB_E_LIMIT, "SUBJECT: needs X of WHAT, over the Y limit (SOURCE)", when bytes more
 * would pass the ceiling; checked before a big allocation. */
vb_result vb_budget_check(uint64_t bytes, const char* subject, const char* what, vb_error* err);
/* "1.2 GiB" */
void vb_format_bytes(uint64_t bytes, char* buf, size_t size);

/* ------------------------------------------------------------------ affine */

/* world = A * index + b; a is row-major (a[3*row + col]). */
typedef struct vb_affine {
    double a[9];
    double b[3];
} vb_affine;

/* Inverse of an affine map; returns 0 if A is singular or not finite. */
int vb_affine_invert(const vb_affine* m, vb_affine* inv);
/* p_out = A * p + b */
void vb_affine_apply(const vb_affine* m, const double p[3], double out[3]);

/* ------------------------------------------------------------------ volume */

/* A sparse VEUV grid made of 8^3 bricks (memory follows the texels present).
 * Texel (x,y,z) of a brick is at index origin + (x,y,z); its slot is x + 8*(y + 8*z). */
#define VB_BRICK_LOG2 3
#define VB_BRICK_DIM 8
#define VB_BRICK_TEXELS 512

typedef struct vb_brick {
    int32_t origin[3]; /* multiple of 8 */
    float u[VB_BRICK_TEXELS];
    float v[VB_BRICK_TEXELS];
    int32_t zone[VB_BRICK_TEXELS];         /* 0 = empty (not present) */
    uint64_t active[VB_BRICK_TEXELS / 64]; /* bit s of word s/64: the texel is in the active set */
    float* normal; /* NULL, or 3 floats an ACTIVE texel, in slot order (issue 13: a narrow band's
                    * bricks are partly active; vb_brick_normal): unit shading normal (0,0,0 = none) */
    /* where the brick's tangents are (vb_tangents_size; the volume sets both from the active
     * bits as it sorts and activates: after a change in place, vb__volume_rank_tangents) */
    uint64_t tangent_base; /* active texels of the bricks before this one */
    uint16_t word_rank[8]; /* active texels of active[0 .. w-1] */
} vb_brick;

/* The set bits of x.  Without the POPCNT instruction (the baseline x86-64 build),
 * __builtin_popcountll is a call into libgcc: 21 instructions a call, 2.3 % of a DamagedHelmet
 * bake's (issue 13: the ranks of the normal and tangent accessors); inline, the same count. */
static inline int vb_popcount64(uint64_t x)
{
#if defined(__POPCNT__)
    return __builtin_popcountll(x);
#else
    x = x - ((x >> 1) & UINT64_C(0x5555555555555555));
    x = (x & UINT64_C(0x3333333333333333)) + ((x >> 2) & UINT64_C(0x3333333333333333));
    x = (x + (x >> 4)) & UINT64_C(0x0F0F0F0F0F0F0F0F);
    return (int)((x * UINT64_C(0x0101010101010101)) >> 56);
#endif
}

/* How many of the brick's active texels come before slot s: the index of s's normal. */
static inline int vb_brick_active_rank(const vb_brick* b, int s)
{
    int r = 0;
    for (int w = 0; w < (s >> 6); ++w)
        r += vb_popcount64(b->active[w]);
    return r + vb_popcount64(b->active[s >> 6] & (((uint64_t)1 << (s & 63)) - 1));
}
/* Texel s's shading normal (3 floats), or NULL: the brick has none, or s is not active. */
static inline float* vb_brick_normal(const vb_brick* b, int s)
{
    if (!b->normal || !((b->active[s >> 6] >> (s & 63)) & 1))
        return NULL;
    return b->normal + 3 * vb_brick_active_rank(b, s);
}
/* The normals of the row of slots s0 .. s0+7 (s0 a multiple of 8) into row, 3 floats a slot,
 * (0,0,0) where a texel is not active; returns row, or NULL (row untouched) without normals. */
static inline const float* vb_brick_row_normals(const vb_brick* b, int s0, float row[3 * VB_BRICK_DIM])
{
    if (!b->normal)
        return NULL;
    const float* n = b->normal + 3 * vb_brick_active_rank(b, s0);
    unsigned bits = (unsigned)(b->active[s0 >> 6] >> (s0 & 63)) & 0xFFu;
    for (int i = 0; i < VB_BRICK_DIM; ++i, bits >>= 1) {
        const int on = bits & 1u;
        for (int c = 0; c < 3; ++c)
            row[3 * i + c] = on ? n[c] : 0.0f;
        n += 3 * on;
    }
    return row;
}

/* The tangents array's layout (issue 13: 16 bytes an ACTIVE texel, not a brick slot): 4 floats
 * an active texel, brick after brick, each brick's in slot order.  The index of slot s's
 * tangent (s active; else of the next active slot's). */
static inline size_t vb_brick_tangent_rank(const vb_brick* b, int s)
{
    const uint64_t below = b->active[s >> 6] & (((uint64_t)1 << (s & 63)) - 1);
    return (size_t)b->tangent_base + b->word_rank[s >> 6] + (size_t)vb_popcount64(below);
}
/* THE accessor of a texel's tangent (t.x, t.y, t.z, w) in a tangents array (vb_tangents_size),
 * or NULL: s is not active (its tangent is (0,0,0,0) and has no room).  As strchr: writable
 * only where tangents is (one accessor for readers and writers). */
static inline float* vb_brick_tangent(const float* tangents, const vb_brick* b, int s)
{
    if (!((b->active[s >> 6] >> (s & 63)) & 1))
        return NULL;
    return (float*)(uintptr_t)(tangents + 4 * vb_brick_tangent_rank(b, s)); /* strchr's rule */
}
/* The tangents of the row of slots s0 .. s0+7 (s0 a multiple of 8) into row, 4 floats a slot,
 * (0,0,0,0) where a texel is not active; returns row, or NULL (row untouched) when none is. */
static inline const float* vb_brick_row_tangents(const float* tangents, const vb_brick* b, int s0,
                                                 float row[4 * VB_BRICK_DIM])
{
    unsigned bits = (unsigned)(b->active[s0 >> 6] >> (s0 & 63)) & 0xFFu;
    if (!bits)
        return NULL;
    const float* t = tangents + 4 * vb_brick_tangent_rank(b, s0);
    for (int i = 0; i < VB_BRICK_DIM; ++i, bits >>= 1) {
        const int on = bits & 1u;
        for (int c = 0; c < 4; ++c)
            row[4 * i + c] = on ? t[c] : 0.0f;
        t += 4 * on;
    }
    return row;
}

typedef struct vb_volume vb_volume;

/* Creates an empty volume with the given index->world transform. */
vb_result vb_volume_create(const vb_affine* index_to_world, vb_volume** out, vb_error* err);
void vb_volume_free(vb_volume* vol);

/* The brick containing index (i,j,k); creates it (all texels empty) when create != 0.
 * Returns NULL when absent (create == 0) or out of memory (create != 0).
 * Pointers stay valid until the next creating call. */
vb_brick* vb_volume_brick_at(vb_volume* vol, int32_t i, int32_t j, int32_t k, int create);
const vb_brick* vb_volume_brick_find(const vb_volume* vol, int32_t i, int32_t j, int32_t k);
/* Bricks in creation order; brick_index in [0, vb_volume_brick_count). */
size_t vb_volume_brick_count(const vb_volume* vol);
vb_brick* vb_volume_brick(vb_volume* vol, size_t brick_index);
const vb_brick* vb_volume_brick_const(const vb_volume* vol, size_t brick_index);
/* Index of a brick pointer returned by this volume. */
size_t vb_volume_brick_index(const vb_volume* vol, const vb_brick* b);
/* Sorts bricks by (z, y, x) of their origins, so that the order (and everything derived
 * from it) does not depend on how the volume was filled. */
void vb_volume_sort_bricks(vb_volume* vol);

/* Sets one texel (creates its brick).  Returns 0 on out of memory. */
int vb_volume_set(vb_volume* vol, int32_t i, int32_t j, int32_t k, float u, float v, int32_t zone);
/* Reads one texel; returns its zone (0 when absent/empty), u/v may be NULL. */
int32_t vb_volume_get(const vb_volume* vol, int32_t i, int32_t j, int32_t k, float* u, float* v);

const vb_affine* vb_volume_transform(const vb_volume* vol);
/* The index box of the bricks present: lo = the least brick origin, hi = the greatest
 * origin + 7, per axis (a bound on every present texel); returns 0 for an empty volume. */
int vb_volume_index_bounds(const vb_volume* vol, int32_t lo[3], int32_t hi[3]);

typedef struct vb_volume_stats {
    uint64_t present;     /* texels with zone != 0 */
    uint64_t active;      /* present texels in the active set */
    int32_t index_min[3]; /* bounding box of the present texels (undefined when present == 0) */
    int32_t index_max[3];
    uint32_t zones; /* distinct zone ids among the present texels */
} vb_volume_stats;
void vb_volume_compute_stats(const vb_volume* vol, vb_volume_stats* out);

/* Treats texels whose u or v is NaN/Inf as empty (SPEC §4); returns how many there were. */
uint64_t vb_volume_drop_invalid(vb_volume* vol);
/* How many bits of float32 carry the uv's per-texel steps (a large uv offset eats them). */
typedef struct vb_uv_precision {
    double bits;    /* log2(step / ulp(max_abs)); 24 when there is no step; may be < 0 */
    double step;    /* median nonzero step between same-zone neighbours */
    double max_abs; /* largest |u| or |v| */
    double ulp;     /* float32 spacing at max_abs */
} vb_uv_precision;
/* Returns 0 on out of memory. */
int vb_volume_uv_precision(const vb_volume* vol, vb_uv_precision* out);

/* Marks every present texel active (--no-mesh). */
void vb_volume_activate_all(vb_volume* vol);
/* Marks nothing active and drops normals. */
void vb_volume_clear_active(vb_volume* vol);

/* ------------------------------------------------------------------ mesh */

enum vb_primitive_flags {
    VB_PRIM_NORMAL_MAP = 1 << 0, /* material has a tangent-space normal map (any extension's) */
    VB_PRIM_SELECTED = 1 << 1,   /* chosen for the bake */
};

typedef struct vb_primitive {
    uint32_t first_triangle; /* into vb_mesh.indices / 3 */
    uint32_t triangle_count;
    int32_t material;     /* -1: none */
    int32_t mesh;         /* glTF mesh index (-1 for OBJ) */
    int32_t node;         /* glTF node index (-1 for OBJ) */
    uint32_t flags;       /* vb_primitive_flags */
    int32_t texcoord_set; /* the TEXCOORD_n the normal texture uses (0 by default) */
} vb_primitive;

/* A triangle mesh in scene space, flattened from every primitive reachable from the
 * default scene (node transforms applied). */
typedef struct vb_mesh {
    size_t vertex_count;
    float* positions; /* 3 per vertex */
    float* normals;   /* 3 per vertex, unit length (computed, area-weighted, if absent) */
    float* texcoords; /* 2 per vertex (the primitive's texcoord_set), or NULL */
    float* tangents;  /* 4 per vertex (xyz, w), or NULL */
    size_t triangle_count;
    uint32_t* indices; /* 3 per triangle */
    size_t primitive_count;
    vb_primitive* primitives;
    int normals_computed; /* 1 if some primitive had no NORMAL */
} vb_mesh;

/* Allocates an empty mesh with the given sizes (all arrays zeroed; texcoords/tangents
 * allocated when the flags are set). */
vb_result vb_mesh_create(size_t vertex_count, size_t triangle_count, size_t primitive_count, int with_texcoords,
                         int with_tangents, vb_mesh** out, vb_error* err);
void vb_mesh_free(vb_mesh* mesh);
/* Area-weighted vertex normals from the triangles (overwrites mesh->normals). */
void vb_mesh_compute_normals(vb_mesh* mesh);

/* ------------------------------------------------------------------ active set */

typedef struct vb_active_options {
    int pad;            /* dilation in texels (6-connected steps), default 0 */
    int all_primitives; /* 1: use every triangle, not only VB_PRIM_SELECTED ones */
    int threads;        /* 0 == all cores (the result does not depend on it) */
} vb_active_options;

typedef struct vb_active_stats {
    uint64_t triangles;            /* triangles considered */
    uint64_t triangles_outside;    /* triangles overlapping no present texel's voxel */
    uint64_t degenerate_triangles; /* zero-area or non-finite, skipped */
    uint64_t voxels;               /* (triangle, voxel) overlaps */
    uint64_t active;               /* active present texels after dilation */
} vb_active_stats;

/* Computes the active set (SPEC §2): every present corner texel of every voxel that a
 * selected triangle overlaps (exact triangle/box test), dilated by pad; stores the
 * texel's shading normal (the mesh normal at the closest point of the closest triangle
 * within 2 texels, or of the one whose uv is the texel's when the closest's is not: see
 * active_set.c) in brick->normal (vb_brick_normal). */
vb_result vb_active_set_compute(vb_volume* vol, const vb_mesh* mesh, const vb_active_options* opt,
                                vb_active_stats* stats, vb_error* err);

/* The convex polygon p (n corners) clipped to lo <= x[axis] <= hi (Sutherland-Hodgman)
 * into out, at most cap <= VB_CLIP_MAX_CORNERS corners: the count, 0 once fewer than
 * min_corners remain.  A triangle clipped to a box has at most 9. */
#define VB_CLIP_MAX_CORNERS 12
int vb_clip_convex_axis(double (*p)[3], int n, int axis, double lo, double hi, int min_corners, int cap,
                        double (*out)[3]);

/* Exact triangle / axis-aligned box overlap (separating axis theorem). */
int vb_triangle_box_overlap(const double center[3], const double half[3], const double v0[3], const double v1[3],
                            const double v2[3]);

/* ------------------------------------------------------------------ charts and encode
 * `volbake encode` (issue 4): a VEUV grid from a mesh's own uvs.  The core part; the
 * band of texels and their closest triangles come from OpenVDB (vb_vdb_mesh_band). */

#define VB_CHART_NONE UINT32_MAX

typedef struct vb_charts {
    uint32_t count;
    uint32_t* triangle_chart; /* per triangle: its chart, numbered by first triangle (VB_CHART_NONE: unused) */
    uint32_t* triangles;      /* per chart: triangle count */
    uint8_t* mirrored;        /* per chart: 1 when its uv winding makes w = -1 (glTF's top-left uv origin) */
    double* self_seam_jump;   /* 2 per chart, (u, v): the smallest uv jump across a seam where the chart
                               * meets itself (a cylinder unwrapped into one rectangle), over the seams
                               * whose jump is mostly along u (resp. v); INFINITY if none */
    float* uv;                /* per vertex, 2: the uvs after welding (the encode's uvs; issue 14) */
    uint64_t uv_welded;       /* vertices whose uv moved to their weld cluster's mean */
    double* area;             /* 2 per chart: world area, uv area (both unsigned) */
    size_t seam_count;        /* self-seam edges: where a chart meets itself with other (welded) uvs */
    struct vb_chart_seam {
        uint32_t chart;
        uint8_t axis;  /* 0 u, 1 v: the larger component of the jump */
        double lo, hi; /* along axis: the two sides' coordinates (a cut between them separates) */
        double jump;   /* the jump (L-inf, the smaller of the edge's two ends) */
    } * seams;
} vb_charts;

/* UV charts (src/core/charts.c): triangles joined across edges whose two ends share position
 * and uv exactly, unless their uv windings disagree (a mirror line).  use: per triangle, 0 =
 * leave out (NULL: all).  Needs mesh->texcoords. */
vb_result vb_mesh_charts(const vb_mesh* mesh, const uint8_t* use, vb_charts* out, vb_error* err);
/* The same with uvs welded (issue 14): vertices at the same position (exactly) whose uvs
 * differ by at most uv_weld (L-inf, in uv units; 0: exact) are one vertex, with the mean uv. */
vb_result vb_mesh_charts_welded(const vb_mesh* mesh, const uint8_t* use, double uv_weld, vb_charts* out, vb_error* err);
void vb_charts_free(vb_charts* charts);
/* Twice the signed uv area of triangle t. */
double vb_triangle_uv_area2(const vb_mesh* mesh, size_t t);

/* How a texel's uv comes from its closest triangle. */
typedef enum vb_uv_rule {
    VB_UV_RULE_CLOSEST = 0, /* the uv of the closest point of the triangle (clamped past its edges) */
    VB_UV_RULE_PLANE,       /* the triangle's affine uv map at the texel's projection (encode's default) */
    VB_UV_RULE_COUNT
} vb_uv_rule;
const char* vb_uv_rule_name(vb_uv_rule r);
vb_uv_rule vb_uv_rule_parse(const char* name); /* VB_UV_RULE_COUNT if unknown */

/* A texel of the band around the mesh and a triangle close to it (a candidate). */
typedef struct vb_band_texel {
    int32_t ijk[3];
    uint32_t triangle;
} vb_band_texel;

typedef struct vb_encode_stats {
    uint64_t texels;
    uint32_t zones;
    uint32_t charts_split;   /* charts cut into more than one zone because they meet themselves */
    uint64_t reassigned;     /* texels whose closest triangle is a neighbour's candidate */
    uint64_t owned_by_cover; /* texels given to another chart than their closest triangle's (issue 14) */
} vb_encode_stats;

/* Builds the VEUV volume (src/core/encode.c): for each band texel the closest triangle among
 * its own and its 6 face neighbours' candidates (ties: the smaller index), uv by `rule`
 * (alt, if non-NULL, gets the other rule's uv with the same zones; a chart left with no texel
 * takes some back, see "ownership" in encode.c), zone = the triangle's chart,
 * cut by the fewest straight uv lines where the chart meets itself (vb_encode_zone_plan).
 * Deterministic for any thread count. */
vb_result vb_encode_volume(const vb_mesh* mesh, const vb_charts* charts, const vb_affine* index_to_world,
                           const vb_band_texel* band, size_t band_count, vb_uv_rule rule, int threads, vb_volume** out,
                           vb_volume** alt, vb_encode_stats* stats, vb_error* err);

/* How encode zones a chart (src/core/encode.c, issue 14). */
typedef struct vb_chart_zones {
    uint32_t zones;        /* (cuts[0] + 1) * (cuts[1] + 1) */
    uint32_t cuts[2];      /* straight cuts across u (a line u = const), across v */
    double first_cut[2];   /* the first cut's coordinate per axis, NaN if none */
    uint32_t seams;        /* self-seam edges whose jump would corrupt a difference: cut */
    uint32_t seams_small;  /* self-seam edges with a jump under 2 texels of 2048^2 (any grid): whole */
    uint32_t seams_narrow; /* of seams: a side within 2 grid texels' uv of its cut (the margins) */
    double min_jump[2];    /* smallest cut jump per axis (uv), INFINITY if none */
    double uv_step;        /* the uv change across one grid texel on this chart */
    int too_small;         /* fewer than 2 texels across (sqrt(area) / voxel) */
} vb_chart_zones;

/* uv weld tolerances are given in texels of a texture this size a side (as the fidelity). */
#define VB_UV_WELD_TEXTURE 2048.0

/* The zones of every chart for a grid of voxel size `voxel` (per_chart: charts->count entries). */
vb_result vb_encode_zone_plan(const vb_charts* charts, double voxel, vb_chart_zones* per_chart, vb_error* err);

typedef struct vb_fidelity {
    uint64_t vertices;        /* vertices measured */
    uint64_t unreconstructed; /* vertices with no texel of their zone around them */
    double mean, p99, max;    /* |uv error| in texels of a 2048^2 texture (NaN when vertices == 0) */
} vb_fidelity;

/* The uv fidelity of a grid (src/core/encode.c): each vertex's uv reconstructed by a
 * zone-aware trilinear fetch against its mesh uv; overall and per chart (per_chart: NULL or
 * charts->count entries). */
vb_result vb_encode_fidelity(const vb_mesh* mesh, const vb_charts* charts, const vb_volume* vol, const uint8_t* use,
                             vb_fidelity* all, vb_fidelity* per_chart, vb_error* err);

/* ------------------------------------------------------------------ bake */

typedef enum vb_tangent_def {
    VB_TANGENT_DPDU = 0, /* dP/du at constant v (MikkTSpace-compatible), default */
    VB_TANGENT_GRADU,    /* grad u (the seed's) */
} vb_tangent_def;

typedef enum vb_fill_mode {
    VB_FILL_NEIGHBORS = 0, /* mean of the same-zone 3x3x3 neighbours that have the component */
    VB_FILL_NONE,          /* 0 */
} vb_fill_mode;

typedef enum vb_ortho_mode {
    VB_ORTHO_AUTO = 0, /* on where the texel has a shading normal */
    VB_ORTHO_ON,
    VB_ORTHO_OFF,
} vb_ortho_mode;

typedef enum vb_uv_origin {
    VB_UV_TOP_LEFT = 0, /* glTF */
    VB_UV_BOTTOM_LEFT,
} vb_uv_origin;

/* --border-tangents (src/core/border_tangents.c): what a texel next to a zone cut stores */
typedef enum vb_border_tangents {
    VB_BORDER_TANGENTS_AUTO = 0, /* mesh with a mesh that has TEXCOORD and --seam-order lsq, else grid */
    VB_BORDER_TANGENTS_MESH,     /* the tangent of the nearest triangle of its own chart */
    VB_BORDER_TANGENTS_GRID,     /* the differences of SPEC §4 alone */
} vb_border_tangents;

/* --seam-fit (src/core/seam_fit.c): border texels fitted to the mesh through the coherent fetch */
typedef enum vb_seam_fit_mode {
    VB_SEAM_FIT_ON = 0, /* with a mesh that has TEXCOORD, where |w| carries the seam side */
    VB_SEAM_FIT_OFF
} vb_seam_fit_mode;

/* --seam-order lsq: second-order stencils, a least-squares quadratic fit where an axis
 * has none, and the degenerate fill extended across the whole zone (SPEC §4) */
#define VB_SEAM_LSQ 3

typedef struct vb_bake_options {
    int seam_order;              /* 1, 2 or VB_SEAM_LSQ; 0 == VB_SEAM_LSQ */
    vb_fill_mode fill;           /* default VB_FILL_NEIGHBORS */
    vb_tangent_def tangent;      /* default VB_TANGENT_DPDU */
    vb_ortho_mode orthogonalize; /* default VB_ORTHO_AUTO */
    vb_uv_origin uv_origin;      /* default VB_UV_TOP_LEFT */
    int zone_unaware;            /* bench baseline: difference across zones as if one zone; default 0 */
    int threads;                 /* 0 == all cores */
    /* default VB_BORDER_TANGENTS_AUTO (used by the pipeline: vb_border_tangents_bake) */
    vb_border_tangents border_tangents;
    /* default VB_SEAM_FIT_ON (used by the pipeline: vb_seam_fit, src/core/seam_fit.c) */
    vb_seam_fit_mode seam_fit;
} vb_bake_options;

typedef struct vb_bake_stats {
    uint64_t baked;               /* texels written (active, present) */
    uint64_t one_sided;           /* texels with at least one one-sided difference */
    uint64_t filled;              /* texels with at least one missing component (filled per --fill) */
    uint64_t degenerate;          /* texels whose tangent came from the degenerate fill (or failed) */
    uint64_t unresolved;          /* degenerate texels left (0,0,0,0) */
    uint64_t dpdu_fallback;       /* texels where g_u, g_v were near parallel: gradu used */
    uint64_t orthogonalized;      /* texels made orthogonal to a shading normal */
    uint64_t handedness_negative; /* baked texels with w = -1 */
} vb_bake_stats;

/* Floats needed for the result of vb_tangents_bake: 4 per ACTIVE texel (issue 13), at
 * vb_brick_tangent, whose ranks the volume sets as it sorts its bricks and marks texels
 * active (vb_volume_sort_bricks, vb_volume_activate_all, vb_volume_clear_active). */
size_t vb_tangents_size(const vb_volume* vol);

/* The bake of SPEC §4 over the active present texels.  out receives, for active slot s of
 * brick b, (t.x, t.y, t.z, w) at vb_brick_tangent(out, b, s); texels not baked are (0,0,0,0).
 * VB_E_USAGE when active bits were changed in place since the ranks were set.
 * Never writes NaN/Inf; the result does not depend on opt->threads. */
vb_result vb_tangents_bake(const vb_volume* vol, const vb_bake_options* opt, float* out, vb_bake_stats* stats,
                           vb_error* err);

/* What vb_border_tangents_bake did: texels = replaced + no_triangle + degenerate. */
typedef struct vb_border_tangents_stats {
    uint64_t texels;      /* active texels with an axis without a second-order stencil in their zone */
    uint64_t replaced;    /* of those, given the tangent of their own chart's nearest triangle */
    uint64_t no_triangle; /* no triangle within 2 texels whose uv map holds the texel's uv: kept */
    uint64_t degenerate;  /* no shading normal, or the triangle's tangent along it: kept */
    uint64_t corrected;   /* texels with every second-order stencil whose differences were off
                           * their chart's triangle's tangent by over 20 deg (or in w): given it */
} vb_border_tangents_stats;

/* What vb_seam_fit did (--seam-fit, src/core/seam_fit.h; the bake report's seam_fit). */
typedef struct vb_seam_fit_stats {
    uint64_t texels;   /* texels whose value was fitted */
    uint64_t samples;  /* surface samples that fetch one of them */
    double before_deg; /* the samples' area-weighted mean fetch error before the fit */
    int ran;           /* the fit ran (a mesh with TEXCOORD): the report's seam_fit is not null */
} vb_seam_fit_stats;

/* --border-tangents mesh (src/core/border_tangents.c): after vb_tangents_bake, each active
 * texel with an axis that has no second-order stencil in its zone (neither the central nor a
 * second-order one-sided difference: lsq, first order or fill) takes the exact tangent of the
 * nearest triangle (within 2 texels) whose uv map holds the texel's uv (mesh->texcoords, in
 * opt's definition and uv origin), orthogonal to its shading normal, w = +-1.  *stats
 * counts them.  Does nothing without mesh->texcoords (stats all 0).  The same result for
 * any threads. */
vb_result vb_border_tangents_bake(vb_volume* vol, const vb_mesh* mesh, const vb_bake_options* opt, int all_primitives,
                                  float* tangents, vb_border_tangents_stats* stats, vb_error* err);

/* ------------------------------------------------------------------ packing */

typedef enum vb_format {
    VB_FORMAT_RGBA8 = 0, /* R8G8B8A8_SNORM */
    VB_FORMAT_RGB10A2,   /* A2B10G10R10_UNORM_PACK32 */
    VB_FORMAT_RGBA16F,   /* R16G16B16A16_SFLOAT */
    VB_FORMAT_RGBA32F,   /* R32G32B32A32_SFLOAT */
    VB_FORMAT_RGBA8U,    /* R8G8B8A8_UNORM: xyz = t*0.5+0.5, A = w*0.5+0.5 (128 empty) */
    VB_FORMAT_COUNT
} vb_format;

typedef struct vb_format_info {
    const char* name;    /* "rgba8", ... */
    const char* vk_name; /* "VK_FORMAT_R8G8B8A8_SNORM", ... */
    uint32_t vk_format;  /* VkFormat value */
    uint32_t bytes;      /* per texel */
} vb_format_info;

const vb_format_info* vb_format_get(vb_format f);
/* Parses a packing name; returns VB_FORMAT_COUNT if unknown. */
vb_format vb_format_parse(const char* name);

/* Packs one texel: t = (x,y,z,w), |xyz| = 1 (or 0 for empty), w in {-1,0,+1}.
 * Picks the representable vector whose direction is closest to xyz (SPEC §5).
 * out receives vb_format_get(f)->bytes bytes, little-endian. */
void vb_pack_texel(vb_format f, const float t[4], uint8_t* out);
/* Decodes one packed texel to (x,y,z,w) floats (as a GPU's format conversion would). */
void vb_unpack_texel(vb_format f, const uint8_t* in, float t[4]);

/* IEEE half conversions (round to nearest even). */
uint16_t vb_half_from_float(float f);
float vb_half_to_float(uint16_t h);

/* ------------------------------------------------------------------ dense texture */

/* A packed dense 3D tangent texture over the index box [index_min, index_min + dims). */
typedef struct vb_texture {
    vb_format format;
    uint32_t dims[3];
    int32_t index_min[3];
    uint8_t* data; /* dims[0]*dims[1]*dims[2]*bytes, x fastest, then y, then z */
    size_t data_bytes;
    vb_affine index_to_world;
    double world_to_texture[16]; /* column-major 4x4 (SPEC §5) */
} vb_texture;

/* World->texture matrix M = S * T(-imin + 0.5) * (world->index), column-major.
 * Returns 0 if the transform is not invertible. */
int vb_world_to_texture(const vb_affine* index_to_world, const int32_t index_min[3], const uint32_t dims[3],
                        double m[16]);
/* src/io/io_texture.c: NULL when a stored world->texture matrix (column-major) is usable
 * (finite, affine: bottom row 0 0 0 1, invertible 3x3 part), else what is wrong with it;
 * readers refuse the others (VB_E_INPUT) rather than measure nothing. */
const char* vb_world_to_texture_problem(const double m[16]);
/* index->world as a column-major 4x4. */
void vb_affine_to_mat4(const vb_affine* m, double out[16]);

/* Packs the baked tangents of every brick into a dense texture covering
 * [index_min, index_max]; fails with VB_E_LIMIT past max_texels (0 = no limit). */
vb_result vb_texture_pack(const vb_volume* vol, const float* tangents, vb_format f, const int32_t index_min[3],
                          const int32_t index_max[3], uint64_t max_texels, int threads, vb_texture** out,
                          vb_error* err);
void vb_texture_free(vb_texture* tex);
/* The dense texture written z-slab by z-slab, never whole in memory (issue 13): the plan
 * is vb_texture_pack's header without its bytes (data NULL, data_bytes set); a
 * vb_texture_slabs packs slices [z0, z1) of it into dst (z1 - z0 slices), the bytes
 * vb_texture_pack puts there, whatever the thread count. */
vb_result vb_texture_plan(const vb_volume* vol, vb_format f, const int32_t index_min[3], const int32_t index_max[3],
                          uint64_t max_texels, vb_texture* plan, vb_error* err);
typedef struct vb_texture_slabs vb_texture_slabs;
vb_result vb_texture_slabs_create(const vb_volume* vol, const float* tangents, const vb_texture* plan, int threads,
                                  vb_texture_slabs** out, vb_error* err);
void vb_texture_slabs_pack(vb_texture_slabs* slabs, uint32_t z0, uint32_t z1, uint8_t* dst);
void vb_texture_slabs_free(vb_texture_slabs* slabs);

/* ------------------------------------------------------------------ threads */

/* Number of online cores (>= 1). */
int vb_cpu_count(void);
/* Calls fn(ctx, i, thread) for i in [0, count) on `threads` threads (0 == all cores);
 * items are handed out in chunks in a fixed order; fn must not depend on which thread
 * runs an item for the result to be deterministic. */
void vb_parallel_for(size_t count, int threads, void (*fn)(void* ctx, size_t i, int thread), void* ctx);

/* ================================================================== io
 * One adapter per format.  Readers of untrusted bytes have a from-memory twin. */

/* Key/value text pairs stored as metadata (VDB metadata, KTX2 key/value data). */
typedef struct vb_kv {
    const char* key;
    const char* value;
} vb_kv;

/* ---- atomic outputs: a temporary file in the target folder, then rename (SPEC §5) */
typedef struct vb_output vb_output;
/* Opens a temporary file next to path.  The temporary is registered so that
 * vb_output_cleanup_all (e.g. from a signal handler) can remove it. */
vb_result vb_output_open(const char* path, vb_output** out, vb_error* err);
/* VB_OK if path can be an output: it is not a folder's name, it does not exist or is a
 * regular file (a device, FIFO or folder is never replaced), and its folder exists and is
 * writable.  vb_output_open checks it; a job checks every output before any work. */
vb_result vb_output_check(const char* path, vb_error* err);
FILE* vb_output_file(vb_output* o);                  /* the open temporary (binary) */
const char* vb_output_temp_path(const vb_output* o); /* for libraries that write by path */
const char* vb_output_path(const vb_output* o);
/* Flushes, fsyncs, closes and renames over the target; frees o in every case. */
vb_result vb_output_commit(vb_output* o, vb_error* err);
/* Closes and removes the temporary; frees o (NULL accepted). */
void vb_output_abort(vb_output* o);
/* Removes every registered temporary (async-signal-safe: only unlink).  For a process that
 * is ending: afterwards a thread that opens or commits an output waits for the end. */
void vb_output_cleanup_all(void);
/* Call once at start-up, before any thread: caches the umask (outputs get 0666 & ~umask)
 * and installs the handler that removes the temporaries on SIGINT, SIGTERM, SIGHUP,
 * SIGQUIT, SIGALRM, SIGUSR1, SIGUSR2, SIGPIPE, SIGXFSZ and SIGXCPU, then dies of the
 * signal (signals already ignored stay ignored). */
void vb_output_init(void);
/* Writes a whole buffer atomically. */
vb_result vb_file_write_atomic(const char* path, const void* data, size_t size, vb_error* err);
/* Reads a whole file (caller frees *data with vb_free); fails past max_bytes (0 = 4 GiB). */
vb_result vb_file_read_all(const char* path, size_t max_bytes, uint8_t** data, size_t* size, vb_error* err);
/* Opens an input for reading after checking, without blocking, that it is a regular file
 * (a FIFO or device given as an input would block forever or never end: VB_E_IO). */
vb_result vb_file_open_regular(const char* path, FILE** out, vb_error* err);
/* VB_E_IO naming path unless it is a regular file (stat: follows symlinks, never opens). */
vb_result vb_file_check_regular(const char* path, vb_error* err);
/* VB_OK if file's real path (symlinks resolved) lies inside dir's real path, VB_E_INPUT
 * naming both if a symlink leads out; always VB_OK after vb_set_follow_symlinks(1). */
vb_result vb_path_confined(const char* file, const char* dir, vb_error* err);
void vb_set_follow_symlinks(int on);
/* Nesting limit of every JSON volbake reads (src/io/json_depth.c): VB_E_INPUT past it,
 * checked before a recursive parser sees the text. */
#define VB_JSON_MAX_DEPTH 64
vb_result vb_json_check_depth(const char* text, size_t len, const char* name, vb_error* err);
/* 1 if both paths name the same existing file (same device and inode). */
int vb_path_same_file(const char* a, const char* b);
/* 1 and the file's device and inode if path names an existing file (symlinks followed). */
int vb_path_identity(const char* path, uint64_t* dev, uint64_t* ino);
/* An absolute text for path that does not need the file to exist: the folder through
 * realpath (when it exists), the last name as given, "." and ".." resolved.  vb_free it;
 * NULL on out of memory. */
char* vb_path_canonical(const char* path);
/* The extension of path, lower-case, without the dot ("" if none); buf >= 16 bytes. */
const char* vb_path_ext(const char* path, char* buf, size_t buf_size);

/* ---- OpenVDB (src/io/io_vdb.cpp) */

typedef struct vb_vdb_info {
    char uv_source[32];      /* "uv" (Vec3SGrid) or "u+v" (two FloatGrids) */
    char zone_source[32];    /* "Int32Grid", "FloatGrid" or "none" */
    uint64_t tiles_expanded; /* texels that came from tiles */
} vb_vdb_info;

/* Reads a VEUV grid (SPEC §3.1) into a new volume.  info may be NULL. */
vb_result vb_vdb_read_veuv(const char* path, vb_volume** out, vb_vdb_info* info, vb_error* err);
/* The same from memory; name is used in messages. */
vb_result vb_vdb_read_veuv_memory(const void* data, size_t size, const char* name, vb_volume** out, vb_vdb_info* info,
                                  vb_error* err);
/* The reader of vb_vdb_read_veuv_memory started ahead (issue 13, src/io/io_vdb_isolate.c):
 * with a helper registered (vb_vdb_isolate), its process loads OpenVDB while the caller
 * reads its inputs.  NULL without a helper or when it cannot start (the read then starts
 * its own).  Pass it to vb_vdb_read_veuv_memory_with (same name) or to
 * vb_vdb_reader_cancel (NULL is fine): either ends it, no process left.  load_here: the
 * caller will use OpenVDB itself (a write), which the read then loads while it waits. */
typedef struct vb_vdb_reader vb_vdb_reader;
vb_vdb_reader* vb_vdb_reader_start(const char* name, int load_here);
vb_result vb_vdb_read_veuv_memory_with(vb_vdb_reader* reader, const void* data, size_t size, const char* name,
                                       vb_volume** out, vb_vdb_info* info, vb_error* err);
void vb_vdb_reader_cancel(vb_vdb_reader* reader);
/* Hands the grid's bytes to the reader now, so it parses them while the caller reads its
 * other inputs (the mesh); the read then only collects.  The same data and size must go
 * to the read (else it parses them itself); NULL reader: nothing. */
void vb_vdb_reader_send(vb_vdb_reader* reader, const void* data, size_t size);
/* Writes a VEUV grid: `uv` (Vec3SGrid, z = 0) and `zone` (Int32Grid) with the volume's
 * transform and the given file metadata.  Deterministic bytes (SPEC §4). */
vb_result vb_vdb_write_veuv(const char* path, const vb_volume* vol, const vb_kv* meta, size_t meta_count,
                            vb_error* err);

typedef struct vb_vdb_tangent_options {
    int bitangent; /* 1: also write `bitangent` = cross(n, t) * w where a normal exists */
    int consume;   /* 1: the tangents and the volume are dead after the call: the pages of the
                    * tangents and of the bricks (without bitangent) go back to the system as the
                    * leaves are built (peak memory); their values are then undefined and only
                    * vb_volume_free may follow */
    int threads;   /* the leaves are built on these (0 == all cores; the file does not depend on it) */
} vb_vdb_tangent_options;
/* Writes `tangent` (Vec3SGrid, covariant-normalize) and `handedness` (FloatGrid, +-1)
 * with only the baked texels (w != 0) active, the volume's transform and metadata. */
vb_result vb_vdb_write_tangents(const char* path, const vb_volume* vol, const float* tangents,
                                const vb_vdb_tangent_options* opt, const vb_kv* meta, size_t meta_count, vb_error* err);

/* src/io/io_vdb_mesh_band.cpp: the texels within `band` texels of the triangles (use[t] != 0,
 * NULL: all) on the grid index_to_world, each with a closest triangle, from
 * openvdb::tools::meshToVolume (unsigned distance, closest-polygon index grid); threads 0 ==
 * OpenVDB's default.  *out is vb_malloc'ed. */
vb_result vb_vdb_mesh_band(const vb_mesh* mesh, const uint8_t* use, const vb_affine* index_to_world, double band,
                           int threads, vb_band_texel** out, size_t* count, vb_error* err);

/* ---- meshes (src/io/io_gltf.cpp, src/io/io_obj.cpp) */

typedef struct vb_mesh_read_options {
    int want_texcoords; /* read TEXCOORD (texcoord_set per primitive); 2: only if every selected
                         * primitive has it (else mesh->texcoords is NULL, no error) */
    int want_tangents;  /* read TANGENT (error if a selected primitive lacks it) */
    int uv_set;         /* with uv_set_given: TEXCOORD_n for every primitive */
    int uv_set_given;   /* 0: each primitive uses the set its normal texture uses (default 0) */
    int all_primitives; /* 1: select every triangle primitive */
    int for_bake;       /* 1: non-triangle modes of selected primitives are input errors */
    /* Called with every file the reader reads (the mesh, its external buffers, an .mtl) and
     * its bytes, in reading order: dependency files and input hashes (NULL: none). */
    void (*on_file)(void* user, const char* path, const uint8_t* data, size_t size);
    void* on_file_user;
    /* Called (with on_file_user) with every file the mesh names but volbake never reads: a
     * glTF's images, its normal map among them.  No output may overwrite them (NULL: none). */
    void (*on_reference)(void* user, const char* path);
} vb_mesh_read_options;

typedef struct vb_mesh_info {
    uint32_t primitives;          /* triangle primitives read */
    uint32_t primitives_selected; /* with a normal map (or all, with all_primitives) */
    uint32_t primitives_skipped;  /* non-triangle primitives skipped */
    uint32_t external_files;      /* external buffers read */
    char external[8][256];        /* their paths (the first 8), for depfiles */
} vb_mesh_info;

/* Reads .gltf/.glb (tinygltf) or .obj (tinyobjloader) by extension.  info may be NULL. */
vb_result vb_mesh_read(const char* path, const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info,
                       vb_error* err);
vb_result vb_gltf_read(const char* path, const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info,
                       vb_error* err);
/* From memory (a .gltf whose buffers are data URIs, or a .glb); base_dir may be NULL
 * (then no external file is read). */
vb_result vb_gltf_read_memory(const void* data, size_t size, const char* name, const char* base_dir,
                              const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info, vb_error* err);
/* Writes an .obj (v, vt with v flipped to OBJ's bottom-left origin, vn, f v/vt/vn), floats
 * printed so that they read back bit-identical; deterministic bytes. */
vb_result vb_obj_write(const char* path, const vb_mesh* mesh, const char* generator, vb_error* err);
vb_result vb_obj_read(const char* path, const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info,
                      vb_error* err);
vb_result vb_obj_read_memory(const void* data, size_t size, const char* name, const vb_mesh_read_options* opt,
                             vb_mesh** out, vb_mesh_info* info, vb_error* err);

typedef struct vb_gltf_write_options {
    const char* normal_map_uri; /* if set: one material with this normalTexture (a PNG next to the .gltf) */
    const char* generator;      /* asset.generator */
} vb_gltf_write_options;
/* Writes a .gltf plus a .bin next to it (POSITION, NORMAL, TEXCOORD_0, TANGENT if present),
 * one primitive per vb_primitive, deterministic bytes. */
vb_result vb_gltf_write(const char* path, const vb_mesh* mesh, const vb_gltf_write_options* opt, vb_error* err);

/* ---- images (src/io/io_png.c) */
/* Writes an 8-bit RGB PNG (rows top to bottom), deterministic bytes. */
vb_result vb_png_write_rgb8(const char* path, uint32_t width, uint32_t height, const uint8_t* rgb, vb_error* err);

/* ---- any image (src/io/io_image.c; OpenImageIO behind the module volbake-oiio.so, loaded
 * only when a non-PNG image is touched: SPEC §7, issue 12) */
typedef struct vb_image {
    int width, height, channels; /* channels 1..4 (gray, gray+alpha, RGB, RGBA) */
    int bits;                    /* 8: uint8_t, 16: uint16_t, 32: float per channel */
    void* pixels;                /* rows top to bottom, channels interleaved; the file's codes */
    const char* reader;          /* "libpng" or "OpenImageIO" (static text) */
} vb_image;
/* Reads an image's pixels as stored (no colour conversion: normal maps are data).  PNG goes
 * through libpng; KTX2/Basis images are refused (VB_E_UNSUPPORTED); anything else through
 * OpenImageIO.  max_pixels: VB_E_LIMIT past it (0 = 2^28). */
vb_result vb_image_read(const char* path, uint64_t max_pixels, vb_image** out, vb_error* err);
void vb_image_free(vb_image* img);
/* Writes any format OpenImageIO writes, by extension (.tif, .tga, ...): lossless (no
 * lossy compression is asked for), linear (no sRGB/gamma tag), atomically (temporary +
 * rename).  bits: 8 or 16 (unsigned) or 32 (float); pixels as vb_image's. */
vb_result vb_image_write_oiio(const char* path, int width, int height, int channels, int bits, const void* pixels,
                              vb_error* err);

/* ---- KTX 2.0 (src/io/io_ktx2.c) */
/* Encodes a texture as a KTX2 file in memory (SPEC §5): *out_data is vb_malloc'ed.
 * kv: extra keys (sorted with KTXorientation/KTXwriter by the writer).  zstd_level 0 = none. */
vb_result vb_ktx2_encode(const vb_texture* tex, const vb_kv* kv, size_t kv_count, int zstd_level, uint8_t** out_data,
                         size_t* out_size, vb_error* err);
vb_result vb_ktx2_write(const char* path, const vb_texture* tex, const vb_kv* kv, size_t kv_count, int zstd_level,
                        vb_error* err);
/* The same file from a plan (vb_texture_plan) packed slab by slab into the file, and through
 * zstd's streaming API (the same frame as ZSTD_compress of the whole level). */
vb_result vb_ktx2_write_slabs(const char* path, const vb_texture* plan, vb_texture_slabs* slabs, const vb_kv* kv,
                              size_t kv_count, int zstd_level, vb_error* err);
/* Decodes a KTX2 written by volbake (any of the four packings, zstd or not).
 * kv_out (may be NULL) receives "key=value" lines, vb_malloc'ed. */
vb_result vb_ktx2_decode(const void* data, size_t size, const char* name, vb_texture** out, char** kv_out,
                         vb_error* err);
vb_result vb_ktx2_read(const char* path, vb_texture** out, char** kv_out, vb_error* err);
/* One key's value from a KTX2 file's key/value data, without decoding the level (the
 * up-to-date check); *found = 0 when the key is absent. */
vb_result vb_ktx2_lookup_key(const void* data, size_t size, const char* name, const char* key, char* buf,
                             size_t buf_size, int* found, vb_error* err);

/* ---- any tangent texture (src/io/io_texture.c): .ktx2, .raw (+ .json) or .vdb by extension.
 * A .vdb is densified over the index box of its active `tangent` voxels as rgba32f
 * (xyz = tangent, w = handedness, empty = 0).  kv_out as for vb_ktx2_decode (may be NULL):
 * the KTX2 keys, the .vdb file metadata, or the .raw report's volbake.generator/options/
 * tangent; volbake.tangent=dpdu|gradu whenever the file tells (else from --tangent in
 * volbake.options).  An unknown extension is VB_E_USAGE. */
vb_result vb_texture_read(const char* path, vb_texture** out, char** kv_out, vb_error* err);
/* src/io/io_vdb_tangents.cpp: reads a volbake tangent .vdb (`tangent` Vec3SGrid and
 * `handedness` FloatGrid, one affine transform) as for vb_texture_read; VB_E_LIMIT past
 * max_texels (0 == 1<<28).  No active tangent: a 1x1x1 empty texture at index (0,0,0). */
vb_result vb_vdb_read_tangents(const char* path, uint64_t max_texels, vb_texture** out, char** kv_out, vb_error* err);

/* ---- raw + json (src/io/io_raw.c) */
/* Writes OUT.raw (the texels) and OUT.json (raw_size and raw_crc32 of OUT.raw, dims,
 * format, vk_format, bytes, index_min, world_to_texture, index_to_world, and report_json,
 * an object's text, under "report"); OUT.raw is renamed first, OUT.json last. */
vb_result vb_raw_write(const char* path, const vb_texture* tex, const char* report_json, vb_error* err);
/* The same pair from a plan (vb_texture_plan) packed slab by slab into OUT.raw. */
vb_result vb_raw_write_slabs(const char* path, const vb_texture* plan, vb_texture_slabs* slabs, const char* report_json,
                             vb_error* err);
/* Reads OUT.raw through OUT.json; a .raw whose size or CRC-32 is not the one OUT.json
 * records is VB_E_INPUT naming both files. */
vb_result vb_raw_read(const char* path, vb_texture** out, vb_error* err);
/* The report's generator, options, tangent and inputs (hash) in OUT.json as
 * "volbake.<field>=value\n" lines (vb_malloc'ed, possibly empty), after the pair check
 * of vb_raw_verify_pair (the up-to-date check: a mixed pair is not up to date). */
vb_result vb_raw_read_report(const char* raw_path, char** kv_out, vb_error* err);
/* The same keys without the pair check (for a caller that has just read the .raw with
 * vb_raw_read, which checks it). */
vb_result vb_raw_read_keys(const char* raw_path, char** kv_out, vb_error* err);
/* VB_OK when OUT.json records OUT.raw's size and CRC-32 ("raw_size", "raw_crc32") and they
 * match, or records none; else VB_E_INPUT naming both files (an interrupted write). */
vb_result vb_raw_verify_pair(const char* raw_path, vb_error* err);
/* The .json path for a .raw path (buf >= strlen(path) + 6). */
void vb_raw_json_path(const char* raw_path, char* buf, size_t buf_size);

/* ---- inspect: info and diff
 * Readers that describe a file without judging it (src/io/io_texture.c,
 * src/io/io_vdb_tangents.cpp), texel statistics and the two jobs (src/pipeline/info.c,
 * src/pipeline/diff.c). */

/* The value of key in "key=value\n" lines (kv_out of the readers), copied to buf
 * (truncated); returns 0 when the key is absent. */
int vb_kv_lookup(const char* lines, const char* key, char* buf, size_t buf_size);

/* One grid of a .vdb file, as OpenVDB describes it. */
typedef struct vb_vdb_grid_desc {
    char name[128];
    char type[64];          /* "FloatGrid", "Vec3SGrid", ... (the tree type for others) */
    char value_type[32];    /* "float", "vec3s", "int32", ... */
    char grid_class[32];    /* "unknown", "level set", "fog volume", "staggered" */
    char vector_type[48];   /* vector grids: "covariant normalize", ...; "" for others */
    uint64_t active_voxels; /* active voxels, tiles counted by their voxels */
    uint64_t leaf_count, active_tiles;
    int empty;                          /* no active value: index_min/max undefined */
    int32_t index_min[3], index_max[3]; /* the index box of the active values */
    char map_type[32];                  /* "AffineMap", "UniformScaleTranslateMap", ... */
    int linear;                         /* 1: the map is affine, index_to_world holds it */
    vb_affine index_to_world;
    double voxel_size[3];
    int64_t zones;  /* a `zone` Int32Grid/FloatGrid: distinct non-zero stored values; else -1 */
    char* metadata; /* the grid's own metadata, "key=value\n" lines (vb_malloc'ed) */
} vb_vdb_grid_desc;

typedef struct vb_vdb_desc {
    uint32_t file_version;                 /* OpenVDB file format version (e.g. 224) */
    uint32_t library_major, library_minor; /* of the library that wrote it */
    char uuid[40];
    size_t grid_count;
    vb_vdb_grid_desc* grids; /* in file order */
    char* metadata;          /* file metadata, "key=value\n" lines (vb_malloc'ed) */
} vb_vdb_desc;

/* Describes every grid of a .vdb file (src/io/io_vdb_tangents.cpp). */
vb_result vb_vdb_describe(const char* path, vb_vdb_desc** out, vb_error* err);
void vb_vdb_desc_free(vb_vdb_desc* desc);
/* All that `info` shows of a .vdb from one helper (OpenVDB is loaded once, issue
 * 13): its description (*desc), its VEUV grid when it has one (a "uv" grid, or "u" and
 * "v": *vol and *info, else NULL), its "tangent" grid when it has one (*tex, as
 * vb_vdb_read_tangents with max_texels, else NULL).  The first error of the three reads
 * in that order, with nothing returned. */
vb_result vb_vdb_read_whole(const char* path, uint64_t max_texels, vb_vdb_desc** desc, vb_volume** vol,
                            vb_vdb_info* info, vb_texture** tex, vb_error* err);

/* src/io/io_vdb_isolate.c: OpenVDB can corrupt memory on a corrupt file, so with a helper
 * registered every .vdb reader above (vb_vdb_read_veuv[_memory], vb_vdb_read_tangents,
 * vb_vdb_describe, vb_vdb_read_whole) parses in a helper process: helper_exe run with argv[1] ==
 * VB_VDB_HELPER_COMMAND, which must call vb_vdb_helper_main(argc - 1, argv + 1).  A crash
 * there is VB_E_INPUT "FILE: corrupt OpenVDB file (the reader crashed: signal N, ...)".
 * Call once before starting threads; NULL (the default) parses in this process. */
#define VB_VDB_HELPER_COMMAND "__vdb-read"
void vb_vdb_isolate(const char* helper_exe);
/* The helper's side: argv[0] == VB_VDB_HELPER_COMMAND; returns the exit status. */
int vb_vdb_helper_main(int argc, char** argv);
/* src/io/io_vdb_stamp.c, no OpenVDB: the file metadata string `key` of a .vdb that
 * volbake wrote and nobody changed since (its header UUID is the hash of its other bytes),
 * copied to buf (truncated); *found = 0 when absent.  VB_E_INPUT for any other file. */
vb_result vb_vdb_stamped_key(const char* path, const char* key, char* buf, size_t buf_size, int* found, vb_error* err);

/* Texel statistics of a tangent texture, decoded with vb_unpack_texel; a texel is
 * present when w != 0 (SPEC §5). */
typedef struct vb_texture_stats {
    uint64_t texels; /* dims product */
    uint64_t present;
    uint64_t positive, negative;            /* present texels with w > 0 / w < 0 */
    uint64_t nonfinite;                     /* texels with a NaN or infinite component */
    uint64_t zero_vector;                   /* present texels with xyz = 0 */
    double length_min, length_max;          /* |xyz| over present finite texels (0 when none); the
                               * quantized packings trade length for direction (SPEC §5) */
    int32_t present_min[3], present_max[3]; /* index box of present texels (present > 0) */
} vb_texture_stats;
void vb_texture_compute_stats(const vb_texture* tex, vb_texture_stats* out);

/* volbake info FILE (src/pipeline/info.c): any volbake input or output, by extension. */
typedef enum vb_info_kind {
    VB_INFO_VDB = 0, /* .vdb: VEUV input, tangent output or any other grids */
    VB_INFO_KTX2,
    VB_INFO_RAW,      /* .raw through its .json */
    VB_INFO_MESH,     /* .gltf, .glb, .obj */
    VB_INFO_IMAGE,    /* .png, .jpg, .tif, ...: an image as vb_image_read reads it (issue 12) */
    VB_INFO_FLIPBOOK, /* .png, .exr with a sidecar OUT.json: a volbake flipbook (issue 12) */
} vb_info_kind;

typedef struct vb_info_job {
    const char* path;
    uint64_t max_texels; /* densifying a tangent .vdb; 0 == 1<<28 */
    const char* generator;
} vb_info_job;

typedef struct vb_info_report {
    vb_info_kind kind;
    uint64_t file_bytes;
    /* textures: .ktx2, .raw and a .vdb with a `tangent` grid */
    int has_texture;
    vb_texture texture; /* data == NULL: the description only */
    vb_texture_stats stats;
    char tangent[8];             /* "dpdu", "gradu", "" when unknown */
    char w_code[32];             /* volbake.wCode ("sign", "side", "side+height"), "" when absent */
    char* keys;                  /* "key=value\n": KTX2 keys, .vdb file metadata, .raw report fields */
    struct vb_ktx2_header* ktx2; /* VB_INFO_KTX2: header and DFD (layout: src/io/io_internal.h) */
    char raw_json_path[1024];    /* VB_INFO_RAW */
    vb_vdb_desc* vdb;            /* VB_INFO_VDB */
    int has_veuv;                /* the .vdb is a VEUV grid (uv or u+v grids): read as bake would */
    vb_volume_stats veuv;
    vb_vdb_info veuv_info;
    uint64_t veuv_invalid; /* texels with NaN/Inf uv */
    /* VB_INFO_MESH */
    size_t vertices, triangles;
    size_t primitive_count;
    vb_primitive* primitives; /* vb_malloc'ed copy */
    vb_mesh_info mesh_info;
    uint32_t needs_tangents; /* primitives with a tangent-space normal map */
    int normals_computed;
    /* VB_INFO_IMAGE: the description (pixels NULL) and, for 3+ channels, the pixels read as
     * a tangent-space normal map (rgb * 2 - 1): mean length, how many have z < 0 */
    vb_image image;
    double normal_mean_length;
    uint64_t normal_negative_z;
} vb_info_report;

vb_result vb_info_run(const vb_info_job* job, vb_info_report* report, vb_error* err);
void vb_info_report_free(vb_info_report* report);
/* The report as one JSON object, schema "volbake.info/1" (vb_malloc'ed text). */
char* vb_info_report_json(const vb_info_report* report, const vb_info_job* job);

/* volbake diff A B (src/pipeline/diff.c): two tangent textures in any containers and
 * packings, compared texel by texel over index space (texel (x,y,z) is index
 * index_min + (x,y,z)).  Texels outside a texture's box are empty. */
typedef struct vb_diff_job {
    const char* path_a;
    const char* path_b;
    int has_max_angle; /* 1: fail when the largest angle exceeds max_angle_deg */
    double max_angle_deg;
    int has_mean_angle; /* 1: fail when the mean angle exceeds mean_angle_deg */
    double mean_angle_deg;
    int allow_missing; /* 1: texels present in only one texture are not differences */
    const char* generator;
} vb_diff_job;

#define VB_DIFF_WORST 8
typedef struct vb_diff_texel {
    int32_t index[3];
    double angle_deg;
    float a[4], b[4]; /* decoded (x,y,z,w) */
} vb_diff_texel;

typedef struct vb_diff_side {
    vb_format format;
    uint32_t dims[3];
    int32_t index_min[3];
    char tangent[8]; /* "dpdu", "gradu", "" when unknown */
    uint64_t present;
} vb_diff_side;

typedef struct vb_diff_report {
    vb_diff_side a, b;
    int dims_differ;       /* dims differ */
    int boxes_differ;      /* dims or index_min differ */
    int transforms_differ; /* index->world differs (beyond 1e-9 relative): warn, texels still compared by index */
    int tangents_differ;   /* both definitions known and different: warn */
    int32_t common_min[3]; /* the common index box; common_dims 0 when they do not overlap */
    uint32_t common_dims[3];
    uint64_t compared;  /* present in both */
    uint64_t identical; /* compared texels with equal decoded (x,y,z,w) */
    uint64_t only_a, only_b;
    uint64_t handedness_mismatch; /* compared texels whose w differ in sign */
    uint64_t nonfinite;           /* compared texels with a NaN/Inf component (angle 180) */
    double angle_mean, angle_p50, angle_p95, angle_p99, angle_max; /* degrees; NaN when compared == 0 */
    size_t worst_count; /* differing texels with the largest angles, largest first */
    vb_diff_texel worst[VB_DIFF_WORST];
    int identical_all;  /* the same present texels with equal decoded values */
    int pass;           /* the verdict: exit 0 if 1, exit 1 if 0 */
    char failures[512]; /* why not, "; "-separated ("" when pass) */
} vb_diff_report;

vb_result vb_diff_run(const vb_diff_job* job, vb_diff_report* report, vb_error* err);
/* The comparison alone, in memory (kv_a/kv_b: "key=value\n" lines or NULL). */
vb_result vb_diff_textures(const vb_texture* a, const char* kv_a, const vb_texture* b, const char* kv_b,
                           const vb_diff_job* job, vb_diff_report* report, vb_error* err);
/* The report as one JSON object, schema "volbake.diff/1" (vb_malloc'ed text). */
char* vb_diff_report_json(const vb_diff_report* report, const vb_diff_job* job);

/* ================================================================== pipeline
 * One job a file (src/pipeline/): options struct in, report struct out. */

/* Callbacks a job uses to talk to the user (all optional). */
typedef struct vb_job_hooks {
    void (*warn)(void* user, const char* msg);                        /* one line, no prefix */
    void (*progress)(void* user, const char* stage, double fraction); /* fraction in [0,1] */
    void* user;
} vb_job_hooks;

typedef struct vb_bake_job {
    const char* mesh_path; /* NULL: --no-mesh (every present texel is active) */
    const char* grid_path;
    const char* output_path; /* .ktx2, .vdb, .raw or a flipbook (.png, .exr, ...); NULL with dry_run */
    vb_format format;        /* default VB_FORMAT_RGBA8 (ignored by .vdb) */
    vb_bake_options bake;
    vb_active_options active;
    int zstd_level;           /* KTX2 supercompression level; 0 = none */
    int bitangent;            /* .vdb: also write `bitangent` */
    uint64_t max_texels;      /* dense containers; 0 == 1<<28 */
    uint64_t tiles;           /* flipbooks: COLS << 32 | ROWS (--tiles); 0 = near-square */
    int strict;               /* warnings are errors (VB_E_INPUT) */
    int dry_run;              /* read, validate and report; write nothing */
    int force;                /* bake even when the output is up to date */
    const char* depfile_path; /* NULL, or a Makefile-syntax dependency file written after the output
                              * (also when it was up to date): OUT: MESH BUFFERS... GRID */
    const char* options_text; /* the bake options of the command line, stored in outputs */
    const char* generator;    /* "volbake X.Y.Z" (fixed under --testrun) */
    vb_job_hooks hooks;
} vb_bake_job;

/* Fewer bits than this per texel step (angles then off by up to ~2^-bits rad, 0.22 deg at
 * 8 bits): a warning.  A 2048-texel torus with uv in [0,1) keeps 10.4 bits. */
#define VB_UV_MIN_BITS 8.0

typedef struct vb_bake_report {
    vb_volume_stats grid; /* present, active, bbox, zones */
    uint32_t dims[3];     /* output texture dims */
    vb_bake_stats bake;
    vb_active_stats active;
    uint64_t invalid; /* texels with NaN/Inf uv, treated as empty */
    uint32_t warnings;
    uint32_t primitives, primitives_selected;
    char output_path[1024];
    vb_format format;
    uint64_t output_bytes;
    double seconds_read, seconds_active_set, seconds_bake, seconds_write, seconds_total;
    double seconds_border_sides;  /* vb_border_sides and its |w| (issue 13): apart from seconds_bake, the kernel */
    vb_uv_precision uv_precision; /* warned about below VB_UV_MIN_BITS */
    uint64_t inputs_hash;         /* of the inputs' bytes and the byte-changing options (stored in the output) */
    int up_to_date;               /* the output held the same inputs hash: nothing was baked or written */
    uint32_t input_files;         /* files read: mesh, its external files, grid */
    int border_tangents;          /* 1: --border-tangents mesh ran (a mesh with TEXCOORD) */
    vb_border_tangents_stats border;
    vb_seam_fit_stats seam_fit; /* src/core/seam_fit.h */
    double seconds_seam_fit;
} vb_bake_report;

/* read -> active set -> tangents -> pack -> write (SPEC §4, §5).  Every output records
 * inputs_hash (KTX2 key / VDB metadata volbake.inputs, the .raw report's "inputs"); when
 * the output exists with the same hash and !force, nothing is baked (up_to_date). */
vb_result vb_bake_run(const vb_bake_job* job, vb_bake_report* report, vb_error* err);
/* The report as one JSON object (vb_malloc'ed text), fields of SPEC §6.  for_output 1
 * leaves out the timings and the output path: a report stored inside an output must not
 * change its bytes from run to run or with the output's name. */
char* vb_bake_report_json(const vb_bake_report* report, const vb_bake_job* job, int for_output);

/* ---- batches (src/pipeline/batch.c): many bakes in one process (issue 6) */

typedef enum vb_batch_status {
    VB_BATCH_NOT_RUN = 0, /* --fail-fast stopped before it */
    VB_BATCH_BAKED,
    VB_BATCH_UP_TO_DATE, /* the output already held the same inputs hash */
    VB_BATCH_DRY_RUN,
    VB_BATCH_FAILED,
} vb_batch_status;
const char* vb_batch_status_name(vb_batch_status s); /* "baked", "up_to_date", ... */

typedef struct vb_batch_item {
    vb_bake_job job;        /* in (job.bake.threads and the hooks are set by the batch) */
    const char* name;       /* in: the asset's name in messages */
    vb_batch_status status; /* out */
    vb_bake_report report;  /* out */
    vb_error error;         /* out: why it failed */
    int exit_code;          /* out: SPEC §6 code of this asset */
    const char* origin;     /* in, may be NULL: where the job comes from (MANIFEST:LINE) */
} vb_batch_item;

typedef struct vb_batch_options {
    int threads;   /* shared between jobs and kernels; 0 == all cores */
    int fail_fast; /* start no job after the first failure (default: keep going) */
    /* called under a lock, from the worker threads */
    void (*progress)(void* user, size_t done, size_t total, size_t failed, const char* last);
    void (*warn)(void* user, const char* name, const char* msg);
    void* user;
} vb_batch_options;

typedef struct vb_batch_summary {
    size_t baked, up_to_date, dry_run, failed, not_run;
    int exit_code;                  /* the worst (largest) exit code of a failed job; 0 if none failed */
    int concurrent, kernel_threads; /* jobs at once, threads each */
    double seconds;
} vb_batch_summary;

/* Before any job runs: VB_E_USAGE naming both jobs (origin, else name) when a file one job
 * writes (output, .raw's .json, depfile; none with dry_run) is one another job writes or
 * reads as MESH or GRID.  Existing files are compared by identity (device + inode), the
 * others by vb_path_canonical text.  A mesh's own files (glTF buffers, .mtl) are known only
 * once it is read: each bake checks its own (vb_bake_run), not against other jobs.  MANIFEST
 * (NULL: none, e.g. stdin) is read too: no job may write it. */
vb_result vb_batch_check_collisions(const vb_batch_item* items, size_t count, const char* manifest, vb_error* err);
/* One item's bake with these kernel threads and hooks: report, error, status, exit_code
 * (the single bake of the CLI runs through it too). */
vb_result vb_batch_run_one(vb_batch_item* item, int threads, const vb_job_hooks* hooks);
/* Runs every item's bake (deterministic outputs for any thread count). */
void vb_batch_run(vb_batch_item* items, size_t count, const vb_batch_options* opt, vb_batch_summary* summary);
/* The batch report, schema "volbake.batch/1" (vb_malloc'ed text): every job with its bake
 * report, then the summary; meshes_without_grid counts folder mode's skipped meshes. */
char* vb_batch_report_json(const vb_batch_item* items, size_t count, const vb_batch_summary* summary,
                           size_t meshes_without_grid, const char* generator);

typedef enum vb_synth_shape {
    VB_SHAPE_TORUS = 0,
    VB_SHAPE_SPHERE,
    VB_SHAPE_CYLINDER,
    VB_SHAPE_BLOB, /* mesh only: a bumpy cube-sphere in a 6-chart UV atlas, one chart mirrored
                           * and one turned (src/pipeline/synth_blob.c); its grid comes from encode */
    VB_SHAPE_COUNT
} vb_synth_shape;
#define VB_SHAPE_ANALYTIC_COUNT 3 /* torus, sphere, cylinder: analytic grids and vb_synth_exact */

typedef struct vb_synth_options {
    vb_synth_shape shape;
    int resolution;    /* texels across the longest side; 0 == 64 */
    int zones;         /* sectors along u; 0 == 2 (at least 2: u wraps).  Zone count: zones
                           * (sphere, cylinder), 2 * zones (torus: also cut at t = 0 and 0.5,
                           * v wraps); ids 1 + sector + zones * (torus t >= 0.5).  With mirror,
                           * ceil(zones/2) sectors cover s in [0, 0.5), the rest [0.5, 1) */
    int mirror;        /* uv mirrored on half the shape (w = -1 there) */
    double skew;       /* u = s + skew * t: a non-orthogonal uv map */
    double voxel_size; /* overrides resolution when > 0 */
    int rotate;        /* rotated, anisotropic grid transform */
    double band;       /* half-width of the texel band around the surface, in texels; 0 == 4 */
    int mesh_segments; /* segments along u of the mesh; 0 == 192 (blob: segments/8 a face edge) */
    int obj;           /* also write PREFIX.obj (positions, uvs, normals; exact round trip) */
    const char* generator;
} vb_synth_options;

typedef struct vb_synth_report {
    uint64_t texels;
    uint32_t zones;
    uint64_t vertices, triangles;
    double voxel_size;
} vb_synth_report;

/* The analytic asset in memory: mesh with exact TANGENT, VEUV volume (blob: *vol = NULL). */
vb_result vb_synth_build(const vb_synth_options* opt, vb_mesh** mesh, vb_volume** vol, vb_synth_report* report,
                         vb_error* err);
/* The blob's mesh (segments a face edge; 0 == 24), with exact TANGENT. */
vb_result vb_synth_blob_build(int segments, vb_mesh** out, vb_error* err);
/* Writes PREFIX.gltf (+ PREFIX.bin, PREFIX_normal.png), PREFIX.vdb (not for blob) and, with
 * opt->obj, PREFIX.obj. */
vb_result vb_synth_run(const vb_synth_options* opt, const char* prefix, vb_synth_report* report, vb_error* err);
const char* vb_synth_shape_name(vb_synth_shape s);
/* The report as one JSON object, schema "volbake.synth/1" (vb_malloc'ed text). */
char* vb_synth_report_json(const vb_synth_report* report, const vb_synth_options* opt, const char* prefix);
vb_synth_shape vb_synth_shape_parse(const char* name);
/* Exact analytic tangent (normalized dP/du, w) and normal at the point of the shape's
 * parametrization closest to world position p (in the shape's own frame); returns the zone. */
int32_t vb_synth_exact(const vb_synth_options* opt, const double p[3], double tangent[4], double normal[3]);

/* ---- eval (src/pipeline/eval.c): the baked texture sampled on the surface (SPEC §6) */

typedef enum vb_eval_ref {
    VB_EVAL_REF_TANGENTS = 0, /* the mesh's TANGENT interpolated at p (default) */
    VB_EVAL_REF_UV,           /* each triangle's exact tangent from the mesh's TEXCOORD */
} vb_eval_ref;

typedef struct vb_eval_options {
    vb_eval_ref ref;        /* default VB_EVAL_REF_TANGENTS */
    vb_tangent_def tangent; /* the definition the texture was baked with (for VB_EVAL_REF_UV); default dpdu */
    vb_uv_origin uv_origin; /* the bake's uv origin (VB_EVAL_REF_UV handedness); default top-left */
    uint64_t samples;       /* area-uniform surface points; 0 == 100000 */
    int sample_vertices;    /* 1: one sample at every vertex instead (eval --samples vertices) */
    uint64_t seed;          /* of the sample positions; 0 == a fixed default */
    int all_primitives;     /* 1: every triangle, not only VB_PRIM_SELECTED ones; default 0 */
    int threads;            /* 0 == all cores (the result does not depend on it) */
    uint8_t* heatmap_rgb;   /* NULL, or heatmap_size^2 RGB bytes: the error over the uv layout */
    uint32_t heatmap_size;  /* 0 == 512 */
    double heatmap_max_deg; /* the top of the colour ramp; 0 == 2 */
    int heights;            /* 1: |w| holds the side and the height (volbake.wCode side+height), the
                               coherent fetch's plane test is on; 0: sign or side (vb_eval_run sets
                               it from the texture's key, README "Near chart borders") */
} vb_eval_options;

/* The figures of one class of samples.  Angles are between the evaluated and the
 * reference tangent, both made orthogonal to the shading normal, in degrees; the
 * statistics cover the `measured` samples (percentiles: nearest rank, exact). */
typedef struct vb_eval_stats {
    uint64_t samples;       /* samples of this class inside the texture */
    uint64_t measured;      /* of those, with a defined tangent and reference */
    uint64_t nan;           /* evaluated tangent NaN or undefined (zero, or along the normal) */
    uint64_t ref_undefined; /* reference undefined (zero TANGENT, degenerate uv triangle) */
    double mean_deg, p50_deg, p95_deg, p99_deg, max_deg; /* NaN when measured == 0 */
    double handedness_agreement; /* fraction of measured with sign(w) == reference's; NaN when 0 */
} vb_eval_stats;

typedef struct vb_eval_figures {
    vb_eval_stats all;
    vb_eval_stats interior;  /* neither the point's voxel nor a face neighbour is a gap voxel */
    vb_eval_stats near_seam; /* the others (SPEC §6: within one voxel of a gap voxel) */
} vb_eval_figures;

typedef struct vb_eval_report {
    uint64_t samples; /* area_samples + vertex_samples */
    uint64_t area_samples, vertex_samples;
    uint64_t outside;               /* outside the texture, or all 8 texels empty: in no figure */
    uint64_t triangles_off_texture; /* sampled primitives' triangles wholly outside the texture's box */
    vb_eval_figures gpu;            /* one trilinear fetch over the 8 texels, as a shader samples */
    vb_eval_figures zone_aware;     /* only the texels of the point's zone, weights renormalized */
    vb_eval_figures baseline;       /* the mesh's own per-vertex TANGENT, interpolated (has_baseline) */
    vb_eval_figures coherent;       /* the README's seam-aware fetch (eval.c: coherent_fetch) */
    int has_baseline;               /* VB_EVAL_REF_UV and the mesh has TANGENT */
    int heights;                    /* the coherent fetch decoded heights (vb_eval_options.heights) */
    uint64_t triangles;             /* triangles sampled (selected, non-degenerate) */
    double area;                    /* their total area inside the texture's box (what is sampled) */
    double area_outside;            /* their area outside the texture's box: not sampled, warned about */
    /* filled by vb_eval_run only: */
    vb_format format;
    uint32_t dims[3];
    vb_tangent_def tangent; /* the definition used for VB_EVAL_REF_UV */
    int tangent_source;     /* 0 default (dpdu), 1 the texture's volbake.tangent, 2 the job's */
    char w_code[32];        /* the texture's volbake.wCode, "" when absent (then heights off) */
    uint32_t primitives, primitives_selected;
    uint32_t warnings;
    double seconds_read, seconds_eval, seconds_total;
} vb_eval_report;

/* Evaluates tex, baked from grid for mesh, on mesh's surface (SPEC §6 `eval`):
 * deterministic samples (the same for any thread count), reference per opt->ref.
 * grid gives the zones (zone-aware variant, near_seam); mesh needs tangents for
 * VB_EVAL_REF_TANGENTS and texcoords for VB_EVAL_REF_UV or a heatmap; opt may be NULL. */
vb_result vb_eval_memory(const vb_mesh* mesh, const vb_volume* grid, const vb_texture* tex, const vb_eval_options* opt,
                         vb_eval_report* report, vb_error* err);

typedef struct vb_eval_job {
    const char* mesh_path;
    const char* grid_path;     /* the VEUV grid the texture was baked from */
    const char* tangents_path; /* .ktx2, .raw or .vdb (vb_texture_read) */
    vb_eval_options eval;      /* heatmap_rgb is ignored (see heatmap_path) */
    int tangent_given;         /* 1: eval.tangent overrides the texture's volbake.tangent; default 0 */
    int uv_origin_given;       /* 1: eval.uv_origin overrides the texture's volbake.options; default 0 */
    const char* heatmap_path;  /* NULL, or a PNG of the error over the uv layout (never an input) */
    vb_job_hooks hooks;
} vb_eval_job;

/* read mesh, grid, texture -> vb_eval_memory -> heatmap PNG. */
vb_result vb_eval_run(const vb_eval_job* job, vb_eval_report* report, vb_error* err);
/* eval's thresholds and how the report met them (SPEC §6: exit 1 past one). */
typedef struct vb_eval_verdict {
    double max_mean, max_p99; /* degrees; NaN: not given */
    int fail_mean, fail_p99;  /* the gpu figure over all samples exceeds it (or is undefined) */
} vb_eval_verdict;
/* The report as one JSON object, schema "volbake.eval/2" (vb_malloc'ed text): the top
 * level is the coherent fetch, the plain one is under "trilinear". */
char* vb_eval_report_json(const vb_eval_report* report, const vb_eval_job* job, const char* generator,
                          const vb_eval_verdict* verdict);

/* ---- encode (src/pipeline/encode.c): a VEUV grid from a mesh's own uvs (issue 4) */

typedef struct vb_encode_job {
    const char* mesh_path;   /* .gltf, .glb, .obj (every triangle primitive) */
    const vb_mesh* mesh;     /* non-NULL: encode this mesh (with texcoords) instead of reading mesh_path,
                               * which then only names it in messages (bench) */
    const char* output_path; /* .vdb (NULL with dry_run) */
    int resolution;          /* texels across the longest side of the mesh's box; 0 == 128 */
    double voxel_size;       /* > 0: overrides resolution */
    double band;             /* texels kept within band texels of the surface; 0 == 3 */
    int uv_set;              /* with uv_set_given: TEXCOORD_n; else the set each normal texture uses */
    int uv_set_given;
    vb_uv_rule rule;     /* default VB_UV_RULE_CLOSEST */
    int resolution_auto; /* pick the resolution from a ladder by the near-border share (issue 14) */
    double uv_weld;      /* with uv_weld_given: uv weld tolerance in texels of a 2048^2 texture (0 exact) */
    int uv_weld_given;   /* else the default, 0.5 */
    int threads;         /* 0 == all cores (the grid does not depend on it) */
    int strict;          /* warnings are errors (VB_E_INPUT) */
    int dry_run;         /* everything but the write */
    const char* generator;
    vb_job_hooks hooks;
} vb_encode_job;

typedef struct vb_encode_chart {
    uint32_t triangles;
    int mirrored;  /* w = -1 on this chart */
    int self_seam; /* meets itself across a seam (cut into more than one zone) */
    vb_fidelity fidelity;
    vb_chart_zones zones; /* its zones and why */
} vb_encode_chart;

typedef struct vb_encode_report {
    uint64_t vertices, triangles, triangles_skipped; /* skipped: zero area in space or uv */
    uint64_t triangles_coincident;                   /* left out: the same corner positions as an earlier triangle */
    uint32_t primitives;
    uint64_t mesh_hash; /* of the triangles' corner positions and uvs (stored in the grid) */
    uint32_t charts, charts_mirrored, charts_split;
    vb_encode_chart* chart_info; /* charts entries (vb_encode_report_free) */
    double voxel_size, band;
    uint32_t dims[3];
    int32_t index_min[3];
    uint64_t texels;
    uint32_t zones;
    uint64_t reassigned;       /* texels whose closest triangle was a neighbour's candidate */
    uint64_t surface_voxels;   /* voxels a triangle touches */
    uint64_t gap_voxels;       /* of those, with a corner texel missing (0 unless the band is too thin) */
    uint64_t seam_voxels;      /* of those, with corners of more than one zone */
    double near_border_share;  /* (seam + gap) / surface voxels: the surface within a texel of a zone border */
    uint32_t charts_too_small; /* charts fewer than 2 texels across at this grid */
    double uv_weld_texels;     /* the weld tolerance used, texels of 2048^2 */
    uint64_t uv_welded;        /* vertices whose uv the weld moved */
    int resolution;            /* the resolution used (0: from voxel_size) */
    uint32_t auto_count;       /* --resolution auto: the rungs tried */
    struct {
        int resolution;
        double near_border_share;
        uint64_t texels;
    } auto_tried[8];
    int auto_memory_stop; /* auto stopped before a rung over the memory cap */
    vb_uv_rule rule, alt_rule;
    vb_fidelity fidelity;     /* of the grid written (rule) */
    vb_fidelity fidelity_alt; /* the same texels by the other rule */
    uint32_t warnings;
    char output_path[1024];
    uint64_t output_bytes;
    double seconds_read, seconds_charts, seconds_band, seconds_texels, seconds_fidelity, seconds_write, seconds_total;
} vb_encode_report;

vb_result vb_encode_run(const vb_encode_job* job, vb_encode_report* report, vb_error* err);
void vb_encode_report_free(vb_encode_report* report);
/* Why a chart has the zones it has, one line (the text and JSON reports). */
void vb_encode_split_reason(const vb_chart_zones* zones, char* buf, size_t size);
/* The report as one JSON object, schema "volbake.encode/1" (vb_malloc'ed text). */
char* vb_encode_report_json(const vb_encode_report* report, const vb_encode_job* job);

/* ---- bench (src/pipeline/bench.c; baselines in src/io/io_vdb_bench.cpp) */
typedef struct vb_bench_options {
    int quick;   /* small sizes, for make test: checks the files, not the timings */
    int repeats; /* timing repeats (median); 0 == 5 (quick: 3) */
    int threads; /* 0 == all cores */
    const char* generator;
    const char* self_exe; /* the volbake binary: table 6 runs it as separate processes (NULL: skipped) */
    const char* work_dir; /* scratch folder for table 6's assets (NULL: skipped) */
    const char* asset;    /* table 8's real asset (a mesh, encoded at 256; NULL or missing: skipped) */
    unsigned tables;      /* bit t-1: run table t (1..8); 0 == all */
    vb_job_hooks hooks;
} vb_bench_options;

typedef struct vb_bench_report {
    char* markdown;  /* the tables with SPEC §7 targets marked PASS/MISS (vb_malloc'ed) */
    char* csv;       /* one row per measurement: table,case,metric,value */
    char* plot_data; /* gnuplot data: time against error, one block per asset */
    uint32_t targets_pass, targets_miss;
} vb_bench_report;

vb_result vb_bench_run(const vb_bench_options* opt, vb_bench_report* report, vb_error* err);
void vb_bench_report_free(vb_bench_report* report);

/* ------------------------------------------------------------------ hashing */

/* 64-bit FNV-1a style content hash used for derived ids (not cryptographic). */
uint64_t vb_hash64(const void* data, size_t size, uint64_t seed);

#ifdef __cplusplus
}
#endif
#endif /* VB_H */
