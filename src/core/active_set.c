/* This file is part of volbake; see vb.h for version/license details */
/* The active set (SPEC §2): the corner texels of every voxel a selected triangle
 * overlaps, and each such texel's shading normal, so the bake skips the texels no
 * triangle needs.
 *
 * References: T. Akenine-Möller, "Fast 3D triangle-box overlap testing" (2001): the
 * 13 separating axes; C. Ericson, "Real-Time Collision Detection" §5.1.5: closest
 * point on a triangle. */
#include "closest.h"
#include "vb_internal.h"

#include <math.h>
#include <string.h>

static inline double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline void sub3(const double a[3], const double b[3], double r[3])
{
    r[0] = a[0] - b[0], r[1] = a[1] - b[1], r[2] = a[2] - b[2];
}
static inline void cross3(const double a[3], const double b[3], double r[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

/* fmin and fmax as C11 7.12.12 defines them (a NaN argument gives the other one), inline:
 * the libm calls cost more than the triangle tests around them.  A zero's sign may differ
 * from libm's, which no caller can see (comparisons and floor only). */
static inline double min_d(double a, double b) { return (b < a || a != a) ? b : a; }
static inline double max_d(double a, double b) { return (b > a || a != a) ? b : a; }

/* Separated along axis l?  (triangle relative to the box centre) */
static int separated(const double l[3], const double* v[3], const double half[3])
{
    double p0 = dot3(l, v[0]), p1 = dot3(l, v[1]), p2 = dot3(l, v[2]);
    double lo = min_d(p0, min_d(p1, p2)), hi = max_d(p0, max_d(p1, p2));
    double r = half[0] * fabs(l[0]) + half[1] * fabs(l[1]) + half[2] * fabs(l[2]);
    return lo > r || hi < -r;
}

/* separated along the axis (l1 on axis i1, l2 on axis i2, 0 on the third; i1 < i2) */
static int separated2(double l1, double l2, int i1, int i2, const double* v[3], const double half[3])
{
    double p0 = l1 * v[0][i1] + l2 * v[0][i2], p1 = l1 * v[1][i1] + l2 * v[1][i2], p2 = l1 * v[2][i1] + l2 * v[2][i2];
    double lo = min_d(p0, min_d(p1, p2)), hi = max_d(p0, max_d(p1, p2));
    double r = half[i1] * fabs(l1) + half[i2] * fabs(l2);
    return lo > r || hi < -r;
}

int vb_triangle_box_overlap(const double center[3], const double half[3], const double v0[3], const double v1[3],
                            const double v2[3])
{
    double a[3], b[3], c[3];
    sub3(v0, center, a);
    sub3(v1, center, b);
    sub3(v2, center, c);
    const double* v[3] = {a, b, c};
    /* the box's own axes: the bounding boxes overlap */
    for (int k = 0; k < 3; ++k) {
        double lo = min_d(a[k], min_d(b[k], c[k])), hi = max_d(a[k], max_d(b[k], c[k]));
        if (lo > half[k] || hi < -half[k])
            return 0;
    }
    double e[3][3];
    sub3(b, a, e[0]);
    sub3(c, b, e[1]);
    sub3(a, c, e[2]);
    /* the triangle's plane */
    double n[3];
    cross3(e[0], e[1], n);
    if (separated(n, v, half))
        return 0;
    /* the 9 cross products of box axes and triangle edges: axis k x e has a zero k-th
     * component, so only the other two enter (the products and sums of the full 3-vector
     * test, less the terms that are zero: the same values but for a zero's sign, which no
     * comparison sees) */
    for (int i = 0; i < 3; ++i) {
        const double* ei = e[i];
        if ((ei[2] != 0.0 || ei[1] != 0.0) && separated2(-ei[2], ei[1], 1, 2, v, half)) /* x: (0, -e2, e1) */
            return 0;
        if ((ei[2] != 0.0 || ei[0] != 0.0) && separated2(ei[2], -ei[0], 0, 2, v, half)) /* y: (e2, 0, -e0) */
            return 0;
        if ((ei[1] != 0.0 || ei[0] != 0.0) && separated2(-ei[1], ei[0], 0, 1, v, half)) /* z: (-e1, e0, 0) */
            return 0;
    }
    return 1;
}

/* The axes of vb_triangle_box_overlap from the triangle's own edges (v1 - v0 where the exact
 * test takes (v1 - c) - (v0 - c)), with each axis's bounds widened by tol: the exact test's
 * projections differ from these by rounding only (below 2^-45 (|l| + M (|e| + 1)) (M + 1),
 * M the largest coordinate + 2), so a voxel past a bound by tol is decided alike by both.  A
 * cross axis is left out where its edge components are zero: so is it by the exact test (an
 * edge component that is zero here is zero there; one that is zero only there is tiny, and
 * its axis decides nothing here). */
void vb__tri_sat_init(vb_tri_sat* t, const double v0[3], const double v1[3], const double v2[3])
{
    const double* v[3] = {v0, v1, v2};
    t->v0 = v0, t->v1 = v1, t->v2 = v2;
    double e[3][3], big = 0.0, emax = 0.0;
    sub3(v1, v0, e[0]);
    sub3(v2, v1, e[1]);
    sub3(v0, v2, e[2]);
    for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) {
            big = max_d(big, fabs(v[i][c]));
            emax = max_d(emax, fabs(e[i][c]));
        }
    const double m = big + 2.0; /* a voxel centre tested lies within 1.5 of the triangle's box */
    /* the plane first and the box's own axes last: the plane separates most voxels that do
     * not overlap, the box's axes (the voxels walked are the triangle's box) almost none */
    double l[13][3];
    memset(l, 0, sizeof(l));
    int n = 0;
    cross3(e[0], e[1], l[n++]);
    for (int i = 0; i < 3; ++i) { /* box axis x edge i: x (0, -e2, e1), y (e2, 0, -e0), z (-e1, e0, 0) */
        const double* ei = e[i];
        if (ei[2] != 0.0 || ei[1] != 0.0)
            l[n][1] = -ei[2], l[n++][2] = ei[1];
        if (ei[2] != 0.0 || ei[0] != 0.0)
            l[n][0] = ei[2], l[n++][2] = -ei[0];
        if (ei[1] != 0.0 || ei[0] != 0.0)
            l[n][0] = -ei[1], l[n++][1] = ei[0];
    }
    for (int k = 0; k < 3; ++k)
        l[n++][k] = 1.0;
    t->axes = n;
    int finite = isfinite(m) && isfinite(emax);
    for (int k = 0; k < n; ++k) {
        memcpy(t->l[k], l[k], sizeof(l[k]));
        double p0 = dot3(l[k], v0), p1 = dot3(l[k], v1), p2 = dot3(l[k], v2);
        double lo = min_d(p0, min_d(p1, p2)), hi = max_d(p0, max_d(p1, p2));
        double l1 = fabs(l[k][0]) + fabs(l[k][1]) + fabs(l[k][2]), r = 0.5 * l1;
        double tol = 1e-10 * (l1 + m * (emax + 1.0)) * (m + 1.0); /* 2^-33: 2^12 past the bound */
        /* separated where lo - l.c > r or hi - l.c < -r */
        t->sep_lo[k] = lo - r - tol, t->sep_hi[k] = hi + r + tol;
        t->clear_lo[k] = lo - r + tol, t->clear_hi[k] = hi + r - tol;
        finite &= isfinite(t->sep_lo[k]) && isfinite(t->sep_hi[k]) && isfinite(t->clear_lo[k]) &&
                  isfinite(t->clear_hi[k]) && isfinite(l1);
    }
    t->usable = finite;
}

int vb__tri_sat_overlap(const vb_tri_sat* t, const double c[3])
{
    static const double half[3] = {0.5, 0.5, 0.5};
    if (!t->usable)
        return vb_triangle_box_overlap(c, half, t->v0, t->v1, t->v2);
    int clear = 1;
    for (int k = 0; k < t->axes; ++k) {
        const double lc = t->l[k][0] * c[0] + t->l[k][1] * c[1] + t->l[k][2] * c[2];
        if (lc < t->sep_lo[k] || lc > t->sep_hi[k])
            return 0;
        clear &= lc > t->clear_lo[k] && lc < t->clear_hi[k];
    }
    return clear ? 1 : vb_triangle_box_overlap(c, half, t->v0, t->v1, t->v2);
}

/* vb__tri_sat_overlap of the row of voxels x0 .. x0+n-1 (n <= 8) at (y, z), centres (x +
 * 0.5, y + 0.5, z + 0.5): bit i for voxel x0 + i.  An axis's projection is l0 cx + (l1 cy +
 * l2 cz), the row's part summed once (issue 13); it differs from vb__tri_sat_overlap's ((l0
 * cx + l1 cy) + l2 cz) by rounding only (a few ulps of the terms, a millionth of tol), so the
 * bounds decide alike and the exact test decides the rest as there.  An axis with l0 = 0 is
 * one value for the whole row (the same sum as there: (0 + l1 cy) + l2 cz). */
unsigned vb__tri_sat_row(const vb_tri_sat* t, int64_t x0, int n, int64_t y, int64_t z)
{
    static const double half[3] = {0.5, 0.5, 0.5};
    const unsigned all = (1u << n) - 1u;
    const double cy = (double)y + 0.5, cz = (double)z + 0.5;
    double cx[VB_BRICK_DIM];
    for (int i = 0; i < n; ++i)
        cx[i] = (double)(x0 + i) + 0.5;
    unsigned live = all, clear = all; /* live: separated along no axis yet */
    if (!t->usable)
        clear = 0;
    for (int k = 0; t->usable && k < t->axes && live; ++k) {
        const double part = t->l[k][1] * cy + t->l[k][2] * cz;
        if (t->l[k][0] == 0.0) {
            if (part < t->sep_lo[k] || part > t->sep_hi[k])
                return 0;
            if (!(part > t->clear_lo[k] && part < t->clear_hi[k]))
                clear = 0;
            continue;
        }
        for (int i = 0; i < n; ++i) {
            const double lc = t->l[k][0] * cx[i] + part;
            if (lc < t->sep_lo[k] || lc > t->sep_hi[k])
                live &= ~(1u << i);
            else if (!(lc > t->clear_lo[k] && lc < t->clear_hi[k]))
                clear &= ~(1u << i);
        }
    }
    for (unsigned todo = live & ~clear; todo; todo &= todo - 1) {
        const int i = __builtin_ctz(todo);
        const double c[3] = {cx[i], cy, cz};
        if (!vb_triangle_box_overlap(c, half, t->v0, t->v1, t->v2))
            live &= ~(1u << i);
    }
    return live;
}

/* Closest point of triangle (a,b,c) to p as barycentric weights (closest.h), for the
 * callers that need no inlining (encode). */
void vb__closest_barycentric(const double p[3], const double a[3], const double b[3], const double c[3], double w[3])
{
    vb__closest_barycentric_inline(p, a, b, c, w);
}

static inline int in_i32(int64_t x) { return x >= INT32_MIN && x <= INT32_MAX; }

/* x clamped to [lo, hi] (NaN gives lo) before it becomes an int. */
static int clamp_slot(double x, int lo, int hi)
{
    if (!(x > (double)lo))
        return lo;
    return x > (double)hi ? hi : (int)x;
}

/* uv units: 2 texels of encode's 2048^2 reference texture (VB_UV_WELD_TEXTURE), four times
 * the uv weld's default, so welded uvs (encode's) still match the mesh's own */
#define OWN_UV_TOL (2.0 / VB_UV_WELD_TEXTURE)

typedef struct normal_ctx {
    vb_volume* vol;
    const vb_mesh* mesh;
    const vb_affine* xform;
    const vb_affine* w2i;
    vb_tri_bins* bins;
} normal_ctx;

/* How far the uv of triangle t at pw is from (u, v) (max norm), by the better of encode's two
 * rules (src/core/encode.c texel_uv): bc, the closest point's barycentrics (closest), or the
 * plane projection's (plane), which is only computed when closest misses. */
static double uv_mismatch(const vb_mesh* m, uint32_t t, const double pw[3], const double bc[3], float u, float v)
{
    const uint32_t* idx = &m->indices[3 * (size_t)t];
    const float* uv[3] = {&m->texcoords[2 * (size_t)idx[0]], &m->texcoords[2 * (size_t)idx[1]],
                          &m->texcoords[2 * (size_t)idx[2]]};
    double cu = bc[0] * uv[0][0] + bc[1] * uv[1][0] + bc[2] * uv[2][0];
    double cv = bc[0] * uv[0][1] + bc[1] * uv[1][1] + bc[2] * uv[2][1];
    double e = max_d(fabs(cu - u), fabs(cv - v));
    if (e <= OWN_UV_TOL)
        return e;
    double a[3][3], e0[3], e1[3], d[3], wp[3];
    for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c)
            a[k][c] = m->positions[3 * (size_t)idx[k] + c];
    sub3(a[1], a[0], e0);
    sub3(a[2], a[0], e1);
    sub3(pw, a[0], d);
    double d00 = dot3(e0, e0), d01 = dot3(e0, e1), d11 = dot3(e1, e1), d20 = dot3(d, e0), d21 = dot3(d, e1);
    double den = d00 * d11 - d01 * d01;
    if (!(den > 1e-30 * d00 * d11) || !isfinite(den))
        return e; /* no plane: the closest point is all there is (as encode) */
    wp[1] = (d11 * d20 - d01 * d21) / den;
    wp[2] = (d00 * d21 - d01 * d20) / den;
    wp[0] = 1.0 - wp[1] - wp[2];
    double pu = wp[0] * uv[0][0] + wp[1] * uv[1][0] + wp[2] * uv[2][0];
    double pv = wp[0] * uv[0][1] + wp[1] * uv[1][1] + wp[2] * uv[2][1];
    return min_d(e, max_d(fabs(pu - u), fabs(pv - v)));
}

/* The closest point of triangle t to pw: its barycentrics bc, the squared distance in index
 * units (through w2i's linear part) returned. */
static double closest_on(const vb_mesh* m, const vb_affine* w2i, uint32_t t, const double pw[3], double bc[3])
{
    const uint32_t* idx = &m->indices[3 * (size_t)t];
    double a[3][3], q[3], d[3];
    for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c)
            a[k][c] = m->positions[3 * (size_t)idx[k] + c];
    vb__closest_barycentric_inline(pw, a[0], a[1], a[2], bc);
    for (int c = 0; c < 3; ++c)
        q[c] = bc[0] * a[0][c] + bc[1] * a[1][c] + bc[2] * a[2][c];
    sub3(pw, q, d);
    const double* l = w2i->a;
    double di[3] = {l[0] * d[0] + l[1] * d[1] + l[2] * d[2], l[3] * d[0] + l[4] * d[1] + l[5] * d[2],
                    l[6] * d[0] + l[7] * d[1] + l[8] * d[2]};
    return dot3(di, di);
}

/* The unit mesh normal of triangle t at barycentrics bc into out; 0 when it has none. */
static int normal_at(const vb_mesh* m, uint32_t t, const double bc[3], float out[3])
{
    const uint32_t* idx = &m->indices[3 * (size_t)t];
    double nn[3];
    for (int c = 0; c < 3; ++c)
        nn[c] = bc[0] * m->normals[3 * (size_t)idx[0] + c] + bc[1] * m->normals[3 * (size_t)idx[1] + c] +
                bc[2] * m->normals[3 * (size_t)idx[2] + c];
    double len = sqrt(dot3(nn, nn));
    if (!(len > 0.0) || !isfinite(len))
        return 0;
    for (int c = 0; c < 3; ++c)
        out[c] = (float)(nn[c] / len);
    return 1;
}

/* See brick_normals: texel s of b (world position pw, closest triangle near, at barycentrics
 * bc) takes the normal of the candidate that gives its uv, when near does not. */
static void own_uv_normal(const normal_ctx* ctx, const vb_brick* b, size_t bi, int s, const double pw[3], uint32_t near,
                          const double bc[3])
{
    const vb_mesh* m = ctx->mesh;
    if (uv_mismatch(m, near, pw, bc, b->u[s], b->v[s]) <= OWN_UV_TOL)
        return;
    uint32_t pick = UINT32_MAX;
    double pick_e = INFINITY, pick_d2 = INFINITY, pick_bc[3] = {0, 0, 0};
    for (uint32_t ti = 0; ti < ctx->bins->count[bi]; ++ti) {
        const uint32_t t = ctx->bins->tri[bi][ti];
        double tb[3];
        const double d2 = closest_on(m, ctx->w2i, t, pw, tb);
        if (!(d2 <= 3.0)) /* a triangle the texel is no voxel corner of */
            continue;
        const double e = uv_mismatch(m, t, pw, tb, b->u[s], b->v[s]);
        if (!(e <= OWN_UV_TOL) || e > pick_e || (e == pick_e && !(d2 < pick_d2)))
            continue;
        pick = t, pick_e = e, pick_d2 = d2;
        memcpy(pick_bc, tb, sizeof(tb));
    }
    float nn[3];
    float* out = vb_brick_normal(b, s);
    if (pick != UINT32_MAX && normal_at(m, pick, pick_bc, nn) &&
        (double)nn[0] * out[0] + (double)nn[1] * out[1] + (double)nn[2] * out[2] < VB_CREASE_COS)
        memcpy(out, nn, sizeof(nn));
}

/* The shading normal of each active texel of one brick: the mesh normal at the closest
 * point of the closest triangle among those within 2 texels (every triangle that
 * overlaps a voxel near the texel, so the true foot point of a texel up to sqrt(3)
 * texels off the surface is among them).  Ties go to the first triangle in mesh order.
 * A texel whose uv its closest triangle does not give (by either of encode's uv rules,
 * within OWN_UV_TOL) serves another surface: encode gave it to a chart whose surface had
 * no corner of its own in a cell (src/core/encode.c, "ownership"), such as a dome's foot
 * on the plate it stands on.  Its tangent is that chart's, so its normal is too: the
 * normal of the candidate within sqrt(3) texels (a triangle the texel can be a voxel corner
 * of) whose uv at the texel is nearest the texel's (then the nearer triangle, then mesh
 * order), if one is within OWN_UV_TOL and turns from the closest
 * triangle's normal by more than encode's crease angle (VB_CREASE_COS).  Across a seam of
 * a smooth surface (a torus's u = 0 / 1, a mirror line) the texel keeps its closest
 * triangle's normal: the two are the same surface.  With the closest triangle's
 * normal the bake made the dome's vertical tangent orthogonal to the plate's normal, a
 * horizontal direction the fetch then used on the dome (issue 14: ClearCoatTest at 256,
 * 0.523 deg mean with the plate's normal, 0.425 with the chart's; README "encode"). */
static void brick_normals(void* p, size_t bi, int thread)
{
    (void)thread;
    normal_ctx* ctx = (normal_ctx*)p;
    vb_brick* b = vb_volume_brick(ctx->vol, bi);
    uint32_t n = ctx->bins->count[bi];
    if (!n)
        return;
    double pos[VB_BRICK_TEXELS][3]; /* world positions of the active texels, computed once */
    /* the squared world distance to each texel's best surface point so far: scratch of
     * this brick's search (float, as the comparisons below have always rounded it) */
    float dist2[VB_BRICK_TEXELS];
    /* each active texel's normal (vb_brick_normal ranks the active bits): found once here,
     * not at every closer triangle (issue 13) */
    float* normal_of[VB_BRICK_TEXELS];
    uint32_t near[VB_BRICK_TEXELS]; /* the closest triangle so far, UINT32_MAX: none */
    double near_bc[VB_BRICK_TEXELS][3];
    /* dist2 times vb__affine_area_unit (1 at common voxel sizes): a world d2 past FLT_MAX (voxels
     * over ~1e19) was inf, and the last triangle in range won, not the closest
     * (stress/voxel_size_huge) */
    const double unit = vb__affine_area_unit(ctx->w2i);
    for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
        dist2[s] = INFINITY;
        near[s] = UINT32_MAX;
        if (!VB_ACTIVE_GET(b, s))
            continue; /* never visited below: the rows' active bits */
        normal_of[s] = vb_brick_normal(b, s);
        double tidx[3] = {b->origin[0] + (s & 7), b->origin[1] + ((s >> 3) & 7), b->origin[2] + (s >> 6)};
        vb_affine_apply(ctx->xform, tidx, pos[s]);
    }
    for (uint32_t ti = 0; ti < n; ++ti) {
        const uint32_t* idx = &ctx->mesh->indices[3 * (size_t)ctx->bins->tri[bi][ti]];
        double w[3][3], ix[3][3];
        const float* vn[3];
        for (int k = 0; k < 3; ++k) {
            const float* vp = &ctx->mesh->positions[3 * (size_t)idx[k]];
            w[k][0] = vp[0], w[k][1] = vp[1], w[k][2] = vp[2];
            vb_affine_apply(ctx->w2i, w[k], ix[k]);
            vn[k] = &ctx->mesh->normals[3 * (size_t)idx[k]];
        }
        /* the distance to the triangle's plane bounds the distance to the triangle */
        double e1[3], e2[3], fn[3];
        sub3(w[1], w[0], e1);
        sub3(w[2], w[0], e2);
        cross3(e1, e2, fn);
        double fl = sqrt(dot3(fn, fn));
        if (!(fl > 0.0))
            continue;
        for (int c = 0; c < 3; ++c)
            fn[c] /= fl;
        /* the triangle's world box, widened by a relative margin past any rounding of the
         * closest point: a texel farther from it than its best distance so far cannot take
         * this triangle (the exact test below would refuse it), so it is skipped early */
        double wlo[3], whi[3];
        for (int c = 0; c < 3; ++c) {
            wlo[c] = min_d(w[0][c], min_d(w[1][c], w[2][c]));
            whi[c] = max_d(w[0][c], max_d(w[1][c], w[2][c]));
            const double m = 1e-6 * (fabs(wlo[c]) + fabs(whi[c]) + (whi[c] - wlo[c]));
            wlo[c] -= m, whi[c] += m;
        }
        int lo[3], hi[3];
        for (int c = 0; c < 3; ++c) { /* clamped in double: a huge float to int is UB */
            /* [0, 8] and [-1, 7]: a range past the brick stays empty */
            lo[c] = clamp_slot(floor(min_d(ix[0][c], min_d(ix[1][c], ix[2][c]))) - 2.0 - b->origin[c], 0, 8);
            hi[c] = clamp_slot(floor(max_d(ix[0][c], max_d(ix[1][c], ix[2][c]))) + 3.0 - b->origin[c], -1, 7);
        }
        if (lo[0] > hi[0])
            continue;
        /* the x range as a mask of a row's 8 bits: only the active texels are visited */
        const unsigned xmask = (0xFFu >> (7 - hi[0])) & (0xFFu << lo[0]);
        for (int z = lo[2]; z <= hi[2]; ++z)
            for (int y = lo[1]; y <= hi[1]; ++y)
                for (unsigned row = (unsigned)(b->active[z] >> (8 * y)) & xmask; row; row &= row - 1) {
                    const int s = VB_SLOT(__builtin_ctz(row), y, z);
                    const double* pw = pos[s];
                    double rel[3], bc[3];
                    sub3(pw, w[0], rel);
                    double pd = dot3(rel, fn);
                    if (!(pd * pd * unit < dist2[s]))
                        continue;
                    double bd2 = 0.0; /* squared distance to the widened box: a lower bound */
                    for (int c = 0; c < 3; ++c) {
                        const double e = pw[c] < wlo[c] ? wlo[c] - pw[c] : pw[c] > whi[c] ? pw[c] - whi[c] : 0.0;
                        bd2 += e * e;
                    }
                    if (bd2 * unit > 1.000001 * (double)dist2[s])
                        continue;
                    vb__closest_barycentric_inline(pw, w[0], w[1], w[2], bc);
                    double q[3], d[3];
                    for (int c = 0; c < 3; ++c)
                        q[c] = bc[0] * w[0][c] + bc[1] * w[1][c] + bc[2] * w[2][c];
                    sub3(pw, q, d);
                    double d2 = dot3(d, d) * unit;
                    if (!(d2 < dist2[s]))
                        continue;
                    double nn[3];
                    for (int c = 0; c < 3; ++c)
                        nn[c] = bc[0] * vn[0][c] + bc[1] * vn[1][c] + bc[2] * vn[2][c];
                    double len = sqrt(dot3(nn, nn));
                    if (!(len > 0.0) || !isfinite(len))
                        continue;
                    dist2[s] = (float)d2;
                    near[s] = ctx->bins->tri[bi][ti];
                    memcpy(near_bc[s], bc, sizeof(bc));
                    float* out = normal_of[s];
                    for (int c = 0; c < 3; ++c)
                        out[c] = (float)(nn[c] / len);
                }
    }
    if (!ctx->mesh->texcoords)
        return;
    for (int s = 0; s < VB_BRICK_TEXELS; ++s)
        if (near[s] != UINT32_MAX)
            own_uv_normal(ctx, b, bi, s, pos[s], near[s], near_bc[s]);
}

static int brick_exists(const vb_volume* vol, int64_t x, int64_t y, int64_t z)
{
    return in_i32(x) && in_i32(y) && in_i32(z) && vb_volume_brick_find(vol, (int32_t)x, (int32_t)y, (int32_t)z);
}

/* Which of the bricks holding a corner of the voxels whose min corner lies in the chunk
 * at (bx,by,bz) comes first (d = dx + 2 dy + 4 dz, the brick at chunk + 8 d), or -1. */
static int chunk_first_brick(const vb_volume* vol, int64_t bx, int64_t by, int64_t bz)
{
    for (int d = 0; d < 8; ++d)
        if (brick_exists(vol, bx + 8 * (d & 1), by + 8 * ((d >> 1) & 1), bz + 8 * (d >> 2)))
            return d;
    return -1;
}

/* floor(x) clamped to [lo, hi], in double first: converting a float beyond the integer
 * range is undefined behaviour (C11 6.3.1.4), and an outlier vertex gives such values. */
static int64_t floor_clamp(double x, int64_t lo, int64_t hi)
{
    double f = floor(x);
    if (!(f >= (double)lo))
        return lo;
    if (f > (double)hi)
        return hi;
    return (int64_t)f;
}

static int64_t floor8(int64_t x) { return x >= 0 ? x / 8 * 8 : -((-x + 7) / 8) * 8; }

/* A triangle in index space and its voxels (min corners) clipped to the grid's chunks:
 * 0 if it is degenerate or not finite (bad), 1 if its box misses the chunks (empty), 2 if
 * there are voxels to walk.  Pure: the serial passes and the bricks compute it alike. */
static int tri_voxels(const vb_mesh* mesh, const vb_affine* w2i, uint32_t tri, const int64_t glo[3],
                      const int64_t ghi[3], double v[3][3], int64_t lo[3], int64_t hi[3])
{
    const uint32_t* idx = &mesh->indices[3 * (size_t)tri];
    int bad = 0;
    for (int k = 0; k < 3 && !bad; ++k) {
        if (idx[k] >= mesh->vertex_count) {
            bad = 1;
            break;
        }
        const float* p = &mesh->positions[3 * (size_t)idx[k]];
        double wp[3] = {p[0], p[1], p[2]};
        bad |= !isfinite(wp[0]) || !isfinite(wp[1]) || !isfinite(wp[2]);
        vb_affine_apply(w2i, wp, v[k]);
    }
    double e1[3], e2[3], n[3];
    if (!bad) {
        sub3(v[1], v[0], e1);
        sub3(v[2], v[0], e2);
        cross3(e1, e2, n);
        bad = !(dot3(n, n) > 0.0) || !isfinite(dot3(n, n));
    }
    if (bad)
        return 0;
    /* the triangle's voxels, clipped to the grid's chunks: voxels past them have no
     * present corner, so work follows what overlaps the grid, never the size of the
     * triangle (an outlier vertex, a node scale of 1e30) */
    int empty = 0;
    for (int c = 0; c < 3; ++c) {
        lo[c] = floor_clamp(min_d(v[0][c], min_d(v[1][c], v[2][c])), glo[c], ghi[c] + 1);
        hi[c] = floor_clamp(max_d(v[0][c], max_d(v[1][c], v[2][c])), glo[c] - 1, ghi[c]);
        empty |= lo[c] > hi[c];
    }
    return empty ? 1 : 2;
}

typedef struct mark_ctx {
    vb_volume* vol;
    const vb_mesh* mesh;
    const vb_affine* w2i;
    const vb_tri_bins* bins; /* per brick: the triangles whose voxels reach a chunk it may own */
    int64_t glo[3], ghi[3];
    uint8_t* touched; /* per triangle: marked a present texel (relaxed atomic stores of 1) */
    uint64_t voxels;  /* atomic sum */
    /* per brick: its zoned slots as bits (8 words), found by the first item that needs them
     * (present_done, release / acquire; two finding them at once store the same words) */
    uint64_t* present;
    uint8_t* present_done;
} mark_ctx;

/* brick bi's zoned slots as 8 words of bits into mask (bit s % 64 of word s / 64: zone != 0);
 * every access atomic (a second item may store the same words while this one reads) */
static void brick_present(const mark_ctx* ctx, size_t bi, uint64_t mask[VB_BRICK_TEXELS / 64])
{
    uint64_t* at = &ctx->present[VB_BRICK_TEXELS / 64 * bi];
    if (__atomic_load_n(&ctx->present_done[bi], __ATOMIC_ACQUIRE)) {
        for (int w = 0; w < VB_BRICK_TEXELS / 64; ++w)
            mask[w] = __atomic_load_n(&at[w], __ATOMIC_RELAXED);
        return;
    }
    const vb_brick* t = vb_volume_brick(ctx->vol, bi);
    for (int w = 0; w < VB_BRICK_TEXELS / 64; ++w) {
        uint64_t m = 0;
        for (int i = 0; i < 64; ++i)
            m |= (uint64_t)(t->zone[64 * w + i] != 0) << i;
        mask[w] = m;
        __atomic_store_n(&at[w], m, __ATOMIC_RELAXED);
    }
    __atomic_store_n(&ctx->present_done[bi], (uint8_t)1, __ATOMIC_RELEASE);
}

/* Bins a triangle to the bricks that own its voxels' chunks (the chunk at c is walked
 * by its first brick c + 8 d, chunk_first_brick).  A box of more chunks than 8 bricks
 * (an outlier vertex, a grid of scattered bricks) bins to every brick that may own one
 * of them instead, so work follows the grid, never the triangle's size. */
static int bin_to_owners(vb_tri_bins* bn, vb_volume* vol, size_t nb, const int64_t lo[3], const int64_t hi[3],
                         uint32_t tri)
{
    double chunks = 1.0; /* up to 2^87 for a grid spanning the int32 range */
    for (int c = 0; c < 3; ++c)
        chunks *= (double)((hi[c] - floor8(lo[c])) / 8 + 1);
    if (chunks > 8.0 * (double)nb) {
        int64_t blo[3], bhi[3];
        for (int c = 0; c < 3; ++c)
            blo[c] = floor8(lo[c]), bhi[c] = floor8(hi[c]) + 8;
        return vb__tri_bins_add_box(bn, vol, blo, bhi, tri, NULL, NULL);
    }
    for (int64_t bz = floor8(lo[2]); bz <= hi[2]; bz += 8)
        for (int64_t by = floor8(lo[1]); by <= hi[1]; by += 8)
            for (int64_t bx = floor8(lo[0]); bx <= hi[0]; bx += 8) {
                const int d = chunk_first_brick(vol, bx, by, bz);
                if (d < 0)
                    continue;
                /* the owner exists, so its origin is within the int32 range */
                const size_t bi = vb__volume_find_index(
                    vol, (int32_t)(bx + 8 * (d & 1)), (int32_t)(by + 8 * ((d >> 1) & 1)), (int32_t)(bz + 8 * (d >> 2)));
                if (!vb__tri_bins_add(bn, bi, tri))
                    return 0;
            }
    return 1;
}

/* Pass 1 of one brick B: the chunks B owns (chunk c = B - 8 d is walked by the first
 * brick among c + 8 d' that exists, as chunk_first_brick), each triangle of B's bin
 * walking its voxels in them.  A corner may lie in a neighbouring brick (B - 8 .. B + 8),
 * which other items mark too: the bits are gathered per neighbour and set with atomic ORs
 * at the end, so the set is the same for any thread count and order, as are the counts
 * (sums) and the touched flags. */
static void brick_marks(void* p, size_t bi, int thread)
{
    (void)thread;
    mark_ctx* ctx = (mark_ctx*)p;
    uint32_t n = ctx->bins->count[bi];
    if (!n)
        return;
    const vb_brick* b = vb_volume_brick(ctx->vol, bi);
    int64_t own[8][3];
    int owned = 0;
    for (int d = 0; d < 8; ++d) {
        const int64_t cb[3] = {(int64_t)b->origin[0] - 8 * (d & 1), (int64_t)b->origin[1] - 8 * ((d >> 1) & 1),
                               (int64_t)b->origin[2] - 8 * (d >> 2)};
        if (chunk_first_brick(ctx->vol, cb[0], cb[1], cb[2]) == d)
            memcpy(own[owned++], cb, sizeof(cb));
    }
    if (!owned)
        return;
    vb_brick* nbr[27]; /* the bricks at B + 8 (dx, dy, dz), d in -1..1: (dx+1) + 3 (dy+1) + 9 (dz+1) */
    size_t nbi[27];    /* and their indices */
    for (int q = 0; q < 27; ++q) {
        int64_t o[3] = {(int64_t)b->origin[0] + 8 * (q % 3 - 1), (int64_t)b->origin[1] + 8 * (q / 3 % 3 - 1),
                        (int64_t)b->origin[2] + 8 * (q / 9 - 1)};
        nbi[q] = in_i32(o[0]) && in_i32(o[1]) && in_i32(o[2])
                     ? vb__volume_find_index(ctx->vol, (int32_t)o[0], (int32_t)o[1], (int32_t)o[2])
                     : SIZE_MAX;
        nbr[q] = nbi[q] == SIZE_MAX ? NULL : vb_volume_brick(ctx->vol, nbi[q]);
    }
    uint64_t voxels = 0;
    /* the bits this item sets in each neighbour (nbr's order), merged once at the end: one
     * atomic OR a word that changed instead of one a corner */
    uint64_t marks[27][VB_BRICK_TEXELS / 64];
    memset(marks, 0, sizeof(marks));
    for (uint32_t ti = 0; ti < n; ++ti) {
        const uint32_t tri = ctx->bins->tri[bi][ti];
        double v[3][3];
        int64_t lo[3], hi[3];
        if (tri_voxels(ctx->mesh, ctx->w2i, tri, ctx->glo, ctx->ghi, v, lo, hi) != 2)
            continue;
        int touched = 0;
        vb_tri_sat sat;
        vb__tri_sat_init(&sat, v[0], v[1], v[2]);
        for (int k = 0; k < owned; ++k) {
            const int64_t* cb = own[k];
            int64_t a0[3], a1[3];
            int out = 0;
            for (int c = 0; c < 3; ++c) {
                a0[c] = cb[c] > lo[c] ? cb[c] : lo[c];
                a1[c] = cb[c] + 7 < hi[c] ? cb[c] + 7 : hi[c];
                out |= a0[c] > a1[c];
            }
            if (out)
                continue;
            /* the overlapped voxels of the chunk (min corners, bit x + 8 y of word z) */
            uint64_t vox[VB_BRICK_DIM];
            memset(vox, 0, sizeof(vox));
            const int sx = (int)(a0[0] - cb[0]);
            for (int64_t z = a0[2]; z <= a1[2]; ++z)
                for (int64_t y = a0[1]; y <= a1[1]; ++y) {
                    const unsigned row = vb__tri_sat_row(&sat, a0[0], (int)(a1[0] - a0[0] + 1), y, z);
                    voxels += (uint64_t)vb_popcount64(row);
                    vox[z - cb[2]] |= (uint64_t)(row << sx) << (8 * (y - cb[1]));
                }
            /* their corners (voxel + {0,1}^3), in the chunk's brick (e = 0) and in the next
             * one along each axis (e = 1: the corners at 8) */
            uint64_t cx[2][VB_BRICK_DIM], cy[4][VB_BRICK_DIM];
            for (int z = 0; z < VB_BRICK_DIM; ++z) {
                cx[0][z] = vox[z] | ((vox[z] << 1) & ~UINT64_C(0x0101010101010101));
                cx[1][z] = (vox[z] >> 7) & UINT64_C(0x0101010101010101);
                for (int ex = 0; ex < 2; ++ex) {
                    cy[ex][z] = cx[ex][z] | (cx[ex][z] << 8);
                    cy[2 + ex][z] = cx[ex][z] >> 56;
                }
            }
            for (int e = 0; e < 8; ++e) { /* e = ex + 2 ey + 4 ez */
                const int ex = e & 1, ey = (e >> 1) & 1, ez = e >> 2;
                const uint64_t* src = cy[ex + 2 * ey];
                uint64_t c[VB_BRICK_DIM], any = 0;
                for (int z = 0; z < VB_BRICK_DIM; ++z) {
                    c[z] = ez ? (z == 0 ? src[VB_BRICK_DIM - 1] : 0) : src[z] | (z ? src[z - 1] : 0);
                    any |= c[z];
                }
                if (!any)
                    continue;
                /* the brick at cb + 8 e relative to B: cb = B - 8 d */
                const int64_t o[3] = {cb[0] + 8 * ex - b->origin[0], cb[1] + 8 * ey - b->origin[1],
                                      cb[2] + 8 * ez - b->origin[2]};
                const int q = (int)(o[0] / 8 + 1) + 3 * (int)(o[1] / 8 + 1) + 9 * (int)(o[2] / 8 + 1);
                const vb_brick* t = nbr[q];
                if (!t)
                    continue;
                uint64_t present[VB_BRICK_TEXELS / 64];
                brick_present(ctx, nbi[q], present);
                for (int z = 0; z < VB_BRICK_DIM; ++z) {
                    const uint64_t hit = c[z] & present[z];
                    marks[q][z] |= hit;
                    touched |= hit != 0;
                }
            }
        }
        if (touched)
            __atomic_store_n(&ctx->touched[tri], (uint8_t)1, __ATOMIC_RELAXED);
    }
    for (int q = 0; q < 27; ++q)
        for (int w = 0; w < VB_BRICK_TEXELS / 64; ++w)
            if (marks[q][w])
                __atomic_fetch_or(&nbr[q]->active[w], marks[q][w], __ATOMIC_RELAXED);
    __atomic_fetch_add(&ctx->voxels, voxels, __ATOMIC_RELAXED);
}

/* The two serial passes over the used triangles (in mesh order, each with tri_voxels'
 * kind and voxel range): pass 0 counts them and bins them for the marks, the pass after
 * the marks bins the triangles that marked a texel for the normals. */
typedef struct pass_ctx {
    vb_volume* vol;
    size_t nb;
    vb_tri_bins* bins;
    const mark_ctx* marks;
    vb_active_stats* stats;
    const int64_t *glo, *ghi;
} pass_ctx;

/* 0: out of memory (the walk stops) */
typedef int (*tri_visit)(pass_ctx* pc, uint32_t tri, int kind, const int64_t lo[3], const int64_t hi[3]);

static int each_triangle(const vb_mesh* mesh, const vb_active_options* opt, const vb_affine* w2i, const int64_t glo[3],
                         const int64_t ghi[3], tri_visit visit, pass_ctx* pc)
{
    for (size_t pi = 0; pi < mesh->primitive_count; ++pi) {
        const vb_primitive* prim = &mesh->primitives[pi];
        if (!opt->all_primitives && !(prim->flags & VB_PRIM_SELECTED))
            continue;
        for (uint32_t tri = prim->first_triangle; tri < prim->first_triangle + prim->triangle_count; ++tri) {
            double v[3][3];
            int64_t lo[3], hi[3];
            const int kind = tri_voxels(mesh, w2i, tri, glo, ghi, v, lo, hi);
            if (!visit(pc, tri, kind, lo, hi))
                return 0;
        }
    }
    return 1;
}

/* pass 0: the counts, and the bins of pass 1 (the bricks that own the triangle's chunks) */
static int count_and_bin(pass_ctx* pc, uint32_t tri, int kind, const int64_t lo[3], const int64_t hi[3])
{
    pc->stats->triangles++;
    if (kind == 0) {
        pc->stats->degenerate_triangles++;
        return 1;
    }
    if (kind == 1) {
        pc->stats->triangles_outside++;
        return 1;
    }
    return bin_to_owners(pc->bins, pc->vol, pc->nb, lo, hi, tri);
}

/* after pass 1: a triangle that marked a texel, binned to the bricks within 2 texels (brick
 * origins, within the grid's box) for the normals of pass 2; one that marked none is outside */
static int bin_near(pass_ctx* pc, uint32_t tri, int kind, const int64_t lo[3], const int64_t hi[3])
{
    if (kind != 2)
        return 1;
    const int touched = pc->marks->touched[tri];
    pc->stats->triangles_outside += !touched;
    if (!touched)
        return 1;
    int64_t blo[3], bhi[3];
    for (int c = 0; c < 3; ++c) {
        blo[c] = floor8(lo[c] - 2 > pc->glo[c] ? lo[c] - 2 : pc->glo[c]);
        bhi[c] = hi[c] + 3 < pc->ghi[c] ? hi[c] + 3 : pc->ghi[c];
    }
    return vb__tri_bins_add_box(pc->bins, pc->vol, blo, bhi, tri, NULL, NULL);
}

/* Dilation by one 6-connected step: new texels take the normalized sum of their
 * active neighbours' normals (two phases, so the result is order-independent). */
static vb_result dilate_once(vb_volume* vol, vb_error* err)
{
    size_t nb = vb_volume_brick_count(vol);
    uint64_t* grow = (uint64_t*)vb_calloc(nb * 8 + 1, sizeof(uint64_t));
    float* gn = (float*)vb_calloc(nb * VB_BRICK_TEXELS * 3 + 1, sizeof(float));
    if (!grow || !gn) {
        vb_free(grow);
        vb_free(gn);
        return vb_error_set(err, VB_E_NOMEM, "out of memory dilating the active set");
    }
    static const int off[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (size_t bi = 0; bi < nb; ++bi) {
        const vb_brick* b = vb_volume_brick(vol, bi);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            if (b->zone[s] == 0 || VB_ACTIVE_GET(b, s))
                continue;
            int64_t p[3] = {(int64_t)b->origin[0] + (s & 7), (int64_t)b->origin[1] + ((s >> 3) & 7),
                            (int64_t)b->origin[2] + (s >> 6)};
            double n[3] = {0.0, 0.0, 0.0};
            int any = 0;
            for (int k = 0; k < 6; ++k) {
                int64_t t[3] = {p[0] + off[k][0], p[1] + off[k][1], p[2] + off[k][2]};
                if (!in_i32(t[0]) || !in_i32(t[1]) || !in_i32(t[2]))
                    continue; /* past the int32 index limits: absent */
                const vb_brick* q = vb_volume_brick_find(vol, (int32_t)t[0], (int32_t)t[1], (int32_t)t[2]);
                if (!q)
                    continue;
                int qs = VB_SLOT((int)(t[0] - q->origin[0]), (int)(t[1] - q->origin[1]), (int)(t[2] - q->origin[2]));
                if (!VB_ACTIVE_GET(q, qs))
                    continue;
                any = 1;
                const float* qn = vb_brick_normal(q, qs);
                if (qn)
                    for (int c = 0; c < 3; ++c)
                        n[c] += qn[c];
            }
            if (!any)
                continue;
            grow[8 * bi + (s >> 6)] |= (uint64_t)1 << (s & 63);
            double len = sqrt(dot3(n, n));
            if (len > 0.0)
                for (int c = 0; c < 3; ++c)
                    gn[3 * (VB_BRICK_TEXELS * bi + s) + c] = (float)(n[c] / len);
        }
    }
    int ok = 1;
    for (size_t bi = 0; ok && bi < nb; ++bi) {
        vb_brick* b = vb_volume_brick(vol, bi);
        if (!(ok = vb__volume_grow_active(vol, bi, &grow[8 * bi])) || !b->normal)
            continue;
        for (int s = 0; s < VB_BRICK_TEXELS; ++s)
            if ((grow[8 * bi + (s >> 6)] >> (s & 63)) & 1)
                memcpy(vb_brick_normal(b, s), &gn[3 * (VB_BRICK_TEXELS * bi + s)], 3 * sizeof(float));
    }
    vb_free(grow);
    vb_free(gn);
    return ok ? VB_OK : vb_error_set(err, VB_E_NOMEM, "out of memory for the texel normals");
}

vb_result vb_active_set_compute(vb_volume* vol, const vb_mesh* mesh, const vb_active_options* opt_in,
                                vb_active_stats* stats, vb_error* err)
{
    vb_active_options opt = opt_in ? *opt_in : (vb_active_options){0};
    memset(stats, 0, sizeof(*stats));
    vb_volume_clear_active(vol);
    const vb_affine* xform = vb_volume_transform(vol);
    vb_affine w2i;
    if (!vb_affine_invert(xform, &w2i))
        return vb_error_set(err, VB_E_INPUT, "grid transform is singular");

    size_t nb = vb_volume_brick_count(vol);
    int32_t g32lo[3] = {0, 0, 0}, g32hi[3] = {-1, -1, -1};
    vb_volume_index_bounds(vol, g32lo, g32hi);
    /* the min corners of the voxels in a chunk near a brick (see brick_marks) */
    int64_t glo[3], ghi[3];
    for (int c = 0; c < 3; ++c)
        glo[c] = (int64_t)g32lo[c] - VB_BRICK_DIM, ghi[c] = g32hi[c];
    vb_tri_bins bn; /* triangles near each brick: the candidates for its texels' normals */
    memset(&bn, 0, sizeof(bn));
    vb_result r = VB_OK;
    mark_ctx mctx;
    memset(&mctx, 0, sizeof(mctx));
    mctx.vol = vol, mctx.mesh = mesh, mctx.w2i = &w2i;
    memcpy(mctx.glo, glo, sizeof(glo));
    memcpy(mctx.ghi, ghi, sizeof(ghi));
    mctx.touched = (uint8_t*)vb_calloc(mesh->triangle_count + 1, 1);
    mctx.present = (uint64_t*)vb_malloc((nb + 1) * (VB_BRICK_TEXELS / 64) * sizeof(uint64_t));
    mctx.present_done = (uint8_t*)vb_calloc(nb + 1, 1);
    vb_tri_bins mb; /* pass 1's bins: the triangles whose voxels reach a chunk a brick may own */
    memset(&mb, 0, sizeof(mb));
    if (!mctx.touched || !mctx.present || !mctx.present_done || !vb__tri_bins_init(&mb, nb)) {
        r = vb_error_set(err, VB_E_NOMEM, "out of memory for the active set");
        goto done;
    }
    /* pass 0, in mesh order: count and bin the triangles (a brick owns chunks up to 8
     * below its origin, so the bricks up to 8 past the triangle's chunks) */
    pass_ctx pc = {vol, nb, &mb, &mctx, stats, glo, ghi};
    if (!each_triangle(mesh, &opt, &w2i, glo, ghi, count_and_bin, &pc)) {
        r = vb_error_set(err, VB_E_NOMEM, "out of memory for the active set");
        goto done;
    }
    /* pass 1, brick by brick in parallel: mark the corners of the overlapped voxels */
    mctx.bins = &mb;
    vb_parallel_for(nb, opt.threads, brick_marks, &mctx);
    stats->voxels = mctx.voxels;
    vb__tri_bins_free(&mb);
    vb_free(mctx.present);
    vb_free(mctx.present_done);
    mctx.present = NULL, mctx.present_done = NULL;
    /* the normals, 12 bytes an active texel (issue 13), once the marks are known */
    if (!vb__volume_alloc_normals(vol)) {
        r = vb_error_set(err, VB_E_NOMEM, "out of memory for the texel normals");
        goto done;
    }
    if (!vb__tri_bins_init(&bn, nb)) {
        r = vb_error_set(err, VB_E_NOMEM, "out of memory for the active set");
        goto done;
    }
    /* in mesh order: bin each overlapping triangle to the bricks within 2 texels of it */
    pc.bins = &bn;
    if (!each_triangle(mesh, &opt, &w2i, glo, ghi, bin_near, &pc)) {
        r = vb_error_set(err, VB_E_NOMEM, "out of memory for the active set");
        goto done;
    }
    /* pass 2, brick by brick in parallel: every texel's normal from its candidates */
    normal_ctx nctx = {vol, mesh, xform, &w2i, &bn};
    vb_parallel_for(nb, opt.threads, brick_normals, &nctx);
done:
    vb__tri_bins_free(&mb);
    vb__tri_bins_free(&bn);
    vb_free(mctx.touched);
    vb_free(mctx.present);
    vb_free(mctx.present_done);
    if (r != VB_OK)
        return r;
    for (int step = 0; step < opt.pad; ++step) {
        vb_result rd = dilate_once(vol, err);
        if (rd != VB_OK)
            return rd;
    }
    /* the active count (the caller's vb_volume_compute_stats recounts everything else), and
     * the tangents' ranks of the final bits (vb_brick_tangent) */
    stats->active = vb__volume_rank_tangents(vol);
    return VB_OK;
}
