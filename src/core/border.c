/* This file is part of volbake; see vb.h for version/license details */
/* The seam side of every baked texel (issue 14): how far, in texels, the texel's surface
 * point lies inside its own chart, measured across the chart border.  The bake writes it
 * into the magnitude of w (SPEC §5 packing, README "Near chart borders"), and the seam-aware
 * fetch of shaders/volbake_tangent.glsl uses it to decide which chart a fragment is on.
 *
 * Why a distance: within a voxel that a chart border crosses, the fragment's chart is the
 * side of the border it lies on.  Give each corner texel k of chart A the signed distance
 * s_k of its position to the border (positive: A's side); the trilinear blend of the s_k,
 * taken with +s for the corners of a candidate chart and -s for the others, is the signed
 * distance of the fragment to that border, exactly so where the border is straight and
 * the surface flat (trilinear interpolation reproduces affine functions).  Its sign picks
 * the chart.  Zones alone (which chart a texel belongs to) place the border only to the
 * nearest texel, which is where the plain and the largest-weight fetches fail (measured:
 * DamagedHelmet at 256, a zone-labelled largest-weight choice 3.89 deg mean, the true chart
 * 1.34 deg).
 *
 * The distance: with d_own the distance from the texel to the nearest triangle of its own
 * zone and d_other to the nearest triangle of another zone, s = sqrt(d_other^2 - d_own^2)
 * (clamped at 0).  Where two charts meet on a flat surface along a straight seam, a texel
 * at height h over it and lateral distance x from the seam has d_own = h and
 * d_other = sqrt(h^2 + x^2): s = x, independent of h.  It is 0 on the two charts' Voronoi
 * border in general.
 * A triangle's zone is the zone of the texels whose closest triangle it is (the rule
 * encode assigned zones with), by majority in texel order (deterministic for any thread
 * count); a triangle no texel is closest to takes the zone of a neighbour (fill_unvoted).  Distances are in
 * index space, among the triangles within 2 texels of the texel's brick (as the shading
 * normals, src/core/active_set.c), and clamped to VB_SIDE_MAX texels.
 */
#include "border.h"
#include "closest.h"
#include "vb_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct side_ctx {
    vb_volume* vol;
    const vb_mesh* mesh;
    const double* ix;  /* index-space vertex positions, 3 a vertex */
    const double* box; /* per triangle: its index-space box, lo[3] then hi[3] */
    vb_tri_bins* bins;
    uint32_t* closest; /* per texel: closest triangle + 1 (0: none) */
    const int32_t* tri_zone;
    const float* tangents; /* the bake's (vb_brick_tangent): which zones are one chart */
    float* side;
    float* height;     /* NULL, or per texel slot: signed height over its own sheet */
    const double* nrm; /* per triangle: its unit normal in index space, shading side */
    int plain;         /* pass 2's reference: every triangle of the bin for every texel */
} side_ctx;

#define COMPAT_MAX 8
/* the coherent fetch's grouping (shaders/volbake_tangent.glsl): within 30 degrees */
#define COMPAT_COS 0.8660254037844386

/* A brick's texels and those within 2 of it (the reach of compat_zones): zone and tangent
 * of each, gathered once a brick (27 brick lookups) instead of a lookup per neighbour of
 * every texel (issue 13: 125 lookups a texel cost more than the rest of the side). */
#define NB_DIM (VB_BRICK_DIM + 4)
#define NB_AT(x, y, z) (((z) + 2) * NB_DIM * NB_DIM + ((y) + 2) * NB_DIM + ((x) + 2))
#define NB_TEXELS (NB_DIM * NB_DIM * NB_DIM)
#define NB_SILENT 0xFF
typedef struct neighbourhood {
    int32_t zone[NB_TEXELS];         /* 0: absent (no brick, past int32, empty) */
    const float* tangent[NB_TEXELS]; /* the bake's 4 floats, where zone != 0 */
    /* What compat_zones asks of each neighbour, once a brick instead of once for each texel
     * whose reach holds it (issue 13: 125 a texel).  The zones that speak (have a tangent
     * somewhere in the neighbourhood), the first 64 (nz; -1: more, compat_zones then takes
     * compat_reference); per neighbour its zone's index (NB_SILENT: no tangent, says
     * nothing), its tangent's length (the same expression, so the same double) and sign. */
    int nz;
    int32_t zl[64];
    uint8_t id[NB_TEXELS];
    double len[NB_TEXELS];
    uint8_t neg[NB_TEXELS];
    /* the zones (bits of zl) that speak within reach in x of each texel of each x row (z, y of
     * the neighbourhood, x of the brick), within reach in x and y of each texel of each slab
     * (z of the neighbourhood, y and x of the brick), and within reach of each brick texel */
    uint64_t row[NB_DIM * NB_DIM * VB_BRICK_DIM];
    uint64_t slab[NB_DIM * VB_BRICK_DIM * VB_BRICK_DIM];
    uint64_t reach[VB_BRICK_TEXELS];
} neighbourhood;

/* Texel s's tangent (vb_brick_tangent), (0,0,0,0) where it is not active. */
static inline const float* tangent_or_none(const float* tangents, const vb_brick* b, int s)
{
    static const float none[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    const float* t = vb_brick_tangent(tangents, b, s);
    return t ? t : none;
}

static inline double tangent_length(const float* t)
{
    return sqrt((double)t[0] * t[0] + (double)t[1] * t[1] + (double)t[2] * t[2]);
}

/* The zones within reach (2) of each texel: a 5^3 box filter of the zone bits, separable (x
 * rows, then y, then z). */
static void summarize_reach(neighbourhood* nh, const uint64_t bit[NB_TEXELS])
{
    enum { D = NB_DIM, B = VB_BRICK_DIM };
    for (int r = 0; r < D * D; ++r) /* rows of x: (z, y) */
        for (int x = 0; x < B; ++x) {
            uint64_t m = 0;
            for (int d = 0; d < 5; ++d)
                m |= bit[r * D + x + d];
            nh->row[r * B + x] = m;
        }
    for (int z = 0; z < D; ++z)
        for (int y = 0; y < B; ++y)
            for (int x = 0; x < B; ++x) {
                uint64_t m = 0;
                for (int d = 0; d < 5; ++d)
                    m |= nh->row[(z * D + y + d) * B + x];
                nh->slab[(z * B + y) * B + x] = m;
            }
    for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
        const int x = s & 7, y = (s >> 3) & 7, z = s >> 6;
        uint64_t m = 0;
        for (int d = 0; d < 5; ++d)
            m |= nh->slab[((z + d) * B + y) * B + x];
        nh->reach[s] = m;
    }
}

/* the speaking zones' list and indices, each neighbour's length and sign, the reach bits */
static void index_zones(neighbourhood* nh)
{
    uint64_t bit[NB_TEXELS]; /* each neighbour's zone bit, 0 where it is silent */
    nh->nz = 0;
    int last = 0;
    for (int k = 0; k < NB_TEXELS; ++k) {
        nh->id[k] = NB_SILENT;
        bit[k] = 0;
        if (!nh->zone[k] || nh->tangent[k][3] == 0.0f)
            continue;
        const int32_t z = nh->zone[k];
        if (!(last < nh->nz && nh->zl[last] == z)) {
            last = 0;
            while (last < nh->nz && nh->zl[last] != z)
                ++last;
            if (last == nh->nz) {
                if (nh->nz == 64) {
                    nh->nz = -1;
                    return;
                }
                nh->zl[nh->nz++] = z;
            }
        }
        nh->id[k] = (uint8_t)last;
        bit[k] = UINT64_C(1) << last;
        nh->len[k] = tangent_length(nh->tangent[k]);
        nh->neg[k] = nh->tangent[k][3] < 0.0f;
    }
    summarize_reach(nh, bit);
}

static void gather_neighbourhood(const side_ctx* ctx, const vb_brick* b, neighbourhood* nh)
{
    memset(nh->zone, 0, sizeof(nh->zone));
    for (int q = 0; q < 27; ++q) {
        const int ox = q % 3 - 1, oy = q / 3 % 3 - 1, oz = q / 9 - 1;
        int64_t o[3] = {(int64_t)b->origin[0] + VB_BRICK_DIM * ox, (int64_t)b->origin[1] + VB_BRICK_DIM * oy,
                        (int64_t)b->origin[2] + VB_BRICK_DIM * oz};
        if (o[0] < INT32_MIN || o[1] < INT32_MIN || o[2] < INT32_MIN || o[0] > INT32_MAX || o[1] > INT32_MAX ||
            o[2] > INT32_MAX)
            continue;
        size_t nbi = vb__volume_find_index(ctx->vol, (int32_t)o[0], (int32_t)o[1], (int32_t)o[2]);
        const vb_brick* nbk = nbi == SIZE_MAX ? NULL : vb_volume_brick((vb_volume*)ctx->vol, nbi);
        if (!nbk)
            continue;
        /* the part of [-2, 10)^3 (relative to b) that lies in this neighbour */
        int lo[3], hi[3];
        const int off[3] = {ox, oy, oz};
        for (int c = 0; c < 3; ++c) {
            lo[c] = off[c] < 0 ? -2 : (off[c] > 0 ? VB_BRICK_DIM : 0);
            hi[c] = off[c] < 0 ? 0 : (off[c] > 0 ? VB_BRICK_DIM + 2 : VB_BRICK_DIM);
        }
        for (int z = lo[2]; z < hi[2]; ++z)
            for (int y = lo[1]; y < hi[1]; ++y)
                for (int x = lo[0]; x < hi[0]; ++x) {
                    const int qs = VB_SLOT(x - VB_BRICK_DIM * ox, y - VB_BRICK_DIM * oy, z - VB_BRICK_DIM * oz);
                    nh->zone[NB_AT(x, y, z)] = nbk->zone[qs];
                    nh->tangent[NB_AT(x, y, z)] = tangent_or_none(ctx->tangents, nbk, qs);
                }
    }
    index_zones(nh);
}

/* The zones that the fetch groups with texel s of brick bi: its own, and those whose
 * texels within 2 (the triangles' reach) all have the same sign of w as it and a tangent
 * within 30 degrees of its own (texels without a tangent say nothing).  A cut between two
 * zones of one continuous tangent field (a torus cut open for its uv jump) is no border
 * for the fetch.  "All", not "any": a zone whose tangents turn past 30 degrees within reach
 * is a border for the fetch wherever it turns, and one of its texels that happens to be
 * close was enough to make its triangles this texel's own and the side 2 (issue 14,
 * measured: a chart 46 degrees off its neighbour at the fragment took DamagedHelmet's
 * fragments; 256: near-seam 1.78 -> 1.73 deg, spot 2.51 -> 2.39, the rotated mirrored synth
 * torus 1.59 -> 1.31).  In z, y, x order of first appearance (the first COMPAT_MAX zones). */
static int compat_reference(const float* t, int sx, int sy, int sz, const neighbourhood* nh, int32_t out[COMPAT_MAX])
{
    int n = 1;
    double tl = tangent_length(t);
    int32_t seen[125]; /* the other zones within reach, and whether each is still compatible */
    int ok[125], ns = 0;
    for (int dz = -2; dz <= 2; ++dz)
        for (int dy = -2; dy <= 2; ++dy)
            for (int dx = -2; dx <= 2; ++dx) {
                const int k = NB_AT(sx + dx, sy + dy, sz + dz);
                const int32_t zq = nh->zone[k];
                const float* u = nh->tangent[k];
                if (!zq || zq == out[0] || u[3] == 0.0f)
                    continue;
                double ul = tangent_length(u);
                double d = (double)t[0] * u[0] + (double)t[1] * u[1] + (double)t[2] * u[2];
                int same = (u[3] < 0.0f) == (t[3] < 0.0f) && d >= COMPAT_COS * tl * ul;
                int i = 0;
                while (i < ns && seen[i] != zq)
                    ++i;
                if (i == ns) {
                    seen[ns] = zq;
                    ok[ns++] = same;
                } else {
                    ok[i] &= same;
                }
            }
    for (int i = 0; i < ns && n < COMPAT_MAX; ++i)
        if (ok[i])
            out[n++] = seen[i];
    return n;
}

/* compat_reference with the brick's zone bits: only the zones still compatible (live) are
 * looked at, slabs and rows holding none of them skipped, and the scan ends when none is
 * left.  The same list: an incompatible zone is not in it, so where its texels are does not
 * matter, and the others keep their order of first appearance. */
static int compat_zones(const side_ctx* ctx, const vb_brick* b, int s, const neighbourhood* nh, int32_t out[COMPAT_MAX])
{
    const float* t = tangent_or_none(ctx->tangents, b, s);
    int n = 0;
    out[n++] = b->zone[s];
    if (t[3] == 0.0f)
        return n;
    const int sx = s & 7, sy = (s >> 3) & 7, sz = s >> 6;
    if (ctx->plain || nh->nz < 0)
        return compat_reference(t, sx, sy, sz, nh, out);
    /* s speaks (zone, tangent): its zone is in the list */
    uint64_t live = nh->reach[s] & ~(UINT64_C(1) << nh->id[NB_AT(sx, sy, sz)]);
    if (!live)
        return n;
    double tl = tangent_length(t);
    uint64_t seen = 0;
    uint8_t order[64];
    int ns = 0;
    for (int dz = -2; dz <= 2 && live; ++dz) {
        if (!(nh->slab[((sz + dz + 2) * VB_BRICK_DIM + sy) * VB_BRICK_DIM + sx] & live))
            continue;
        for (int dy = -2; dy <= 2 && live; ++dy) {
            if (!(nh->row[((sz + dz + 2) * NB_DIM + sy + dy + 2) * VB_BRICK_DIM + sx] & live))
                continue;
            for (int dx = -2; dx <= 2; ++dx) {
                const int k = NB_AT(sx + dx, sy + dy, sz + dz);
                const uint8_t j = nh->id[k];
                if (j == NB_SILENT || !(live >> j & 1))
                    continue;
                const float* u = nh->tangent[k];
                double d = (double)t[0] * u[0] + (double)t[1] * u[1] + (double)t[2] * u[2];
                if (!(nh->neg[k] == (t[3] < 0.0f) && d >= COMPAT_COS * tl * nh->len[k])) {
                    live &= ~(UINT64_C(1) << j);
                    continue;
                }
                if (!(seen >> j & 1)) {
                    seen |= UINT64_C(1) << j;
                    order[ns++] = j;
                }
            }
        }
    }
    for (int i = 0; i < ns && n < COMPAT_MAX; ++i)
        if (live >> order[i] & 1)
            out[n++] = nh->zl[order[i]];
    return n;
}

/* One axis's term of the squared distance from a texel to a triangle's box (a lower bound
 * of the distance to the triangle): the box test below is ((0 + dx^2) + dy^2) + dz^2, and
 * as rounding is monotonic, dz^2 alone and dy^2 + dz^2 never exceed it: a slab or a row of
 * texels whose best so far is no more than those is skipped as a whole, exactly as the
 * texels' own tests would skip it. */
static inline double axis_d2(double p, double lo, double hi) { return vb__gap2(p, p, lo, hi); }

/* the signed distance from p to the plane of triangle t, along its shading-side normal */
static double plane_height(const side_ctx* ctx, uint32_t t, const double p[3])
{
    const double* a = &ctx->ix[3 * (size_t)ctx->mesh->indices[3 * (size_t)t]];
    const double* nn = &ctx->nrm[3 * (size_t)t];
    return (p[0] - a[0]) * nn[0] + (p[1] - a[1]) * nn[1] + (p[2] - a[2]) * nn[2];
}

static void put_height(const side_ctx* ctx, size_t slot, uint32_t t, const double p[3])
{
    if (!ctx->height)
        return;
    double h = plane_height(ctx, t, p);
    ctx->height[slot] = (float)fmax(-VB_HEIGHT_MAX, fmin(VB_HEIGHT_MAX, h));
}

/* The texels a brick's search visits: one byte of x bits a row (y + 8 z), its zoned active
 * texels. */
static void search_rows(const vb_brick* b, uint8_t rows[VB_BRICK_DIM * VB_BRICK_DIM])
{
    for (int r = 0; r < VB_BRICK_DIM * VB_BRICK_DIM; ++r) {
        unsigned m = 0;
        for (int x = 0; x < VB_BRICK_DIM; ++x) {
            const int s = r * VB_BRICK_DIM + x;
            m |= (unsigned)(b->zone[s] && VB_ACTIVE_GET(b, s)) << x;
        }
        rows[r] = (uint8_t)m;
    }
}

/* A brick's texel coordinates along each axis, as doubles (origin + i, as each texel's pt). */
static void brick_coords(const vb_brick* b, double pc[3][VB_BRICK_DIM])
{
    for (int c = 0; c < 3; ++c)
        for (int i = 0; i < VB_BRICK_DIM; ++i)
            pc[c][i] = b->origin[c] + i;
}

/* The largest of a slab's row bounds (-1: nothing to search). */
static double slab_max(const double* rowmax)
{
    double m = -1.0;
    for (int y = 0; y < VB_BRICK_DIM; ++y)
        m = rowmax[y] > m ? rowmax[y] : m;
    return m;
}

/* Row r's bound is now m; returns whether that changed it. */
static int set_row_bound(double* rowmax, int r, double m)
{
    const int changed = m != rowmax[r];
    rowmax[r] = m;
    return changed;
}

/* After slab z's rows: its bound again where one of them changed; returns changed. */
static int slab_done(const double* rowmax, double zmax[VB_BRICK_DIM], int z, int changed)
{
    if (changed)
        zmax[z] = slab_max(&rowmax[VB_BRICK_DIM * z]);
    return changed;
}

/* pass 1: every active texel's closest triangle (ties: the first in mesh order).  The brick's
 * triangles are visited nearest first (vb__near_sort) and a texel keeps the closer, or as close
 * and earlier in the bin: the same triangle as a search in mesh order that keeps the first of
 * equals (issue 13: the best tightens early, so fewer exact tests, and the visit ends at the
 * first triangle whose brick bound is past every texel's best).  The triangle loop is outside
 * so that whole rows and slabs whose texels cannot take the triangle are skipped at once, with
 * the bounds of axis_d2 (a bound equal to the best still visits: a tie may be earlier). */
static void closest_brick(void* p, size_t bi, int thread)
{
    (void)thread;
    side_ctx* ctx = (side_ctx*)p;
    vb_brick* b = vb_volume_brick(ctx->vol, bi);
    uint32_t* out = &ctx->closest[VB_BRICK_TEXELS * bi];
    memset(out, 0, VB_BRICK_TEXELS * sizeof(uint32_t));
    uint8_t rows[VB_BRICK_DIM * VB_BRICK_DIM];
    double best[VB_BRICK_TEXELS], rowmax[VB_BRICK_DIM * VB_BRICK_DIM], zmax[VB_BRICK_DIM];
    uint32_t at[VB_BRICK_TEXELS]; /* the best's place in the bin */
    search_rows(b, rows);
    double pc[3][VB_BRICK_DIM]; /* the texels' coordinates (as the per-texel pt of a search) */
    brick_coords(b, pc);
    for (int s = 0; s < VB_BRICK_TEXELS; ++s)
        best[s] = INFINITY, at[s] = 0; /* no tie with "no triangle": an infinite d2 stays refused */
    for (int r = 0; r < VB_BRICK_DIM * VB_BRICK_DIM; ++r)
        rowmax[r] = rows[r] ? INFINITY : -1.0;
    for (int z = 0; z < VB_BRICK_DIM; ++z)
        zmax[z] = slab_max(&rowmax[VB_BRICK_DIM * z]);
    const uint32_t n = ctx->bins->count[bi];
    if (!n)
        return;
    vb_near_item stack[256], *order = n <= 256 ? stack : (vb_near_item*)vb_malloc(n * sizeof(vb_near_item));
    const uint32_t* bin = ctx->bins->tri[bi];
    for (uint32_t i = 0; order && i < n; ++i) {
        const double* bx = &ctx->box[6 * (size_t)bin[i]];
        double key = 0.0; /* ((0 + gx) + gy) + gz: no more than any texel's d2b */
        for (int c = 0; c < 3; ++c)
            key += vb__gap2(pc[c][0], pc[c][VB_BRICK_DIM - 1], bx[c], bx[3 + c]);
        order[i].key = key, order[i].pos = i;
    }
    if (order)
        vb__near_sort(order, n);
    double top = slab_max(zmax); /* the largest best of the brick (-1: no texel) */
    for (uint32_t i = 0; i < n; ++i) {
        if (order && !(order[i].key <= top))
            break; /* this and every later triangle are past every texel's best */
        const uint32_t pos = order ? order[i].pos : i, t = bin[pos];
        const double* bx = &ctx->box[6 * (size_t)t];
        const uint32_t* idx = &ctx->mesh->indices[3 * (size_t)t];
        const double *va = &ctx->ix[3 * (size_t)idx[0]], *vb = &ctx->ix[3 * (size_t)idx[1]],
                     *vc = &ctx->ix[3 * (size_t)idx[2]];
        /* the distance to the triangle's plane bounds the distance to it: the exact test's
         * closest point lies on the plane but for rounding (below 2^-48 (M + 1), M the largest
         * coordinate), so a texel whose plane distance, less 1e-12 (M + 1), is past its best
         * cannot take the triangle nor tie */
        double slack = -1.0; /* set at the first texel that needs it */
        int zchanged = 0;
        for (int z = 0; z < VB_BRICK_DIM; ++z) {
            const double dz2 = axis_d2(pc[2][z], bx[2], bx[5]);
            if (!(dz2 <= zmax[z]))
                continue;
            int changed = 0;
            for (int y = 0; y < VB_BRICK_DIM; ++y) {
                const int r = y + VB_BRICK_DIM * z;
                const double dy2 = axis_d2(pc[1][y], bx[1], bx[4]);
                if (!rows[r] || !(dy2 + dz2 <= rowmax[r]))
                    continue;
                double m = -1.0;
                for (unsigned row = rows[r]; row; row &= row - 1) {
                    const int x = __builtin_ctz(row), s = r * VB_BRICK_DIM + x;
                    double d2b = 0.0; /* box_dist2: ((0 + dx^2) + dy^2) + dz^2 */
                    d2b += axis_d2(pc[0][x], bx[0], bx[3]);
                    d2b += dy2;
                    d2b += dz2;
                    if (d2b <= best[s]) { /* else it cannot be closer nor as close */
                        const double pt[3] = {pc[0][x], pc[1][y], pc[2][z]};
                        if (slack < 0.0) {
                            double big = 0.0;
                            for (int c = 0; c < 6; ++c)
                                big = fmax(big, fabs(bx[c]));
                            for (int c = 0; c < 3; ++c)
                                big = fmax(big, fmax(fabs(pc[c][0]), fabs(pc[c][VB_BRICK_DIM - 1])));
                            slack = 1e-12 * (big + 1.0);
                        }
                        const double h = fabs(plane_height(ctx, t, pt)) - slack;
                        if (h > 0.0 && h * h * (1.0 - 1e-12) > best[s]) {
                            m = best[s] > m ? best[s] : m;
                            continue;
                        }
                        double d2 = vb__tri_dist2(pt, va, vb, vc);
                        if (d2 < best[s] || (d2 == best[s] && pos < at[s])) {
                            best[s] = d2;
                            at[s] = pos;
                            out[s] = t + 1;
                        }
                    }
                    m = best[s] > m ? best[s] : m;
                }
                changed |= set_row_bound(rowmax, r, m);
            }
            zchanged |= slab_done(rowmax, zmax, z, changed);
        }
        top = zchanged ? slab_max(zmax) : top;
    }
    if (order != stack)
        vb_free(order);
}

/* The zones of a brick's bin that a texel counts as its own (compat_zones), one bit each: the
 * first 64 distinct zones of the bin in bin order (zl); a triangle of a later zone is matched
 * against the texel's list instead. */
typedef struct zone_bits {
    int32_t zl[64];
    int nz;
    uint64_t mine[VB_BRICK_TEXELS];
} zone_bits;

static int zone_index(const zone_bits* zb, int32_t tz)
{
    for (int j = 0; j < zb->nz; ++j)
        if (zb->zl[j] == tz)
            return j;
    return -1;
}

static int is_mine(const zone_bits* zb, int j, int32_t tz, int s, int nc, const int32_t compat[COMPAT_MAX])
{
    if (j >= 0)
        return (int)(zb->mine[s] >> j & 1);
    int mine = 0;
    for (int c = 0; c < nc; ++c)
        mine |= compat[c] == tz;
    return mine;
}

/* triangle box bx widened by 1e-12 (M + 1) (M: the largest of its coordinates and bigb) into
 * wb; returns that margin */
static double widened_box(const double* bx, double bigb, double wb[6])
{
    double big = bigb;
    for (int c = 0; c < 6; ++c)
        big = fmax(big, fabs(bx[c]));
    const double margin = 1e-12 * (big + 1.0);
    for (int c = 0; c < 3; ++c)
        wb[c] = bx[c] - margin, wb[3 + c] = bx[3 + c] + margin;
    return margin;
}

/* Texel s's own (mine) or other distance as the loop in mesh order over the bin finds it that
 * tests a triangle when the gap to its box, ((0 + dx^2) + dy^2) + dz^2, is below the best so
 * far and keeps the first of equals (side_search's reference, and what it falls back to for a
 * texel whose nearest triangle is past its box by rounding: then the loop's own bound may have
 * skipped it, depending on the triangles before it).  *at: the place in the bin of the best
 * (UINT32_MAX: none). */
static double side_plain(const side_ctx* ctx, const uint32_t* bin, uint32_t n, const zone_bits* zb, int s,
                         const double pt[3], int nc, const int32_t compat[COMPAT_MAX], int mine, uint32_t* at)
{
    double best = INFINITY;
    *at = UINT32_MAX;
    for (uint32_t i = 0; i < n; ++i) {
        const uint32_t t = bin[i];
        const int32_t tz = ctx->tri_zone[t];
        if (!tz || is_mine(zb, zone_index(zb, tz), tz, s, nc, compat) != mine)
            continue;
        const double* bx = &ctx->box[6 * (size_t)t];
        double d2b = 0.0;
        d2b += axis_d2(pt[0], bx[0], bx[3]);
        d2b += axis_d2(pt[1], bx[1], bx[4]);
        d2b += axis_d2(pt[2], bx[2], bx[5]);
        if (!(d2b < best))
            continue;
        const uint32_t* idx = &ctx->mesh->indices[3 * (size_t)t];
        const double d2 =
            vb__tri_dist2(pt, &ctx->ix[3 * (size_t)idx[0]], &ctx->ix[3 * (size_t)idx[1]], &ctx->ix[3 * (size_t)idx[2]]);
        if (d2 < best)
            best = d2, *at = i;
    }
    return best;
}

/* Is the least distance d2 (to triangle t) what side_plain finds?  So it is where t's box
 * gap is no more than d2: side_plain tests t (its best is above d2 until t, which is the
 * first of the least in the bin) and keeps it. */
static int plain_agrees(const side_ctx* ctx, uint32_t t, const double pt[3], double d2)
{
    const double* bx = &ctx->box[6 * (size_t)t];
    double d2b = 0.0;
    d2b += axis_d2(pt[0], bx[0], bx[3]);
    d2b += axis_d2(pt[1], bx[1], bx[4]);
    d2b += axis_d2(pt[2], bx[2], bx[5]);
    return d2b <= d2;
}

/* The other distance past which the side is VB_SIDE_MAX whatever it is (s = sqrt(other - own)
 * clamped: other - own >= VB_SIDE_MAX^2), with a margin far above any rounding of own (so
 * also for side_plain's own, which may be a rounding above it: see plain_agrees). */
static inline double other_cap(double own) { return (own + (double)VB_SIDE_MAX * VB_SIDE_MAX) * (1.0 + 1e-9) + 1e-9; }

/* What a texel's search still looks for: its own distance, and its other one up to the cap. */
static inline double texel_bound(double own, double other)
{
    const double cap = other_cap(own), o = other < cap ? other : cap;
    return own > o ? own : o;
}

/* Pass 2's search: each active texel's own distance (the least squared distance to a triangle
 * of its own zones, and the first such triangle in the bin, own_t) and other distance (to a
 * triangle of another zone), as side_plain finds them (the loop pass 2 has always run: the
 * same bytes).  Issue 13: found as the exact least (the first of equals), in any order of
 * visit, which is side_plain's but where its box bound skipped a nearer triangle (rounding:
 * plain_agrees; side_plain then runs for that texel, 2 texels of DamagedHelmet at 256).  Each
 * texel starts from its closest triangle of pass 1 (one of its two distances is the least from
 * the start); then the bin is visited nearest first and a triangle, slab, row or texel whose
 * bound is past what it could change is skipped, and the visit ends at the first triangle past
 * every texel.  The other distance is looked for up to other_cap only.  The bounds are the gaps
 * to the triangle's box widened by 1e-12 (M + 1), M the largest coordinate: the closest point
 * vb__tri_dist2 computes is a convex combination of the corners but for rounding (a few ulps
 * of M), so within the widened box, and as rounding is monotonic a gap is no more than the
 * distance (the plane's distance, less as much, likewise).  A bound equal to the best still
 * visits: a tie may be earlier in the bin. */
static void side_search(const side_ctx* ctx, size_t bi, const uint8_t rows[VB_BRICK_DIM * VB_BRICK_DIM],
                        const double pc[3][VB_BRICK_DIM], const int nc[VB_BRICK_TEXELS],
                        const int32_t compat[VB_BRICK_TEXELS][COMPAT_MAX], double own[VB_BRICK_TEXELS],
                        double other[VB_BRICK_TEXELS], uint32_t own_t[VB_BRICK_TEXELS])
{
    const uint32_t n = ctx->bins->count[bi], *bin = ctx->bins->tri[bi];
    uint32_t at[VB_BRICK_TEXELS], ato[VB_BRICK_TEXELS]; /* the places in the bin of own's and other's */
    for (int s = 0; s < VB_BRICK_TEXELS; ++s)
        own[s] = other[s] = INFINITY, own_t[s] = at[s] = ato[s] = UINT32_MAX;
    zone_bits zb;
    zb.nz = 0;
    for (uint32_t i = 0; i < n && zb.nz < 64; ++i) {
        const int32_t tz = ctx->tri_zone[bin[i]];
        if (tz && zone_index(&zb, tz) < 0)
            zb.zl[zb.nz++] = tz;
    }
    for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
        zb.mine[s] = 0;
        for (int c = 0; c < nc[s]; ++c) {
            const int j = zone_index(&zb, compat[s][c]);
            zb.mine[s] |= j >= 0 ? (uint64_t)1 << j : 0;
        }
    }
    double bigb = 0.0; /* the largest coordinate of the brick's texels */
    for (int c = 0; c < 3; ++c)
        bigb = fmax(bigb, fmax(fabs(pc[c][0]), fabs(pc[c][VB_BRICK_DIM - 1])));
    vb_near_item stack[256], *order = NULL;
    if (!ctx->plain)
        order = n <= 256 ? stack : (vb_near_item*)vb_malloc(n * sizeof(vb_near_item));
    if (!order) { /* the reference (or out of memory): side_plain for every texel */
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            if (!(rows[s / VB_BRICK_DIM] >> (s % VB_BRICK_DIM) & 1))
                continue;
            const double pt[3] = {pc[0][s & 7], pc[1][(s >> 3) & 7], pc[2][s >> 6]};
            own[s] = side_plain(ctx, bin, n, &zb, s, pt, nc[s], compat[s], 1, &at[s]);
            own_t[s] = at[s] == UINT32_MAX ? UINT32_MAX : bin[at[s]];
            other[s] = side_plain(ctx, bin, n, &zb, s, pt, nc[s], compat[s], 0, &ato[s]);
        }
        return;
    }
    uint32_t m = 0;
    for (uint32_t i = 0; i < n; ++i) {
        if (!ctx->tri_zone[bin[i]])
            continue;
        double wb[6];
        widened_box(&ctx->box[6 * (size_t)bin[i]], bigb, wb);
        double key = 0.0; /* ((0 + gx) + gy) + gz: no more than any texel's */
        for (int c = 0; c < 3; ++c)
            key += vb__gap2(pc[c][0], pc[c][VB_BRICK_DIM - 1], wb[c], wb[3 + c]);
        order[m].key = key, order[m++].pos = i;
    }
    vb__near_sort(order, m);
    /* each texel's closest triangle of pass 1 first (in the bin: the same bins; zoned: its
     * texels voted), so one of its two distances is the least from the start */
    const uint32_t* closest = &ctx->closest[VB_BRICK_TEXELS * bi];
    double rowmax[VB_BRICK_DIM * VB_BRICK_DIM], zmax[VB_BRICK_DIM]; /* the largest texel_bound */
    for (int r = 0; r < VB_BRICK_DIM * VB_BRICK_DIM; ++r) {
        rowmax[r] = rows[r] ? -INFINITY : -1.0;
        for (unsigned row = rows[r]; row; row &= row - 1) {
            const int s = r * VB_BRICK_DIM + __builtin_ctz(row);
            const uint32_t t = closest[s] - 1;
            const int32_t tz = closest[s] ? ctx->tri_zone[t] : 0;
            uint32_t lo = 0, hi = n; /* t's place in the bin (in mesh order: ascending) */
            while (tz && lo < hi) {
                const uint32_t mid = lo + (hi - lo) / 2;
                if (bin[mid] < t)
                    lo = mid + 1;
                else
                    hi = mid;
            }
            if (tz && lo < n && bin[lo] == t) {
                const double pt[3] = {pc[0][s & 7], pc[1][(s >> 3) & 7], pc[2][s >> 6]};
                const uint32_t* idx = &ctx->mesh->indices[3 * (size_t)t];
                const double d2 = vb__tri_dist2(pt, &ctx->ix[3 * (size_t)idx[0]], &ctx->ix[3 * (size_t)idx[1]],
                                                &ctx->ix[3 * (size_t)idx[2]]);
                if (is_mine(&zb, zone_index(&zb, tz), tz, s, nc[s], compat[s]))
                    own[s] = d2, own_t[s] = t, at[s] = lo;
                else
                    other[s] = d2, ato[s] = lo;
            }
            const double tb = texel_bound(own[s], other[s]);
            rowmax[r] = tb > rowmax[r] ? tb : rowmax[r];
        }
    }
    for (int z = 0; z < VB_BRICK_DIM; ++z)
        zmax[z] = slab_max(&rowmax[VB_BRICK_DIM * z]);
    double top = slab_max(zmax);
    for (uint32_t i = 0; i < m; ++i) {
        if (order[i].key > top)
            break; /* this and every later triangle are past every texel's own and other */
        const uint32_t pos = order[i].pos, t = bin[pos];
        const int32_t tz = ctx->tri_zone[t];
        const int j = zone_index(&zb, tz);
        double wb[6];
        const double slack = widened_box(&ctx->box[6 * (size_t)t], bigb, wb);
        const uint32_t* idx = &ctx->mesh->indices[3 * (size_t)t];
        const double *va = &ctx->ix[3 * (size_t)idx[0]], *vb = &ctx->ix[3 * (size_t)idx[1]],
                     *vc = &ctx->ix[3 * (size_t)idx[2]];
        int zchanged = 0;
        for (int z = 0; z < VB_BRICK_DIM; ++z) {
            const double dz2 = axis_d2(pc[2][z], wb[2], wb[5]);
            if (dz2 > zmax[z])
                continue;
            int changed = 0;
            for (int y = 0; y < VB_BRICK_DIM; ++y) {
                const int r = y + VB_BRICK_DIM * z;
                const double dy2 = axis_d2(pc[1][y], wb[1], wb[4]);
                if (!rows[r] || dy2 + dz2 > rowmax[r])
                    continue;
                double mx = -1.0;
                for (unsigned row = rows[r]; row; row &= row - 1) {
                    const int x = __builtin_ctz(row), s = r * VB_BRICK_DIM + x;
                    const int mine = is_mine(&zb, j, tz, s, nc[s], compat[s]);
                    double d2b = 0.0;
                    d2b += axis_d2(pc[0][x], wb[0], wb[3]);
                    d2b += dy2;
                    d2b += dz2;
                    const double cap = other_cap(own[s]), cur = mine ? own[s] : (other[s] < cap ? other[s] : cap);
                    if (d2b <= cur) {
                        const double pt[3] = {pc[0][x], pc[1][y], pc[2][z]};
                        const double h = fabs(plane_height(ctx, t, pt)) - slack;
                        if (!(h > 0.0 && h * h * (1.0 - 1e-12) > cur)) {
                            const double d2 = vb__tri_dist2(pt, va, vb, vc);
                            if (mine) {
                                if (d2 < own[s] || (d2 == own[s] && pos < at[s]))
                                    own[s] = d2, own_t[s] = t, at[s] = pos;
                            } else if (d2 < other[s] || (d2 == other[s] && pos < ato[s])) {
                                other[s] = d2, ato[s] = pos;
                            }
                        }
                    }
                    const double hi = texel_bound(own[s], other[s]);
                    mx = hi > mx ? hi : mx;
                }
                changed |= set_row_bound(rowmax, r, mx);
            }
            zchanged |= slab_done(rowmax, zmax, z, changed);
        }
        top = zchanged ? slab_max(zmax) : top;
    }
    if (order != stack)
        vb_free(order);
    for (int s = 0; s < VB_BRICK_TEXELS; ++s) { /* where side_plain may differ, side_plain */
        if (!(rows[s / VB_BRICK_DIM] >> (s % VB_BRICK_DIM) & 1))
            continue;
        const double pt[3] = {pc[0][s & 7], pc[1][(s >> 3) & 7], pc[2][s >> 6]};
        /* past the cap of the own distance found (every triangle nearer was visited, so the
         * least is past it too): side VB_SIDE_MAX, as side_plain's */
        if (!(other[s] <= other_cap(own[s])))
            other[s] = INFINITY;
        else if (!plain_agrees(ctx, bin[ato[s]], pt, other[s]))
            other[s] = side_plain(ctx, bin, n, &zb, s, pt, nc[s], compat[s], 0, &ato[s]);
        if (at[s] != UINT32_MAX && !plain_agrees(ctx, own_t[s], pt, own[s])) {
            own[s] = side_plain(ctx, bin, n, &zb, s, pt, nc[s], compat[s], 1, &at[s]);
            own_t[s] = bin[at[s]];
        }
    }
}

/* pass 2: the side of every active texel (side_search: each texel's own and other distance) */
static void side_brick(void* p, size_t bi, int thread)
{
    (void)thread;
    side_ctx* ctx = (side_ctx*)p;
    vb_brick* b = vb_volume_brick(ctx->vol, bi);
    /* a brick whose triangles are all of one zone: no border within reach (the loop
     * below would find other = inf for that zone's texels, own = inf for the rest) */
    int32_t only = 0;
    int mixed = 0;
    for (uint32_t i = 0; i < ctx->bins->count[bi] && !mixed; ++i) {
        int32_t tz = ctx->tri_zone[ctx->bins->tri[bi][i]];
        if (tz && only && tz != only)
            mixed = 1;
        else if (tz)
            only = tz;
    }
    float* side = &ctx->side[VB_BRICK_TEXELS * bi];
    const uint32_t* closest = &ctx->closest[VB_BRICK_TEXELS * bi];
    if (!mixed) {
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            if (closest[s] && ctx->height) { /* the closest sheet */
                double pt[3] = {b->origin[0] + (s & 7), b->origin[1] + ((s >> 3) & 7), b->origin[2] + (s >> 6)};
                put_height(ctx, VB_BRICK_TEXELS * bi + (size_t)s, closest[s] - 1, pt);
            }
            side[s] = b->zone[s] == only || !only || !VB_ACTIVE_GET(b, s) ? (float)VB_SIDE_MAX : 0.0f;
        }
        return;
    }
    neighbourhood nh;
    gather_neighbourhood(ctx, b, &nh);
    uint8_t rows[VB_BRICK_DIM * VB_BRICK_DIM];
    search_rows(b, rows);
    double pc[3][VB_BRICK_DIM]; /* the texels' coordinates (as the per-texel pt of a search) */
    brick_coords(b, pc);
    double own[VB_BRICK_TEXELS], other[VB_BRICK_TEXELS];
    uint32_t own_t[VB_BRICK_TEXELS];
    int32_t compat[VB_BRICK_TEXELS][COMPAT_MAX];
    int nc[VB_BRICK_TEXELS];
    for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
        nc[s] = rows[s / VB_BRICK_DIM] >> (s % VB_BRICK_DIM) & 1 ? compat_zones(ctx, b, s, &nh, compat[s]) : 0;
    }
    side_search(ctx, bi, rows, pc, nc, compat, own, other, own_t);
    for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
        double pt[3] = {b->origin[0] + (s & 7), b->origin[1] + ((s >> 3) & 7), b->origin[2] + (s >> 6)};
        if (closest[s] && ctx->height) /* the closest sheet; the own chart's below */
            put_height(ctx, VB_BRICK_TEXELS * bi + (size_t)s, closest[s] - 1, pt);
        side[s] = (float)VB_SIDE_MAX;
        if (!(rows[s / VB_BRICK_DIM] >> (s % VB_BRICK_DIM) & 1))
            continue; /* no zone or not active */
        if (own_t[s] != UINT32_MAX)
            put_height(ctx, VB_BRICK_TEXELS * bi + (size_t)s, own_t[s], pt);
        if (isinf(other[s]))
            continue; /* no other chart within reach: deep inside */
        if (isinf(own[s])) {
            side[s] = 0.0f; /* no triangle of its own chart near: no say in the choice */
            continue;
        }
        double x = sqrt(fmax(other[s] - own[s], 0.0));
        side[s] = (float)fmin(x, (double)VB_SIDE_MAX);
    }
}

/* A triangle that is no texel's closest (a mesh finer than the grid: the synth torus has
 * two triangles a texel) takes the zone of a neighbour that shares a vertex with it and
 * has the same uv orientation (the sign of its uv area: a mirror cut whose two sides share
 * their vertices has both orientations).  Shared vertices share their uv, so the neighbour
 * is of the same chart.  Before, such triangles were not used: a fine mesh's border then
 * lay where the nearest voted triangle happened to be, up to a texel off (measured: the
 * mirrored synth torus, sides 0.53..0.94 for texels 0.5 from the cut, and 43 of 100000
 * samples flipped).  Sequential passes in triangle order, each taking the first zoned
 * vertex's zone: deterministic for any thread count. */
static int uv_orientation(const vb_mesh* mesh, size_t t)
{
    if (!mesh->texcoords)
        return 0;
    const float* a = &mesh->texcoords[2 * (size_t)mesh->indices[3 * t]];
    const float* b = &mesh->texcoords[2 * (size_t)mesh->indices[3 * t + 1]];
    const float* c = &mesh->texcoords[2 * (size_t)mesh->indices[3 * t + 2]];
    double d = ((double)b[0] - a[0]) * ((double)c[1] - a[1]) - ((double)c[0] - a[0]) * ((double)b[1] - a[1]);
    return d < 0.0;
}

#define FILL_PASSES 64 /* vertex rings an unvoted region is filled across */

static vb_result fill_unvoted(const vb_mesh* mesh, int32_t* tri_zone, vb_error* err)
{
    /* per vertex and orientation: the zone of the first zoned triangle there */
    int32_t* vz = (int32_t*)vb_calloc(2 * (size_t)mesh->vertex_count + 1, sizeof(int32_t));
    if (!vz)
        return vb_error_set(err, VB_E_NOMEM, "out of memory for the seam sides");
    for (int pass = 0; pass < FILL_PASSES; ++pass) {
        int changed = 0;
        for (size_t t = 0; t < mesh->triangle_count; ++t) {
            if (!tri_zone[t])
                continue;
            int o = uv_orientation(mesh, t);
            for (int k = 0; k < 3; ++k) {
                int32_t* v = &vz[2 * (size_t)mesh->indices[3 * t + (size_t)k] + (size_t)o];
                if (!*v)
                    *v = tri_zone[t];
            }
        }
        for (size_t t = 0; t < mesh->triangle_count; ++t) {
            if (tri_zone[t])
                continue;
            int o = uv_orientation(mesh, t);
            for (int k = 0; k < 3 && !tri_zone[t]; ++k) {
                int32_t v = vz[2 * (size_t)mesh->indices[3 * t + (size_t)k] + (size_t)o];
                if (v) {
                    tri_zone[t] = v;
                    changed = 1;
                }
            }
        }
        if (!changed)
            break;
    }
    vb_free(vz);
    return VB_OK;
}

size_t vb_border_slots(vb_volume* vol)
{
    size_t nb = vb_volume_brick_count(vol);
    while (nb) {
        const vb_brick* b = vb_volume_brick(vol, nb - 1);
        uint64_t any = 0;
        for (int w = 0; w < VB_BRICK_TEXELS / 64; ++w)
            any |= b->active[w];
        if (any)
            break;
        --nb;
    }
    return nb * VB_BRICK_TEXELS;
}

static vb_result sides(vb_volume* vol, const vb_mesh* mesh, const float* tangents, int all_primitives, int threads,
                       float* side, float* height, vb_error* err, int plain)
{
    /* peak memory (issue 13): side, height and closest cover only the bricks up to the last
     * with an active texel (vb_border_slots); a brick past it has no active texel to search
     * for, so its slots would hold VB_SIDE_MAX and height 0, which no reader takes */
    const size_t nb = vb_border_slots(vol) / VB_BRICK_TEXELS;
    for (size_t i = 0; i < nb * VB_BRICK_TEXELS; ++i) {
        side[i] = (float)VB_SIDE_MAX;
        if (height)
            height[i] = 0.0f;
    }
    vb_affine w2i;
    if (!vb_affine_invert(vb_volume_transform(vol), &w2i))
        return VB_OK; /* a singular transform: the bake refused it earlier */
    vb_result r = VB_OK;
    vb_tri_bins bn = {NULL, NULL, NULL, 0};
    double* ix = (double*)vb_malloc((3 * (size_t)mesh->vertex_count + 1) * sizeof(double));
    int32_t* tri_zone = (int32_t*)vb_calloc((size_t)mesh->triangle_count + 1, sizeof(int32_t));
    uint32_t* votes = (uint32_t*)vb_calloc((size_t)mesh->triangle_count + 1, sizeof(uint32_t));
    double* box = (double*)vb_calloc(6 * (size_t)mesh->triangle_count + 1, sizeof(double));
    double* nrm = (double*)vb_calloc(3 * (size_t)mesh->triangle_count + 1, sizeof(double));
    uint32_t* closest = (uint32_t*)vb_malloc((nb * VB_BRICK_TEXELS + 1) * sizeof(uint32_t));
    /* the bins cover every brick: the binning indexes bricks by the volume's table */
    if (!vb__tri_bins_init(&bn, vb_volume_brick_count(vol)) || !ix || !tri_zone || !votes || !box || !nrm || !closest) {
        r = vb_error_set(err, VB_E_NOMEM, "out of memory for the seam sides");
        goto done;
    }
    for (size_t v = 0; v < mesh->vertex_count; ++v) {
        double w[3] = {mesh->positions[3 * v], mesh->positions[3 * v + 1], mesh->positions[3 * v + 2]};
        vb_affine_apply(&w2i, w, &ix[3 * v]);
    }
    /* det(A) of world -> index: (A e1) x (A e2) = det(A) A^-T (e1 x e2), so an index-space
     * cross product points to the world normal's side (as the fetch's A^-T n) times sign(det) */
    const double* A = w2i.a;
    double det =
        A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) + A[2] * (A[3] * A[7] - A[4] * A[6]);
    /* bin every used triangle to the bricks within 2 texels of its box */
    for (size_t pi = 0; pi < mesh->primitive_count; ++pi) {
        const vb_primitive* pr = &mesh->primitives[pi];
        if (!all_primitives && !(pr->flags & VB_PRIM_SELECTED))
            continue;
        for (uint32_t t = pr->first_triangle; t < pr->first_triangle + pr->triangle_count; ++t) {
            const uint32_t* idx = &mesh->indices[3 * (size_t)t];
            double lo[3], hi[3];
            int ok = 1;
            double* tb = &box[6 * (size_t)t];
            for (int c = 0; c < 3; ++c) {
                tb[c] = fmin(ix[3 * (size_t)idx[0] + c], fmin(ix[3 * (size_t)idx[1] + c], ix[3 * (size_t)idx[2] + c]));
                tb[3 + c] =
                    fmax(ix[3 * (size_t)idx[0] + c], fmax(ix[3 * (size_t)idx[1] + c], ix[3 * (size_t)idx[2] + c]));
                lo[c] = tb[c] - 2.0;
                hi[c] = tb[3 + c] + 2.0;
                ok &= isfinite(lo[c]) && isfinite(hi[c]);
            }
            double e1[3], e2[3], x[3];
            for (int c = 0; c < 3; ++c) {
                e1[c] = ix[3 * (size_t)idx[1] + c] - ix[3 * (size_t)idx[0] + c];
                e2[c] = ix[3 * (size_t)idx[2] + c] - ix[3 * (size_t)idx[0] + c];
            }
            x[0] = e1[1] * e2[2] - e1[2] * e2[1];
            x[1] = e1[2] * e2[0] - e1[0] * e2[2];
            x[2] = e1[0] * e2[1] - e1[1] * e2[0];
            double xl = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
            if (!ok || !(xl > 0.0) || !isfinite(xl))
                continue; /* degenerate (as for the shading normals), or past double's range */
            /* its normal on the side of its vertex normals (the shading side) */
            double ns = 0.0, fw[3], ew1[3], ew2[3];
            for (int c = 0; c < 3; ++c) {
                ew1[c] = (double)mesh->positions[3 * (size_t)idx[1] + c] - mesh->positions[3 * (size_t)idx[0] + c];
                ew2[c] = (double)mesh->positions[3 * (size_t)idx[2] + c] - mesh->positions[3 * (size_t)idx[0] + c];
            }
            fw[0] = ew1[1] * ew2[2] - ew1[2] * ew2[1];
            fw[1] = ew1[2] * ew2[0] - ew1[0] * ew2[2];
            fw[2] = ew1[0] * ew2[1] - ew1[1] * ew2[0];
            for (int k = 0; k < 3; ++k)
                for (int c = 0; c < 3; ++c)
                    ns += fw[c] * (double)mesh->normals[3 * (size_t)idx[k] + c];
            double sg = (ns < 0.0) != (det < 0.0) ? -1.0 : 1.0;
            for (int c = 0; c < 3; ++c)
                nrm[3 * (size_t)t + c] = sg * x[c] / xl;
            if (!vb__tri_bins_add_near(&bn, vol, lo, hi, t, &ix[3 * (size_t)idx[0]], &ix[3 * (size_t)idx[1]],
                                       &ix[3 * (size_t)idx[2]], 2.0)) {
                r = vb_error_set(err, VB_E_NOMEM, "out of memory for the seam sides");
                goto done;
            }
        }
    }
    side_ctx ctx = {vol, mesh, ix, box, &bn, closest, tri_zone, tangents, side, height, nrm, plain};
    vb_parallel_for(nb, threads, closest_brick, &ctx);
    /* a triangle's zone: the majority (Boyer-Moore, in texel order) of its closest texels */
    for (size_t bi = 0; bi < nb; ++bi) {
        const vb_brick* b = vb_volume_brick(vol, bi);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            uint32_t t = closest[VB_BRICK_TEXELS * bi + (size_t)s];
            if (!t--)
                continue;
            if (votes[t] == 0) {
                tri_zone[t] = b->zone[s];
                votes[t] = 1;
            } else if (tri_zone[t] == b->zone[s]) {
                votes[t]++;
            } else {
                votes[t]--;
            }
        }
    }
    r = fill_unvoted(mesh, tri_zone, err);
    if (r != VB_OK)
        goto done;
    vb_parallel_for(nb, threads, side_brick, &ctx);
done:
    vb__tri_bins_free(&bn);
    vb_free(ix);
    vb_free(tri_zone);
    vb_free(votes);
    vb_free(box);
    vb_free(nrm);
    vb_free(closest);
    return r;
}

vb_result vb_border_sides(vb_volume* vol, const vb_mesh* mesh, const float* tangents, int all_primitives, int threads,
                          float* side, float* height, vb_error* err)
{
    return sides(vol, mesh, tangents, all_primitives, threads, side, height, err, 0);
}

vb_result vb__border_sides_plain(vb_volume* vol, const vb_mesh* mesh, const float* tangents, int all_primitives,
                                 int threads, float* side, float* height, vb_error* err)
{
    return sides(vol, mesh, tangents, all_primitives, threads, side, height, err, 1);
}

float vb_side_to_w_magnitude(float side)
{
    float x = side > 0.0f ? (side < (float)VB_SIDE_MAX ? side : (float)VB_SIDE_MAX) : 0.0f;
    return 0.5f + 0.5f * x / (float)VB_SIDE_MAX;
}

float vb_side_height_to_w_magnitude(float side, float height)
{
    const long smax = (1L << (10 - VB_HEIGHT_BITS)) - 1, hmax = (1L << VB_HEIGHT_BITS) - 1;
    float x = side > 0.0f ? (side < (float)VB_SIDE_MAX ? side : (float)VB_SIDE_MAX) : 0.0f;
    long sc = lrint((double)x * (double)smax / VB_SIDE_MAX);
    double h = height > -VB_HEIGHT_MAX ? (height < VB_HEIGHT_MAX ? height : VB_HEIGHT_MAX) : -VB_HEIGHT_MAX;
    long hc = lrint((h + VB_HEIGHT_MAX) * (double)hmax / (2.0 * VB_HEIGHT_MAX));
    return 0.5f + (float)((sc << VB_HEIGHT_BITS) + hc) / 2048.0f;
}
