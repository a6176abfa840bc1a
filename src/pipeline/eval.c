/* This file is part of volbake; see vb.h for version/license details */
/* The eval job (SPEC §6 `eval`): the baked tangent texture sampled on the mesh's surface
 * the way a shader samples it, against a reference tangent.
 *
 * Per sample point p on a triangle (barycentrics b):
 *   shading normal n = normalize(sum b_i N_i) (the mesh's interpolated vertex normal);
 *   gpu:        c = M * p (SPEC §5), the 8 texels around c * dims - 0.5 (texel centres at
 *               (i + 0.5) / n, clamp-to-edge), decoded (vb_unpack_texel), trilinearly
 *               weighted, then made orthogonal to n and normalized; w = sign(sum weight * w).
 *               Weights are exact (doubles): the 8-bit sub-texel weights of common GPUs are
 *               not emulated.
 *   zone_aware: the same with only the corners of the point's zone, weights renormalized;
 *               the point's zone is that of the nearest present corner texel of GRID (in
 *               index space, as a nearest-filtered zone fetch would pick it; a vertex
 *               sample looks it up a hair inside its own triangle, see eval_point);
 *   reference:  VB_EVAL_REF_TANGENTS: sum b_i T_i orthogonalized, w = sign(sum b_i w_i);
 *               VB_EVAL_REF_UV: the triangle's exact dP/du (or grad u) from its TEXCOORD,
 *               orthogonalized, w = sign(dot(cross(n, t), B)) with B = -dP/dv (dpdu) or
 *               -grad v (gradu), negated for a bottom-left uv origin (as the bake, SPEC §4).
 *   class:      near_seam when the point's voxel or one of its 6 face neighbours is a gap
 *               voxel (8 corner texels not all present and of one zone, SPEC §1), else
 *               interior; outside when c is outside [0,1]^3 or all 8 texels are empty.
 *   coherent:   the seam-aware fetch of the README's shader (coherent_fetch): the largest
 *               same-chart cluster of the 8 texels, weights renormalized.
 *   baseline:   with VB_EVAL_REF_UV and a mesh TANGENT: sum b_i T_i orthogonalized,
 *               w = sign(sum b_i w_i), against the same reference (per-vertex MikkTSpace).
 * Samples: `samples` area-uniform points (a counter-based hash of (seed, i), so the set does
 * not depend on the thread count; the triangle by binary search in the cumulative areas,
 * then the uniform barycentrics of Osada et al. 2002, "Shape distributions", §4.2); or,
 * with sample_vertices, every vertex of the sampled triangles once (at its first
 * triangle, in index order) and no area samples.
 */
#define _POSIX_C_SOURCE 200809L
#include "../vb.h"
#include "../core/stats.h"
#include "../core/settings.h"
#include "job.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define DEFAULT_SAMPLES 100000
#define DEFAULT_SEED 0x766f6c62616b6531ull /* "volbake1" */
#define DEFAULT_HEATMAP_SIZE 512
#define DEFAULT_HEATMAP_MAX_DEG 2.0
#define SAMPLES_PER_ITEM 1024
/* |t - n(n.t)| below this fraction of |t|: t is along the normal, its direction undefined */
#define ALONG_NORMAL_EPS 1e-6
/* vertex samples choose their zone this far (index units) inside their triangle */
#define VERTEX_NUDGE_VOXELS 1e-4
/* the coherent fetch: corners whose tangents are within 30 degrees are of one chart */
#define COHERENT_COS 0.8660254037844386
#define COHERENT_SIDE_MAX 2.0 /* texels: VB_SIDE_MAX of src/core/border.h */

enum sample_flags {
    S_OUTSIDE = 1 << 0,   /* outside the texture or all 8 texels empty: in no figure */
    S_NEAR_SEAM = 1 << 1, /* within one voxel of a gap voxel */
    S_REF_UNDEF = 1 << 2, /* the reference tangent is undefined */
    S_GPU_NAN = 1 << 3,   /* the trilinear tangent is NaN or undefined */
    S_ZONE_NAN = 1 << 4,  /* the zone-aware tangent is NaN or undefined */
    S_GPU_W_OK = 1 << 5,  /* sign(w) agrees with the reference */
    S_ZONE_W_OK = 1 << 6,
    S_HAS_UV = 1 << 7,   /* uv holds the point's texture coordinate (heatmap) */
    S_BASE_NAN = 1 << 8, /* the mesh's interpolated TANGENT is undefined */
    S_BASE_W_OK = 1 << 9,
    S_COH_NAN = 1 << 10, /* the coherent fetch is undefined */
    S_COH_W_OK = 1 << 11,
};

/* the variants of a sample, in the report's order */
enum { V_GPU = 0, V_ZONE, V_BASE, V_COH, V_COUNT };

typedef struct sample_out {
    double gpu_deg, zone_deg, base_deg, coh_deg;
    float uv[2];
    uint32_t flags;
} sample_out;

/* The part of a triangle inside the texture's box, as a convex polygon in the triangle's
 * barycentrics (b1, b2), with the cumulative areas of its fan (p[0], p[i], p[i+1]). */
#define CLIP_MAX 9 /* a triangle clipped by six planes: at most 3 + 6 vertices */
typedef struct clip_poly {
    int n;
    double p[CLIP_MAX][2];
    double fan_cum[CLIP_MAX - 2];
} clip_poly;

typedef struct eval_ctx {
    const vb_mesh* mesh;
    const vb_volume* grid;
    const vb_texture* tex;
    vb_eval_ref ref;
    vb_tangent_def tangent;
    double b_sign; /* -1: B = -dP/dv (top-left uv origin), +1: bottom-left */
    vb_affine grid_w2i;
    uint32_t bytes;         /* per texel */
    const uint32_t* tris;   /* the sampled triangles */
    const double* cum;      /* their cumulative areas (the part inside the texture's box) */
    const int32_t* clip;    /* per sampled triangle: -1 whole, else its entry in polys */
    const clip_poly* polys; /* the parts inside the box of triangles that cross its faces */
    size_t tri_count;
    double area;
    const uint32_t* vert_tri; /* vertex sample j: its triangle (index into mesh) and corner */
    const uint8_t* vert_corner;
    uint64_t area_samples, total;
    uint64_t seed;
    int baseline; /* the mesh's TANGENT against the uv reference (V_BASE) */
    sample_out* out;
} eval_ctx;

/* ------------------------------------------------------------------ small vector helpers */

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static int normalize3(double v[3])
{
    double len = sqrt(dot3(v, v));
    if (!(len > 0.0) || !isfinite(len))
        return 0;
    for (int a = 0; a < 3; ++a)
        v[a] /= len;
    return 1;
}

/* t made orthogonal to the unit normal n and normalized; 0 when undefined (zero, NaN,
 * or along n), as the bake's degenerate test (SPEC §4). */
static int orthonormalize(const double t[3], const double n[3], double out[3])
{
    double len_t = sqrt(dot3(t, t));
    if (!(len_t > 0.0) || !isfinite(len_t))
        return 0;
    double d = dot3(t, n);
    for (int a = 0; a < 3; ++a)
        out[a] = t[a] - d * n[a];
    double len = sqrt(dot3(out, out));
    if (!(len > ALONG_NORMAL_EPS * len_t))
        return 0;
    for (int a = 0; a < 3; ++a)
        out[a] /= len;
    return 1;
}

static int sign_of(double w) { return w > 0.0 ? 1 : (w < 0.0 ? -1 : 0); }

/* splitmix64 (Steele, Lea, Flood 2014): a counter-based stream per sample */
static uint64_t splitmix64(uint64_t* state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static double unit_double(uint64_t* state) { return (double)(splitmix64(state) >> 11) * 0x1p-53; }

/* ------------------------------------------------------------------ one sample */

/* Zones of the 4x4x4 texels base-1 .. base+2 (the point's voxel and its face neighbours). */
static void fetch_zones(const vb_volume* grid, const int32_t base[3], int32_t z[4][4][4])
{
    const vb_brick* b = NULL;
    for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 4; ++i) {
                int32_t x = base[0] - 1 + i, y = base[1] - 1 + j, w = base[2] - 1 + k;
                if (!b || x < b->origin[0] || y < b->origin[1] || w < b->origin[2] ||
                    x >= b->origin[0] + VB_BRICK_DIM || y >= b->origin[1] + VB_BRICK_DIM ||
                    w >= b->origin[2] + VB_BRICK_DIM)
                    b = vb_volume_brick_find(grid, x, y, w);
                if (!b) {
                    z[k][j][i] = 0;
                    continue;
                }
                int s = (x - b->origin[0]) + VB_BRICK_DIM * ((y - b->origin[1]) + VB_BRICK_DIM * (w - b->origin[2]));
                z[k][j][i] = b->zone[s];
            }
}

/* SPEC §1: a gap voxel's 8 corner texels are not all present and of one zone. */
static int gap_voxel(int32_t z[4][4][4], int i, int j, int k)
{
    int32_t first = z[k][j][i];
    if (first == 0)
        return 1;
    for (int c = 1; c < 8; ++c)
        if (z[k + (c >> 2)][j + ((c >> 1) & 1)][i + (c & 1)] != first)
            return 1;
    return 0;
}

static const uint8_t* texel_at(const vb_texture* tex, uint32_t bytes, int64_t x, int64_t y, int64_t z)
{
    return tex->data + ((size_t)((uint64_t)z * tex->dims[1] + (uint64_t)y) * tex->dims[0] + (size_t)x) * bytes;
}

static int64_t clamp_i64(int64_t v, int64_t lo, int64_t hi) { return v < lo ? lo : (v > hi ? hi : v); }

/* The reference tangent and handedness at p; 0 when undefined. */
static int reference(const eval_ctx* c, const uint32_t* idx, const double b[3], const double P[3][3], const double n[3],
                     double t[3], int* w)
{
    const vb_mesh* m = c->mesh;
    if (c->ref == VB_EVAL_REF_TANGENTS) {
        double acc[4] = {0, 0, 0, 0};
        for (int v = 0; v < 3; ++v)
            for (int a = 0; a < 4; ++a)
                acc[a] += b[v] * (double)m->tangents[4 * (size_t)idx[v] + a];
        *w = acc[3] < 0.0 ? -1 : 1; /* glTF: w is +-1 */
        return orthonormalize(acc, n, t);
    }
    /* the exact tangent of the triangle's linear uv map */
    double e1[3], e2[3];
    const float* uv0 = &m->texcoords[2 * (size_t)idx[0]];
    const float* uv1 = &m->texcoords[2 * (size_t)idx[1]];
    const float* uv2 = &m->texcoords[2 * (size_t)idx[2]];
    double du1 = (double)uv1[0] - uv0[0], dv1 = (double)uv1[1] - uv0[1];
    double du2 = (double)uv2[0] - uv0[0], dv2 = (double)uv2[1] - uv0[1];
    for (int a = 0; a < 3; ++a) {
        e1[a] = P[1][a] - P[0][a];
        e2[a] = P[2][a] - P[0][a];
    }
    double tu[3], bv[3];
    if (c->tangent == VB_TANGENT_DPDU) {
        /* e1 = dP/du du1 + dP/dv dv1, e2 = dP/du du2 + dP/dv dv2, solved by Cramer's rule */
        double det = du1 * dv2 - du2 * dv1;
        if (!(fabs(det) > 0.0) || !isfinite(det))
            return 0;
        for (int a = 0; a < 3; ++a) {
            tu[a] = (e1[a] * dv2 - e2[a] * dv1) / det;
            bv[a] = (e2[a] * du1 - e1[a] * du2) / det;
        }
    } else {
        /* grad f in the triangle's plane: g = x e1 + y e2 with g.e1 = df1, g.e2 = df2 */
        double g11 = dot3(e1, e1), g12 = dot3(e1, e2), g22 = dot3(e2, e2), det = g11 * g22 - g12 * g12;
        if (!(det > 0.0) || !isfinite(det))
            return 0;
        double xu = (g22 * du1 - g12 * du2) / det, yu = (g11 * du2 - g12 * du1) / det;
        double xv = (g22 * dv1 - g12 * dv2) / det, yv = (g11 * dv2 - g12 * dv1) / det;
        for (int a = 0; a < 3; ++a) {
            tu[a] = xu * e1[a] + yu * e2[a];
            bv[a] = xv * e1[a] + yv * e2[a];
        }
    }
    if (!orthonormalize(tu, n, t))
        return 0;
    double nt[3];
    cross3(n, t, nt);
    /* SPEC §4: w = sign(dot(cross(n, t), B)), B = -dP/dv (or -grad v) for top-left uv */
    double s = c->b_sign * dot3(nt, bv);
    *w = s < 0.0 ? -1 : 1;
    return isfinite(s) && s != 0.0;
}

/* The seam side a texel's |w| carries (src/core/border.c): |w| in [0.5, 1] is 0..2 texels
 * inside its chart, measured across the chart border.  A w of exactly +-1 (rgb10a2,
 * rgba8u, textures baked before the side existed, the seed's options) reads as 2
 * everywhere, and the choice below is then the largest trilinear weight. */
static double coherent_side(float w)
{
    double m = fabs((double)w);
    m = m > 1.0 ? 1.0 : (m < 0.5 ? 0.5 : m);
    return (m - 0.5) * 2.0 * COHERENT_SIDE_MAX;
}

/* The seam-aware fetch the README ships (shaders/volbake_tangent.glsl), from the 8
 * corner texels of the trilinear footprint and their weights, knowing only the shading
 * normal n.  Corners of one chart hold nearly the same tangent (a few degrees a texel);
 * corners of unrelated charts do not, and a mirrored chart has the other sign of w.  So:
 * each corner's tangent is projected onto n's plane; corner k's cluster is the non-empty
 * corners j with the same sign of w whose projected tangent is within COHERENT_COS of
 * k's.  The cluster whose side score, sum of weight * side over its corners minus the
 * same over the other non-empty corners, is largest wins (the first corner on a tie):
 * that score is the trilinear blend of the signed distance to the chart border, exact
 * where the border is straight and the surface flat, so its sign says which side of the
 * border the point is on (src/core/border.c).  The winner's weighted mean, weights
 * renormalized, is the result.  In a chart's interior every corner is in every cluster:
 * the result is the plain trilinear fetch.  Returns 0 when no corner has a tangent off
 * the normal. */
static int coherent_fetch(const float corner[8][4], const double wt[8], const double n[3], double out[4])
{
    double p[8][3], side[8];
    int ok[8];
    for (int k = 0; k < 8; ++k) {
        double t[3] = {corner[k][0], corner[k][1], corner[k][2]};
        ok[k] = corner[k][3] != 0.0f && orthonormalize(t, n, p[k]);
        side[k] = coherent_side(corner[k][3]);
    }
    int best = -1;
    double best_w = -INFINITY;
    unsigned best_set = 0;
    for (int k = 0; k < 8; ++k) {
        if (!ok[k])
            continue;
        double sum = 0.0;
        unsigned set = 0;
        for (int j = 0; j < 8; ++j) {
            if (!ok[j])
                continue;
            if ((corner[j][3] < 0.0f) == (corner[k][3] < 0.0f) && dot3(p[j], p[k]) >= COHERENT_COS) {
                sum += wt[j] * side[j];
                set |= 1u << j;
            } else {
                sum -= wt[j] * side[j];
            }
        }
        if (sum > best_w) {
            best_w = sum;
            best = k;
            best_set = set;
        }
    }
    if (best < 0)
        return 0;
    double acc[4] = {0, 0, 0, 0}, wsum = 0.0;
    for (int j = 0; j < 8; ++j)
        if ((best_set >> j) & 1) {
            wsum += wt[j];
            for (int a = 0; a < 4; ++a)
                acc[a] += wt[j] * (double)corner[j][a];
        }
    if (!(wsum > 0.0)) { /* the winner's corners all have weight 0: the winner alone */
        for (int a = 0; a < 4; ++a)
            acc[a] = corner[best][a];
        wsum = 1.0;
    }
    for (int a = 0; a < 4; ++a)
        out[a] = acc[a] / wsum;
    return 1;
}

static void eval_point(const eval_ctx* c, uint32_t tri, const double b[3], int vertex, sample_out* o)
{
    const vb_mesh* m = c->mesh;
    const uint32_t* idx = &m->indices[3 * (size_t)tri];
    double P[3][3], p[3] = {0, 0, 0}, n[3] = {0, 0, 0};
    memset(o, 0, sizeof(*o));
    o->gpu_deg = o->zone_deg = o->base_deg = o->coh_deg = NAN;
    for (int v = 0; v < 3; ++v)
        for (int a = 0; a < 3; ++a) {
            P[v][a] = (double)m->positions[3 * (size_t)idx[v] + a];
            p[a] += b[v] * P[v][a];
            n[a] += b[v] * (double)m->normals[3 * (size_t)idx[v] + a];
        }
    if (!normalize3(n)) { /* opposite vertex normals: the face normal */
        double e1[3], e2[3];
        for (int a = 0; a < 3; ++a) {
            e1[a] = P[1][a] - P[0][a];
            e2[a] = P[2][a] - P[0][a];
        }
        cross3(e1, e2, n);
        normalize3(n);
    }
    if (m->texcoords) {
        double u = 0.0, v = 0.0;
        for (int k = 0; k < 3; ++k) {
            u += b[k] * (double)m->texcoords[2 * (size_t)idx[k]];
            v += b[k] * (double)m->texcoords[2 * (size_t)idx[k] + 1];
        }
        o->uv[0] = (float)u;
        o->uv[1] = (float)v;
        o->flags |= S_HAS_UV;
    }

    /* ---- gpu: one trilinear fetch at M * p (SPEC §5) */
    const vb_texture* tex = c->tex;
    const double* M = tex->world_to_texture; /* column-major */
    int64_t i0[3];
    double f[3];
    for (int r = 0; r < 3; ++r) {
        double tc = M[r] * p[0] + M[4 + r] * p[1] + M[8 + r] * p[2] + M[12 + r];
        if (!(tc >= 0.0 && tc <= 1.0)) {
            o->flags |= S_OUTSIDE;
            return;
        }
        double x = tc * (double)tex->dims[r] - 0.5; /* texel centres at (i + 0.5) / n */
        double fl = floor(x);
        i0[r] = (int64_t)fl;
        f[r] = x - fl;
    }
    double acc[4] = {0, 0, 0, 0}, corner_w[8];
    float corner_t[8][4];
    int any = 0;
    for (int k = 0; k < 8; ++k) {
        int64_t x = clamp_i64(i0[0] + (k & 1), 0, (int64_t)tex->dims[0] - 1); /* clamp-to-edge */
        int64_t y = clamp_i64(i0[1] + ((k >> 1) & 1), 0, (int64_t)tex->dims[1] - 1);
        int64_t z = clamp_i64(i0[2] + (k >> 2), 0, (int64_t)tex->dims[2] - 1);
        double wt = ((k & 1) ? f[0] : 1.0 - f[0]) * ((k & 2) ? f[1] : 1.0 - f[1]) * ((k & 4) ? f[2] : 1.0 - f[2]);
        float* t = corner_t[k];
        vb_unpack_texel(tex->format, texel_at(tex, c->bytes, x, y, z), t);
        corner_w[k] = wt;
        any |= t[3] != 0.0f;
        for (int a = 0; a < 4; ++a)
            acc[a] += wt * (double)t[a];
    }
    if (!any) { /* only empty texels: the texture says nothing here */
        o->flags |= S_OUTSIDE;
        return;
    }

    /* ---- grid: the point's zone and class */
    double q[3];
    vb_affine_apply(&c->grid_w2i, p, q);
    int32_t base[3], zones[4][4][4];
    double g[3];
    int grid_ok = 1;
    for (int a = 0; a < 3; ++a) {
        double fl = floor(q[a]);
        grid_ok &= fl > (double)INT32_MIN + 2 && fl < (double)INT32_MAX - 2;
        base[a] = grid_ok ? (int32_t)fl : 0;
        g[a] = q[a] - fl;
    }
    if (grid_ok)
        fetch_zones(c->grid, base, zones);
    else
        memset(zones, 0, sizeof(zones));
    static const int face[7][3] = {{1, 1, 1}, {0, 1, 1}, {2, 1, 1}, {1, 0, 1}, {1, 2, 1}, {1, 1, 0}, {1, 1, 2}};
    for (int v = 0; v < 7; ++v)
        if (gap_voxel(zones, face[v][0], face[v][1], face[v][2])) {
            o->flags |= S_NEAR_SEAM;
            break;
        }

    double ref_t[3];
    int ref_w = 0;
    if (!reference(c, idx, b, P, n, ref_t, &ref_w)) {
        o->flags |= S_REF_UNDEF;
        ref_w = 0;
    }

    double t[3];
    if (orthonormalize(acc, n, t)) {
        if (!(o->flags & S_REF_UNDEF))
            o->gpu_deg = vb__angle_deg(t, ref_t);
        if (sign_of(acc[3]) == ref_w)
            o->flags |= S_GPU_W_OK;
    } else {
        o->flags |= S_GPU_NAN;
    }

    /* ---- baseline: the mesh's own per-vertex TANGENT, interpolated as a rasterizer does */
    if (c->baseline) {
        double bt[4] = {0, 0, 0, 0}, bo[3];
        for (int v = 0; v < 3; ++v)
            for (int a = 0; a < 4; ++a)
                bt[a] += b[v] * (double)m->tangents[4 * (size_t)idx[v] + a];
        if (orthonormalize(bt, n, bo)) {
            if (!(o->flags & S_REF_UNDEF))
                o->base_deg = vb__angle_deg(bo, ref_t);
            if ((bt[3] < 0.0 ? -1 : 1) == ref_w)
                o->flags |= S_BASE_W_OK;
        } else {
            o->flags |= S_BASE_NAN;
        }
    }

    /* ---- coherent: the README's seam-aware fetch, from the same 8 texels */
    double ct[4];
    if (coherent_fetch(corner_t, corner_w, n, ct) && orthonormalize(ct, n, t)) {
        if (!(o->flags & S_REF_UNDEF))
            o->coh_deg = vb__angle_deg(t, ref_t);
        if (sign_of(ct[3]) == ref_w)
            o->flags |= S_COH_W_OK;
    } else {
        o->flags |= S_COH_NAN;
    }

    /* ---- zone-aware: the corners of the nearest present corner's zone */
    double gz[3] = {g[0], g[1], g[2]}; /* where the zone is looked up */
    if (vertex) {
        /* A vertex on a chart cut belongs to every chart meeting there (its copies have
         * the same position but, across a mirror cut, opposite w): it is the corner of
         * the triangle it was drawn from, so a tie goes to that triangle's side.  The
         * step, 1e-4 voxel towards the centroid, changes nothing else measurably. */
        double cen[3] = {0, 0, 0}, qc[3], dir[3];
        for (int v = 0; v < 3; ++v)
            for (int a = 0; a < 3; ++a)
                cen[a] += P[v][a] / 3.0;
        vb_affine_apply(&c->grid_w2i, cen, qc);
        for (int a = 0; a < 3; ++a)
            dir[a] = qc[a] - q[a];
        if (normalize3(dir))
            for (int a = 0; a < 3; ++a)
                gz[a] += VERTEX_NUDGE_VOXELS * dir[a];
    }
    int32_t zone = 0;
    double best = INFINITY;
    for (int k = 0; k < 8; ++k) {
        int32_t zk = zones[1 + (k >> 2)][1 + ((k >> 1) & 1)][1 + (k & 1)];
        if (zk == 0)
            continue;
        /* in index space, as a nearest-filtered fetch of a zone texture would pick it */
        double d[3] = {(double)(k & 1) - gz[0], (double)((k >> 1) & 1) - gz[1], (double)(k >> 2) - gz[2]};
        double d2 = dot3(d, d);
        if (d2 < best) { /* strict: ties go to the first corner */
            best = d2;
            zone = zk;
        }
    }
    double zacc[4] = {0, 0, 0, 0}, wsum = 0.0;
    for (int k = 0; zone && k < 8; ++k) {
        if (zones[1 + (k >> 2)][1 + ((k >> 1) & 1)][1 + (k & 1)] != zone)
            continue;
        int64_t x = (int64_t)base[0] + (k & 1) - tex->index_min[0];
        int64_t y = (int64_t)base[1] + ((k >> 1) & 1) - tex->index_min[1];
        int64_t z = (int64_t)base[2] + (k >> 2) - tex->index_min[2];
        if (x < 0 || y < 0 || z < 0 || x >= tex->dims[0] || y >= tex->dims[1] || z >= tex->dims[2])
            continue;
        float tv[4];
        vb_unpack_texel(tex->format, texel_at(tex, c->bytes, x, y, z), tv);
        if (tv[3] == 0.0f) /* present in the grid but not baked (not active) */
            continue;
        double wt = ((k & 1) ? g[0] : 1.0 - g[0]) * ((k & 2) ? g[1] : 1.0 - g[1]) * ((k & 4) ? g[2] : 1.0 - g[2]);
        wsum += wt;
        for (int a = 0; a < 4; ++a)
            zacc[a] += wt * (double)tv[a];
    }
    if (wsum > 0.0) {
        for (int a = 0; a < 4; ++a)
            zacc[a] /= wsum;
    }
    if (wsum > 0.0 && orthonormalize(zacc, n, t)) {
        if (!(o->flags & S_REF_UNDEF))
            o->zone_deg = vb__angle_deg(t, ref_t);
        if (sign_of(zacc[3]) == ref_w)
            o->flags |= S_ZONE_W_OK;
    } else {
        o->flags |= S_ZONE_NAN;
    }
}

static void eval_item(void* p, size_t item, int thread)
{
    (void)thread;
    const eval_ctx* c = (const eval_ctx*)p;
    uint64_t begin = (uint64_t)item * SAMPLES_PER_ITEM, end = begin + SAMPLES_PER_ITEM;
    if (end > c->total)
        end = c->total;
    for (uint64_t i = begin; i < end; ++i) {
        double b[3];
        uint32_t tri;
        if (i < c->area_samples) {
            uint64_t state = c->seed ^ (i * 0xd1342543de82ef95ull);
            double r0 = unit_double(&state), r1 = unit_double(&state), r2 = unit_double(&state);
            /* the first triangle whose cumulative area exceeds r0 * area */
            double target = r0 * c->area;
            size_t lo = 0, hi = c->tri_count - 1;
            while (lo < hi) {
                size_t mid = lo + (hi - lo) / 2;
                if (c->cum[mid] > target)
                    hi = mid;
                else
                    lo = mid + 1;
            }
            tri = c->tris[lo];
            double su = sqrt(r1); /* Osada et al. 2002, §4.2: uniform over the triangle */
            if (c->clip[lo] < 0) {
                b[0] = 1.0 - su;
                b[1] = su * (1.0 - r2);
                b[2] = su * r2;
            } else {
                /* uniform over the part inside the box: the fan triangle from where r0 fell
                 * within this triangle's share, then uniform within it */
                const clip_poly* q = &c->polys[c->clip[lo]];
                double before = lo ? c->cum[lo - 1] : 0.0, share = c->cum[lo] - before;
                double f = share > 0.0 ? (target - before) / share : 0.0;
                double at = f * q->fan_cum[q->n - 3];
                int fan = 0;
                while (fan < q->n - 3 && q->fan_cum[fan] <= at)
                    ++fan;
                const double *p0 = q->p[0], *p1 = q->p[fan + 1], *p2 = q->p[fan + 2];
                double w0 = 1.0 - su, w1 = su * (1.0 - r2), w2 = su * r2;
                b[1] = w0 * p0[0] + w1 * p1[0] + w2 * p2[0];
                b[2] = w0 * p0[1] + w1 * p1[1] + w2 * p2[1];
                b[0] = 1.0 - b[1] - b[2];
            }
        } else {
            uint64_t j = i - c->area_samples;
            tri = c->vert_tri[j];
            b[0] = b[1] = b[2] = 0.0;
            b[c->vert_corner[j]] = 1.0;
        }
        eval_point(c, tri, b, i >= c->area_samples, &c->out[i]);
    }
}

/* ------------------------------------------------------------------ figures */

/* cls: 0 all, 1 interior, 2 near seam; var: V_GPU .. V_COH */
static void figures(const sample_out* out, uint64_t total, int cls, int var, double* buf, vb_eval_stats* s)
{
    memset(s, 0, sizeof(*s));
    static const uint32_t nan_flags[V_COUNT] = {S_GPU_NAN, S_ZONE_NAN, S_BASE_NAN, S_COH_NAN};
    static const uint32_t w_flags[V_COUNT] = {S_GPU_W_OK, S_ZONE_W_OK, S_BASE_W_OK, S_COH_W_OK};
    uint32_t nan_flag = nan_flags[var], w_flag = w_flags[var];
    uint64_t agree = 0;
    size_t n = 0;
    double sum = 0.0;
    for (uint64_t i = 0; i < total; ++i) {
        uint32_t fl = out[i].flags;
        if ((fl & S_OUTSIDE) || (cls == 1 && (fl & S_NEAR_SEAM)) || (cls == 2 && !(fl & S_NEAR_SEAM)))
            continue;
        s->samples++;
        if (fl & nan_flag) {
            s->nan++;
            continue;
        }
        if (fl & S_REF_UNDEF) {
            s->ref_undefined++;
            continue;
        }
        double d = var == V_GPU    ? out[i].gpu_deg
                   : var == V_ZONE ? out[i].zone_deg
                   : var == V_BASE ? out[i].base_deg
                                   : out[i].coh_deg;
        buf[n++] = d;
        sum += d; /* in sample order: the same for any thread count */
        agree += (fl & w_flag) != 0;
    }
    s->measured = n;
    if (n == 0) {
        s->mean_deg = s->p50_deg = s->p95_deg = s->p99_deg = s->max_deg = s->handedness_agreement = NAN;
        return;
    }
    qsort(buf, n, sizeof(double), vb__cmp_double);
    s->mean_deg = sum / (double)n;
    s->p50_deg = vb__percentile(buf, n, 0.50);
    s->p95_deg = vb__percentile(buf, n, 0.95);
    s->p99_deg = vb__percentile(buf, n, 0.99);
    s->max_deg = buf[n - 1];
    s->handedness_agreement = (double)agree / (double)n;
}

/* ------------------------------------------------------------------ heatmap */

/* A dark-blue -> blue -> green -> yellow -> red ramp over [0, 1]. */
static void ramp(double x, uint8_t rgb[3])
{
    static const double stops[5][3] = {{40, 20, 90}, {40, 110, 240}, {30, 200, 120}, {250, 210, 40}, {215, 30, 30}};
    x = x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
    double s = x * 4.0;
    int k = s >= 4.0 ? 3 : (int)s;
    double f = s - k;
    for (int a = 0; a < 3; ++a)
        rgb[a] = (uint8_t)lround(stops[k][a] + f * (stops[k + 1][a] - stops[k][a]));
}

/* Each sample splatted as a disc at its (wrapped) uv; a pixel shows the largest error
 * splatted on it, so isolated bad samples stay visible.  Undefined: magenta. */
static vb_result heatmap(const eval_ctx* c, const vb_eval_options* opt, vb_error* err)
{
    uint32_t size = opt->heatmap_size ? opt->heatmap_size : DEFAULT_HEATMAP_SIZE;
    double top = opt->heatmap_max_deg > 0.0 ? opt->heatmap_max_deg : DEFAULT_HEATMAP_MAX_DEG;
    float* px = (float*)vb_malloc((size_t)size * size * sizeof(float));
    if (!px)
        return vb_error_set(err, VB_E_NOMEM, "eval: out of memory for a %u x %u heatmap", size, size);
    for (size_t i = 0; i < (size_t)size * size; ++i)
        px[i] = -1.0f; /* no sample */
    /* disc radius from the sample density over the uv area, so that discs cover it */
    const vb_mesh* m = c->mesh;
    double uv_area = 0.0;
    for (size_t t = 0; t < c->tri_count; ++t) {
        const uint32_t* idx = &m->indices[3 * (size_t)c->tris[t]];
        const float *a = &m->texcoords[2 * (size_t)idx[0]], *b = &m->texcoords[2 * (size_t)idx[1]],
                    *d = &m->texcoords[2 * (size_t)idx[2]];
        uv_area +=
            0.5 * fabs(((double)b[0] - a[0]) * ((double)d[1] - a[1]) - ((double)d[0] - a[0]) * ((double)b[1] - a[1]));
    }
    double per_pixel = (double)c->total / (fmin(fmax(uv_area, 1e-9), 1.0) * (double)size * size);
    int radius = (int)ceil(1.5 * sqrt(1.0 / (3.14159265358979323846 * per_pixel)));
    radius = radius < 1 ? 1 : (radius > 16 ? 16 : radius);
    for (uint64_t i = 0; i < c->total; ++i) {
        const sample_out* o = &c->out[i];
        if (!(o->flags & S_HAS_UV) || !isfinite(o->uv[0]) || !isfinite(o->uv[1]))
            continue;
        float val = (o->flags & (S_OUTSIDE | S_GPU_NAN | S_REF_UNDEF)) ? INFINITY : (float)o->gpu_deg;
        double u = o->uv[0] - floor(o->uv[0]), v = o->uv[1] - floor(o->uv[1]); /* REPEAT wrapping */
        int64_t cx = (int64_t)(u * size), cy = (int64_t)(v * size);            /* v grows down, like image rows */
        for (int dy = -radius; dy <= radius; ++dy)
            for (int dx = -radius; dx <= radius; ++dx) {
                if (dx * dx + dy * dy > radius * radius)
                    continue;
                int64_t x = ((cx + dx) % size + size) % size, y = ((cy + dy) % size + size) % size;
                float* dst = &px[(size_t)y * size + (size_t)x];
                if (val > *dst)
                    *dst = val;
            }
    }
    uint8_t* rgb = opt->heatmap_rgb;
    for (size_t i = 0; i < (size_t)size * size; ++i) {
        if (px[i] < 0.0f) {
            rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = 24;
        } else if (isinf(px[i])) {
            rgb[3 * i] = 255, rgb[3 * i + 1] = 0, rgb[3 * i + 2] = 255;
        } else {
            ramp((double)px[i] / top, &rgb[3 * i]);
        }
    }
    vb_free(px);
    return VB_OK;
}

/* The part of triangle idx inside the texture's box [0,1]^3 (c = M p, SPEC §5), by
 * Sutherland-Hodgman against its six faces in the triangle's own barycentrics (an affine
 * map keeps area ratios within a plane, so the fraction is the same in world space).
 * Returns the fraction of the area inside (0: wholly outside, 1: wholly inside); for a
 * triangle in between, *poly gets the part and its fan.  Samples follow what overlaps the
 * texture: an outlier vertex or a node scaled by 1e30 cannot take them all. */
static double inside_part(const double* M, const vb_mesh* mesh, const uint32_t idx[3], clip_poly* poly)
{
    double tc[3][3];
    for (int k = 0; k < 3; ++k) {
        const float* p = &mesh->positions[3 * (size_t)idx[k]];
        for (int r = 0; r < 3; ++r)
            tc[k][r] = M[r] * p[0] + M[4 + r] * p[1] + M[8 + r] * p[2] + M[12 + r];
    }
    int inside = 1;
    for (int k = 0; k < 3; ++k)
        for (int r = 0; r < 3; ++r)
            inside &= tc[k][r] >= 0.0 && tc[k][r] <= 1.0;
    if (inside)
        return 1.0;
    double cur[CLIP_MAX + 1][2] = {{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}}, next[CLIP_MAX + 1][2];
    int n = 3;
    for (int plane = 0; plane < 6 && n > 0; ++plane) {
        const int r = plane >> 1;
        const double sgn = plane & 1 ? -1.0 : 1.0, off = plane & 1 ? 1.0 : 0.0; /* sgn * (c_r - off) >= 0 */
        double f[CLIP_MAX + 1];
        for (int i = 0; i < n; ++i) {
            double c = tc[0][r] + cur[i][0] * (tc[1][r] - tc[0][r]) + cur[i][1] * (tc[2][r] - tc[0][r]);
            f[i] = sgn * (c - off);
            if (!isfinite(f[i]))
                return 0.0; /* coordinates past double's range: nothing to measure there */
        }
        int m = 0;
        for (int i = 0; i < n && m < CLIP_MAX; ++i) {
            int j = (i + 1) % n;
            if (f[i] >= 0.0)
                next[m][0] = cur[i][0], next[m][1] = cur[i][1], ++m;
            if ((f[i] >= 0.0) != (f[j] >= 0.0) && m < CLIP_MAX) {
                double t = f[i] / (f[i] - f[j]);
                next[m][0] = cur[i][0] + t * (cur[j][0] - cur[i][0]);
                next[m][1] = cur[i][1] + t * (cur[j][1] - cur[i][1]);
                ++m;
            }
        }
        memcpy(cur, next, sizeof(next[0]) * (size_t)m);
        n = m;
    }
    if (n < 3)
        return 0.0;
    double total = 0.0;
    for (int i = 1; i + 1 < n; ++i) {
        double fan = 0.5 * fabs((cur[i][0] - cur[0][0]) * (cur[i + 1][1] - cur[0][1]) -
                                (cur[i + 1][0] - cur[0][0]) * (cur[i][1] - cur[0][1]));
        total += fan;
        poly->fan_cum[i - 1] = total;
    }
    poly->n = n;
    memcpy(poly->p, cur, sizeof(cur[0]) * (size_t)n);
    double fraction = 2.0 * total; /* the whole triangle is 1/2 in (b1, b2) */
    return fraction > 1.0 ? 1.0 : fraction;
}

/* ------------------------------------------------------------------ in memory */

vb_result vb_eval_memory(const vb_mesh* mesh, const vb_volume* grid, const vb_texture* tex,
                         const vb_eval_options* opt_in, vb_eval_report* rep, vb_error* err)
{
    vb_eval_options opt;
    if (opt_in)
        opt = *opt_in;
    else
        memset(&opt, 0, sizeof(opt));
    memset(rep, 0, sizeof(*rep));
    if (!mesh || !grid || !tex)
        return vb_error_set(err, VB_E_USAGE, "eval: missing mesh, grid or texture");
    const vb_format_info* fi = vb_format_get(tex->format);
    if (!fi || !tex->data || tex->data_bytes < (size_t)tex->dims[0] * tex->dims[1] * tex->dims[2] * fi->bytes)
        return vb_error_set(err, VB_E_USAGE, "eval: the texture has no (or too few) texels");
    if (opt.ref == VB_EVAL_REF_TANGENTS && !mesh->tangents)
        return vb_error_set(err, VB_E_INPUT, "eval: the mesh has no TANGENT (--ref uv compares with its uv map)");
    if ((opt.ref == VB_EVAL_REF_UV || opt.heatmap_rgb) && !mesh->texcoords)
        return vb_error_set(err, VB_E_INPUT, "eval: the mesh has no TEXCOORD (needed by --ref uv and --heatmap)");

    eval_ctx c;
    memset(&c, 0, sizeof(c));
    c.mesh = mesh;
    c.grid = grid;
    c.tex = tex;
    c.ref = opt.ref;
    c.tangent = opt.tangent;
    c.b_sign = opt.uv_origin == VB_UV_BOTTOM_LEFT ? 1.0 : -1.0;
    c.bytes = fi->bytes;
    c.seed = opt.seed ? opt.seed : DEFAULT_SEED;
    if (!vb_affine_invert(vb_volume_transform(grid), &c.grid_w2i))
        return vb_error_set(err, VB_E_INPUT, "eval: the grid transform is not invertible");

    /* the sampled triangles: selected (or all), with a positive finite area */
    vb_result r = VB_OK;
    uint32_t* tris = (uint32_t*)vb_malloc((mesh->triangle_count + 1) * sizeof(uint32_t));
    int32_t* clip = (int32_t*)vb_malloc((mesh->triangle_count + 1) * sizeof(int32_t));
    clip_poly* polys = NULL;
    size_t poly_count = 0, poly_cap = 0;
    uint64_t off_box = 0;
    double area_outside = 0.0;
    double* cum = (double*)vb_malloc((mesh->triangle_count + 1) * sizeof(double));
    uint32_t* first_tri = (uint32_t*)vb_malloc((mesh->vertex_count + 1) * sizeof(uint32_t));
    uint8_t* first_corner = (uint8_t*)vb_malloc(mesh->vertex_count + 1);
    uint32_t* vert_tri = NULL;
    uint8_t* vert_corner = NULL;
    double* buf = NULL;
    if (!tris || !clip || !cum || !first_tri || !first_corner) {
        r = vb_error_set(err, VB_E_NOMEM, "eval: out of memory for %zu triangles", mesh->triangle_count);
        goto done;
    }
    for (size_t v = 0; v < mesh->vertex_count; ++v)
        first_tri[v] = UINT32_MAX;
    double area = 0.0;
    for (size_t pi = 0; pi < mesh->primitive_count; ++pi) {
        const vb_primitive* pr = &mesh->primitives[pi];
        if (!opt.all_primitives && !(pr->flags & VB_PRIM_SELECTED))
            continue;
        if ((size_t)pr->first_triangle + pr->triangle_count > mesh->triangle_count) {
            r = vb_error_set(err, VB_E_USAGE, "eval: primitive %zu runs past the mesh's triangles", pi);
            goto done;
        }
        for (uint32_t t = pr->first_triangle; t < pr->first_triangle + pr->triangle_count; ++t) {
            const uint32_t* idx = &mesh->indices[3 * (size_t)t];
            if (idx[0] >= mesh->vertex_count || idx[1] >= mesh->vertex_count || idx[2] >= mesh->vertex_count) {
                r = vb_error_set(err, VB_E_USAGE, "eval: triangle %u has a vertex index out of range", t);
                goto done;
            }
            double e[2][3];
            for (int a = 0; a < 3; ++a) {
                e[0][a] = (double)mesh->positions[3 * (size_t)idx[1] + a] - mesh->positions[3 * (size_t)idx[0] + a];
                e[1][a] = (double)mesh->positions[3 * (size_t)idx[2] + a] - mesh->positions[3 * (size_t)idx[0] + a];
            }
            double x[3];
            cross3(e[0], e[1], x);
            double ta = 0.5 * sqrt(dot3(x, x));
            if (!(ta > 0.0) || !isfinite(ta))
                continue; /* degenerate: no area to sample, and no normal */
            clip_poly part;
            double fraction = inside_part(tex->world_to_texture, mesh, idx, &part);
            area_outside += ta * (1.0 - fraction);
            if (!(fraction > 0.0)) {
                ++off_box; /* no sample of it can be measured: its area must not draw them */
                continue;
            }
            clip[c.tri_count] = -1;
            if (fraction < 1.0) {
                if (poly_count == poly_cap) {
                    size_t cap = poly_cap ? 2 * poly_cap : 64;
                    clip_poly* grown =
                        (clip_poly*)vb_realloc(polys, poly_cap * sizeof(clip_poly), cap * sizeof(clip_poly));
                    if (!grown) {
                        r = vb_error_set(err, VB_E_NOMEM, "eval: out of memory for %zu clipped triangles", cap);
                        goto done;
                    }
                    polys = grown, poly_cap = cap;
                }
                polys[poly_count] = part;
                clip[c.tri_count] = (int32_t)poly_count++;
            }
            area += ta * fraction;
            tris[c.tri_count] = t;
            cum[c.tri_count++] = area;
            for (int k = 0; k < 3; ++k)
                if (first_tri[idx[k]] == UINT32_MAX) {
                    first_tri[idx[k]] = t;
                    first_corner[idx[k]] = (uint8_t)k;
                }
        }
    }
    rep->triangles_off_texture = off_box;
    if (c.tri_count == 0) {
        if (off_box)
            r = vb_error_set(err, VB_E_INPUT,
                             "eval: none of %llu triangles reaches the texture's box: nothing "
                             "measured",
                             (unsigned long long)off_box);
        else
            r = vb_error_set(err, VB_E_INPUT,
                             "eval: no triangle to sample (no primitive with a normal map and a "
                             "non-zero area; --all-primitives samples all)");
        goto done;
    }
    /* vertex samples in vertex-index order */
    size_t nv = 0;
    for (size_t v = 0; v < mesh->vertex_count; ++v)
        nv += first_tri[v] != UINT32_MAX;
    vert_tri = (uint32_t*)vb_malloc((nv + 1) * sizeof(uint32_t));
    vert_corner = (uint8_t*)vb_malloc(nv + 1);
    if (!vert_tri || !vert_corner) {
        r = vb_error_set(err, VB_E_NOMEM, "eval: out of memory for %zu vertices", nv);
        goto done;
    }
    nv = 0;
    for (size_t v = 0; v < mesh->vertex_count; ++v)
        if (first_tri[v] != UINT32_MAX) {
            vert_tri[nv] = first_tri[v];
            vert_corner[nv++] = first_corner[v];
        }

    c.tris = tris;
    c.cum = cum;
    c.clip = clip;
    c.polys = polys;
    c.area = area;
    c.vert_tri = vert_tri;
    c.vert_corner = vert_corner;
    /* area-uniform samples by default: what a user sees is area, and unwelded meshes (three
     * vertices a triangle) would weight corners over area; vertex samples on request */
    if (opt.sample_vertices) {
        c.area_samples = 0;
    } else {
        c.area_samples = opt.samples ? opt.samples : DEFAULT_SAMPLES;
        nv = 0;
    }
    c.baseline = opt.ref == VB_EVAL_REF_UV && mesh->tangents != NULL;
    c.total = c.area_samples + nv;
    if (c.total > SIZE_MAX / sizeof(sample_out)) {
        r = vb_error_set(err, VB_E_LIMIT, "eval: %llu samples do not fit in memory", (unsigned long long)c.total);
        goto done;
    }
    c.out = (sample_out*)vb_malloc((size_t)c.total * sizeof(sample_out));
    buf = (double*)vb_malloc((size_t)c.total * sizeof(double));
    if (!c.out || !buf) {
        r = vb_error_set(err, VB_E_NOMEM, "eval: out of memory for %llu samples", (unsigned long long)c.total);
        goto done;
    }
    vb_parallel_for((size_t)((c.total + SAMPLES_PER_ITEM - 1) / SAMPLES_PER_ITEM), opt.threads, eval_item, &c);

    rep->samples = c.total;
    rep->area_samples = c.area_samples;
    rep->vertex_samples = nv;
    rep->triangles = c.tri_count;
    rep->area = area;
    rep->area_outside = area_outside;
    for (uint64_t i = 0; i < c.total; ++i)
        rep->outside += (c.out[i].flags & S_OUTSIDE) != 0;
    rep->has_baseline = c.baseline;
    for (int var = 0; var < V_COUNT; ++var) {
        vb_eval_figures* fg = var == V_GPU    ? &rep->gpu
                              : var == V_ZONE ? &rep->zone_aware
                              : var == V_BASE ? &rep->baseline
                                              : &rep->coherent;
        if (var == V_BASE && !c.baseline)
            continue;
        figures(c.out, c.total, 0, var, buf, &fg->all);
        figures(c.out, c.total, 1, var, buf, &fg->interior);
        figures(c.out, c.total, 2, var, buf, &fg->near_seam);
    }
    if (opt.heatmap_rgb)
        r = heatmap(&c, &opt, err);
done:
    vb_free(c.out);
    vb_free(buf);
    vb_free(tris);
    vb_free(clip);
    vb_free(polys);
    vb_free(cum);
    vb_free(first_tri);
    vb_free(first_corner);
    vb_free(vert_tri);
    vb_free(vert_corner);
    return r;
}

/* ------------------------------------------------------------------ the job */

/* The texture's M against the one the grid's transform gives for the same box: a
 * texture baked from another grid is evaluated, but the figures then mean little. */
static int same_transform(const vb_volume* grid, const vb_texture* tex)
{
    double m[16], scale = 0.0, diff = 0.0;
    if (!vb_world_to_texture(vb_volume_transform(grid), tex->index_min, tex->dims, m))
        return 0;
    for (int i = 0; i < 16; ++i) {
        scale = fmax(scale, fabs(m[i]));
        diff = fmax(diff, fabs(m[i] - tex->world_to_texture[i]));
    }
    return diff <= 1e-6 * scale;
}

vb_result vb_eval_run(const vb_eval_job* job, vb_eval_report* rep, vb_error* err)
{
    memset(rep, 0, sizeof(*rep));
    double t_start = vb__now_seconds();
    if (!job->mesh_path || !job->grid_path || !job->tangents_path)
        return vb_error_set(err, VB_E_USAGE, "eval: needs MESH, GRID and TANGENTS");
    if (job->heatmap_path) {
        const char* inputs[3] = {job->mesh_path, job->grid_path, job->tangents_path};
        for (int i = 0; i < 3; ++i)
            if (vb_path_same_file(inputs[i], job->heatmap_path) || !strcmp(inputs[i], job->heatmap_path))
                return vb_error_set(err, VB_E_USAGE, "%s: the heatmap would overwrite an input", job->heatmap_path);
    }
    vb_eval_options opt = job->eval;
    opt.heatmap_rgb = NULL;

    vb__job_progress(&job->hooks, "read", 0.0);
    vb_volume* grid = NULL;
    vb_mesh* mesh = NULL;
    vb_texture* tex = NULL;
    char* kv = NULL;
    uint8_t* rgb = NULL;
    vb_result r = vb_vdb_read_veuv(job->grid_path, &grid, NULL, err);
    if (r != VB_OK)
        goto done;
    uint64_t invalid = vb_volume_drop_invalid(grid); /* as the bake: NaN/Inf uv is empty (SPEC §4) */
    if (invalid)
        vb__job_warn(&job->hooks, &rep->warnings,
                     "%s: %llu texels have a NaN or infinite u or v and are treated as empty", job->grid_path,
                     (unsigned long long)invalid);

    r = vb_texture_read(job->tangents_path, &tex, &kv, err);
    if (r != VB_OK)
        goto done;
    rep->format = tex->format;
    memcpy(rep->dims, tex->dims, sizeof(rep->dims));
    if (!same_transform(grid, tex))
        vb__job_warn(&job->hooks, &rep->warnings,
                     "%s: its world->texture matrix is not the one %s's transform gives: was it baked from "
                     "another grid?",
                     job->tangents_path, job->grid_path);

    /* the definition the texture was baked with (SPEC §6: read from its metadata) */
    char value[512];
    if (job->tangent_given) {
        rep->tangent_source = 2;
    } else {
        opt.tangent = VB_TANGENT_DPDU;
        const vb_setting* ts = vb_setting_get(VB_SET_TANGENT);
        vb_setting_value tv;
        if (vb_kv_lookup(kv, ts->meta_key, value, sizeof(value))) {
            if (vb_setting_parse(ts, value, &tv, NULL, 0))
                opt.tangent = (vb_tangent_def)tv.i;
            else
                vb__job_warn(&job->hooks, &rep->warnings, "%s: unknown volbake.tangent '%s': dpdu assumed",
                             job->tangents_path, value);
            rep->tangent_source = 1;
        } else if (opt.ref == VB_EVAL_REF_UV) {
            vb__job_warn(&job->hooks, &rep->warnings,
                         "%s: no volbake.tangent in its metadata: dpdu assumed (--tangent sets it)",
                         job->tangents_path);
        }
    }
    if (!job->uv_origin_given) { /* volbake.uvOrigin, or an older file's options text (settings table) */
        vb_setting_value origin;
        vb_texture_setting(kv, VB_SET_UV_ORIGIN, &origin);
        opt.uv_origin = (vb_uv_origin)origin.i;
    }
    rep->tangent = opt.tangent;

    vb_mesh_read_options mopt;
    memset(&mopt, 0, sizeof(mopt));
    mopt.all_primitives = opt.all_primitives;
    mopt.want_tangents = opt.ref == VB_EVAL_REF_TANGENTS;
    mopt.want_texcoords = opt.ref == VB_EVAL_REF_UV || job->heatmap_path != NULL;
    vb_mesh_info info;
    memset(&info, 0, sizeof(info));
    if (opt.ref == VB_EVAL_REF_UV) {
        /* the baseline row: the mesh's own TANGENT, when every selected primitive has one */
        mopt.want_tangents = 1;
        vb_error quiet = {VB_OK, {0}};
        r = vb_mesh_read(job->mesh_path, &mopt, &mesh, &info, &quiet);
        if (r != VB_OK) {
            mopt.want_tangents = 0;
            r = vb_mesh_read(job->mesh_path, &mopt, &mesh, &info, err);
        }
    } else {
        r = vb_mesh_read(job->mesh_path, &mopt, &mesh, &info, err);
    }
    if (r != VB_OK) {
        size_t len = err ? strlen(err->msg) : 0;
        if (len && mopt.want_tangents && strstr(err->msg, "no TANGENT"))
            snprintf(err->msg + len, sizeof(err->msg) - len, " (--ref uv compares with its uv map instead)");
        goto done;
    }
    rep->primitives = info.primitives;
    for (size_t i = 0; i < mesh->primitive_count; ++i)
        rep->primitives_selected += (mesh->primitives[i].flags & VB_PRIM_SELECTED) != 0;
    if (rep->primitives_selected == 0) {
        r = vb_error_set(err, VB_E_INPUT,
                         "%s: no primitive uses a normal map: nothing to evaluate "
                         "(--all-primitives evaluates all)",
                         job->mesh_path);
        goto done;
    }
    double t_read = vb__now_seconds();
    rep->seconds_read = t_read - t_start;

    vb__job_progress(&job->hooks, "eval", 0.0);
    if (job->heatmap_path) {
        uint32_t size = opt.heatmap_size ? opt.heatmap_size : DEFAULT_HEATMAP_SIZE;
        opt.heatmap_size = size;
        if (!(rgb = (uint8_t*)vb_malloc((size_t)size * size * 3))) {
            r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory for a %u x %u image", job->heatmap_path, size, size);
            goto done;
        }
        opt.heatmap_rgb = rgb;
    }
    /* the report's file fields survive vb_eval_memory, which clears the report */
    vb_eval_report files = *rep;
    r = vb_eval_memory(mesh, grid, tex, &opt, rep, err);
    rep->format = files.format;
    memcpy(rep->dims, files.dims, sizeof(rep->dims));
    rep->tangent = files.tangent;
    rep->tangent_source = files.tangent_source;
    rep->primitives = files.primitives;
    rep->primitives_selected = files.primitives_selected;
    rep->warnings = files.warnings;
    rep->seconds_read = files.seconds_read;
    if (r == VB_E_INPUT && rep->triangles == 0 && rep->triangles_off_texture && err) {
        err->code = VB_OK; /* the same failure, said with the files it concerns */
        r = vb_error_set(err, VB_E_INPUT,
                         "%s: none of %llu triangles of %s reaches the texture's box: nothing measured (is it "
                         "baked from %s?)",
                         job->tangents_path, (unsigned long long)rep->triangles_off_texture, job->mesh_path,
                         job->grid_path);
    }
    if (r != VB_OK)
        goto done;
    if (rep->gpu.all.measured == 0 && rep->zone_aware.all.measured == 0) {
        /* no figure to compare with a threshold: passing would be a lie (exit 3, not 0) */
        if (rep->outside == rep->samples)
            r = vb_error_set(err, VB_E_INPUT,
                             "%s: none of %llu samples falls inside the texture on a present texel: nothing measured "
                             "(is it baked from %s?)",
                             job->tangents_path, (unsigned long long)rep->samples, job->grid_path);
        else
            r = vb_error_set(err, VB_E_INPUT,
                             "%s: no sample could be measured (%llu samples: %llu outside, %llu NaN, %llu without a "
                             "reference tangent)",
                             job->tangents_path, (unsigned long long)rep->samples, (unsigned long long)rep->outside,
                             (unsigned long long)rep->zone_aware.all.nan,
                             (unsigned long long)rep->zone_aware.all.ref_undefined);
        goto done;
    }
    if (rep->area_outside > 0.0) /* a texture that covers only part of the mesh says so */
        vb__job_warn(&job->hooks, &rep->warnings,
                     "%s: %.2f%% of the sampled surface lies outside the texture's box (not sampled)", job->mesh_path,
                     100.0 * rep->area_outside / (rep->area + rep->area_outside));
    if (rep->outside)
        vb__job_warn(&job->hooks, &rep->warnings,
                     "%s: %llu of %llu samples (%.2f%%) fall outside the texture or on empty texels", job->mesh_path,
                     (unsigned long long)rep->outside, (unsigned long long)rep->samples,
                     100.0 * (double)rep->outside / (double)rep->samples);
    double t_eval = vb__now_seconds();
    rep->seconds_eval = t_eval - t_read;
    if (rgb) {
        vb__job_progress(&job->hooks, "write", 0.0);
        r = vb_png_write_rgb8(job->heatmap_path, opt.heatmap_size, opt.heatmap_size, rgb, err);
    }
    rep->seconds_total = vb__now_seconds() - t_start;
done:
    vb_free(rgb);
    vb_free(kv);
    vb_texture_free(tex);
    vb_mesh_free(mesh);
    vb_volume_free(grid);
    return r;
}
