/* This file is part of volbake; see vb.h for version/license details */
/* Mesh-assisted border tangents (issue 14; --border-tangents, SPEC §4).
 *
 * Why: in a zone's interior the zone-aware central differences of SPEC §4 are second-order
 * accurate, but a texel next to a zone cut has an incomplete stencil: a one-sided difference,
 * the lsq extrapolation from its zone's other texels, or the fill.  Where a chart is one or two
 * texels thin (production UV atlases are full of such charts), its zone has too few texels of
 * its own for any difference, and what the texel stores is off by tens of degrees (measured:
 * DamagedHelmet at 256, about 1.0 deg of the 2.6 deg near-seam mean came from samples where no
 * corner texel held a tangent within 10 deg of the truth).  A better fetch cannot repair that;
 * the texel's value must change.
 *
 * What: with a mesh whose TEXCOORD is the grid's uv map (what `volbake encode` writes: a
 * texel's zone and uv are those of its closest triangle, SPEC §3.1), a texel with an axis
 * that has no second-order stencil (needs_mesh: the lsq, first-order and fill cases) stores the
 * tangent of its own chart's surface: the exact tangent (SPEC §4's definition, dpdu or gradu,
 * the one `eval --ref uv` measures against) of the nearest triangle whose uv map holds the
 * texel's own uv.  That is right by construction, however thin the chart: a flat sheet with a
 * linear uv field gets its exact tangent.  "Holds the texel's uv": the triangle's affine uv map
 * at the texel's projection onto its plane differs from the grid's uv by at most UV_TOL texels
 * of surface (the uv difference mapped back through the triangle's dP/du, dP/dv); so a grid
 * whose uvs are not the mesh's TEXCOORD, a triangle of another chart (a uv jump) or a
 * mirrored neighbour whose map extrapolates elsewhere is never used.  Then, as in tangent.c:
 * orthogonal to the texel's shading normal, unit, w = sign(dot(cross(n, t), B)).  A texel
 * without such a triangle, or with a degenerate one, keeps the value of the differences.
 * Other texels (central or second-order one-sided differences on every axis) keep the
 * differences while they agree with that triangle's tangent (within AGREE_COS, the same sign
 * of w): the differences are the method there, smooth and second order on a finely
 * tessellated curve.  Where they disagree by more, the stencil straddles what one plane's uv
 * map cannot describe (a crease or hard edge whose faces give the stencil's texels different
 * planes, another sheet, a coarse facet) and the triangle's exact tangent is stored instead
 * (corrected; issue 14).  Each texel reads only the grid and the mesh and writes only itself:
 * the same bytes for any thread count.  The texels it serves are counted (replaced, no
 * triangle, degenerate, corrected: vb_border_tangents_stats) for the bake report. */
#include "closest.h"
#include "vb_internal.h"
#include "tangent_math.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define REACH 2.0  /* texels: the triangles considered (as the shading normals, active_set.c) */
#define UV_TOL 0.5 /* texels of surface: the triangle's uv map holds the texel's uv */
/* The differences of a texel with every second-order stencil are kept while they are within
 * this of its chart's nearest triangle's tangent: they are smooth where the facets are not,
 * so the bound is above the turn between neighbouring facets of a coarse smooth-shaded mesh
 * (the synth torus with 16 segments, 22.5 deg a segment, keeps every texel at 64; at 10 deg
 * its mean against its exact TANGENT rose from 0.38 to 0.65 deg) and below a hard edge's.
 * Measured at 256 (rgba16f, eval --ref uv, coherent mean) with 5 / 10 / 20 deg:
 * DamagedHelmet_mikk 0.97 / 1.05 / 1.10 (1.13 without), spot 0.89 / 0.99 / 1.06 (1.10),
 * NormalTangentMirrorTest 0.26 / 0.30 / 0.35 (0.45), ctrl 0.96 / 1.04 / 1.14 (1.58). */
#define AGREE_COS 0.93969262078590838 /* cos 20 deg */

typedef struct bt_tri {
    double a[3];  /* index space: vertex 0 */
    double pu[3]; /* index space: dP/du, dP/dv (the map from uv offsets to positions) */
    double pv[3];
    double t[3];  /* world: the tangent in the bake's definition (not unit) */
    double gv[3]; /* world: grad v in the triangle's plane (the handedness' B) */
    double e1[3]; /* index space: edges from vertex 0, and their Gram inverse */
    double e2[3];
    double g[3];     /* (g11, g12, g22) of the inverse Gram matrix */
    double uv[3][2]; /* the vertices' uvs in the grid's convention */
    double box[6];   /* index space: lo, hi, widened by a rounding margin (see bound_d2) */
    double n[3];     /* index space: the unit normal of the plane (see nearest_holding) */
    double big;      /* the largest coordinate of its corners */
    int ok;
} bt_tri;

typedef struct bt_ctx {
    const vb_volume* vol;
    const vb_mesh* mesh;
    const vb_bake_options* opt;
    const double* ix;
    const bt_tri* tri;
    vb_tri_bins* bins;
    float* tangents;
    vb_border_tangents_stats* counts; /* per thread */
    int plain;                        /* the reference: every triangle of the bin in mesh order */
} bt_ctx;

static double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* The triangle's maps: uv -> position in index space (dP/du, dP/dv), its tangent and grad v in
 * world space (SPEC §4: t = dP/du, or grad u for --tangent gradu). */
static void tri_setup(const vb_mesh* mesh, const double* ix, uint32_t t, int flip_v, int gradu, bt_tri* out)
{
    const uint32_t* idx = &mesh->indices[3 * (size_t)t];
    double uv[3][2], pw[3][3], pi[3][3];
    for (int k = 0; k < 3; ++k) {
        const float* tc = &mesh->texcoords[2 * (size_t)idx[k]];
        uv[k][0] = tc[0];
        uv[k][1] = flip_v ? 1.0 - (double)tc[1] : tc[1];
        for (int c = 0; c < 3; ++c) {
            pw[k][c] = mesh->positions[3 * (size_t)idx[k] + c];
            pi[k][c] = ix[3 * (size_t)idx[k] + c];
        }
    }
    memset(out, 0, sizeof(*out));
    memcpy(out->uv, uv, sizeof(uv));
    double du1 = uv[1][0] - uv[0][0], dv1 = uv[1][1] - uv[0][1];
    double du2 = uv[2][0] - uv[0][0], dv2 = uv[2][1] - uv[0][1];
    double det = du1 * dv2 - du2 * dv1;
    if (!(fabs(det) > 0.0) || !isfinite(det))
        return;
    double wu[3], wv[3];
    for (int c = 0; c < 3; ++c) {
        double ew1 = pw[1][c] - pw[0][c], ew2 = pw[2][c] - pw[0][c];
        double ei1 = pi[1][c] - pi[0][c], ei2 = pi[2][c] - pi[0][c];
        wu[c] = (dv2 * ew1 - dv1 * ew2) / det; /* world dP/du, dP/dv */
        wv[c] = (du1 * ew2 - du2 * ew1) / det;
        out->pu[c] = (dv2 * ei1 - dv1 * ei2) / det;
        out->pv[c] = (du1 * ei2 - du2 * ei1) / det;
        out->a[c] = pi[0][c];
        out->e1[c] = ei1;
        out->e2[c] = ei2;
    }
    /* grad u, grad v: the dual basis of (dP/du, dP/dv) in the plane */
    double uu = dot3(wu, wu), uvd = dot3(wu, wv), vv = dot3(wv, wv), gram = uu * vv - uvd * uvd;
    double g11 = dot3(out->e1, out->e1), g12 = dot3(out->e1, out->e2), g22 = dot3(out->e2, out->e2);
    double gd = g11 * g22 - g12 * g12;
    if (!(gram > 0.0) || !isfinite(gram) || !(gd > 0.0) || !isfinite(gd))
        return;
    for (int c = 0; c < 3; ++c) {
        double gu = (vv * wu[c] - uvd * wv[c]) / gram;
        out->gv[c] = (uu * wv[c] - uvd * wu[c]) / gram;
        out->t[c] = gradu ? gu : wu[c];
    }
    out->g[0] = g22 / gd, out->g[1] = -g12 / gd, out->g[2] = g11 / gd;
    /* the closest point vb__tri_dist2 computes is a convex combination of the corners, so in
     * their box but for rounding (a few ulps of the largest coordinate): widened by far more */
    double big = 0.0;
    for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c)
            big = fmax(big, fabs(pi[k][c]));
    double margin = 1e-12 * (big + 1.0);
    double nrm[3] = {out->e1[1] * out->e2[2] - out->e1[2] * out->e2[1],
                     out->e1[2] * out->e2[0] - out->e1[0] * out->e2[2],
                     out->e1[0] * out->e2[1] - out->e1[1] * out->e2[0]};
    double nl = sqrt(dot3(nrm, nrm));
    for (int c = 0; c < 3; ++c)
        out->n[c] = nrm[c] / nl;
    out->big = big;
    for (int c = 0; c < 3; ++c) {
        out->box[c] = fmin(pi[0][c], fmin(pi[1][c], pi[2][c])) - margin;
        out->box[3 + c] = fmax(pi[0][c], fmax(pi[1][c], pi[2][c])) + margin;
    }
    out->ok = isfinite(dot3(out->t, out->t)) && isfinite(dot3(out->gv, out->gv));
}

int vb__border_tri_tangent(const vb_mesh* mesh, const double* ix, uint32_t t, int flip_v, int gradu, double tu[3],
                           double gv[3])
{
    bt_tri tr;
    tri_setup(mesh, ix, t, flip_v, gradu, &tr);
    for (int c = 0; c < 3; ++c) {
        tu[c] = tr.t[c];
        gv[c] = tr.gv[c];
    }
    return tr.ok;
}

/* The squared distance from p to triangle t. */
static double tri_d2(const bt_ctx* ctx, uint32_t t, const double p[3])
{
    const uint32_t* idx = &ctx->mesh->indices[3 * (size_t)t];
    return vb__tri_dist2(p, &ctx->ix[3 * (size_t)idx[0]], &ctx->ix[3 * (size_t)idx[1]], &ctx->ix[3 * (size_t)idx[2]]);
}

/* The mismatch (texels of surface) between triangle t's uv map at p's projection onto its
 * plane and uv. */
static double tri_mismatch(const bt_ctx* ctx, uint32_t t, const double p[3], const float uv[2])
{
    const bt_tri* tr = &ctx->tri[t];
    /* the plane's (unclamped) barycentric coordinates of p's projection */
    double d[3] = {p[0] - tr->a[0], p[1] - tr->a[1], p[2] - tr->a[2]};
    double r1 = dot3(d, tr->e1), r2 = dot3(d, tr->e2);
    double s1 = tr->g[0] * r1 + tr->g[1] * r2, s2 = tr->g[1] * r1 + tr->g[2] * r2;
    double pu = tr->uv[0][0] + s1 * (tr->uv[1][0] - tr->uv[0][0]) + s2 * (tr->uv[2][0] - tr->uv[0][0]);
    double pv = tr->uv[0][1] + s1 * (tr->uv[1][1] - tr->uv[0][1]) + s2 * (tr->uv[2][1] - tr->uv[0][1]);
    double du = (double)uv[0] - pu, dv = (double)uv[1] - pv, m[3];
    for (int k = 0; k < 3; ++k)
        m[k] = du * tr->pu[k] + dv * tr->pv[k];
    return sqrt(dot3(m, m));
}

/* A lower bound of tri_d2 with any point of [lo, hi] (a texel: lo = hi): the squared gap to
 * the triangle's widened box, ((0 + gx) + gy) + gz, shrunk by far more than the rounding of
 * either (the same bound for the brick's key and a texel's, so a texel's is never below the
 * key). */
static double bound_d2(const bt_tri* tr, const double lo[3], const double hi[3])
{
    double g = 0.0;
    for (int c = 0; c < 3; ++c)
        g += vb__gap2(lo[c], hi[c], tr->box[c], tr->box[3 + c]);
    return g * (1.0 - 1e-12);
}

/* The bin of brick bi (tri[n]) and, for each of its eight 4x4x4 octants, the triangles that
 * can be within REACH of one of its texels nearest first (vb__near_sort: the bound of any of
 * its texels, then the place in the bin), order[8 n] (octant k from 8 k, m[k] of them); NULL
 * (out of memory, or the reference) visits the whole bin in mesh order.  big: the largest
 * coordinate of the brick's texels. */
typedef struct bt_bin {
    const uint32_t* tri;
    uint32_t n;
    vb_near_item* order;
    uint32_t m[8];
    double big;
} bt_bin;

/* Can triangle t (place pos in the bin) take texel pt from the best so far (d2 best, place
 * at; UINT32_MAX: none yet)?  Closer, or as close and earlier in the bin; REACH itself is
 * out, as "d2 < REACH^2" of a loop in mesh order.  The uv map is tested last, only for a
 * triangle that would take the texel. */
static int takes(const bt_ctx* ctx, uint32_t pos, uint32_t t, const double pt[3], const float uv[2], double best,
                 uint32_t at, double* d2)
{
    *d2 = tri_d2(ctx, t, pt);
    if (!(*d2 < best || (*d2 == best && at != UINT32_MAX && pos < at)))
        return 0;
    return tri_mismatch(ctx, t, pt, uv) <= UV_TOL;
}

/* Texel pt's nearest triangle of the bin whose uv map holds uv (UINT32_MAX: none within
 * REACH): the least (d2, place in the bin), so what a loop in mesh order that keeps the first
 * of equals finds, in any order of visit.  hint (a place in the bin, the previous texel's
 * triangle, or UINT32_MAX) is tried first, so the best is tight from the start; then the bin
 * nearest first: a triangle whose bound (its box's, or its plane's distance) is past the best
 * cannot be closer nor as close and is not tested, and the visit ends at the first key past
 * the best.  The plane's distance bounds the distance to the triangle: vb__tri_dist2's
 * closest point lies on the plane but for rounding (a few ulps of the largest coordinate M),
 * so the distance less 1e-12 (M + 1), squared and shrunk, is no more than its d2. */
static uint32_t nearest_holding(const bt_ctx* ctx, const bt_bin* bin, int s, const double pt[3], const float uv[2],
                                uint32_t hint)
{
    if (!bin->order) { /* the reference (or out of memory): the loop in mesh order */
        double best = REACH * REACH;
        uint32_t at = UINT32_MAX;
        for (uint32_t i = 0; i < bin->n; ++i) {
            double d2 = tri_d2(ctx, bin->tri[i], pt);
            if (d2 < best && tri_mismatch(ctx, bin->tri[i], pt, uv) <= UV_TOL) /* ties: the first */
                best = d2, at = i;
        }
        return at;
    }
    double best = REACH * REACH, d2;
    uint32_t at = UINT32_MAX; /* the best's place in the bin */
    if (hint < bin->n && takes(ctx, hint, bin->tri[hint], pt, uv, best, at, &d2))
        best = d2, at = hint;
    const int oct = ((s >> 2) & 1) | ((s >> 4) & 2) | ((s >> 6) & 4); /* x, y, z >= 4 */
    const vb_near_item* order = &bin->order[(size_t)oct * bin->n];
    for (uint32_t i = 0; i < bin->m[oct]; ++i) {
        if (order[i].key > best)
            break; /* this and every later triangle's bound are past the best */
        const uint32_t pos = order[i].pos, t = bin->tri[pos];
        const bt_tri* tr = &ctx->tri[t];
        if (pos == at || bound_d2(tr, pt, pt) > best)
            continue;
        double h = fabs((pt[0] - tr->a[0]) * tr->n[0] + (pt[1] - tr->a[1]) * tr->n[1] + (pt[2] - tr->a[2]) * tr->n[2]);
        h -= 1e-12 * ((tr->big > bin->big ? tr->big : bin->big) + 1.0); /* both finite: fmax, inline */
        if (h > 0.0 && h * h * (1.0 - 1e-12) > best)
            continue;
        if (takes(ctx, pos, t, pt, uv, best, at, &d2))
            best = d2, at = pos;
    }
    return at;
}

/* The zones of a brick and of the two layers of texels past each of its faces (the axes'
 * stencils of needs_mesh), in a 12^3 box (index + 2; edges and corners unused); 0 where
 * absent.  Per brick: each face's neighbour is looked up once, not at every texel. */
#define ZP (VB_BRICK_DIM + 4)
#define ZSLOT(x, y, z) ((x) + 2 + ZP * ((y) + 2 + ZP * ((z) + 2)))
static void brick_zones(const vb_volume* vol, const vb_brick* b, int32_t* zp)
{
    for (int s = 0; s < VB_BRICK_TEXELS; ++s)
        zp[ZSLOT(s & 7, (s >> 3) & 7, s >> 6)] = b->zone[s];
    for (int a = 0; a < 3; ++a)
        for (int side = -1; side <= 1; side += 2) {
            int64_t o[3] = {b->origin[0], b->origin[1], b->origin[2]};
            o[a] += side * VB_BRICK_DIM;
            size_t bi = o[a] < INT32_MIN || o[a] > INT32_MAX
                            ? SIZE_MAX
                            : vb__volume_find_index(vol, (int32_t)o[0], (int32_t)o[1], (int32_t)o[2]);
            const vb_brick* nb = bi == SIZE_MAX ? NULL : vb_volume_brick_const(vol, bi);
            /* the layer's texels (i, j along the two other axes) by strides: both slot maps are
             * linear in x, y, z */
            const int zstep[3] = {1, ZP, ZP * ZP}, bstep[3] = {1, VB_BRICK_DIM, VB_BRICK_DIM * VB_BRICK_DIM};
            const int a1 = (a + 1) % 3, a2 = (a + 2) % 3;
            for (int d = 1; d <= 2; ++d) {                            /* the layer d texels past the face */
                const int in = side < 0 ? VB_BRICK_DIM - d : d - 1;   /* in the neighbour */
                const int out = side < 0 ? -d : VB_BRICK_DIM - 1 + d; /* in this brick's box */
                int32_t* dst = &zp[ZSLOT(0, 0, 0) + out * zstep[a]];
                for (int j = 0; j < VB_BRICK_DIM; ++j)
                    for (int i = 0; i < VB_BRICK_DIM; ++i)
                        dst[i * zstep[a1] + j * zstep[a2]] =
                            nb ? nb->zone[in * bstep[a] + i * bstep[a1] + j * bstep[a2]] : 0;
            }
        }
}

/* A texel with an axis that has no second-order stencil of its own zone (SPEC §4: neither the
 * central difference nor a second-order one-sided one): the zone is one or two texels deep
 * along it, and the grid has only the lsq extrapolation, the first-order rule or the fill.
 * Where a second-order stencil exists it stays: it is second-order accurate on any surface,
 * while a triangle's tangent is a facet's (measured on the synth torus, rotated with 4 zones,
 * at 64 texels against its analytic tangent: replacing every texel without a central
 * difference raised the near-seam max from 0.38 to 0.73 deg, this rule leaves it at 0.38). */
static int needs_mesh(const int32_t* zp, int s)
{
    const int step[3] = {1, ZP, ZP * ZP}, at = ZSLOT(s & 7, (s >> 3) & 7, s >> 6);
    const int32_t z = zp[at];
    for (int a = 0; a < 3; ++a) {
        int same[5];
        for (int o = -2; o <= 2; ++o)
            same[o + 2] = zp[at + o * step[a]] == z;
        if (!(same[1] && same[3]) && !(same[3] && same[4]) && !(same[1] && same[0]))
            return 1;
    }
    return 0;
}

/* The tangent of texel s's own chart (SPEC §4's definition) from its nearest triangle whose uv
 * map holds the texel's uv, made as tangent.c makes it: orthogonal to the texel's shading
 * normal, unit, with w.  0: a tangent (o), 1: no such triangle, 2: degenerate (no normal, the
 * tangent along it, not finite). */
static int chart_tangent(const bt_ctx* ctx, const vb_brick* b, const bt_bin* bin, int s, uint32_t* hint, float o[4])
{
    const float* normal = vb_brick_normal(b, s);
    if (!vb__tm_has_normal(normal))
        return 2;
    double pt[3] = {b->origin[0] + (s & 7), b->origin[1] + ((s >> 3) & 7), b->origin[2] + (s >> 6)};
    const float uv[2] = {b->u[s], b->v[s]};
    uint32_t at = nearest_holding(ctx, bin, s, pt, uv, *hint);
    if (at == UINT32_MAX)
        return 1;
    *hint = at;
    const bt_tri* tr = &ctx->tri[bin->tri[at]];
    double n[3] = {normal[0], normal[1], normal[2]}, t[3] = {tr->t[0], tr->t[1], tr->t[2]};
    double nn = sqrt(dot3(n, n));
    for (int c = 0; c < 3; ++c)
        n[c] /= nn;
    double tt = dot3(t, t);
    if (ctx->opt->orthogonalize != VB_ORTHO_OFF) {
        double to = vb__tm_orthogonalize_d(t, n);
        if (!vb__tm_ortho_defined_d(to, tt, 1.0))
            return 2; /* t parallel to n: keep the differences' value */
        tt = to;
    }
    double inv = vb__tm_inv_length_d(tt);
    for (int c = 0; c < 3; ++c)
        o[c] = (float)(t[c] * inv);
    o[3] = (float)vb__tm_handedness_d(n, t, tr->gv, ctx->opt->uv_origin == VB_UV_TOP_LEFT);
    return isfinite(o[0]) && isfinite(o[1]) && isfinite(o[2]) ? 0 : 2;
}

/* Do the differences' value d and the chart's tangent o agree (AGREE_COS, the same w)? */
static int agrees(const float d[4], const float o[4])
{
    double c = (double)d[0] * o[0] + (double)d[1] * o[1] + (double)d[2] * o[2];
    double ld = sqrt((double)d[0] * d[0] + (double)d[1] * d[1] + (double)d[2] * d[2]);
    return d[3] == o[3] && ld > 0.0 && c >= AGREE_COS * ld; /* o is unit */
}

static void border_brick(void* p, size_t bi, int thread)
{
    bt_ctx* ctx = (bt_ctx*)p;
    const vb_brick* b = vb_volume_brick_const(ctx->vol, bi);
    if (!ctx->bins->count[bi])
        return;
    vb_border_tangents_stats* count = &ctx->counts[thread];
    /* the brick's order of its bin (issue 13: every active texel searches it) */
    bt_bin bin = {ctx->bins->tri[bi], ctx->bins->count[bi], NULL, {0}, 0.0};
    vb_near_item stack[8 * 64];
    if (!ctx->plain)
        bin.order = bin.n <= 64 ? stack : (vb_near_item*)vb_malloc(8 * (size_t)bin.n * sizeof(vb_near_item));
    for (int k = 0; bin.order && k < 8; ++k) {
        vb_near_item* order = &bin.order[(size_t)k * bin.n];
        double lo[3], hi[3];
        for (int c = 0; c < 3; ++c) {
            lo[c] = (double)b->origin[c] + ((k >> c) & 1) * (VB_BRICK_DIM / 2);
            hi[c] = lo[c] + (VB_BRICK_DIM / 2 - 1);
            bin.big = fmax(bin.big, fmax(fabs(lo[c]), fabs(hi[c])));
        }
        for (uint32_t i = 0; i < bin.n; ++i) {
            double key = bound_d2(&ctx->tri[bin.tri[i]], lo, hi);
            if (key < REACH * REACH) /* else no texel of the octant can take it (d2 < REACH^2) */
                order[bin.m[k]].key = key, order[bin.m[k]++].pos = i;
        }
        vb__near_sort(order, bin.m[k]);
    }
    uint32_t hint = UINT32_MAX; /* the last texel's triangle (its place in the bin) */
    int32_t zp[ZP * ZP * ZP];
    brick_zones(ctx->vol, b, zp);
    for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
        float* out = vb_brick_tangent(ctx->tangents, b, s); /* NULL: not active */
        if (!b->zone[s] || !out)
            continue;
        float o[4];
        if (!needs_mesh(zp, s)) { /* every second-order stencil: kept where it agrees */
            if (chart_tangent(ctx, b, &bin, s, &hint, o) == 0 && !agrees(out, o)) {
                memcpy(out, o, sizeof(o));
                count->corrected++;
            }
            continue;
        }
        count->texels++;
        int got = chart_tangent(ctx, b, &bin, s, &hint, o);
        if (got == 1) {
            count->no_triangle++;
        } else if (got == 2) {
            count->degenerate++;
        } else {
            memcpy(out, o, sizeof(o));
            count->replaced++;
        }
    }
    if (bin.order != stack)
        vb_free(bin.order);
}

static vb_result bake(vb_volume* vol, const vb_mesh* mesh, const vb_bake_options* opt, int all_primitives,
                      float* tangents, vb_border_tangents_stats* stats, vb_error* err, int plain)
{
    memset(stats, 0, sizeof(*stats));
    if (!mesh->texcoords)
        return VB_OK;
    vb_affine w2i;
    if (!vb_affine_invert(vb_volume_transform(vol), &w2i))
        return VB_OK; /* a singular transform: the bake refused it earlier */
    size_t nb = vb_volume_brick_count(vol);
    int threads = opt->threads > 0 ? opt->threads : vb_cpu_count();
    vb_result r = VB_OK;
    vb_tri_bins bn = {NULL, NULL, NULL, 0};
    double* ix = (double*)vb_malloc((3 * (size_t)mesh->vertex_count + 1) * sizeof(double));
    bt_tri* tri = (bt_tri*)vb_calloc((size_t)mesh->triangle_count + 1, sizeof(bt_tri));
    vb_border_tangents_stats* count =
        (vb_border_tangents_stats*)vb_calloc((size_t)threads, sizeof(vb_border_tangents_stats));
    if (!vb__tri_bins_init(&bn, nb) || !ix || !tri || !count) {
        r = vb_error_set(err, VB_E_NOMEM, "out of memory for the border tangents");
        goto done;
    }
    for (size_t v = 0; v < mesh->vertex_count; ++v) {
        double w[3] = {mesh->positions[3 * v], mesh->positions[3 * v + 1], mesh->positions[3 * v + 2]};
        vb_affine_apply(&w2i, w, &ix[3 * v]);
    }
    for (size_t pi = 0; pi < mesh->primitive_count; ++pi) {
        const vb_primitive* pr = &mesh->primitives[pi];
        if (!all_primitives && !(pr->flags & VB_PRIM_SELECTED))
            continue;
        for (uint32_t t = pr->first_triangle; t < pr->first_triangle + pr->triangle_count; ++t) {
            tri_setup(mesh, ix, t, opt->uv_origin == VB_UV_BOTTOM_LEFT, opt->tangent == VB_TANGENT_GRADU, &tri[t]);
            if (!tri[t].ok)
                continue;
            const uint32_t* idx = &mesh->indices[3 * (size_t)t];
            double lo[3], hi[3];
            int ok = 1;
            for (int c = 0; c < 3; ++c) {
                lo[c] = fmin(ix[3 * (size_t)idx[0] + c], fmin(ix[3 * (size_t)idx[1] + c], ix[3 * (size_t)idx[2] + c]));
                hi[c] = fmax(ix[3 * (size_t)idx[0] + c], fmax(ix[3 * (size_t)idx[1] + c], ix[3 * (size_t)idx[2] + c]));
                lo[c] -= REACH;
                hi[c] += REACH;
                ok &= isfinite(lo[c]) && isfinite(hi[c]);
            }
            if (!ok)
                continue;
            if (!vb__tri_bins_add_near(&bn, vol, lo, hi, t, &ix[3 * (size_t)idx[0]], &ix[3 * (size_t)idx[1]],
                                       &ix[3 * (size_t)idx[2]], REACH)) {
                r = vb_error_set(err, VB_E_NOMEM, "out of memory for the border tangents");
                goto done;
            }
        }
    }
    bt_ctx ctx = {vol, mesh, opt, ix, tri, &bn, tangents, count, plain};
    vb_parallel_for(nb, threads, border_brick, &ctx);
    for (int t = 0; t < threads; ++t) { /* sums: the same for any thread count */
        stats->texels += count[t].texels;
        stats->replaced += count[t].replaced;
        stats->no_triangle += count[t].no_triangle;
        stats->degenerate += count[t].degenerate;
        stats->corrected += count[t].corrected;
    }

done:
    vb__tri_bins_free(&bn);
    vb_free(ix);
    vb_free(tri);
    vb_free(count);
    return r;
}

vb_result vb_border_tangents_bake(vb_volume* vol, const vb_mesh* mesh, const vb_bake_options* opt, int all_primitives,
                                  float* tangents, vb_border_tangents_stats* stats, vb_error* err)
{
    return bake(vol, mesh, opt, all_primitives, tangents, stats, err, 0);
}

vb_result vb__border_tangents_bake_plain(vb_volume* vol, const vb_mesh* mesh, const vb_bake_options* opt,
                                         int all_primitives, float* tangents, vb_border_tangents_stats* stats,
                                         vb_error* err)
{
    return bake(vol, mesh, opt, all_primitives, tangents, stats, err, 1);
}
