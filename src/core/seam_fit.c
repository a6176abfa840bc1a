/* This file is part of volbake; see vb.h for version/license details */
/* The seam fit (--seam-fit, issue 14; seam_fit.h).
 *
 * Why: near a chart border the README's coherent fetch keeps, of the 8 corner texels of the
 * trilinear footprint, the cluster of one chart and blends it.  The values those corners hold
 * come from the differences or from one nearest triangle (border_tangents.c): each is right at
 * its own texel centre, but a fragment between them, on a bevel narrower than a texel or where
 * the winning cluster has only the far corners, gets a blend that no corner choice repairs
 * (measured on button, controller and DamagedHelmet_mikk at 256: in 19-36 % of the near-seam
 * samples no corner held a tangent within 8 deg of the truth).  So the values change: each
 * border texel takes the value that makes the fetch right where the surface actually is.
 *
 * What: surface samples of our own (each selected triangle cut into n x n equal sub-triangles,
 * n = ceil(SAMPLES_PER_TEXEL * its longest edge in texels), one sample at each one's centroid,
 * weighted by its world area), the ones whose footprint holds a border texel (active, side
 * below VB_SIDE_MAX in |w|).  Each sample's reference is its triangle's exact tangent (SPEC
 * §4's definition from TEXCOORD, made orthogonal to the interpolated vertex normal: what
 * `eval --ref uv` measures against) and w.  The fetch is vb_coherent_fetch on the values the
 * texture will hold; a sample whose winning cluster has the other sign of w (the fit cannot
 * change w) is left out.  With the winners fixed, the fetch is linear in the values: least
 * squares (vb__seam_fit_solve) over free unit 3D values (below) with a prior towards the bake's
 * value (VB_SEAM_FIT_PRIOR of the texel's own sample weight), which keeps a texel that its
 * samples do not determine (they all fetch it with its neighbours in one ratio) near where the
 * bake put it.  The winners are then taken again from the new values (ROUNDS times).  Texels that are not border texels keep their value; a border
 * texel without a sample keeps its value.  Read through fit_load, written through fit_store
 * only.  Memory (issue 13): the samples are never stored; each pass (count, fill, the rounds)
 * makes them again on the -j threads, numbered by the count pass, and only the solve's
 * per-sample arrays and the border texels' normals are kept (DamagedHelmet at 256: peak RSS
 * +17 MB over --seam-fit off, +62 MB when all samples were stored).  Measured at 256 (bake -f
 * rgba16f, eval --ref uv, coherent mean, near-seam / interior): DamagedHelmet 0.725 -> 0.621
 * deg (2.92x -> 2.36x), DamagedHelmet_mikk 1.015 -> 0.903 (4.74x -> 4.15x), controller 1.042 ->
 * 0.894 (5.64x -> 4.36x), button 0.797 -> 0.646 (13.8x -> 10.0x), spot, NormalTangentMirrorTest
 * and ClearCoatTest no worse (README).  A lattice step of one texel (SAMPLES_PER_TEXEL 1) gains
 * a little more (DamagedHelmet 0.604, button 9.6x) for three times the cost (DamagedHelmet:
 * +2.2 s CPU against +0.8 s).
 *
 * Free values (issue 14, bevels narrower than a texel): a texel's value is a unit 3D direction,
 * not held orthogonal to its texel's normal.  The fetch projects each corner onto the fragment's
 * plane, so one value serves both faces of a fold (faces z and x wanting x and -z: (1, 0, -1));
 * held in the texel's plane it served one.  The fetch's tilt test (fetch_coherent.c) drops a
 * corner tilted off the fragment's plane, so the rounds matter: the winners taken again from
 * the fitted values see which fragments drop a tilted value, hence ROUNDS 4 (2 before).
 * Measured on the encodes of grids256e5 (near-seam / interior, rgba16f; rgba8 mean after ";"),
 * held -> free: DamagedHelmet 1.93x -> 1.66x; 0.794 -> 0.741, DamagedHelmet_mikk 4.09x ->
 * 3.78x; 1.468 -> 1.377, controller 4.37x -> 3.84x; 1.129 -> 1.042, button 10.0x -> 8.59x;
 * 0.750 -> 0.673, spot 1.87x -> 1.83x, NormalTangentMirrorTest and ClearCoatTest unchanged; the
 * plain trilinear fetch within 3 % (DamagedHelmet_mikk rgba8 4.06 -> 4.17 deg).  Tried (6
 * sweeps a round; 3 give the same within 0.05x and a mean within 0.02 deg): the
 * exact per-texel H = sum area a^2 P_s (a 3x3 solve): at rgba16f the same within 0.25x, at
 * rgba8 worse than held (DamagedHelmet 0.846): along the shared normal the samples say little and it
 * amplified their normals' scatter into tilts the tilt test dropped; in between (H + p times
 * the normal part) p = 0.5 .. 0.99 moved towards the isotropic H used here.  Free values with 2
 * rounds: button 9.2x, 3 rounds 8.6x, 4 rounds 8.6x (6 rounds, exact H: 8.7x); held values, 4 rounds:
 * button 10.3x (the rounds alone do not help); the tilt test off (fit and fetch) lost on every
 * asset measured (DamagedHelmet 3.0x held, 2.6x free).  Of the fitted texels, tilted off their normal by
 * more than 5 deg: button 20 %, DamagedHelmet 1.6 %. */
#include "seam_fit.h"
#include "border.h"
#include "fetch_coherent.h"
#include "tangent_math.h"
#include "vec3.h"
#include "vb_internal.h"

#include <math.h>
#include <string.h>

#define SAMPLES_PER_TEXEL 0.5 /* lattice steps a texel along a triangle's longest edge (see above) */
#define MAX_SUBDIV 256        /* a triangle's lattice is at most this many steps a side */
#define ROUNDS 4              /* fetch winners taken from the bake's values, then again from the fit's */
#define SWEEPS 3              /* Jacobi sweeps a round (6 before ROUNDS 4: the same within 0.05x) */
#define DAMPING 0.5           /* a sweep moves each value half-way to its own optimum */
#define VB_SEAM_FIT_PRIOR VB_SEAM_FIT_PRIOR_DEFAULT /* seam_fit.h */

/* v made orthogonal to the unit normal n and unit; 0 when undefined. */
static int in_plane_unit(double v[3], const double n[3])
{
    double d = dot3(v, n);
    for (int c = 0; c < 3; ++c)
        v[c] -= d * n[c];
    double l = sqrt(dot3(v, v));
    if (!(l > 1e-12) || !isfinite(l))
        return 0;
    for (int c = 0; c < 3; ++c)
        v[c] /= l;
    return 1;
}

/* ------------------------------------------------------------------ the least squares */

/* b_j = sum_s area_s a_sj (e_s + a_sj P_s t_j), e_s = ref_s - P_s f_s: the residual without j's
 * own part; m_j = sum_s area_s a_sj, for the variables in [lo, hi).  Over the samples in their
 * order (each variable's sums in one fixed order, whichever thread owns it: the same bytes for
 * any thread count). */
static void solve_accumulate(const vb_seam_fit_problem* pb, const double* t, double* acc, size_t lo, size_t hi)
{
    for (size_t s = 0; s < pb->samples; ++s) {
        if (!(pb->area[s] > 0.0f))
            continue;
        const int32_t* var = &pb->var[8 * s];
        const float* a = &pb->a[8 * s];
        int mine = 0;
        for (int k = 0; k < 8; ++k)
            mine |= var[k] >= 0 && (size_t)var[k] >= lo && (size_t)var[k] < hi && a[k] != 0.0f;
        if (!mine)
            continue;
        double f[3] = {pb->fix[3 * s], pb->fix[3 * s + 1], pb->fix[3 * s + 2]};
        for (int k = 0; k < 8; ++k)
            if (var[k] >= 0)
                for (int c = 0; c < 3; ++c)
                    f[c] += a[k] * t[3 * (size_t)var[k] + c];
        const double n[3] = {pb->nrm[3 * s], pb->nrm[3 * s + 1], pb->nrm[3 * s + 2]};
        double d = dot3(f, n), e[3];
        for (int c = 0; c < 3; ++c)
            e[c] = pb->ref[3 * s + c] - (f[c] - d * n[c]);
        for (int k = 0; k < 8; ++k) {
            if (var[k] < 0 || a[k] == 0.0f || (size_t)var[k] < lo || (size_t)var[k] >= hi)
                continue;
            const double* tj = &t[3 * (size_t)var[k]];
            double* bj = &acc[4 * (size_t)var[k]];
            double w = pb->area[s] * a[k], dj = dot3(tj, n);
            for (int c = 0; c < 3; ++c)
                bj[c] += w * (e[c] + a[k] * (tj[c] - dj * n[c]));
            bj[3] += w;
        }
    }
}

typedef struct solve_ctx {
    const vb_seam_fit_problem* pb;
    const double* t;
    double* acc;
    size_t parts;
} solve_ctx;

/* one thread's share of the variables: a contiguous range (samples fetch variables near each
 * other, so most samples are of one range and their residual is taken once) */
static void solve_part(void* p, size_t i, int thread)
{
    (void)thread;
    const solve_ctx* x = (const solve_ctx*)p;
    size_t nv = x->pb->vars;
    solve_accumulate(x->pb, x->t, x->acc, nv * i / x->parts, nv * (i + 1) / x->parts);
}

void vb__seam_fit_solve(const vb_seam_fit_problem* pb, int sweeps, int threads, double* t, double* acc)
{
    if (threads <= 0)
        threads = vb_cpu_count();
    solve_ctx x = {pb, t, acc, (size_t)threads};
    for (int it = 0; it < sweeps; ++it) {
        memset(acc, 0, 4 * pb->vars * sizeof(double));
        if (threads == 1)
            solve_accumulate(pb, t, acc, 0, pb->vars);
        else
            vb_parallel_for(x.parts, threads, solve_part, &x);
        /* each variable's step: the optimum of its own terms with the others held, b / H for
         * H ~ (sum area a^2 + prior m) I, made unit, then a damped step towards it.  A free 3D
         * direction, not held orthogonal to the texel's normal: the fetch projects every corner
         * onto the fragment's plane, so one value serves both faces of a bevel narrower than a
         * texel (faces z and x wanting x and -z: b ~ x - z, whose projections are x and -z).
         * H isotropic, not sum area a^2 P_s: along the normal the samples say little, and the
         * exact H amplified their normals' scatter into tilts that the fetch's tilt test then
         * dropped (DamagedHelmet at 256, rgba8: 0.846 deg against 0.729) */
        for (size_t j = 0; j < pb->vars; ++j) {
            double* bj = &acc[4 * j];
            double* tj = &t[3 * j];
            if (!(bj[3] > 0.0))
                continue;
            for (int c = 0; c < 3; ++c)
                bj[c] += VB_SEAM_FIT_PRIOR * bj[3] * pb->t0[3 * j + c];
            if (!normalize3(bj))
                continue;
            double o[3];
            for (int c = 0; c < 3; ++c)
                o[c] = (1.0 - DAMPING) * tj[c] + DAMPING * bj[c];
            memcpy(tj, normalize3(o) ? o : bj, sizeof(o));
        }
    }
}

/* ------------------------------------------------------------------ the samples */

typedef struct fit_sample {
    uint32_t slot[8]; /* the corners' texel slots (UINT32_MAX: no texel) */
    float f[3];       /* the position in the footprint (corner 0 at 0) */
    float n[3], nu[3], ref[3];
    float curv, area;
    int8_t ref_w, plane;
} fit_sample;

typedef struct fit_state {
    const vb_volume* vol;
    const vb_mesh* mesh;
    const vb_bake_options* opt;
    float* tangents;
    size_t slots;
    /* per slot: its variable, -1 fixed, a border texel -2 (not yet seen), -3 (seen); freed once
     * the samples' corners are variables */
    int32_t* var_of;
    uint64_t* border_bits; /* per slot: 1 for a border texel (the samples' test) */
    int heights;
    uint8_t* brick_border; /* per brick: 1 when it holds a border texel */
    const double* ix;      /* the vertices in index space */
    const vb_affine* w2i;
    const uint32_t* tris;      /* the selected triangles, in mesh order */
    const uint32_t* tri_first; /* per triangle: its first sample (samples are not stored: each pass
                                * makes them again, in the same order) */

    double border_lo[3], border_hi[3]; /* the index box of the border bricks (add_sample's first test) */
    double area_unit;                  /* vb__affine_area_unit: world areas as floats at any voxel size */
} fit_state;

/* One thread's samples: the brick slot_at found last, and what is done with each sample. */
typedef struct fit_sampler {
    const fit_state* st;
    int cache_ok;
    int64_t cache_origin[3];
    size_t cache_bi;
    size_t s; /* the next sample's number */
    void (*visit)(struct fit_sampler* sp, const fit_sample* smp);
    void* ctx;
} fit_sampler;

/* The one place a texel's value is read, and fit_store the one it is written (the tangents'
 * storage may change: these two adapt to it). */
static const float* fit_load(const vb_volume* vol, const float* tangents, size_t slot)
{
    static const float none[4] = {0.0f, 0.0f, 0.0f, 0.0f}; /* an inactive texel: not baked */
    const float* t =
        vb_brick_tangent(tangents, vb_volume_brick_const(vol, slot / VB_BRICK_TEXELS), (int)(slot % VB_BRICK_TEXELS));
    return t ? t : none;
}

static void fit_store(const vb_volume* vol, float* tangents, size_t slot, const double t[3])
{
    float* o =
        vb_brick_tangent(tangents, vb_volume_brick_const(vol, slot / VB_BRICK_TEXELS), (int)(slot % VB_BRICK_TEXELS));
    if (!o) /* a variable is an active texel (slot_at): never taken */
        return;
    for (int c = 0; c < 3; ++c)
        o[c] = (float)t[c];
}

/* The texel slot at index (x, y, z), UINT32_MAX when absent or not active; the last brick found
 * is kept (a triangle's samples are near each other). */
static uint32_t slot_at(fit_sampler* st, int64_t x, int64_t y, int64_t z)
{
    if (x < INT32_MIN || x > INT32_MAX || y < INT32_MIN || y > INT32_MAX || z < INT32_MIN || z > INT32_MAX)
        return UINT32_MAX;
    int64_t o[3] = {x & ~(int64_t)(VB_BRICK_DIM - 1), y & ~(int64_t)(VB_BRICK_DIM - 1),
                    z & ~(int64_t)(VB_BRICK_DIM - 1)};
    if (!st->cache_ok || o[0] != st->cache_origin[0] || o[1] != st->cache_origin[1] || o[2] != st->cache_origin[2]) {
        st->cache_bi = vb__volume_find_index(st->st->vol, (int32_t)x, (int32_t)y, (int32_t)z);
        memcpy(st->cache_origin, o, sizeof(o));
        st->cache_ok = 1;
    }
    size_t bi = st->cache_bi;
    if (bi == SIZE_MAX)
        return UINT32_MAX;
    const vb_brick* b = vb_volume_brick_const(st->st->vol, bi);
    int s = VB_SLOT((int)(x - o[0]), (int)(y - o[1]), (int)(z - o[2]));
    size_t slot = (size_t)VB_BRICK_TEXELS * bi + (size_t)s;
    if (!b->zone[s] || !VB_ACTIVE_GET(b, s) || slot >= st->st->slots)
        return UINT32_MAX;
    return (uint32_t)slot;
}

/* One sample at barycentric (b0, b1, b2) of triangle t: kept when its footprint holds a border
 * texel. */
static void add_sample(fit_sampler* sp, const double bc[3], double area, const double ix[3][3], const double P[3][3],
                       const double N[3][3], const double ax[3][3], const double tu[3], const double gv[3])
{
    const fit_state* st = sp->st;
    double q[3] = {0, 0, 0}, n[3] = {0, 0, 0};
    for (int v = 0; v < 3; ++v)
        for (int a = 0; a < 3; ++a) {
            q[a] += bc[v] * ix[v][a];
            n[a] += bc[v] * N[v][a];
        }
    /* a footprint off the border bricks' box holds no border texel: out before the lookups (a
     * triangle to an outlier vertex far off the grid has MAX_SUBDIV^2 samples, nearly all of
     * them there; hostile/seam_fit_outlier) */
    for (int a = 0; a < 3; ++a)
        if (!(q[a] >= st->border_lo[a] - 2.0 && q[a] <= st->border_hi[a] + 1.0))
            return;
    fit_sample smp;
    memset(&smp, 0, sizeof(smp));
    int64_t i0[3];
    for (int a = 0; a < 3; ++a) {
        double fl = floor(q[a]);
        if (!(fabs(fl) < 2e9))
            return;
        i0[a] = (int64_t)fl;
        smp.f[a] = (float)(q[a] - fl);
    }
    /* most samples are far from any border texel: their footprint's bricks (one, mostly) hold none */
    int near = 0, cross = 0; /* cross: the axes whose corners 1 lie in the next brick */
    for (int a = 0; a < 3; ++a)
        cross |= (((i0[a] + 1) & (VB_BRICK_DIM - 1)) == 0) << a;
    for (int k = 0; k < 8 && !near; ++k) {
        if (k && !(k & cross))
            continue; /* in corner 0's brick */
        (void)slot_at(sp, i0[0] + (k & 1), i0[1] + ((k >> 1) & 1), i0[2] + (k >> 2));
        near = sp->cache_bi != SIZE_MAX && st->brick_border[sp->cache_bi];
    }
    if (!near)
        return;
    int border = 0;
    for (int k = 0; k < 8; ++k) {
        smp.slot[k] = slot_at(sp, i0[0] + (k & 1), i0[1] + ((k >> 1) & 1), i0[2] + (k >> 2));
        border |= smp.slot[k] != UINT32_MAX && ((st->border_bits[smp.slot[k] / 64] >> (smp.slot[k] % 64)) & 1);
    }
    if (!border)
        return;
    double len_n = sqrt(dot3(n, n));
    int face_normal = !(len_n > 0.0) || !isfinite(len_n);
    if (face_normal) {
        double e1[3], e2[3];
        for (int a = 0; a < 3; ++a) {
            e1[a] = P[1][a] - P[0][a];
            e2[a] = P[2][a] - P[0][a];
        }
        n[0] = e1[1] * e2[2] - e1[2] * e2[1];
        n[1] = e1[2] * e2[0] - e1[0] * e2[2];
        n[2] = e1[0] * e2[1] - e1[1] * e2[0];
        double l = sqrt(dot3(n, n));
        if (!(l > 0.0) || !isfinite(l))
            return;
        for (int a = 0; a < 3; ++a)
            n[a] /= l;
    } else {
        for (int a = 0; a < 3; ++a)
            n[a] /= len_n;
    }
    double r[3], nu[3], curv;
    if (!vb_coherent_orthonormalize(tu, n, r))
        return;
    double w = vb__tm_handedness_d(n, r, gv, st->opt->uv_origin == VB_UV_TOP_LEFT);
    smp.plane = (int8_t)vb_coherent_frame(P, N, n, len_n, face_normal, ax, nu, &curv);
    for (int a = 0; a < 3; ++a) {
        smp.n[a] = (float)n[a];
        smp.nu[a] = (float)nu[a];
        smp.ref[a] = (float)r[a];
    }
    smp.curv = (float)curv;
    smp.area = (float)area;
    smp.ref_w = (int8_t)(w < 0.0 ? -1 : 1);
    sp->visit(sp, &smp);
    sp->s++;
}

static void triangle_samples(fit_sampler* sp, uint32_t t)
{
    const fit_state* st = sp->st;
    const double* ix_all = st->ix;
    const vb_affine* w2i = st->w2i;
    const vb_mesh* mesh = st->mesh;
    const uint32_t* idx = &mesh->indices[3 * (size_t)t];
    double ix[3][3], P[3][3], N[3][3], ax[3][3], tu[3], gv[3];
    if (!vb__border_tri_tangent(mesh, ix_all, t, st->opt->uv_origin == VB_UV_BOTTOM_LEFT,
                                st->opt->tangent == VB_TANGENT_GRADU, tu, gv))
        return;
    for (int v = 0; v < 3; ++v)
        for (int a = 0; a < 3; ++a) {
            ix[v][a] = ix_all[3 * (size_t)idx[v] + a];
            P[v][a] = mesh->positions[3 * (size_t)idx[v] + a];
            N[v][a] = mesh->normals[3 * (size_t)idx[v] + a];
        }
    for (int j = 0; j < 3; ++j)
        for (int r = 0; r < 3; ++r)
            ax[j][r] = w2i->a[3 * r + j];
    double longest = 0.0, e1[3], e2[3], cr[3];
    for (int v = 0; v < 3; ++v) {
        const double* p0 = ix[v];
        const double* p1 = ix[(v + 1) % 3];
        double d[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
        longest = fmax(longest, sqrt(dot3(d, d)));
    }
    for (int a = 0; a < 3; ++a) {
        e1[a] = P[1][a] - P[0][a];
        e2[a] = P[2][a] - P[0][a];
    }
    cr[0] = e1[1] * e2[2] - e1[2] * e2[1];
    cr[1] = e1[2] * e2[0] - e1[0] * e2[2];
    cr[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double area = 0.5 * sqrt(dot3(cr, cr));
    if (!(area > 0.0) || !isfinite(area) || !isfinite(longest))
        return;
    int n = (int)ceil(SAMPLES_PER_TEXEL * longest);
    n = n < 1 ? 1 : (n > MAX_SUBDIV ? MAX_SUBDIV : n);
    double sub = area * st->area_unit / ((double)n * n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; i + j < n; ++j)
            for (int up = 0; up < 2; ++up) {
                if (!up && i + j == n - 1)
                    continue; /* the down sub-triangles: i + j < n - 1 */
                double o = up ? 1.0 / 3.0 : 2.0 / 3.0;
                double b1 = (i + o) / n, b2 = (j + o) / n, bc[3] = {1.0 - b1 - b2, b1, b2};
                add_sample(sp, bc, sub, ix, P, N, ax, tu, gv);
            }
}

/* ------------------------------------------------------------------ the passes */

#define TRI_CHUNK 64 /* triangles a task */

/* Every sample of the selected triangles [TRI_CHUNK c, ...), numbered from the chunk's first
 * (tri_first), given to visit on the -j threads; a pass's samples are the same in any pass. */
typedef struct pass_ctx {
    const fit_state* st;
    size_t tris;
    void (*visit)(fit_sampler* sp, const fit_sample* smp);
    void* ctx;
} pass_ctx;

static void pass_chunk(void* p, size_t c, int thread)
{
    (void)thread;
    const pass_ctx* x = (const pass_ctx*)p;
    fit_sampler sp;
    memset(&sp, 0, sizeof(sp));
    sp.st = x->st;
    sp.visit = x->visit;
    sp.ctx = x->ctx;
    size_t end = (c + 1) * TRI_CHUNK < x->tris ? (c + 1) * TRI_CHUNK : x->tris;
    for (size_t i = c * TRI_CHUNK; i < end; ++i) {
        sp.s = x->st->tri_first ? x->st->tri_first[i] : 0;
        triangle_samples(&sp, x->st->tris[i]);
        if (!x->st->tri_first)
            ((uint32_t*)x->ctx)[i + 1] = (uint32_t)sp.s; /* the counting pass: samples of triangle i */
    }
}

static void run_pass(const fit_state* st, size_t tris, int threads, void (*visit)(fit_sampler*, const fit_sample*),
                     void* ctx)
{
    pass_ctx x = {st, tris, visit, ctx};
    vb_parallel_for((tris + TRI_CHUNK - 1) / TRI_CHUNK, threads, pass_chunk, &x);
}

static void visit_count(fit_sampler* sp, const fit_sample* smp) { (void)sp, (void)smp; }

/* the solve's per-sample arrays (vb_seam_fit_problem's) and the first round's error */
typedef struct round_ctx {
    const fit_state* st;
    const double* t; /* the variables' current values */
    int32_t* var;    /* 8 a sample: the corners' slots (uint32, the fill pass), then variables */
    float* nrm;      /* 3 a sample */
    float* ref;      /* 3 a sample */
    float* a;        /* 8 a sample */
    float* fix;      /* 3 a sample */
    float* area;     /* a sample: 0 when left out this round */
    float* err;      /* 2 a sample (first round): the fetch's angle to its reference (NAN: no fetch), the area */
} round_ctx;

/* the fill pass: the corners' slots (the variables follow from them) and the solve's geometry */
static void visit_fill(fit_sampler* sp, const fit_sample* smp)
{
    const round_ctx* x = (const round_ctx*)sp->ctx;
    size_t s = sp->s;
    uint32_t* slot = (uint32_t*)&x->var[8 * s];
    for (int k = 0; k < 8; ++k)
        slot[k] = smp->slot[k];
    for (int c = 0; c < 3; ++c) {
        x->nrm[3 * s + c] = smp->n[c];
        x->ref[3 * s + c] = smp->ref[c];
    }
}

/* The sample's corner values as the texture holds them (the variables' current values). */
static void corners(const round_ctx* x, const fit_sample* smp, size_t s, float c[8][4])
{
    for (int k = 0; k < 8; ++k) {
        memset(c[k], 0, sizeof(c[k]));
        if (smp->slot[k] == UINT32_MAX)
            continue;
        memcpy(c[k], fit_load(x->st->vol, x->st->tangents, smp->slot[k]), sizeof(c[k]));
        int32_t j = x->var[8 * s + k];
        if (j >= 0)
            for (int a = 0; a < 3; ++a)
                c[k][a] = (float)x->t[3 * (size_t)j + a];
    }
}

/* a round's pass: the fetch's winners with the current values, the solve's terms a and fix */
static void visit_round(fit_sampler* sp, const fit_sample* smp)
{
    const round_ctx* x = (const round_ctx*)sp->ctx;
    const fit_state* st = x->st;
    size_t s = sp->s;
    float cv[8][4];
    corners(x, smp, s, cv);
    double wt[8], dk[8][3], n[3], nu[3], out[4], ref[3];
    for (int k = 0; k < 8; ++k) {
        wt[k] = ((k & 1) ? smp->f[0] : 1.0 - smp->f[0]) * ((k & 2) ? smp->f[1] : 1.0 - smp->f[1]) *
                ((k & 4) ? smp->f[2] : 1.0 - smp->f[2]);
        dk[k][0] = (double)(k & 1) - smp->f[0];
        dk[k][1] = (double)((k >> 1) & 1) - smp->f[1];
        dk[k][2] = (double)(k >> 2) - smp->f[2];
    }
    for (int a = 0; a < 3; ++a) {
        n[a] = smp->n[a];
        nu[a] = smp->nu[a];
        ref[a] = smp->ref[a];
    }
    unsigned set = 0;
    double tn[3];
    x->area[s] = 0.0;
    if (x->err) {
        x->err[2 * s] = NAN;
        x->err[2 * s + 1] = smp->area;
    }
    memset(&x->a[8 * s], 0, 8 * sizeof(float));
    memset(&x->fix[3 * s], 0, 3 * sizeof(float));
    if (!vb_coherent_fetch(cv, wt, n, st->heights && smp->plane, dk, nu, smp->curv, out, &set))
        return;
    if (x->err && vb_coherent_orthonormalize(out, n, tn))
        x->err[2 * s] = (float)acos(fmax(-1.0, fmin(1.0, dot3(tn, ref)))) * (180.0 / 3.14159265358979323846);
    if ((out[3] < 0.0 ? -1 : 1) != smp->ref_w)
        return; /* the fit keeps w: the other chart's handedness won here */
    double sum = 0.0;
    for (int k = 0; k < 8; ++k)
        if ((set >> k) & 1)
            sum += wt[k];
    for (int k = 0; k < 8; ++k) {
        if (!((set >> k) & 1))
            continue;
        double ak = sum > 0.0 ? wt[k] / sum : 1.0; /* a winner of weight 0 alone */
        x->a[8 * s + k] = (float)ak;
        if (x->var[8 * s + k] < 0)
            for (int a = 0; a < 3; ++a)
                x->fix[3 * s + a] += (float)(ak * cv[k][a]);
    }
    x->area[s] = smp->area;
}

static double mean_deg(size_t ns, const float* err)
{
    double num = 0.0, den = 0.0;
    for (size_t s = 0; s < ns; ++s)
        if (!isnan(err[2 * s])) {
            num += err[2 * s + 1] * err[2 * s];
            den += err[2 * s + 1];
        }
    return den > 0.0 ? num / den : 0.0;
}

vb_result vb_seam_fit(vb_volume* vol, const vb_mesh* mesh, const vb_bake_options* opt, int all_primitives, int heights,
                      float* tangents, vb_seam_fit_stats* stats, vb_error* err)
{
    memset(stats, 0, sizeof(*stats));
    if (!mesh->texcoords)
        return VB_OK;
    vb_affine w2i;
    if (!vb_affine_invert(vb_volume_transform(vol), &w2i))
        return VB_OK;
    stats->ran = 1;
    int threads = opt->threads > 0 ? opt->threads : vb_cpu_count();
    vb_result r = VB_OK;
    fit_state st;
    memset(&st, 0, sizeof(st));
    st.vol = vol;
    st.mesh = mesh;
    st.opt = opt;
    st.tangents = tangents;
    st.heights = heights;
    st.slots = vb_border_slots(vol);
    st.w2i = &w2i;
    /* a sample's area is a float: a world area past FLT_MAX (voxels over ~1e17) made every weight
     * inf and the fit a no-op (stress/voxel_size_huge) */
    st.area_unit = vb__affine_area_unit(&w2i);
    for (int c = 0; c < 3; ++c) {
        st.border_lo[c] = INFINITY;
        st.border_hi[c] = -INFINITY;
    }
    double *ix = NULL, *t = NULL, *t0 = NULL;
    float *a = NULL, *fix = NULL, *area = NULL, *err_deg = NULL, *nrm = NULL, *ref = NULL;
    int32_t* var = NULL;
    double* acc = NULL;
    uint32_t *var_slot = NULL, *tris = NULL, *tri_first = NULL;
    float* border_nrm = NULL; /* 3 a border texel, in slot order */
    size_t nt = 0;
    st.var_of = (int32_t*)vb_malloc((st.slots + 1) * sizeof(int32_t));
    ix = (double*)vb_malloc((3 * (size_t)mesh->vertex_count + 1) * sizeof(double));
    st.brick_border = (uint8_t*)vb_calloc(vb_volume_brick_count(vol) + 1, 1);
    st.border_bits = (uint64_t*)vb_calloc(st.slots / 64 + 1, sizeof(uint64_t));
    for (size_t pi = 0; pi < mesh->primitive_count; ++pi)
        if (all_primitives || (mesh->primitives[pi].flags & VB_PRIM_SELECTED))
            nt += mesh->primitives[pi].triangle_count;
    tris = (uint32_t*)vb_malloc((nt + 1) * sizeof(uint32_t));
    tri_first = (uint32_t*)vb_calloc(nt + 1, sizeof(uint32_t));
    if (!st.var_of || !ix || !st.brick_border || !st.border_bits || !tris || !tri_first || st.slots >= UINT32_MAX)
        goto nomem;
    st.ix = ix;
    st.tris = tris;
    /* the border texels: active, baked, nearer another chart than VB_SIDE_MAX, with a normal */
    for (size_t bi = 0; bi * VB_BRICK_TEXELS < st.slots; ++bi) {
        const vb_brick* b = vb_volume_brick_const(vol, bi);
        st.brick_border[bi] = 0;
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            size_t slot = bi * VB_BRICK_TEXELS + (size_t)s;
            const float* tv = fit_load(vol, tangents, slot);
            double h;
            st.var_of[slot] = -1;
            if (tv[3] != 0.0f && vb__tm_has_normal(vb_brick_normal(b, s)) &&
                vb_coherent_side(tv[3], heights, &h) < VB_SIDE_MAX) {
                st.var_of[slot] = -2;
                for (int c = 0; c < 3; ++c) {
                    st.border_lo[c] = fmin(st.border_lo[c], b->origin[c]);
                    st.border_hi[c] = fmax(st.border_hi[c], b->origin[c] + (VB_BRICK_DIM - 1));
                }
                st.brick_border[bi] = 1;
                st.border_bits[slot / 64] |= (uint64_t)1 << (slot % 64);
            }
        }
    }
    /* the border texels' normals (the only ones the fit reads), in slot order; the volume's are
     * freed here: the samples and the rounds take their room (peak memory, issue 13) */
    size_t nb = 0;
    for (size_t slot = 0; slot < st.slots; ++slot)
        nb += st.var_of[slot] == -2;
    border_nrm = (float*)vb_malloc((3 * nb + 1) * sizeof(float));
    if (!border_nrm)
        goto nomem;
    for (size_t slot = 0, i = 0; slot < st.slots; ++slot)
        if (st.var_of[slot] == -2)
            memcpy(&border_nrm[3 * i++],
                   vb_brick_normal(vb_volume_brick_const(vol, slot / VB_BRICK_TEXELS), (int)(slot % VB_BRICK_TEXELS)),
                   3 * sizeof(float));
    vb__volume_free_normals(vol);
    vb__heap_give_back();
    for (size_t v = 0; v < mesh->vertex_count; ++v) {
        double w[3] = {mesh->positions[3 * v], mesh->positions[3 * v + 1], mesh->positions[3 * v + 2]};
        vb_affine_apply(&w2i, w, &ix[3 * v]);
    }
    for (size_t pi = 0, i = 0; pi < mesh->primitive_count; ++pi) {
        const vb_primitive* pr = &mesh->primitives[pi];
        if (all_primitives || (pr->flags & VB_PRIM_SELECTED))
            for (uint32_t tri = pr->first_triangle; tri < pr->first_triangle + pr->triangle_count; ++tri)
                tris[i++] = tri;
    }
    /* the samples are made three times (counted, filled, each round), never stored: the count
     * pass numbers them (tri_first), so every pass writes sample s at s on any thread */
    run_pass(&st, nt, threads, visit_count, tri_first);
    for (size_t i = 0; i < nt; ++i) {
        if ((uint64_t)tri_first[i] + tri_first[i + 1] >= UINT32_MAX)
            goto nomem;
        tri_first[i + 1] += tri_first[i];
    }
    size_t ns = tri_first[nt];
    /* the later passes visit only the triangles with samples (most are far from any border:
     * the count pass made their samples and dropped them all); a triangle keeps its numbers */
    size_t nk = 0;
    for (size_t i = 0; i < nt; ++i)
        if (tri_first[i + 1] > tri_first[i]) {
            tris[nk] = tris[i];
            tri_first[nk++] = tri_first[i];
        }
    tri_first[nk] = (uint32_t)ns;
    nt = nk;
    st.tri_first = tri_first;
    stats->samples = ns;
    var = (int32_t*)vb_malloc((8 * ns + 1) * sizeof(int32_t));
    nrm = (float*)vb_malloc((3 * ns + 1) * sizeof(float));
    ref = (float*)vb_malloc((3 * ns + 1) * sizeof(float));
    if (!var || !nrm || !ref)
        goto nomem;
    round_ctx rx = {&st, NULL, var, nrm, ref, NULL, NULL, NULL, NULL};
    run_pass(&st, nt, threads, visit_fill, &rx);
    /* the variables: the border texels the samples fetch, in slot order */
    size_t nv = 0;
    for (size_t i = 0; i < 8 * ns; ++i) {
        uint32_t sl = (uint32_t)var[i];
        if (sl != UINT32_MAX && st.var_of[sl] == -2)
            st.var_of[sl] = -3;
    }
    /* (a subsequence of the border texels, in their order: border_nrm[3 j] becomes variable j's) */
    for (size_t slot = 0, bi = 0; slot < st.slots; ++slot)
        if (st.var_of[slot] == -3) {
            memmove(&border_nrm[3 * nv], &border_nrm[3 * bi++], 3 * sizeof(float));
            st.var_of[slot] = (int32_t)nv++;
        } else if (st.var_of[slot] == -2) {
            st.var_of[slot] = -1;
            bi++;
        }
    stats->texels = nv;
    if (!nv)
        goto done;
    var_slot = (uint32_t*)vb_malloc(nv * sizeof(uint32_t));
    if (!var_slot)
        goto nomem;
    for (size_t i = 0; i < 8 * ns; ++i) {
        uint32_t sl = (uint32_t)var[i];
        int32_t j = sl == UINT32_MAX ? -1 : st.var_of[sl];
        var[i] = j;
        if (j >= 0)
            var_slot[j] = sl;
    }
    vb_free(st.var_of); /* the rounds' room */
    st.var_of = NULL;
    a = (float*)vb_malloc(8 * ns * sizeof(float));
    fix = (float*)vb_malloc(3 * ns * sizeof(float));
    area = (float*)vb_malloc(ns * sizeof(float));
    err_deg = (float*)vb_malloc(2 * ns * sizeof(float));
    t = (double*)vb_malloc(3 * nv * sizeof(double));
    t0 = (double*)vb_malloc(3 * nv * sizeof(double));
    acc = (double*)vb_malloc(4 * nv * sizeof(double));
    if (!a || !fix || !area || !err_deg || !t || !t0 || !acc)
        goto nomem;
    for (size_t j = 0; j < nv; ++j) {
        size_t slot = var_slot[j];
        const float* n = &border_nrm[3 * j];
        double nn = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
        const float* tv = fit_load(vol, tangents, slot);
        double tn[3];
        for (int c = 0; c < 3; ++c) {
            tn[c] = n[c] / nn;
            t0[3 * j + c] = tv[c];
        }
        if (!in_plane_unit(&t0[3 * j], tn))
            for (int c = 0; c < 3; ++c)
                t0[3 * j + c] = tv[c];
        memcpy(&t[3 * j], &t0[3 * j], 3 * sizeof(double));
    }
    rx.t = t;
    rx.a = a;
    rx.fix = fix;
    rx.area = area;
    vb_seam_fit_problem pb = {ns, nv, area, nrm, ref, fix, var, a, t0};
    for (int round = 0; round < ROUNDS; ++round) {
        rx.err = round == 0 ? err_deg : NULL;
        run_pass(&st, nt, threads, visit_round, &rx);
        if (round == 0)
            stats->before_deg = mean_deg(ns, err_deg);
        vb__seam_fit_solve(&pb, SWEEPS, threads, t, acc);
    }
    for (size_t j = 0; j < nv; ++j)
        fit_store(vol, tangents, var_slot[j], &t[3 * j]);
    goto done;

nomem:
    r = vb_error_set(err, VB_E_NOMEM, "out of memory for the seam fit");
done:
    vb_free(st.var_of);
    vb_free(st.brick_border);
    vb_free(st.border_bits);
    vb_free(ix);
    vb_free(tris);
    vb_free(tri_first);
    vb_free(var);
    vb_free(a);
    vb_free(fix);
    vb_free(nrm);
    vb_free(ref);
    vb_free(area);
    vb_free(err_deg);
    vb_free(t);
    vb_free(t0);
    vb_free(var_slot);
    vb_free(acc);
    vb_free(border_nrm);
    return r;
}
