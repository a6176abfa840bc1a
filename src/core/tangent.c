/* This file is part of volbake; see vb.h for version/license details */
/* The bake of SPEC §4: zone-aware central differences of u and v per texel, world
 * gradients through A^-T, the tangent (dP/du or grad u), orthogonalization against
 * the shading normal, the handedness sign, and the degenerate fill.
 *
 * References: Tarini, "Tangent-space normal maps over volume-encoded UV maps"
 * (shared/reference), §3: "the coordinate X of t for a texel i is precomputed as the
 * halved difference of the u values ... of the previous and the next texels in the X
 * direction ... always computed between texels belonging to the same zone".
 *
 * Work is brick by brick: each 8^3 brick gathers a padded 14^3 block (3 texels of
 * neighbours each side: 2 for the second-order one-sided rule, plus 1 for the
 * neighbours used by the missing-component fill) and writes only its own texels, so
 * the result never depends on the thread count.  A zone's interior takes the fast path in
 * float: bake_row_fast a texel at a time (the scalar reference), or the same operations
 * on 8-lane vectors (simd_brick_body, AVX2 picked at run time; AVX-512: a one-zone brick's
 * rows two a 16-lane vector), byte-identical to it. */
#include "vb_internal.h"
#include "tangent_math.h"

#include <float.h>
#include <stdlib.h>
#include <math.h>
#include <string.h>

#define PAD 3
#define BD (VB_BRICK_DIM + 2 * PAD) /* 14 */
#define BLOCK (BD * BD * BD)
#define BIDX(x, y, z) ((x) + BD * ((y) + BD * (z)))

/* the sin^2 thresholds and the contracts on normals: tangent_math.h */
#define DEGENERATE_RINGS 3

typedef struct block {
    float u[BLOCK], v[BLOCK];
    int32_t zone[BLOCK];
} block;

typedef struct bake_ctx {
    const vb_volume* vol;
    const vb_bake_options* opt;
    float* out;
    double grad[9];  /* A^-T scaled by a power of two: only directions matter */
    float grad_f[9]; /* the same, for the float fast path */
    int seam_order;
    int unaware;
    int fast_path; /* 0: every texel by bake_texel (vb__tangents_bake_general) */
    /* the vectorized fast path's brick (NULL: bake_row_fast, the scalar reference) */
    void (*simd_brick)(const struct bake_ctx* ctx, const vb_brick* b, const vb_brick* const nb[6], size_t bi,
                       float* out, float* stage, uint64_t* staged, uint64_t slow[8], vb_bake_stats* st);
    vb_bake_stats* thread_stats; /* one per thread */
    block* blocks;               /* one per thread: 32 KiB is too much for a stack frame */
    float* dense;                /* one brick's 512 slots per thread (bake_brick's partly active bricks) */
    uint64_t* degenerate;        /* 8 words a brick: texels for the degenerate pass */
    float* resolved;             /* degenerate pass results, out's layout (lazy) */
} bake_ctx;

/* The index of the brick containing texel o + d, or SIZE_MAX when absent or past the
 * int32 index limits (the sum is int64: a grid reaching the limits must not overflow). */
static size_t find_at(const vb_volume* vol, const int32_t o[3], int dx, int dy, int dz)
{
    int64_t q[3] = {(int64_t)o[0] + dx, (int64_t)o[1] + dy, (int64_t)o[2] + dz};
    for (int a = 0; a < 3; ++a)
        if (q[a] < INT32_MIN || q[a] > INT32_MAX)
            return SIZE_MAX;
    return vb__volume_find_index(vol, (int32_t)q[0], (int32_t)q[1], (int32_t)q[2]);
}

static const vb_brick* brick_or_null(const vb_volume* vol, size_t bi)
{
    return bi == SIZE_MAX ? NULL : vb_volume_brick_const(vol, bi);
}

/* Copies the part of the dense block (brick + PAD texels of its neighbours; absent =
 * empty) in [box_lo, box_hi) (block coordinates, 0..BD); neighbours outside the box are
 * not even looked up. */
static void gather_box(const vb_volume* vol, const vb_brick* center, block* blk, const int box_lo[3],
                       const int box_hi[3])
{
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                /* source range within the neighbour, per axis, clipped to the box */
                int lo[3], hi[3], d[3] = {dx, dy, dz}, empty = 0;
                for (int a = 0; a < 3; ++a) {
                    int off = PAD + VB_BRICK_DIM * d[a]; /* block coordinate of the neighbour's 0 */
                    lo[a] = d[a] < 0 ? VB_BRICK_DIM - PAD : 0;
                    hi[a] = d[a] > 0 ? PAD : VB_BRICK_DIM;
                    lo[a] = lo[a] > box_lo[a] - off ? lo[a] : box_lo[a] - off;
                    hi[a] = hi[a] < box_hi[a] - off ? hi[a] : box_hi[a] - off;
                    empty |= lo[a] >= hi[a];
                }
                if (empty)
                    continue;
                const vb_brick* nb = (dx | dy | dz) == 0
                                         ? center
                                         : brick_or_null(vol, find_at(vol, center->origin, 8 * dx, 8 * dy, 8 * dz));
                int n = hi[0] - lo[0];
                for (int z = lo[2]; z < hi[2]; ++z)
                    for (int y = lo[1]; y < hi[1]; ++y) {
                        int t = BIDX(lo[0] + PAD + 8 * dx, y + PAD + 8 * dy, z + PAD + 8 * dz);
                        if (!nb) { /* only the zone matters for an absent neighbour */
                            for (int i = 0; i < n; ++i)
                                blk->zone[t + i] = 0;
                            continue;
                        }
                        int s = VB_SLOT(lo[0], y, z);
                        if (n == VB_BRICK_DIM) { /* a size the compiler knows: moves, no call */
                            memcpy(&blk->u[t], &nb->u[s], VB_BRICK_DIM * sizeof(float));
                            memcpy(&blk->v[t], &nb->v[s], VB_BRICK_DIM * sizeof(float));
                            memcpy(&blk->zone[t], &nb->zone[s], VB_BRICK_DIM * sizeof(int32_t));
                            continue;
                        }
                        for (int i = 0; i < n; ++i) {
                            blk->u[t + i] = nb->u[s + i];
                            blk->v[t + i] = nb->v[s + i];
                            blk->zone[t + i] = nb->zone[s + i];
                        }
                    }
            }
}

/* The whole block. */
static void gather(const vb_volume* vol, const vb_brick* center, block* blk)
{
    static const int lo[3] = {0, 0, 0}, hi[3] = {BD, BD, BD};
    gather_box(vol, center, blk, lo, hi);
}

enum { D_MISSING = 0, D_CENTRAL, D_FWD1, D_FWD2, D_BWD1, D_BWD2 };

/* Which difference SPEC §4 takes along one axis, from the zones at c-2e .. c+2e. */
static inline int diff_kind(const int32_t* zc, int stride, int32_t z, int unaware, int seam_order)
{
#define SAME(o) (unaware ? zc[(o)*stride] != 0 : zc[(o)*stride] == z)
    int fwd = SAME(1), bwd = SAME(-1);
    if (fwd && bwd)
        return D_CENTRAL;
    if (fwd)
        return seam_order >= 2 && SAME(2) ? D_FWD2 : D_FWD1;
    if (bwd)
        return seam_order >= 2 && SAME(-2) ? D_BWD2 : D_BWD1;
    return D_MISSING;
#undef SAME
}

/* The difference itself (in double: float inputs, exact subtractions of nearby values;
 * the formulas: tangent_math.inc). */
static inline double diff_apply(int kind, const float* f, int stride)
{
    double c = f[0];
    switch (kind) {
    case D_CENTRAL: return vb__tm_central_d(f[-stride], f[stride]);
    case D_FWD1: return vb__tm_forward1_d(c, f[stride]);
    case D_BWD1: return vb__tm_backward1_d(c, f[-stride]);
    case D_FWD2: return vb__tm_forward2_d(c, f[stride], f[2 * stride]);
    case D_BWD2: return vb__tm_backward2_d(c, f[-stride], f[-2 * stride]);
    default: return 0.0;
    }
}

static const int g_stride[3] = {1, BD, BD* BD};

/* --fill neighbors: mean of the component over the same-zone texels of the 3x3x3
 * neighbourhood that have it (SPEC §4); the block's PAD of 3 covers their differences. */
static void fill_axis(const block* blk, int c, int axis, int32_t z, const bake_ctx* ctx, double* du, double* dv)
{
    double su = 0.0, sv = 0.0;
    int n = 0;
    for (int oz = -1; oz <= 1; ++oz)
        for (int oy = -1; oy <= 1; ++oy)
            for (int ox = -1; ox <= 1; ++ox) {
                int q = c + ox + BD * (oy + BD * oz);
                if (q == c || blk->zone[q] != z)
                    continue;
                int kind = diff_kind(&blk->zone[q], g_stride[axis], z, ctx->unaware, ctx->seam_order);
                if (kind == D_MISSING)
                    continue;
                su += diff_apply(kind, &blk->u[q], g_stride[axis]);
                sv += diff_apply(kind, &blk->v[q], g_stride[axis]);
                ++n;
            }
    *du = n ? su / n : 0.0;
    *dv = n ? sv / n : 0.0;
}

/* --seam-order lsq (the default, SPEC §4): where an axis has no second-order stencil (a
 * first-order one-sided difference, or none: the zone is one or two texels deep along it
 * next to a cut), that component is extrapolated from the neighbours that have one.  The
 * second-order differences along the axis of the texels of c's zone in the 5x5x3
 * neighbourhood (3 deep along the axis: the block's PAD of 3 covers their stencils) are
 * fitted, weighted least squares with weights 1 / (1 + |d|^2)^3 (the nearest dominate:
 * the affine model holds best close to c), by an affine model d(c + e) ~ d0 + k.e, and
 * d0 is the component.  Each neighbour's difference is second-order accurate and the affine
 * model errs by O(|e|^2) too, so the component stays second-order next to the cut.
 * A slope along a direction the points do not span (every point with the same offset on
 * an axis) is left out; the others get a relative ridge of LSQ_RIDGE, so nearly collinear
 * points extrapolate no further than they reach.  Returns 0 when no neighbour has a
 * second-order difference along the axis (the rule of --seam-order 2 then applies). */
#define LSQ_RADIUS 2
#define LSQ_RIDGE 1e-3
static int lsq_axis(const block* blk, int c, int axis, int32_t z, int unaware, double* du, double* dv)
{
    double N[4][4], bu[4], bv[4];
    int seen[3][2 * LSQ_RADIUS + 1];
    memset(N, 0, sizeof(N));
    memset(bu, 0, sizeof(bu));
    memset(bv, 0, sizeof(bv));
    memset(seen, 0, sizeof(seen));
    int points = 0;
    for (int oz = -LSQ_RADIUS; oz <= LSQ_RADIUS; ++oz)
        for (int oy = -LSQ_RADIUS; oy <= LSQ_RADIUS; ++oy)
            for (int ox = -LSQ_RADIUS; ox <= LSQ_RADIUS; ++ox) {
                int q = c + ox + BD * (oy + BD * oz), o[3] = {ox, oy, oz};
                /* along the axis, q's stencil reaches 2 further: at most PAD from c */
                if (o[axis] < -1 || o[axis] > 1)
                    continue;
                if (q == c || (unaware ? blk->zone[q] == 0 : blk->zone[q] != z))
                    continue;
                int kind = diff_kind(&blk->zone[q], g_stride[axis], z, unaware, 2);
                if (kind != D_CENTRAL && kind != D_FWD2 && kind != D_BWD2)
                    continue;
                double phi[4] = {1.0, ox, oy, oz};
                double r2 = 1.0 + (double)(ox * ox + oy * oy + oz * oz), wt = 1.0 / (r2 * r2 * r2);
                double fu = diff_apply(kind, &blk->u[q], g_stride[axis]);
                double fv = diff_apply(kind, &blk->v[q], g_stride[axis]);
                for (int i = 0; i < 4; ++i) {
                    double wp = wt * phi[i];
                    for (int j = 0; j <= i; ++j)
                        N[i][j] += wp * phi[j];
                    bu[i] += wp * fu;
                    bv[i] += wp * fv;
                }
                seen[0][ox + LSQ_RADIUS] = seen[1][oy + LSQ_RADIUS] = seen[2][oz + LSQ_RADIUS] = 1;
                ++points;
            }
    if (!points)
        return 0;
    int map[4], m = 0;
    map[m++] = 0;
    for (int a = 0; a < 3; ++a) {
        int distinct = 0;
        for (int k = 0; k < 2 * LSQ_RADIUS + 1; ++k)
            distinct += seen[a][k];
        if (distinct >= 2)
            map[m++] = 1 + a;
    }
    /* ridge, then Cholesky of the kept terms (N's lower triangle) */
    double L[4][4], yu[4], yv[4];
    for (int i = 0; i < m; ++i) {
        for (int j = 0; j <= i; ++j)
            L[i][j] = N[map[i]][map[j]];
        if (i > 0)
            L[i][i] *= 1.0 + LSQ_RIDGE;
    }
    for (int j = 0; j < m; ++j) {
        double d = L[j][j];
        for (int k = 0; k < j; ++k)
            d -= L[j][k] * L[j][k];
        if (!(d > 1e-12 * N[map[j]][map[j]]) || !isfinite(d))
            return 0;
        L[j][j] = sqrt(d);
        for (int i = j + 1; i < m; ++i) {
            double e = L[i][j];
            for (int k = 0; k < j; ++k)
                e -= L[i][k] * L[j][k];
            L[i][j] = e / L[j][j];
        }
    }
    for (int i = 0; i < m; ++i) { /* L y = b */
        double eu = bu[map[i]], ev = bv[map[i]];
        for (int k = 0; k < i; ++k)
            eu -= L[i][k] * yu[k], ev -= L[i][k] * yv[k];
        yu[i] = eu / L[i][i];
        yv[i] = ev / L[i][i];
    }
    for (int i = m - 1; i >= 0; --i) { /* L^T x = y */
        for (int k = i + 1; k < m; ++k)
            yu[i] -= L[k][i] * yu[k], yv[i] -= L[k][i] * yv[k];
        yu[i] /= L[i][i];
        yv[i] /= L[i][i];
    }
    *du = yu[0];
    *dv = yv[0];
    return isfinite(*du) && isfinite(*dv);
}

/* Tangent and handedness from the index-space differences; returns 0 if degenerate.
 * The double path: the formulas of tangent_math.inc, with exact acceptance tests. */
static int tangent_from_diffs(const bake_ctx* ctx, const double du[3], const double dv[3], const float* normal,
                              float out[4], vb_bake_stats* st)
{
    double gu[3], gv[3], t[3];
    vb__tm_gradient_d(ctx->grad, du, gu); /* g = A^-T d  (SPEC §4) */
    vb__tm_gradient_d(ctx->grad, dv, gv);
    double guu = vb__tm_dot3_d(gu, gu);
    if (!(guu > 0.0) || !isfinite(guu))
        return 0;
    if (ctx->opt->tangent == VB_TANGENT_GRADU) {
        memcpy(t, gu, sizeof(t));
    } else {
        double gvv = vb__tm_dot3_d(gv, gv), guv = vb__tm_dot3_d(gu, gv);
        double det = guu * gvv - guv * guv;
        if (isfinite(det) && gvv > 0.0 && vb__tm_dpdu_defined_d(det, guu, gvv, 1.0)) {
            vb__tm_tangent_dpdu_d(gu, gv, gvv, guv, t);
        } else {
            memcpy(t, gu, sizeof(t)); /* g_u, g_v (nearly) parallel: dP/du undefined */
            st->dpdu_fallback++;
        }
    }
    double n[3] = {0.0, 0.0, 0.0};
    int has_normal = vb__tm_has_normal(normal);
    if (has_normal) {
        assert(vb__tm_unit_or_none_f(normal)); /* the contract (tangent_math.h) */
        /* made unit here, for the formulas' contract (a unit normal from the active set
         * only has float's rounding of it refined) */
        n[0] = normal[0], n[1] = normal[1], n[2] = normal[2];
        double nn = vb__tm_dot3_d(n, n);
        for (int c = 0; c < 3; ++c)
            n[c] /= sqrt(nn);
    }
    double tt = vb__tm_dot3_d(t, t);
    if (!(tt > 0.0) || !isfinite(tt))
        return 0;
    if (has_normal && ctx->opt->orthogonalize != VB_ORTHO_OFF) {
        double to = vb__tm_orthogonalize_d(t, n);
        if (!vb__tm_ortho_defined_d(to, tt, 1.0))
            return 0; /* t parallel to n */
        tt = to;
        st->orthogonalized++;
    }
    double inv = vb__tm_inv_length_d(tt);
    double w = has_normal ? vb__tm_handedness_d(n, t, gv, ctx->opt->uv_origin == VB_UV_TOP_LEFT) : 1.0;
    for (int c = 0; c < 3; ++c)
        out[c] = (float)(t[c] * inv);
    out[3] = (float)w;
    if (!(isfinite(out[0]) && isfinite(out[1]) && isfinite(out[2])))
        return 0;
    return 1;
}

/* The tail of bake_texel (and bake_texel_direct): counts, tangent, degenerate mark. */
static inline void texel_finish(bake_ctx* ctx, const vb_brick* b, size_t bi, int s, const double du[3],
                                const double dv[3], int one_sided, int missing, float* out, vb_bake_stats* st)
{
    st->baked++;
    st->one_sided += one_sided;
    st->filled += missing;
    const float* normal = vb_brick_normal(b, s);
    if (!tangent_from_diffs(ctx, du, dv, normal, &out[4 * s], st)) {
        out[4 * s + 0] = out[4 * s + 1] = out[4 * s + 2] = out[4 * s + 3] = 0.0f;
        ctx->degenerate[8 * bi + (s >> 6)] |= (uint64_t)1 << (s & 63);
        st->degenerate++;
    } else if (out[4 * s + 3] < 0.0f) {
        st->handedness_negative++;
    }
}

/* One texel by the general rules of SPEC §4 (any zone layout). */
static void bake_texel(bake_ctx* ctx, const block* blk, const vb_brick* b, size_t bi, int s, float* out,
                       vb_bake_stats* st)
{
    int x = s & 7, y = (s >> 3) & 7, zz = s >> 6;
    int c = BIDX(x + PAD, y + PAD, zz + PAD);
    int32_t z = blk->zone[c];
    double du[3], dv[3];
    int one_sided = 0, missing = 0;
    for (int a = 0; a < 3; ++a) {
        int kind = diff_kind(&blk->zone[c], g_stride[a], z, ctx->unaware, ctx->seam_order);
        /* --fill none keeps a missing component 0 (SPEC §4) */
        if (ctx->seam_order == VB_SEAM_LSQ &&
            (kind == D_FWD1 || kind == D_BWD1 || (kind == D_MISSING && ctx->opt->fill != VB_FILL_NONE)) &&
            lsq_axis(blk, c, a, z, ctx->unaware, &du[a], &dv[a])) {
            one_sided = 1;
            continue;
        }
        if (kind == D_MISSING) {
            missing = 1;
            if (ctx->opt->fill == VB_FILL_NONE)
                du[a] = dv[a] = 0.0;
            else
                fill_axis(blk, c, a, z, ctx, &du[a], &dv[a]);
            continue;
        }
        one_sided |= kind != D_CENTRAL;
        du[a] = diff_apply(kind, &blk->u[c], g_stride[a]);
        dv[a] = diff_apply(kind, &blk->v[c], g_stride[a]);
    }
    texel_finish(ctx, b, bi, s, du, dv, one_sided, missing, out, st);
}

/* Lanes of a row whose texel is active, present, and has its 6 neighbours in its own
 * zone: those take central differences on every axis (the fast path). */
static unsigned central_lanes(const block* blk, int c0, unsigned active, int unaware)
{
    unsigned lanes = 0;
    for (int i = 0; i < VB_BRICK_DIM; ++i) {
        const int32_t* q = &blk->zone[c0 + i];
        int32_t z = q[0];
        int same =
            unaware
                ? (q[1] != 0) & (q[-1] != 0) & (q[BD] != 0) & (q[-BD] != 0) & (q[BD * BD] != 0) & (q[-BD * BD] != 0)
                : (q[1] == z) & (q[-1] == z) & (q[BD] == z) & (q[-BD] == z) & (q[BD * BD] == z) & (q[-BD * BD] == z);
        lanes |= (unsigned)(same & (z != 0)) << i;
    }
    return lanes & active;
}

/* The common case, a row of 8 texels in a zone's interior, as straight-line float loops
 * the compiler can vectorize: the formulas of tangent_math.inc in float, with range
 * headroom and the margin VB_TM_FAST_MARGIN on the sin^2 tests.  Lanes that come out
 * degenerate, near-parallel or not finite in float are redone by bake_texel in double. */
static void bake_row_fast(bake_ctx* ctx, const block* blk, const vb_brick* b, size_t bi, int s0, int c0, unsigned lanes,
                          float* out, vb_bake_stats* st)
{
    enum { N = VB_BRICK_DIM };
    const float* U = &blk->u[c0];
    const float* V = &blk->v[c0];
    const float* G = ctx->grad_f;
    float gu[3][N], gv[3][N], t[3][N], w[N];
    int ok[N];
    for (int i = 0; i < N; ++i) {
        /* central differences (SPEC §4), then g = A^-T d */
        float du[3] = {vb__tm_central_f(U[i - 1], U[i + 1]), vb__tm_central_f(U[i - BD], U[i + BD]),
                       vb__tm_central_f(U[i - BD * BD], U[i + BD * BD])};
        float dv[3] = {vb__tm_central_f(V[i - 1], V[i + 1]), vb__tm_central_f(V[i - BD], V[i + BD]),
                       vb__tm_central_f(V[i - BD * BD], V[i + BD * BD])};
        float lu[3], lv[3];
        vb__tm_gradient_f(G, du, lu);
        vb__tm_gradient_f(G, dv, lv);
        for (int r = 0; r < 3; ++r)
            gu[r][i] = lu[r], gv[r][i] = lv[r];
    }
    const int gradu = ctx->opt->tangent == VB_TANGENT_GRADU;
    for (int i = 0; i < N; ++i) {
        float lu[3] = {gu[0][i], gu[1][i], gu[2][i]}, lv[3] = {gv[0][i], gv[1][i], gv[2][i]}, lt[3];
        float guu = vb__tm_dot3_f(lu, lu), gvv = vb__tm_dot3_f(lv, lv), guv = vb__tm_dot3_f(lu, lv);
        float det = guu * gvv - guv * guv;
        /* gradu: the dP/du combination with (1, 0), i.e. g_u (branch-free) */
        vb__tm_tangent_dpdu_f(lu, lv, gradu ? 1.0f : gvv, gradu ? 0.0f : guv, lt);
        for (int r = 0; r < 3; ++r)
            t[r][i] = lt[r];
        /* float headroom: anything marginal goes to the double path */
        ok[i] = guu > 1e-30f && guu < 1e30f && gvv < 1e30f &&
                (gradu || (gvv > 1e-30f && vb__tm_dpdu_defined_f(det, guu, gvv, VB_TM_FAST_MARGIN)));
    }
    float nrow[3 * VB_BRICK_DIM];
    const float* nrm = vb_brick_row_normals(b, s0, nrow); /* (0,0,0) off the active set */
    const int ortho = ctx->opt->orthogonalize != VB_ORTHO_OFF;
    const int top_left = ctx->opt->uv_origin == VB_UV_TOP_LEFT;
    /* the formulas' contract: a unit normal (asserted in debug builds; the sign of w does
     * not need it).  In release a lane with any other goes to the double path, which
     * normalizes it first, so that the two paths never disagree */
    if (nrm && ortho)
        for (int i = 0; i < N; ++i)
            ok[i] &= vb__tm_unit_or_none_f(&nrm[3 * i]);
    for (int i = 0; i < N; ++i) {
        float lt[3] = {t[0][i], t[1][i], t[2][i]};
        float tt = vb__tm_dot3_f(lt, lt);
        w[i] = 1.0f;
        if (nrm && vb__tm_has_normal(&nrm[3 * i])) {
            const float* n = &nrm[3 * i];
            if (ortho) {
                float to = vb__tm_orthogonalize_f(lt, n);
                ok[i] &= vb__tm_ortho_defined_f(to, tt, VB_TM_FAST_MARGIN);
                tt = to;
            }
            float lv[3] = {gv[0][i], gv[1][i], gv[2][i]};
            w[i] = vb__tm_handedness_f(n, lt, lv, top_left);
        }
        ok[i] &= tt > 1e-30f && tt < 1e30f;
        float inv = ok[i] ? vb__tm_inv_length_f(tt) : 0.0f;
        for (int r = 0; r < 3; ++r)
            t[r][i] = lt[r] * inv;
    }
    for (int i = 0; i < N; ++i) {
        if (!((lanes >> i) & 1))
            continue;
        if (!ok[i]) {
            bake_texel(ctx, blk, b, bi, s0 + i, out, st); /* counts itself */
            continue;
        }
        float* o = &out[4 * (s0 + i)];
        o[0] = t[0][i], o[1] = t[1][i], o[2] = t[2][i], o[3] = w[i];
        st->baked++;
        st->handedness_negative += w[i] < 0.0f;
        st->orthogonalized += nrm && ortho && vb__tm_has_normal(&nrm[3 * i]);
    }
}

/* 1: every slot of b is active, so its tangents lie in slot order (vb_brick_tangent_rank(b, s)
 * = tangent_base + s) and the brick's kernel writes them in place; -1: none is (no room);
 * 0: partly active, the kernel writes the 512 slots to a buffer that compact_brick packs. */
static int brick_activity(const vb_brick* b)
{
    uint64_t all = ~(uint64_t)0, any = 0;
    for (int w = 0; w < VB_BRICK_TEXELS / 64; ++w)
        all &= b->active[w], any |= b->active[w];
    return all == ~(uint64_t)0 ? 1 : any ? 0 : -1;
}

/* The active slots of a partly active brick's 512 (dense, slot order) to their room in out,
 * one after the other: the rank order, with no per-texel count. */
static void compact_brick(const vb_brick* b, const float* dense, float* out)
{
    float* o = out + 4 * (size_t)b->tangent_base;
    for (int w = 0; w < VB_BRICK_TEXELS / 64; ++w)
        for (uint64_t m = b->active[w]; m; m &= m - 1, o += 4)
            memcpy(o, &dense[4 * (64 * w + __builtin_ctzll(m))], 4 * sizeof(float));
}

static void bake_brick(void* p, size_t bi, int thread)
{
    bake_ctx* ctx = (bake_ctx*)p;
    const vb_brick* b = vb_volume_brick_const(ctx->vol, bi);
    vb_bake_stats* st = &ctx->thread_stats[thread];
    const int activity = brick_activity(b);
    if (activity < 0)
        return; /* no active texel: no tangent (issue 13) */
    float* out =
        activity ? ctx->out + 4 * (size_t)b->tangent_base : ctx->dense + (size_t)4 * VB_BRICK_TEXELS * (size_t)thread;
    memset(out, 0, 4 * VB_BRICK_TEXELS * sizeof(float));

    block* blk = &ctx->blocks[thread];
    gather(ctx->vol, b, blk);
    for (int row = 0; row < VB_BRICK_DIM * VB_BRICK_DIM; ++row) {
        int s0 = VB_BRICK_DIM * row;
        unsigned mask = (unsigned)(b->active[s0 >> 6] >> (s0 & 63)) & 0xffu;
        if (!mask)
            continue;
        int c0 = BIDX(PAD, PAD + (row & 7), PAD + (row >> 3));
        unsigned fast = ctx->fast_path ? central_lanes(blk, c0, mask, ctx->unaware) : 0;
        if (fast)
            bake_row_fast(ctx, blk, b, bi, s0, c0, fast, out, st);
        for (int i = 0; i < VB_BRICK_DIM; ++i)
            if (((mask & ~fast) >> i) & 1 && b->zone[s0 + i] != 0)
                bake_texel(ctx, blk, b, bi, s0 + i, out, st);
    }
    if (!activity)
        compact_brick(b, out, ctx->out);
}

/* ---- the vectorized fast path (SPEC §4; issue 13)
 * The same float formulas as bake_row_fast, written once over 8-lane vectors (GCC/Clang
 * vector extensions: one x-row of a brick per vector) and compiled twice: for the
 * baseline ISA (SSE2 on x86-64: each vector is two registers) and for AVX2, picked at
 * run time (kernel_pick).  Every operation is the scalar path's, in its order (IEEE
 * add, mul, div and sqrt round the same in every lane; -ffp-contract=off keeps FMA out),
 * and every decision is a mask and a blend, so each lane's bits are those of
 * bake_row_fast's lane: tests/unit/test_tangent.c proves it on random fields, zones,
 * transforms, normals and options, and tests/golden on every packing.
 *
 * It reads the brick and its 6 face neighbours in place (the central differences and
 * the interior test reach 1 texel along an axis, no edge or corner neighbour): no
 * padded block.  Texels it does not keep (next to a cut or the grid's edge, or marginal
 * in float) are marked and done afterwards in double, in place when no axis needs the lsq
 * fit or the --fill mean: 4 lanes a vector by edge_half where a half row has 2 or more
 * (the grid's y and z faces), else one by one by bake_texel_direct (the x faces and
 * cuts: one lane a half row); the rest by bake_texel on the full PAD-3 block, gathered
 * only for a brick that has any such texel.  A brick all active and of one zone (the
 * common case) tests no zone per row (uniform_rows): its rows' lanes come from a mask of
 * the neighbours' face texels, built once a brick.  A row with texels for the double path
 * is kept in a brick-sized stage until they are written (row_store), so that every line
 * of the output is streamed once: no line is streamed and then read back and written
 * again by the edge passes. */
#if (defined(__clang__) || (defined(__GNUC__) && __GNUC__ >= 12)) && !defined(VB_NO_SIMD) /* __builtin_shufflevector */
#define VB_SIMD 1
#if defined(__SSE2__)
#define VB_SIMD_STREAM 1
#include <immintrin.h>
#else
#define VB_SIMD_STREAM 0
#endif
typedef float vb_vf __attribute__((vector_size(32), aligned(4)));
typedef int32_t vb_vi __attribute__((vector_size(32), aligned(4)));

enum { NB_XM, NB_XP, NB_YM, NB_YP, NB_ZM, NB_ZP };

/* an absent neighbour: zone 0 (not present), u = v = 0 (never read for a difference) */
static const vb_brick g_zero_brick;

/* The rows of one field around row s0 of the brick: centre, -y, +y, -z, +z, and the
 * x-padded centre (x = -1 .. 8) for the x differences. */
typedef struct rows_f {
    const float *ym, *yp, *zm, *zp;
    float px[VB_BRICK_DIM + 2];
} rows_f;

typedef float vb_vf4 __attribute__((vector_size(16)));
static const vb_vi g_lane_bit = {1, 2, 4, 8, 16, 32, 64, 128};
/* a lane's shuffles: v shifted up a lane with e's first lane in lane 0, or down a lane
 * with e's in lane 7; SHUF: lanes of (a, b) by index (GCC >= 12 and Clang) */
#define SHUF(a, b, ...) __builtin_shufflevector(a, b, __VA_ARGS__)
#define SHIFT_UP(v, e) SHUF(v, e, 8, 0, 1, 2, 3, 4, 5, 6)
#define SHIFT_DOWN(v, e) SHUF(v, e, 1, 2, 3, 4, 5, 6, 7, 8)
/* helpers as macros and pointer arguments: a vector passed by value has an ABI that
 * differs between the two ISA variants (GCC's -Wpsabi) */
#define LOADV(var, p) memcpy(&(var), (p), sizeof(var))
#define BLEND(m, a, b) ((vb_vf)(((vb_vi)(a) & (m)) | ((vb_vi)(b) & ~(m)))) /* m ? a : b */

static inline __attribute__((always_inline)) unsigned lane_bits(const vb_vi* m) /* lanes of a mask */
{
#if VB_SIMD_STREAM
    vb_vf f = (vb_vf)*m;
    vb_vf4 lo = __builtin_shufflevector(f, f, 0, 1, 2, 3), hi = __builtin_shufflevector(f, f, 4, 5, 6, 7);
    return (unsigned)_mm_movemask_ps((__m128)lo) | (unsigned)_mm_movemask_ps((__m128)hi) << 4;
#else
    unsigned r = 0;
    for (int i = 0; i < VB_BRICK_DIM; ++i)
        r |= (unsigned)((*m)[i] & 1) << i;
    return r;
#endif
}

/* The bricks and slots of the rows -y, +y, -z, +z of row s0 = (y, z), picked once a row
 * for all three fields (an absent neighbour is g_zero_brick: no test). */
typedef struct row_nb {
    const vb_brick* src[4];
    int slot[4];
} row_nb;

static inline __attribute__((always_inline)) void row_neighbours(const vb_brick* b, const vb_brick* const nb[6], int y,
                                                                 int z, int s0, row_nb* r)
{
    r->src[0] = y > 0 ? b : nb[NB_YM], r->slot[0] = y > 0 ? s0 - 8 : s0 + 56;
    r->src[1] = y < 7 ? b : nb[NB_YP], r->slot[1] = y < 7 ? s0 + 8 : s0 - 56;
    r->src[2] = z > 0 ? b : nb[NB_ZM], r->slot[2] = z > 0 ? s0 - 64 : s0 + 448;
    r->src[3] = z < 7 ? b : nb[NB_ZP], r->slot[3] = z < 7 ? s0 + 64 : s0 - 448;
}

#define ROW_PTRS(ym, yp, zm, zp, rn, field)                                                                            \
    do {                                                                                                               \
        ym = &(rn)->src[0]->field[(rn)->slot[0]], yp = &(rn)->src[1]->field[(rn)->slot[1]];                            \
        zm = &(rn)->src[2]->field[(rn)->slot[2]], zp = &(rn)->src[3]->field[(rn)->slot[3]];                            \
    } while (0)

/* the counts of a brick's kept lanes, added once a brick */
typedef struct row_counts {
    uint64_t baked, negative, orthogonalized;
} row_counts;

/* The float tangents of 8 lanes (one row), and for the AVX-512 variant of 16 (two rows):
 * tangent_rows.inc, over each vector type. */
#define RT_L 8
#define RT_ATTR
#define RT_VF vb_vf
#define RT_VI vb_vi
#define RT(name) name##8
#define RT_EDGE(f, field) ((vb_vf){f ? nb[NB_XP]->field[s0] : nb[NB_XM]->field[s0 + 7]}) /* lane 0 only read */
#define RT_LOAD_ROWS(var, p, q) LOADV(var, p)
#define RT_SHIFT_UP(v, e) SHIFT_UP(v, e)
#define RT_SHIFT_DOWN(v, e) SHIFT_DOWN(v, e)
#define RT_LANE_BITS(m) lane_bits(&(m))
#define RT_BLEND(m, a, b) BLEND(m, a, b)
/* (t, w) a texel, transposed in registers: two texels a vector */
#define RT_TRANSPOSE(t0, t1, t2, w, pair)                                                                              \
    do {                                                                                                               \
        vb_vf p01 = SHUF(t0, t1, 0, 8, 1, 9, 2, 10, 3, 11), q01 = SHUF(t0, t1, 4, 12, 5, 13, 6, 14, 7, 15);            \
        vb_vf p23 = SHUF(t2, w, 0, 8, 1, 9, 2, 10, 3, 11), q23 = SHUF(t2, w, 4, 12, 5, 13, 6, 14, 7, 15);              \
        pair[0] = SHUF(p01, p23, 0, 1, 8, 9, 2, 3, 10, 11), pair[1] = SHUF(p01, p23, 4, 5, 12, 13, 6, 7, 14, 15);      \
        pair[2] = SHUF(q01, q23, 0, 1, 8, 9, 2, 3, 10, 11), pair[3] = SHUF(q01, q23, 4, 5, 12, 13, 6, 7, 14, 15);      \
    } while (0)
#include "tangent_rows.inc" /* #undefs its RT_* parameters */

#if defined(__x86_64__) || defined(__i386__)
#define VB_SIMD_WIDE 1
#define VB_TARGET_AVX512 __attribute__((target("avx2,avx512f,avx512vl,avx512bw,avx512dq")))
typedef float vb_vf16 __attribute__((vector_size(64), aligned(4)));
typedef int32_t vb_vi16 __attribute__((vector_size(64), aligned(4)));

static inline __attribute__((always_inline)) VB_TARGET_AVX512 unsigned lane_bits16(const vb_vi16* m)
{
    vb_vi lo = SHUF(*m, *m, 0, 1, 2, 3, 4, 5, 6, 7), hi = SHUF(*m, *m, 8, 9, 10, 11, 12, 13, 14, 15);
    return lane_bits(&lo) | lane_bits(&hi) << 8;
}

#define RT_L 16
#define RT_ATTR VB_TARGET_AVX512
#define RT_VF vb_vf16
#define RT_VI vb_vi16
#define RT(name) name##16
/* lanes 0 and 8: the neighbour's texels next to rows s0 and s0 + 8 (only those are read) */
#define RT_EDGE(f, field)                                                                                              \
    ((vb_vf16){f ? nb[NB_XP]->field[s0] : nb[NB_XM]->field[s0 + 7], 0, 0, 0, 0, 0, 0, 0,                               \
               f ? nb[NB_XP]->field[s0 + 8] : nb[NB_XM]->field[s0 + 15]})
/* two rows' loads, then one vector of them (a wide load of two narrow stores stalls) */
#define RT_LOAD_ROWS(var, p, q)                                                                                        \
    do {                                                                                                               \
        vb_vf lo_, hi_;                                                                                                \
        LOADV(lo_, p), LOADV(hi_, q);                                                                                  \
        var = SHUF(lo_, hi_, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);                                    \
    } while (0)
#define RT_SHIFT_UP(v, e) SHUF(v, e, 16, 0, 1, 2, 3, 4, 5, 6, 24, 8, 9, 10, 11, 12, 13, 14)
#define RT_SHIFT_DOWN(v, e) SHUF(v, e, 1, 2, 3, 4, 5, 6, 7, 16, 9, 10, 11, 12, 13, 14, 15, 24)
#define RT_LANE_BITS(m) lane_bits16(&(m))
#define RT_BLEND(m, a, b) ((vb_vf16)(((vb_vi16)(a) & (m)) | ((vb_vi16)(b) & ~(m))))
/* 16 texels: (t0, t1) and (t2, w) interleaved, then two of each a texel */
#define RT_TRANSPOSE(t0, t1, t2, w, pair)                                                                              \
    do {                                                                                                               \
        vb_vf16 p01 = SHUF(t0, t1, 0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23);                            \
        vb_vf16 q01 = SHUF(t0, t1, 8, 24, 9, 25, 10, 26, 11, 27, 12, 28, 13, 29, 14, 30, 15, 31);                      \
        vb_vf16 p23 = SHUF(t2, w, 0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23);                             \
        vb_vf16 q23 = SHUF(t2, w, 8, 24, 9, 25, 10, 26, 11, 27, 12, 28, 13, 29, 14, 30, 15, 31);                       \
        pair[0] = SHUF(p01, p23, 0, 1, 16, 17, 2, 3, 18, 19, 4, 5, 20, 21, 6, 7, 22, 23);                              \
        pair[1] = SHUF(p01, p23, 8, 9, 24, 25, 10, 11, 26, 27, 12, 13, 28, 29, 14, 15, 30, 31);                        \
        pair[2] = SHUF(q01, q23, 0, 1, 16, 17, 2, 3, 18, 19, 4, 5, 20, 21, 6, 7, 22, 23);                              \
        pair[3] = SHUF(q01, q23, 8, 9, 24, 25, 10, 11, 26, 27, 12, 13, 28, 29, 14, 15, 30, 31);                        \
    } while (0)
#include "tangent_rows.inc" /* #undefs its RT_* parameters */
#else
#define VB_SIMD_WIDE 0
#endif

/* Where a row's 32 floats go: a row with lanes `left` for the double path is kept in
 * stage (the edge passes write those lanes there; bake_brick_simd streams the staged rows
 * at the brick's end), any other is streamed to out: each line of out is written once. */
static inline __attribute__((always_inline)) void row_store(float* out, float* stage, uint64_t* staged, int s0,
                                                            const float row[4 * VB_BRICK_DIM], unsigned left,
                                                            int stream)
{
    if (left) {
        memcpy(&stage[4 * s0], row, 4 * VB_BRICK_DIM * sizeof(float));
        *staged |= (uint64_t)1 << (s0 >> 3);
        return;
    }
    float* o = &out[4 * s0];
#if VB_SIMD_STREAM
    /* streaming stores where out is 16-byte aligned (malloc's): they skip reading the
     * lines first, as a large memcpy does.  Correct with the rank storage (vb_brick_tangent):
     * out is here a whole-active brick's room, its slots in order at tangent_base, so a row
     * is 128 bytes of its own, 16-byte aligned with out (16 bytes a texel); a line shared
     * with the next brick's room gets disjoint bytes from each thread (a streaming store
     * writes only its own).  bake_brick_simd fences after its last one, and
     * vb_parallel_for's join orders that before any read of out. */
    if (stream) {
        for (int i = 0; i < 4 * VB_BRICK_DIM; i += 4) {
            vb_vf4 q;
            memcpy(&q, &row[i], sizeof(q));
            _mm_stream_ps(&o[i], (__m128)q);
        }
        return;
    }
#else
    (void)stream;
#endif
    memcpy(o, row, 4 * VB_BRICK_DIM * sizeof(float));
}

/* Bit y of m (8 bits) to bit 8 y: bits 0..6 by one multiply (their shifted copies never
 * meet, so no carry reaches a kept bit), bit 7 by a shift. */
static inline uint64_t spread_bytes(unsigned m)
{
    return (((uint64_t)(m & 0x7fu) * 0x0002040810204081ull) & 0x0101010101010101ull) | (uint64_t)(m >> 7) << 56;
}

/* The rows of a brick all of whose texels are active and in one zone (zone-unaware: all
 * present), the common case: a lane's zone test is needed only where a difference reads
 * across a face, so the 36 rows away from the y and z faces test only their lanes 0 and
 * 7 (one neighbour texel each), and the face rows a bit of a per-brick mask.  Returns 0,
 * having done nothing, for any other brick (simd_brick_body's general rows do it). */
static inline __attribute__((always_inline)) int
uniform_lanes(const bake_ctx* ctx, const vb_brick* b, const vb_brick* const nb[6], uint64_t row_lanes[VB_BRICK_DIM])
{
    const int unaware = ctx->unaware;
    const int32_t z0 = b->zone[0];
    uint64_t act = ~(uint64_t)0;
    for (int w = 0; w < VB_BRICK_TEXELS / 64; ++w)
        act &= b->active[w];
    if (z0 == 0 || act != ~(uint64_t)0)
        return 0;
    /* a neighbour's texel is "in the zone" as diff_kind's SAME: zone z0, or any present
     * one zone-unaware */
    const vb_vi zero_i = {0, 0, 0, 0, 0, 0, 0, 0}, zv0 = zero_i + z0;
#define IN_ZONE(zz) (unaware ? (zz) != zero_i : (zz) == zv0)
    vb_vi all = ~zero_i, zr;
    for (int r = 0; r < VB_BRICK_DIM * VB_BRICK_DIM; ++r) {
        LOADV(zr, &b->zone[VB_BRICK_DIM * r]);
        all &= IN_ZONE(zr);
    }
    if (lane_bits(&all) != 0xffu)
        return 0;
    /* the y and z faces: bit x + 8 z (y faces) or x + 8 y (z faces) of the neighbour's
     * face texel next to the brick's */
    uint64_t face[4] = {0, 0, 0, 0};
    static const int face_nb[4] = {NB_YM, NB_YP, NB_ZM, NB_ZP};
    static const int face_slot[4] = {56, 0, 448, 0}, face_step[4] = {64, 64, 8, 8};
    for (int f = 0; f < 4; ++f)
        for (int k = 0; k < VB_BRICK_DIM; ++k) {
            LOADV(zr, &nb[face_nb[f]]->zone[face_slot[f] + face_step[f] * k]);
            vb_vi m = IN_ZONE(zr);
            face[f] |= (uint64_t)lane_bits(&m) << (8 * k);
        }
    /* byte y of row_lanes[z]: the lanes of row (y, z) whose 6 neighbours are in the zone;
     * lanes 0 and 7 read the x neighbours' texels (zone-unaware: z0 != 0, any present) */
    for (int z = 0; z < VB_BRICK_DIM; ++z) {
        /* the x neighbours' columns next to slice z (x = 7 of -x, x = 0 of +x), lane y */
        vb_vi cm, cp;
        for (int y = 0; y < VB_BRICK_DIM; ++y)
            cm[y] = nb[NB_XM]->zone[64 * z + 8 * y + 7], cp[y] = nb[NB_XP]->zone[64 * z + 8 * y];
        vb_vi mm = IN_ZONE(cm), mp = IN_ZONE(cp);
        uint64_t t = 0x7e7e7e7e7e7e7e7eull | spread_bytes(lane_bits(&mm)) | spread_bytes(lane_bits(&mp)) << 7;
        t &= ~(uint64_t)0xff | ((face[0] >> (8 * z)) & 0xff);
        t &= ~((uint64_t)0xff << 56) | ((face[1] >> (8 * z)) & 0xff) << 56;
        row_lanes[z] = t;
    }
#undef IN_ZONE
    row_lanes[0] &= face[2];
    row_lanes[7] &= face[3];
    return 1;
}

/* uniform_lanes' bricks, a row a vector. */
static inline __attribute__((always_inline)) int uniform_rows(const bake_ctx* ctx, const vb_brick* b,
                                                              const vb_brick* const nb[6], float* out, float* stage,
                                                              uint64_t* staged, uint64_t slow[8], row_counts* n,
                                                              int stream)
{
    uint64_t row_lanes[VB_BRICK_DIM];
    if (!uniform_lanes(ctx, b, nb, row_lanes))
        return 0;
    for (int z = 0; z < VB_BRICK_DIM; ++z) {
        uint64_t left_z = 0;
        for (int y = 0; y < VB_BRICK_DIM; ++y) {
            const int s0 = VB_BRICK_DIM * (y + VB_BRICK_DIM * z);
            const unsigned inner = (unsigned)(row_lanes[z] >> (8 * y)) & 0xffu;
            row_nb rn;
            vb_vf pair[4];
            row_neighbours(b, nb, y, z, s0, &rn);
            const unsigned left = 0xffu & ~row_tangents8(ctx, b, nb, s0, &rn, NULL, inner, pair, n);
            row_store(out, stage, staged, s0, (const float*)pair, left, stream);
            left_z |= (uint64_t)left << (8 * y);
        }
        slow[z] |= left_z;
    }
    return 1;
}

#if VB_SIMD_WIDE
/* uniform_lanes' bricks, the rows y and y + 1 a vector (16 slots from s0): the AVX-512
 * variant's (a function of that target: GCC lowers a 64-byte vector's comparisons lane by
 * lane in any function compiled without it, even one inlined into it later). */
VB_TARGET_AVX512 static int uniform_rows_wide(const bake_ctx* ctx, const vb_brick* b, const vb_brick* const nb[6],
                                              float* out, float* stage, uint64_t* staged, uint64_t slow[8],
                                              row_counts* n, int stream)
{
    uint64_t row_lanes[VB_BRICK_DIM];
    if (!uniform_lanes(ctx, b, nb, row_lanes))
        return 0;
    for (int z = 0; z < VB_BRICK_DIM; ++z) {
        uint64_t left_z = 0;
        for (int y = 0; y < VB_BRICK_DIM; y += 2) {
            const int s0 = VB_BRICK_DIM * (y + VB_BRICK_DIM * z);
            const unsigned inner = (unsigned)(row_lanes[z] >> (8 * y)) & 0xffffu;
            row_nb rn[2];
            vb_vf16 pair[4];
            row_neighbours(b, nb, y, z, s0, &rn[0]);
            row_neighbours(b, nb, y + 1, z, s0 + VB_BRICK_DIM, &rn[1]);
            const unsigned left = 0xffffu & ~row_tangents16(ctx, b, nb, s0, rn, NULL, inner, pair, n);
            row_store(out, stage, staged, s0, (const float*)&pair[0], left & 0xffu, stream);
            row_store(out, stage, staged, s0 + VB_BRICK_DIM, (const float*)&pair[2], left >> 8, stream);
            left_z |= (uint64_t)left << (8 * y);
        }
        slow[z] |= left_z;
    }
    return 1;
}
#endif

/* One brick: writes the 512 texel slots (zeros where not kept) to out, or for a row with
 * texels left to stage (row_store), and sets in slow[] the active present texels the
 * double path must do.  nb: the 6 face neighbours, g_zero_brick where absent.  The body of
 * both ISA variants. */
static inline __attribute__((always_inline)) void simd_brick_body(const bake_ctx* ctx, const vb_brick* b,
                                                                  const vb_brick* const nb[6], float* out, float* stage,
                                                                  uint64_t* staged, uint64_t slow[8], vb_bake_stats* st,
                                                                  int wide)
{
    const int unaware = ctx->unaware;
    row_counts n = {0, 0, 0};
#if VB_SIMD_STREAM
    const int stream = out != stage && ((uintptr_t)out & 15) == 0; /* never into the stack's stage */
#else
    const int stream = 0;
#endif
#if VB_SIMD_WIDE
    const int uniform = wide ? uniform_rows_wide(ctx, b, nb, out, stage, staged, slow, &n, stream)
                             : uniform_rows(ctx, b, nb, out, stage, staged, slow, &n, stream);
#else
    (void)wide;
    const int uniform = uniform_rows(ctx, b, nb, out, stage, staged, slow, &n, stream);
#endif
    if (!uniform)
        for (int s0 = 0; s0 < VB_BRICK_TEXELS; s0 += VB_BRICK_DIM) {
            unsigned act = (unsigned)(b->active[s0 >> 6] >> (s0 & 63)) & 0xffu;
            if (!act) {
                memset(&out[4 * s0], 0, 4 * VB_BRICK_DIM * sizeof(float));
                continue;
            }
            row_nb rn;
            row_neighbours(b, nb, (s0 >> 3) & 7, s0 >> 6, s0, &rn);
            /* zones: the interior lanes (bake_row_fast's central_lanes) */
            const int32_t *z_ym, *z_yp, *z_zm, *z_zp;
            ROW_PTRS(z_ym, z_yp, z_zm, z_zp, &rn, zone);
            vb_vi zc, zxm, zxp, zym, zyp, zzm, zzp, zero_i = {0, 0, 0, 0, 0, 0, 0, 0}, edge;
            LOADV(zc, &b->zone[s0]);
            edge = (vb_vi){nb[NB_XM]->zone[s0 + 7]}; /* SHIFT_* read lane 0 only */
            zxm = SHIFT_UP(zc, edge);
            edge = (vb_vi){nb[NB_XP]->zone[s0]};
            zxp = SHIFT_DOWN(zc, edge);
            LOADV(zym, z_ym), LOADV(zyp, z_yp), LOADV(zzm, z_zm), LOADV(zzp, z_zp);
            vb_vi inner;
            if (unaware)
                inner = (zxp != zero_i) & (zxm != zero_i) & (zyp != zero_i) & (zym != zero_i) & (zzp != zero_i) &
                        (zzm != zero_i);
            else
                inner = (zxp == zc) & (zxm == zc) & (zyp == zc) & (zym == zc) & (zzp == zc) & (zzm == zc);
            vb_vi actv = zero_i + (int32_t)act;
            actv = (actv & g_lane_bit) != zero_i;
            vb_vi present = (zc != zero_i) & actv;
            inner &= present;
            const unsigned todo = lane_bits(&present); /* the double path takes what is not kept */
            vb_vf pair[4];
            unsigned left = todo;
            if (lane_bits(&inner)) {
                left &= ~row_tangents8(ctx, b, nb, s0, &rn, &inner, 0xffu, pair, &n);
            } else {
                memset(pair, 0, sizeof(pair));
            }
            row_store(out, stage, staged, s0, (const float*)pair, left, stream);
            slow[s0 >> 6] |= (uint64_t)left << (s0 & 63);
        }
    st->baked += n.baked;
    st->handedness_negative += n.negative;
    st->orthogonalized += n.orthogonalized;
}
#undef ROW_PTRS
#undef LOADV
#undef BLEND
#undef SHUF
#undef SHIFT_UP
#undef SHIFT_DOWN

/* ---- the edge texels in double, 4 lanes a vector (issue 13)
 * The texels the float path leaves (next to a cut or the grid's edge, or marginal in
 * float) whose axes need neither the lsq fit nor the --fill mean: bake_texel's rules on
 * the brick and its 6 face neighbours read in place, for half a row (4 lanes) at a time.
 * Every stencil kind's difference is computed in every lane and the lane's kind selects
 * one (masks, no per-lane branch); then tangent_from_diffs and texel_finish as mask
 * arithmetic.  Each lane's value is made by the same double operations in the same
 * order as the scalar path's (diff_apply, tangent_math.inc; IEEE add, mul, div, sqrt and
 * the conversions round the same in every lane), so the same bits, and the same counts:
 * tests/unit/test_tangent.c kernels_bit_identical. */
typedef double vb_vd4 __attribute__((vector_size(32), aligned(8)));
typedef int64_t vb_vl4 __attribute__((vector_size(32), aligned(8)));
typedef float vb_vf4u __attribute__((vector_size(16), aligned(4)));
typedef int32_t vb_vi4 __attribute__((vector_size(16), aligned(4)));

#define LOADV(var, p) memcpy(&(var), (p), sizeof(var))
#define BLEND_D(m, a, b) ((vb_vd4)(((vb_vl4)(a) & (m)) | ((vb_vl4)(b) & ~(m)))) /* m ? a : b */
#define SEL_D(m, a) ((vb_vl4)(a) & (m))                                         /* m ? a : +0 (bits) */
#define WIDEN(m) __builtin_convertvector((m), vb_vl4)                           /* a 32-bit mask to 64 */
#define NARROW(m) __builtin_convertvector((m), vb_vi4)
#define TO_D(f) __builtin_convertvector((f), vb_vd4)
#define FINITE_D(x) ((((vb_vl4)(x)) & INT64_MAX) < (int64_t)0x7ff0000000000000LL)

static inline __attribute__((always_inline)) unsigned bits4(const vb_vi4* m)
{
    return (unsigned)((*m)[0] & 1) | (unsigned)((*m)[1] & 1) << 1 | (unsigned)((*m)[2] & 1) << 2 |
           (unsigned)((*m)[3] & 1) << 3;
}

/* The 4 lanes' stencils (za, ua, va: zone, u, v at c-2e .. c+2e along each axis; index 2
 * the texel itself) to their texels `slot`, for the lanes `lanes`: returns the lanes
 * baked (the others need the padded block: bake_texel). */
static inline __attribute__((always_inline)) unsigned edge_finish(const bake_ctx* ctx, const vb_brick* b, size_t bi,
                                                                  const vb_vi4 za[3][5], const vb_vf4u ua[3][5],
                                                                  const vb_vf4u va[3][5], const int slot[4],
                                                                  unsigned lanes, float* out, vb_bake_stats* st)
{
    const vb_vi4 zc = za[0][2], zero4 = {0, 0, 0, 0};
    const int unaware = ctx->unaware, so2 = ctx->seam_order >= 2;
    const int lsq = ctx->seam_order == VB_SEAM_LSQ, fill = ctx->opt->fill != VB_FILL_NONE;
    vb_vi4 bad = zero4, one_sided = zero4, missing = zero4;
    vb_vd4 du[3], dv[3];
    for (int a = 0; a < 3; ++a) {
        /* diff_kind's rules as masks */
#define SAME4(zz) (unaware ? ((zz) != zero4) : ((zz) == zc))
        const vb_vi4 fwd = SAME4(za[a][3]), bwd = SAME4(za[a][1]);
        const vb_vi4 f2 = so2 ? SAME4(za[a][4]) : zero4, b2 = so2 ? SAME4(za[a][0]) : zero4;
#undef SAME4
        const vb_vi4 cen = fwd & bwd, fo = fwd & ~bwd, bo = bwd & ~fwd, mis = ~(fwd | bwd);
        const vb_vi4 mf2 = fo & f2, mf1 = fo & ~f2, mb2 = bo & b2, mb1 = bo & ~b2;
        if (lsq) /* bake_texel's lsq and fill conditions: the block path's texels */
            bad |= mf1 | mb1;
        if (fill)
            bad |= mis;
        one_sided |= fo | bo;
        missing |= mis;
        const vb_vl4 wc = WIDEN(cen), wf1 = WIDEN(mf1), wb1 = WIDEN(mb1), wf2 = WIDEN(mf2), wb2 = WIDEN(mb2);
        /* every lane central (the axes along a face of the texels next to it): the one
         * formula, the value the selection below would give */
        const int all_central = bits4(&cen) == 0xfu;
        for (int f = 0; f < 2; ++f) {
            const vb_vf4u* fl = f ? va[a] : ua[a];
            if (all_central) {
                const vb_vd4 r = (TO_D(fl[3]) - TO_D(fl[1])) * 0.5;
                if (f)
                    dv[a] = r;
                else
                    du[a] = r;
                continue;
            }
            /* diff_apply's formulas (tangent_math.inc), each in its order; missing: +0 */
            const vb_vd4 m2 = TO_D(fl[0]), m1 = TO_D(fl[1]), c0 = TO_D(fl[2]), p1 = TO_D(fl[3]), p2 = TO_D(fl[4]);
            const vb_vd4 r_c = (p1 - m1) * 0.5, r_f1 = p1 - c0, r_b1 = c0 - m1;
            const vb_vd4 r_f2 = (-3.0 * c0 + 4.0 * p1 - p2) * 0.5, r_b2 = (3.0 * c0 - 4.0 * m1 + m2) * 0.5;
            const vb_vd4 r =
                (vb_vd4)(SEL_D(wc, r_c) | SEL_D(wf1, r_f1) | SEL_D(wb1, r_b1) | SEL_D(wf2, r_f2) | SEL_D(wb2, r_b2));
            if (f)
                dv[a] = r;
            else
                du[a] = r;
        }
    }
    const unsigned done = lanes & ~bits4(&bad);
    if (!done)
        return 0;

    /* tangent_from_diffs */
    const double* G = ctx->grad;
    const vb_vl4 zl = {0, 0, 0, 0};
    const vb_vd4 gu0 = G[0] * du[0] + G[1] * du[1] + G[2] * du[2];
    const vb_vd4 gu1 = G[3] * du[0] + G[4] * du[1] + G[5] * du[2];
    const vb_vd4 gu2 = G[6] * du[0] + G[7] * du[1] + G[8] * du[2];
    const vb_vd4 gv0 = G[0] * dv[0] + G[1] * dv[1] + G[2] * dv[2];
    const vb_vd4 gv1 = G[3] * dv[0] + G[4] * dv[1] + G[5] * dv[2];
    const vb_vd4 gv2 = G[6] * dv[0] + G[7] * dv[1] + G[8] * dv[2];
    const vb_vd4 guu = gu0 * gu0 + gu1 * gu1 + gu2 * gu2;
    const vb_vl4 valid_u = (guu > 0.0) & FINITE_D(guu);
    vb_vd4 t0 = gu0, t1 = gu1, t2 = gu2;
    vb_vl4 fallback = zl;
    if (ctx->opt->tangent != VB_TANGENT_GRADU) {
        const vb_vd4 gvv = gv0 * gv0 + gv1 * gv1 + gv2 * gv2, guv = gu0 * gv0 + gu1 * gv1 + gu2 * gv2;
        const vb_vd4 det = guu * gvv - guv * guv;
        /* vb__tm_dpdu_defined_d with margin 1 */
        const vb_vl4 def = FINITE_D(det) & (gvv > 0.0) & (det > 1.0 * (double)VB_TM_DPDU_PARALLEL_SIN2 * guu * gvv);
        t0 = BLEND_D(def, gvv * gu0 - guv * gv0, gu0);
        t1 = BLEND_D(def, gvv * gu1 - guv * gv1, gu1);
        t2 = BLEND_D(def, gvv * gu2 - guv * gv2, gu2);
        fallback = valid_u & ~def;
    }
    vb_vl4 has = zl, ortho_ok = zl, ortho_bad = zl;
    vb_vd4 n0 = {0, 0, 0, 0}, n1 = n0, n2 = n0;
    if (b->normal) {
        static const float none[3] = {0.0f, 0.0f, 0.0f}; /* off the active set */
        const float* nr[4];
        vb_vf4u m0 = {0, 0, 0, 0}, m1 = m0, m2 = m0;
        for (int i = 0; i < 4; ++i) {
            const float* q = vb_brick_normal(b, slot[i]);
            nr[i] = q ? q : none;
            m0[i] = nr[i][0], m1[i] = nr[i][1], m2[i] = nr[i][2];
        }
        has = WIDEN(~((m0 == 0.0f) & (m1 == 0.0f) & (m2 == 0.0f)));
#ifndef NDEBUG
        for (int i = 0; i < 4; ++i)
            assert(!((done >> i) & 1) || vb__tm_unit_or_none_f(nr[i])); /* tangent_from_diffs' contract */
#endif
        n0 = TO_D(m0), n1 = TO_D(m1), n2 = TO_D(m2);
        const vb_vd4 nn = n0 * n0 + n1 * n1 + n2 * n2;
        vb_vd4 len;
        for (int i = 0; i < 4; ++i)
            len[i] = sqrt(nn[i]); /* -fno-math-errno: the correctly rounded instruction */
        n0 = n0 / len, n1 = n1 / len, n2 = n2 / len;
    }
    vb_vd4 tt = t0 * t0 + t1 * t1 + t2 * t2;
    const vb_vl4 valid_t = (tt > 0.0) & FINITE_D(tt);
    if (b->normal && ctx->opt->orthogonalize != VB_ORTHO_OFF) {
        /* vb__tm_orthogonalize_d, vb__tm_ortho_defined_d with margin 1 */
        const vb_vd4 tn = t0 * n0 + t1 * n1 + t2 * n2;
        const vb_vd4 o0 = t0 - tn * n0, o1 = t1 - tn * n1, o2 = t2 - tn * n2;
        const vb_vd4 to = o0 * o0 + o1 * o1 + o2 * o2;
        const vb_vl4 odef = to > 1.0 * (double)VB_TM_ORTHO_PARALLEL_SIN2 * tt;
        ortho_bad = has & ~odef;
        ortho_ok = valid_u & valid_t & has & odef;
        t0 = BLEND_D(has, o0, t0), t1 = BLEND_D(has, o1, t1), t2 = BLEND_D(has, o2, t2);
        tt = BLEND_D(has, to, tt);
    }
    vb_vd4 len;
    for (int i = 0; i < 4; ++i)
        len[i] = sqrt(tt[i]);
    const vb_vd4 inv = 1.0 / len;
    vb_vd4 w = {1.0, 1.0, 1.0, 1.0};
    if (b->normal) { /* vb__tm_handedness_d */
        const vb_vd4 c0 = n1 * t2 - n2 * t1, c1 = n2 * t0 - n0 * t2, c2 = n0 * t1 - n1 * t0;
        vb_vd4 sd = c0 * gv0 + c1 * gv1 + c2 * gv2;
        if (ctx->opt->uv_origin == VB_UV_TOP_LEFT)
            sd = -sd;
        w = BLEND_D(has & (sd < 0.0), -w, w);
    }
    const vb_vf4u o0 = __builtin_convertvector(t0 * inv, vb_vf4u), o1 = __builtin_convertvector(t1 * inv, vb_vf4u),
                  o2 = __builtin_convertvector(t2 * inv, vb_vf4u), o3 = __builtin_convertvector(w, vb_vf4u);
    const vb_vi4 fin = (((vb_vi4)o0 & 0x7fffffff) < 0x7f800000) & (((vb_vi4)o1 & 0x7fffffff) < 0x7f800000) &
                       (((vb_vi4)o2 & 0x7fffffff) < 0x7f800000);
    const vb_vi4 degm = ~NARROW(valid_u & valid_t & ~ortho_bad) | ~fin, negm = o3 < 0.0f;
    const vb_vi4 fbm = NARROW(fallback), orm = NARROW(ortho_ok);
    const unsigned deg = bits4(&degm) & done;

    /* texel_finish */
    for (unsigned m = done; m; m &= m - 1) {
        const int i = __builtin_ctz(m), s = slot[i];
        float* o = &out[4 * s];
        if ((deg >> i) & 1) {
            o[0] = o[1] = o[2] = o[3] = 0.0f;
            ctx->degenerate[8 * bi + (s >> 6)] |= (uint64_t)1 << (s & 63);
        } else {
            o[0] = o0[i], o[1] = o1[i], o[2] = o2[i], o[3] = o3[i];
        }
    }
    st->baked += (uint64_t)__builtin_popcount(done);
    st->one_sided += (uint64_t)__builtin_popcount(done & bits4(&one_sided));
    st->filled += (uint64_t)__builtin_popcount(done & bits4(&missing));
    st->degenerate += (uint64_t)__builtin_popcount(deg);
    st->dpdu_fallback += (uint64_t)__builtin_popcount(done & bits4(&fbm));
    st->orthogonalized += (uint64_t)__builtin_popcount(done & bits4(&orm));
    st->handedness_negative += (uint64_t)__builtin_popcount(done & ~deg & bits4(&negm));
    return done;
}

/* Lanes `lanes` (bit i: x = 4h + i) of row s0. */
static inline __attribute__((always_inline)) unsigned edge_half(const bake_ctx* ctx, const vb_brick* b,
                                                                const vb_brick* const nb[6], size_t bi, int s0, int h,
                                                                unsigned lanes, float* out, vb_bake_stats* st)
{
    static const int step[3] = {1, VB_BRICK_DIM, VB_BRICK_DIM * VB_BRICK_DIM};
    const int q[3] = {0, (s0 >> 3) & 7, s0 >> 6}, sh = s0 + 4 * h;
    /* the stencils' 5 texels c-2e .. c+2e along each axis, 4 lanes each: x from the row
     * padded with 2 of each x neighbour's, y and z rows from the brick or a neighbour */
    vb_vi4 za[3][5];
    vb_vf4u ua[3][5], va[3][5];
    {
        int32_t pz[12];
        float pu[12], pv[12];
        const vb_brick *xm = nb[NB_XM], *xp = nb[NB_XP];
        pz[0] = xm->zone[s0 + 6], pz[1] = xm->zone[s0 + 7], pz[10] = xp->zone[s0], pz[11] = xp->zone[s0 + 1];
        pu[0] = xm->u[s0 + 6], pu[1] = xm->u[s0 + 7], pu[10] = xp->u[s0], pu[11] = xp->u[s0 + 1];
        pv[0] = xm->v[s0 + 6], pv[1] = xm->v[s0 + 7], pv[10] = xp->v[s0], pv[11] = xp->v[s0 + 1];
        memcpy(&pz[2], &b->zone[s0], VB_BRICK_DIM * sizeof(int32_t));
        memcpy(&pu[2], &b->u[s0], VB_BRICK_DIM * sizeof(float));
        memcpy(&pv[2], &b->v[s0], VB_BRICK_DIM * sizeof(float));
        for (int o = 0; o < 5; ++o) {
            LOADV(za[0][o], &pz[4 * h + o]);
            LOADV(ua[0][o], &pu[4 * h + o]);
            LOADV(va[0][o], &pv[4 * h + o]);
        }
    }
    for (int a = 1; a < 3; ++a)
        for (int o = 0; o < 5; ++o) {
            const int c = q[a] + o - 2;
            const vb_brick* src = b;
            int t = sh + (o - 2) * step[a];
            if (c < 0)
                src = nb[2 * a], t += VB_BRICK_DIM * step[a];
            else if (c >= VB_BRICK_DIM)
                src = nb[2 * a + 1], t -= VB_BRICK_DIM * step[a];
            LOADV(za[a][o], &src->zone[t]);
            LOADV(ua[a][o], &src->u[t]);
            LOADV(va[a][o], &src->v[t]);
        }
    const int slot[4] = {sh, sh + 1, sh + 2, sh + 3};
    return edge_finish(ctx, b, bi, (const vb_vi4(*)[5])za, (const vb_vf4u(*)[5])ua, (const vb_vf4u(*)[5])va, slot,
                       lanes, out, st);
}

/* Lanes `lanes` (bit j: y = y0 + j) of the column x of slice z: the x faces and cuts,
 * one lane a half row, taken 4 rows at a time. */
static inline __attribute__((always_inline)) unsigned edge_column(const bake_ctx* ctx, const vb_brick* b,
                                                                  const vb_brick* const nb[6], size_t bi, int x, int y0,
                                                                  int z, unsigned lanes, float* out, vb_bake_stats* st)
{
    vb_vi4 za[3][5];
    vb_vf4u ua[3][5], va[3][5];
    int slot[4];
    for (int j = 0; j < 4; ++j)
        slot[j] = x + VB_BRICK_DIM * (y0 + j) + VB_BRICK_DIM * VB_BRICK_DIM * z;
    for (int o = 0; o < 5; ++o) { /* x and z: each lane's texel where it lies */
        int cx = x + o - 2, dx = o - 2, cz = z + o - 2, dz = 64 * (o - 2);
        const vb_brick *sx = b, *sz = b;
        if (cx < 0)
            sx = nb[NB_XM], dx += VB_BRICK_DIM;
        else if (cx >= VB_BRICK_DIM)
            sx = nb[NB_XP], dx -= VB_BRICK_DIM;
        if (cz < 0)
            sz = nb[NB_ZM], dz += VB_BRICK_TEXELS;
        else if (cz >= VB_BRICK_DIM)
            sz = nb[NB_ZP], dz -= VB_BRICK_TEXELS;
        for (int j = 0; j < 4; ++j) {
            za[0][o][j] = sx->zone[slot[j] + dx], ua[0][o][j] = sx->u[slot[j] + dx], va[0][o][j] = sx->v[slot[j] + dx];
            za[2][o][j] = sz->zone[slot[j] + dz], ua[2][o][j] = sz->u[slot[j] + dz], va[2][o][j] = sz->v[slot[j] + dz];
        }
    }
    { /* y: the column y0 - 2 .. y0 + 5, lane j's offset o at k = j + o */
        int32_t cz[8];
        float cu[8], cv[8];
        for (int k = 0; k < 8; ++k) {
            int c = y0 - 2 + k, t = x + VB_BRICK_DIM * c + VB_BRICK_DIM * VB_BRICK_DIM * z;
            const vb_brick* src = b;
            if (c < 0)
                src = nb[NB_YM], t += VB_BRICK_DIM * VB_BRICK_DIM;
            else if (c >= VB_BRICK_DIM)
                src = nb[NB_YP], t -= VB_BRICK_DIM * VB_BRICK_DIM;
            cz[k] = src->zone[t], cu[k] = src->u[t], cv[k] = src->v[t];
        }
        for (int o = 0; o < 5; ++o) {
            LOADV(za[1][o], &cz[o]);
            LOADV(ua[1][o], &cu[o]);
            LOADV(va[1][o], &cv[o]);
        }
    }
    return edge_finish(ctx, b, bi, (const vb_vi4(*)[5])za, (const vb_vf4u(*)[5])ua, (const vb_vf4u(*)[5])va, slot,
                       lanes, out, st);
}
#undef BLEND_D
#undef SEL_D
#undef WIDEN
#undef NARROW
#undef TO_D
#undef FINITE_D

/* The slow texels of a brick that edge_half can do, in place (the others stay in slow). */
static inline __attribute__((always_inline)) void simd_edges_body(const bake_ctx* ctx, const vb_brick* b,
                                                                  const vb_brick* const nb[6], size_t bi, float* out,
                                                                  uint64_t slow[8], vb_bake_stats* st)
{
    for (int row = 0; row < VB_BRICK_DIM * VB_BRICK_DIM; ++row) {
        const int s0 = VB_BRICK_DIM * row;
        if (!slow[s0 >> 6]) { /* a slice with none: its 8 rows at once */
            row += VB_BRICK_DIM - 1;
            continue;
        }
        const unsigned m = (unsigned)(slow[s0 >> 6] >> (s0 & 63)) & 0xffu;
        if (!m)
            continue;
        /* a half with one such lane (the x faces and cuts: lane 0 or 7) costs less
         * texel by texel (bake_texel_direct, measured in callgrind instructions) */
        unsigned done = 0;
        if (__builtin_popcount(m & 0xfu) >= 2)
            done |= edge_half(ctx, b, nb, bi, s0, 0, m & 0xfu, out, st);
        if (__builtin_popcount(m >> 4) >= 2)
            done |= edge_half(ctx, b, nb, bi, s0, 1, m >> 4, out, st) << 4;
        slow[s0 >> 6] &= ~((uint64_t)done << (s0 & 63));
    }
    for (int z = 0; z < VB_BRICK_DIM; ++z) { /* what is left: 4 rows of a column at a time */
        const uint64_t w = slow[z];
        if (!w)
            continue;
        uint64_t done = 0;
        for (int x = 0; x < VB_BRICK_DIM; ++x) {
            const uint64_t c = (w >> x) & 0x0101010101010101ull; /* bit 8y: (x, y) */
            if (!c)
                continue;
            for (int y0 = 0; y0 < VB_BRICK_DIM; y0 += 4) {
                const unsigned lanes = (unsigned)((c >> (8 * y0)) & 1) | (unsigned)((c >> (8 * y0 + 7)) & 2) |
                                       (unsigned)((c >> (8 * y0 + 14)) & 4) | (unsigned)((c >> (8 * y0 + 21)) & 8);
                if (__builtin_popcount(lanes) < 2)
                    continue;
                const unsigned d = edge_column(ctx, b, nb, bi, x, y0, z, lanes, out, st);
                for (int j = 0; j < 4; ++j)
                    done |= (uint64_t)((d >> j) & 1) << (x + VB_BRICK_DIM * (y0 + j));
            }
        }
        slow[z] &= ~done;
    }
}
#undef LOADV

/* A brick's float rows, then its edge texels in double (into the staged rows: the rows
 * holding such texels are not in out yet). */
static inline __attribute__((always_inline)) void simd_brick_all(const bake_ctx* ctx, const vb_brick* b,
                                                                 const vb_brick* const nb[6], size_t bi, float* out,
                                                                 float* stage, uint64_t* staged, uint64_t slow[8],
                                                                 vb_bake_stats* st, int wide)
{
    simd_brick_body(ctx, b, nb, out, stage, staged, slow, st, wide);
    simd_edges_body(ctx, b, nb, bi, stage, slow, st);
}

static void simd_brick_base(const bake_ctx* ctx, const vb_brick* b, const vb_brick* const nb[6], size_t bi, float* out,
                            float* stage, uint64_t* staged, uint64_t slow[8], vb_bake_stats* st)
{
    simd_brick_all(ctx, b, nb, bi, out, stage, staged, slow, st, 0);
}

#if defined(__x86_64__) || defined(__i386__)
#define VB_SIMD_AVX2 1
__attribute__((target("avx2"))) static void simd_brick_avx2(const bake_ctx* ctx, const vb_brick* b,
                                                            const vb_brick* const nb[6], size_t bi, float* out,
                                                            float* stage, uint64_t* staged, uint64_t slow[8],
                                                            vb_bake_stats* st)
{
    simd_brick_all(ctx, b, nb, bi, out, stage, staged, slow, st, 0);
}
#define VB_SIMD_AVX512 1
VB_TARGET_AVX512 static void simd_brick_avx512(const bake_ctx* ctx, const vb_brick* b, const vb_brick* const nb[6],
                                               size_t bi, float* out, float* stage, uint64_t* staged, uint64_t slow[8],
                                               vb_bake_stats* st)
{
    simd_brick_all(ctx, b, nb, bi, out, stage, staged, slow, st, 1);
}
#endif

/* bake_texel without the padded block, for a texel none of whose axes takes the lsq fit
 * or the --fill neighbors mean (those read edge and corner neighbours): every other rule
 * reads at most 2 texels along one axis, i.e. the brick and its 6 face neighbours, read
 * here in place.  Each axis's 5 texels c-2e .. c+2e are read where they lie (copied to a
 * line where they cross into a neighbour), then the same diff_kind, diff_apply and
 * texel_finish as bake_texel run on them: the same values in the same operations, so the
 * same bits.  Returns 0, having changed
 * nothing, for a texel that needs the block (bake_texel then does it).  nb: as
 * simd_brick_body's (g_zero_brick where absent). */
static int bake_texel_direct(bake_ctx* ctx, const vb_brick* b, const vb_brick* const nb[6], size_t bi, int s,
                             float* out, vb_bake_stats* st)
{
    static const int step[3] = {1, VB_BRICK_DIM, VB_BRICK_DIM * VB_BRICK_DIM};
    const int q[3] = {s & 7, (s >> 3) & 7, s >> 6};
    const int32_t z = b->zone[s];
    const int lsq = ctx->seam_order == VB_SEAM_LSQ, fill = ctx->opt->fill != VB_FILL_NONE;
    int32_t zl[3][5];
    float ul[3][5], vl[3][5];
    const int32_t* zp[3];
    const float *up[3], *vp[3];
    int kind[3], stride[3];
    for (int a = 0; a < 3; ++a) {
        const int inside = q[a] >= 2 && q[a] < VB_BRICK_DIM - 2;
        if (inside) { /* the 5 texels are the brick's: read in place */
            zp[a] = &b->zone[s], up[a] = &b->u[s], vp[a] = &b->v[s], stride[a] = step[a];
        } else {
            zp[a] = &zl[a][2], up[a] = &ul[a][2], vp[a] = &vl[a][2], stride[a] = 1;
        }
        for (int o = -2; o <= 2 && !inside; ++o) {
            int c = q[a] + o;
            const vb_brick* src = b;
            if (c < 0)
                src = nb[2 * a], c += VB_BRICK_DIM;
            else if (c >= VB_BRICK_DIM)
                src = nb[2 * a + 1], c -= VB_BRICK_DIM;
            int t = s + (c - q[a]) * step[a];
            zl[a][o + 2] = src->zone[t], ul[a][o + 2] = src->u[t], vl[a][o + 2] = src->v[t];
        }
        kind[a] = diff_kind(zp[a], stride[a], z, ctx->unaware, ctx->seam_order);
        /* bake_texel's lsq and fill conditions */
        if ((lsq && (kind[a] == D_FWD1 || kind[a] == D_BWD1)) || (kind[a] == D_MISSING && fill))
            return 0;
    }
    double du[3], dv[3];
    int one_sided = 0, missing = 0;
    for (int a = 0; a < 3; ++a) {
        if (kind[a] == D_MISSING) { /* --fill none keeps it 0 (SPEC §4) */
            missing = 1;
            du[a] = dv[a] = 0.0;
            continue;
        }
        one_sided |= kind[a] != D_CENTRAL;
        du[a] = diff_apply(kind[a], up[a], stride[a]);
        dv[a] = diff_apply(kind[a], vp[a], stride[a]);
    }
    texel_finish(ctx, b, bi, s, du, dv, one_sided, missing, out, st);
    return 1;
}

static void bake_brick_simd(void* p, size_t bi, int thread)
{
    bake_ctx* ctx = (bake_ctx*)p;
    const vb_brick* b = vb_volume_brick_const(ctx->vol, bi);
    const int activity = brick_activity(b);
    if (activity < 0)
        return; /* no active texel: no tangent (issue 13) */
    /* counts per brick, added once: no cache line written by two threads per texel */
    vb_bake_stats st;
    memset(&st, 0, sizeof(st));
    const vb_brick* nb[6];
    for (int a = 0; a < 3; ++a) {
        int d[3] = {0, 0, 0};
        d[a] = -VB_BRICK_DIM;
        nb[2 * a] = brick_or_null(ctx->vol, find_at(ctx->vol, b->origin, d[0], d[1], d[2]));
        d[a] = VB_BRICK_DIM;
        nb[2 * a + 1] = brick_or_null(ctx->vol, find_at(ctx->vol, b->origin, d[0], d[1], d[2]));
    }
    for (int i = 0; i < 6; ++i)
        nb[i] = nb[i] ? nb[i] : &g_zero_brick;
    /* the y and z faces the rows read from the neighbours: far from this brick in memory
     * (a row or a plane of bricks away), so no stream prefetcher brings them */
    for (int f = 0; f < 3; ++f)
        for (int i = 0; i < VB_BRICK_DIM; ++i) {
            const int zface = 16 * i; /* the z faces: 64 contiguous slots, 8 lines of 32 B */
            const int yface = 64 * i; /* the y faces: row y = 0 or 7 of each z */
            const vb_brick* fb[4] = {nb[NB_ZM], nb[NB_ZP], nb[NB_YM], nb[NB_YP]};
            const int slot[4] = {448 + zface / 2, zface / 2, 56 + yface, yface};
            for (int k = 0; k < 4; ++k) {
                const char* base = f == 0   ? (const char*)fb[k]->u
                                   : f == 1 ? (const char*)fb[k]->v
                                            : (const char*)fb[k]->zone;
                __builtin_prefetch(base + 4 * slot[k]);
            }
        }
    /* the next brick, most often this thread's next one (vb_parallel_for hands out runs of
     * consecutive indices): its u, v and zone (2 KB each, its own allocation) start streams
     * the hardware prefetchers find late (measured: the kernel's loads stalled); fetched
     * while this brick is baked */
    if (bi + 1 < vb_volume_brick_count(ctx->vol)) {
        const vb_brick* next = vb_volume_brick_const(ctx->vol, bi + 1);
        for (int i = 0; i < VB_BRICK_TEXELS; i += 64 / sizeof(float)) {
            __builtin_prefetch(&next->u[i]);
            __builtin_prefetch(&next->v[i]);
            __builtin_prefetch(&next->zone[i]);
        }
    }
    uint64_t slow[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    /* the rows with texels for the double path: written there, then streamed to out */
    float stage[4 * VB_BRICK_TEXELS] __attribute__((aligned(64)));
    uint64_t staged = 0;
    /* a partly active brick: all 512 slots to stage, then its active ones to out */
    float* out = activity ? ctx->out + 4 * (size_t)b->tangent_base : stage;
    /* the rows, then the texels next to a cut or the grid's edge in place where they can
     * be (edge_half): the block (a gather of up to 26 neighbours) only for the rest */
    ctx->simd_brick(ctx, b, nb, bi, out, stage, &staged, slow, &st);
    uint64_t rest = 0;
    for (int w = 0; w < 8; ++w) {
        for (uint64_t m = slow[w]; m; m &= m - 1) {
            int sl = 64 * w + __builtin_ctzll(m);
            if (bake_texel_direct(ctx, b, nb, bi, sl, stage, &st))
                slow[w] &= ~((uint64_t)1 << (sl & 63));
        }
        rest |= slow[w];
    }
    if (rest) {
        /* bake_texel reads at most PAD texels from its own along any axis (the stencils
         * of --seam-order 2, --fill neighbors and lsq): the block around those texels */
        int lo[3] = {VB_BRICK_DIM, VB_BRICK_DIM, VB_BRICK_DIM}, hi[3] = {0, 0, 0};
        for (int w = 0; w < 8; ++w)
            for (uint64_t m = slow[w]; m; m &= m - 1) {
                int sl = 64 * w + __builtin_ctzll(m), q[3] = {sl & 7, (sl >> 3) & 7, sl >> 6};
                for (int a = 0; a < 3; ++a) {
                    lo[a] = q[a] < lo[a] ? q[a] : lo[a];
                    hi[a] = q[a] + 2 * PAD + 1 > hi[a] ? q[a] + 2 * PAD + 1 : hi[a];
                }
            }
        block* blk = &ctx->blocks[thread];
        gather_box(ctx->vol, b, blk, lo, hi);
        for (int w = 0; w < 8; ++w)
            for (uint64_t m = slow[w]; m; m &= m - 1)
                bake_texel(ctx, blk, b, bi, 64 * w + __builtin_ctzll(m), stage, &st);
    }
    if (!activity) {
#if VB_SIMD_STREAM
        float* o = ctx->out + 4 * (size_t)b->tangent_base;
        if (((uintptr_t)o & 15) == 0) /* compact_brick, streamed */
            for (int w = 0; w < VB_BRICK_TEXELS / 64; ++w)
                for (uint64_t m = b->active[w]; m; m &= m - 1, o += 4)
                    _mm_stream_ps(o, _mm_load_ps(&stage[4 * (64 * w + __builtin_ctzll(m))]));
        else
#endif
            compact_brick(b, stage, ctx->out);
    }
    for (uint64_t m = activity ? staged : 0; m; m &= m - 1) {
        const int s0 = VB_BRICK_DIM * __builtin_ctzll(m);
        float* o = &out[4 * s0];
#if VB_SIMD_STREAM
        if (((uintptr_t)out & 15) == 0) {
            for (int i = 0; i < 4 * VB_BRICK_DIM; i += 4)
                _mm_stream_ps(&o[i], _mm_load_ps(&stage[4 * s0 + i]));
            continue;
        }
#endif
        memcpy(o, &stage[4 * s0], 4 * VB_BRICK_DIM * sizeof(float));
    }
#if VB_SIMD_STREAM
    _mm_sfence(); /* the streaming stores are visible before anything reads them */
#endif
    vb_bake_stats* ts = &ctx->thread_stats[thread];
    ts->baked += st.baked;
    ts->one_sided += st.one_sided;
    ts->filled += st.filled;
    ts->degenerate += st.degenerate;
    ts->dpdu_fallback += st.dpdu_fallback;
    ts->orthogonalized += st.orthogonalized;
    ts->handedness_negative += st.handedness_negative;
}
#endif /* VB_SIMD */
#ifndef VB_SIMD
#define VB_SIMD 0
#endif
#ifndef VB_SIMD_AVX2
#define VB_SIMD_AVX2 0
#endif
#ifndef VB_SIMD_AVX512
#define VB_SIMD_AVX512 0
#endif

/* Degenerate texels take the normalized mean of the same-zone neighbours' tangents,
 * ring by ring (Chebyshev distance 1..3); results go to ctx->resolved first so that
 * no texel sees another's fill (deterministic for any thread count). */
static void resolve_brick(void* p, size_t bi, int thread)
{
    bake_ctx* ctx = (bake_ctx*)p;
    const uint64_t* mask = &ctx->degenerate[8 * bi];
    if (!(mask[0] | mask[1] | mask[2] | mask[3] | mask[4] | mask[5] | mask[6] | mask[7]))
        return;
    const vb_brick* b = vb_volume_brick_const(ctx->vol, bi);
    vb_bake_stats* st = &ctx->thread_stats[thread];
    for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
        if (!((mask[s >> 6] >> (s & 63)) & 1))
            continue;
        int32_t p0[3] = {b->origin[0] + (s & 7), b->origin[1] + ((s >> 3) & 7), b->origin[2] + (s >> 6)};
        int32_t z = b->zone[s];
        float* res = vb_brick_tangent(ctx->resolved, b, s); /* s is active: never NULL */
        int done = 0;
        for (int r = 1; r <= DEGENERATE_RINGS && !done; ++r) {
            double sum[3] = {0.0, 0.0, 0.0}, wsum = 0.0;
            int count = 0;
            for (int oz = -r; oz <= r; ++oz)
                for (int oy = -r; oy <= r; ++oy)
                    for (int ox = -r; ox <= r; ++ox) {
                        int m = abs(ox) > abs(oy) ? abs(ox) : abs(oy);
                        m = abs(oz) > m ? abs(oz) : m;
                        if (m != r)
                            continue;
                        size_t nbi = find_at(ctx->vol, p0, ox, oy, oz);
                        if (nbi == SIZE_MAX)
                            continue;
                        const vb_brick* nb = vb_volume_brick_const(ctx->vol, nbi);
                        int ns = VB_SLOT((int)((int64_t)p0[0] + ox - nb->origin[0]),
                                         (int)((int64_t)p0[1] + oy - nb->origin[1]),
                                         (int)((int64_t)p0[2] + oz - nb->origin[2]));
                        const float* t = vb_brick_tangent(ctx->out, nb, ns);
                        if (!t || nb->zone[ns] != z || t[3] == 0.0f)
                            continue; /* other zone, not baked, or degenerate itself */
                        sum[0] += t[0], sum[1] += t[1], sum[2] += t[2];
                        wsum += t[3];
                        ++count;
                    }
            if (!count)
                continue;
            const float* normal = vb_brick_normal(b, s);
            if (ctx->opt->orthogonalize != VB_ORTHO_OFF && vb__tm_has_normal(normal)) {
                double n[3] = {normal[0], normal[1], normal[2]};
                double nn = sqrt(vb__tm_dot3_d(n, n));
                for (int c = 0; c < 3; ++c)
                    n[c] /= nn;
                vb__tm_orthogonalize_d(sum, n);
            }
            double len = sqrt(vb__tm_dot3_d(sum, sum));
            if (!(len > 1e-6 * count) || !isfinite(len))
                continue; /* the neighbours cancel out: try the next ring */
            for (int c = 0; c < 3; ++c)
                res[c] = (float)(sum[c] / len);
            res[3] = wsum < 0.0 ? -1.0f : 1.0f;
            done = 1;
        }
        if (!done)
            st->unresolved++;
        else if (res[3] < 0.0f)
            st->handedness_negative++;
    }
}

/* The degenerate pass's results (resolved) over the degenerate texels' tangents. */
static void copy_resolved(const bake_ctx* ctx, size_t nb)
{
    for (size_t bi = 0; bi < nb; ++bi) {
        const vb_brick* b = vb_volume_brick_const(ctx->vol, bi);
        for (int w = 0; w < VB_BRICK_TEXELS / 64; ++w)
            for (uint64_t m = ctx->degenerate[8 * bi + (size_t)w]; m; m &= m - 1) {
                const int s = 64 * w + __builtin_ctzll(m);
                memcpy(vb_brick_tangent(ctx->out, b, s), vb_brick_tangent(ctx->resolved, b, s), 4 * sizeof(float));
            }
    }
}

/* --seam-order lsq: every present texel of a zone with any defined tangent gets one (SPEC
 * §4).  The degenerate fill runs again on the texels still unresolved, reading the
 * previous pass's results, until a pass resolves none: each pass reaches 3 texels
 * further into the zone.  Passes read only finished passes: deterministic for any -j. */
static void extend_fill(bake_ctx* ctx, size_t nb, int threads)
{
    for (;;) {
        uint64_t left = 0;
        for (size_t bi = 0; bi < nb; ++bi)
            for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
                uint64_t* word = &ctx->degenerate[8 * bi + (s >> 6)];
                if (!((*word >> (s & 63)) & 1))
                    continue;
                if (vb_brick_tangent(ctx->out, vb_volume_brick_const(ctx->vol, bi), s)[3] != 0.0f)
                    *word &= ~((uint64_t)1 << (s & 63)); /* resolved: a source from now on */
                else
                    ++left;
            }
        for (int t = 0; t < threads; ++t)
            ctx->thread_stats[t].unresolved = 0; /* recounted by the pass */
        if (!left)
            return;
        vb_parallel_for(nb, threads, resolve_brick, ctx);
        uint64_t after = 0;
        for (int t = 0; t < threads; ++t)
            after += ctx->thread_stats[t].unresolved;
        copy_resolved(ctx, nb);
        if (after == left)
            return; /* no progress: the rest have no tangent in reach (zones without one) */
    }
}

/* What VB__KERNEL_BEST runs when vb__kernel_force named one (tests: VOLBAKE_TEST_KERNEL,
 * src/cli/main.c); VB__KERNEL_BEST: the CPU's choice (kernel_pick).  Set before any bake. */
static int g_forced_best = VB__KERNEL_BEST;

/* The brick function of a kernel (vb__kernel, vb_internal.h); NULL: the scalar paths.
 * VB__KERNEL_BEST: AVX-512, else AVX2, where the CPU has it, else the scalar reference: the
 * baseline vectors (two SSE2 registers each, 16 of them) spill, and measured 1.6-1.9x slower
 * than the scalar path (dense 160^3, one thread); AVX2 measured 1.5-2.3x faster; AVX-512
 * (16 lanes in the one-zone bricks, 32 registers) 1.2x faster than AVX2 (dense 256^3, one
 * thread, CPU time). */
static void (*kernel_pick(int kernel))(const bake_ctx*, const vb_brick*, const vb_brick* const[6], size_t, float*,
                                       float*, uint64_t*, uint64_t[8], vb_bake_stats*)
{
    if (kernel == VB__KERNEL_BEST)
        kernel = g_forced_best;
#if VB_SIMD
    if (kernel == VB__KERNEL_BEST)
        kernel = vb__kernel_available(VB__KERNEL_AVX512) ? VB__KERNEL_AVX512
                 : vb__kernel_available(VB__KERNEL_AVX2) ? VB__KERNEL_AVX2
                                                         : VB__KERNEL_SCALAR;
#if VB_SIMD_AVX512
    if (kernel == VB__KERNEL_AVX512 && vb__kernel_available(VB__KERNEL_AVX512))
        return simd_brick_avx512;
#endif
#if VB_SIMD_AVX2
    if (kernel == VB__KERNEL_AVX2 && vb__kernel_available(VB__KERNEL_AVX2))
        return simd_brick_avx2;
#endif
    if (kernel == VB__KERNEL_SIMD || kernel == VB__KERNEL_AVX2 || kernel == VB__KERNEL_AVX512)
        return simd_brick_base;
#else
    (void)kernel;
#endif
    return NULL;
}

const char* vb__kernel_best_name(void)
{
#if VB_SIMD_AVX512
    if (kernel_pick(VB__KERNEL_BEST) == simd_brick_avx512)
        return "avx512";
#endif
#if VB_SIMD_AVX2
    if (kernel_pick(VB__KERNEL_BEST) == simd_brick_avx2)
        return "avx2";
#endif
    return kernel_pick(VB__KERNEL_BEST) ? "simd" : "scalar";
}

/* the names vb__kernel_best_name returns, by kernel */
static const struct {
    const char* name;
    int kernel;
} g_kernel_names[] = {
    {"scalar", VB__KERNEL_SCALAR}, {"simd", VB__KERNEL_SIMD}, {"avx2", VB__KERNEL_AVX2}, {"avx512", VB__KERNEL_AVX512}};

int vb__kernel_force(const char* name)
{
    for (size_t i = 0; i < sizeof(g_kernel_names) / sizeof(g_kernel_names[0]); ++i)
        if (!strcmp(name, g_kernel_names[i].name)) {
            if (!vb__kernel_available(g_kernel_names[i].kernel))
                return -1;
            g_forced_best = g_kernel_names[i].kernel;
            return 0;
        }
    return -2;
}

int vb__kernel_available(int kernel)
{
    switch (kernel) {
    case VB__KERNEL_GENERAL:
    case VB__KERNEL_SCALAR:
    case VB__KERNEL_BEST: return 1;
#if VB_SIMD
    case VB__KERNEL_SIMD: return 1;
#if VB_SIMD_AVX2
    case VB__KERNEL_AVX2: return __builtin_cpu_supports("avx2") != 0;
#endif
#if VB_SIMD_AVX512
    case VB__KERNEL_AVX512:
        return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("avx512f") &&
               __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") &&
               __builtin_cpu_supports("avx512dq");
#endif
#endif
    default: return 0;
    }
}

size_t vb_tangents_size(const vb_volume* vol)
{
    size_t n = 0;
    for (size_t bi = 0; bi < vb_volume_brick_count(vol); ++bi)
        for (int w = 0; w < VB_BRICK_TEXELS / 64; ++w)
            n += (size_t)__builtin_popcountll(vb_volume_brick_const(vol, bi)->active[w]);
    return 4 * n;
}

static vb_result tangents_bake(const vb_volume* vol, const vb_bake_options* opt_in, float* out, vb_bake_stats* stats,
                               int fast_path, vb_error* err)
{
    vb_bake_options opt = opt_in ? *opt_in : (vb_bake_options){0};
    if (opt.seam_order == 0)
        opt.seam_order = VB_SEAM_LSQ;
    if (opt.seam_order != 1 && opt.seam_order != 2 && opt.seam_order != VB_SEAM_LSQ)
        return vb_error_set(err, VB_E_USAGE, "seam order must be 1, 2 or lsq (got %d)", opt.seam_order);
    memset(stats, 0, sizeof(*stats));
    if (!vb__volume_tangent_ranks_current(vol))
        return vb_error_set(err, VB_E_USAGE,
                            "tangents: the active bits changed since the bricks were ranked (vb_brick_tangent)");

    bake_ctx ctx;
    memset(&ctx, 0, sizeof(ctx));
    ctx.vol = vol;
    ctx.opt = &opt;
    ctx.out = out;
    ctx.seam_order = opt.seam_order;
    ctx.unaware = opt.zone_unaware;
    ctx.fast_path = fast_path != VB__KERNEL_GENERAL;
    ctx.simd_brick = kernel_pick(fast_path);

    /* g = A^-T d: invert the linear part; a power-of-two scale keeps tiny or huge voxel
     * sizes inside double range without changing any direction (SPEC §4). */
    vb_affine inv;
    if (!vb_affine_invert(vb_volume_transform(vol), &inv))
        return vb_error_set(err, VB_E_INPUT, "grid transform is singular");
    double maxabs = 0.0;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            ctx.grad[3 * r + c] = inv.a[3 * c + r]; /* transpose */
            maxabs = fmax(maxabs, fabs(inv.a[3 * c + r]));
        }
    int e2;
    frexp(maxabs, &e2);
    for (int i = 0; i < 9; ++i) {
        ctx.grad[i] = ldexp(ctx.grad[i], -e2);
        ctx.grad_f[i] = (float)ctx.grad[i];
    }

    size_t nb = vb_volume_brick_count(vol);
    int threads = opt.threads > 0 ? opt.threads : vb_cpu_count();
    ctx.thread_stats = (vb_bake_stats*)vb_calloc((size_t)threads, sizeof(vb_bake_stats));
    ctx.degenerate = (uint64_t*)vb_calloc(nb * 8 + 1, sizeof(uint64_t));
    ctx.blocks = (block*)vb_malloc((size_t)threads * sizeof(block));
    ctx.dense = (float*)vb_malloc((size_t)threads * 4 * VB_BRICK_TEXELS * sizeof(float));
    if (!ctx.thread_stats || !ctx.degenerate || !ctx.blocks || !ctx.dense) {
        vb_free(ctx.thread_stats);
        vb_free(ctx.degenerate);
        vb_free(ctx.blocks);
        vb_free(ctx.dense);
        return vb_error_set(err, VB_E_NOMEM, "out of memory for the bake of %zu bricks", nb);
    }
#if VB_SIMD
    vb_parallel_for(nb, threads, ctx.simd_brick ? bake_brick_simd : bake_brick, &ctx);
#else
    vb_parallel_for(nb, threads, bake_brick, &ctx);
#endif
    vb_free(ctx.blocks);
    vb_free(ctx.dense);

    uint64_t degenerate = 0;
    for (int t = 0; t < threads; ++t)
        degenerate += ctx.thread_stats[t].degenerate;
    if (degenerate) {
        ctx.resolved = (float*)vb_calloc(4 * (size_t)vb__volume_rank_count(vol) + 1, sizeof(float));
        if (!ctx.resolved) {
            vb_free(ctx.thread_stats);
            vb_free(ctx.degenerate);
            return vb_error_set(err, VB_E_NOMEM, "out of memory for the degenerate fill");
        }
        vb_parallel_for(nb, threads, resolve_brick, &ctx);
        copy_resolved(&ctx, nb);
        if (opt.seam_order == VB_SEAM_LSQ)
            extend_fill(&ctx, nb, threads);
        vb_free(ctx.resolved);
    }
    for (int t = 0; t < threads; ++t) {
        const vb_bake_stats* s = &ctx.thread_stats[t];
        stats->baked += s->baked;
        stats->one_sided += s->one_sided;
        stats->filled += s->filled;
        stats->degenerate += s->degenerate;
        stats->unresolved += s->unresolved;
        stats->dpdu_fallback += s->dpdu_fallback;
        stats->orthogonalized += s->orthogonalized;
        stats->handedness_negative += s->handedness_negative;
    }
    vb_free(ctx.thread_stats);
    vb_free(ctx.degenerate);
    return VB_OK;
}

vb_result vb_tangents_bake(const vb_volume* vol, const vb_bake_options* opt, float* out, vb_bake_stats* stats,
                           vb_error* err)
{
    return tangents_bake(vol, opt, out, stats, VB__KERNEL_BEST, err);
}

vb_result vb__tangents_bake_zeroed(const vb_volume* vol, const vb_bake_options* opt, float* out, vb_bake_stats* stats,
                                   vb_error* err)
{
    return tangents_bake(vol, opt, out, stats, VB__KERNEL_BEST, err);
}

vb_result vb__tangents_bake_general(const vb_volume* vol, const vb_bake_options* opt, float* out, vb_bake_stats* stats,
                                    vb_error* err)
{
    return tangents_bake(vol, opt, out, stats, VB__KERNEL_GENERAL, err);
}

vb_result vb__tangents_bake_kernel(const vb_volume* vol, const vb_bake_options* opt, float* out, vb_bake_stats* stats,
                                   int kernel, vb_error* err)
{
    return tangents_bake(vol, opt, out, stats, kernel, err);
}
