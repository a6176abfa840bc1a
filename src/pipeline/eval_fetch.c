/* This file is part of volbake; see vb.h for version/license details */
/* One eval sample (src/pipeline/eval.c, SPEC §6 `eval`): the reference tangent and the
 * fetches a shader does, trilinear, zone-aware and coherent (shaders/volbake_tangent.glsl). */
#define _POSIX_C_SOURCE 200809L
#include "eval_internal.h"
#include "../core/stats.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* |t - n(n.t)| below this fraction of |t|: t is along the normal, its direction undefined */
#define ALONG_NORMAL_EPS 1e-6
/* the zone-aware fetch's score for a tangent along the normal (no direction in the plane) */
#define ZONE_ALONG_NORMAL_DEG 90.0
/* vertex samples choose their zone this far (index units) inside their triangle */
#define VERTEX_NUDGE_VOXELS 1e-4
/* the coherent fetch: corners whose tangents are within 30 degrees are of one chart */
#define COHERENT_COS 0.8660254037844386
#define COHERENT_SIDE_MAX 2.0 /* texels: VB_SIDE_MAX of src/core/border.h */
/* the height and side codes of rgba16f / rgba32f (src/core/border.h) */
#define COHERENT_HEIGHT_MAX 2.0 /* texels: VB_HEIGHT_MAX */
#define COHERENT_HEIGHT_BITS 5  /* VB_HEIGHT_BITS */
#define COHERENT_HEIGHT_CODES 31
#define COHERENT_SIDE_CODES 31.0
#define COHERENT_HEIGHT_STEP (2.0 * COHERENT_HEIGHT_MAX / COHERENT_HEIGHT_CODES) /* 0.129 texel */
/* A corner whose own plane misses the fragment by more than TOL + curv * rho^2 (rho: its
 * distance from the fragment along the fragment's plane) is on another plane.  TOL: half
 * a height step (the quantization's bound) plus 0.01 texel for float rounding, so a flat
 * surface keeps all its corners.  curv: a surface whose normal turns by kappa radians a
 * texel lies about kappa rho^2 / 2 below its tangent plane; curv = kappa (twice that: the
 * turn varies over the footprint, and a corner's height is over its own triangle, not the
 * fragment's tangent plane), kappa from the shading normal's derivative along the surface
 * (coherent_curvature), not capped: a fold narrower than a texel (a bevel strip between
 * hard edges) has no texels of its own, its corners lie on the faces it joins, kappa rho^2
 * off its plane; the old cap 1 / (2 R), R = 2 texels, dropped them all and the fragment
 * took another chart (issue 14: button.glb at 256, near-seam 6.25 -> 5.61 deg without the
 * cap; tests/cli/eval/hard_edge_strip.sh).  SHEET_CURV_UNKNOWN: the allowance without
 * derivatives (a face normal; volbake_tangent_ng), the old cap.  Before, every
 * surface had the maximum: on a flat one it kept corners of another chart or sheet 0.5
 * texel off the plane at rho = 1.4 (issue 14: DamagedHelmet at 256, near-seam mean 2.16 ->
 * 1.78 deg with kappa, interior 0.43 unchanged). */
#define COHERENT_SHEET_TOL (0.5 * COHERENT_HEIGHT_STEP + 0.01)
#define COHERENT_SHEET_CURV_UNKNOWN 0.25 /* 1 / (2 R), R = 2 texels */
/* A corner's tangent lies in the plane of its own surface.  One whose tangent leaves the
 * fragment's plane, |t.n| > (TILT_TOL + curv * rho) |t|, is of another surface (across a
 * crease, a bevel, another sheet) whatever its height says: the normal turns by about
 * curv * rho radians between the fragment and a corner of its own surface (curv as above),
 * and TILT_TOL covers the packings' direction error (rgba8: 1/127).  Any format, heights or
 * not.  It needs tangents orthogonal to their texel's shading normal, what a bake with a mesh
 * stores by default (--no-orthogonalize leaves them in the face plane, up to the facet's
 * angle off n: such a texture loses its own surface's corners here).  Before, such corners took part in the side score, and a sub-texel strip's side
 * (0.1 texel) lost to its neighbour across the crease (issue 14: DamagedHelmet at 256,
 * near-seam 1.73 -> 1.29 deg, interior 0.43 unchanged). */
#define COHERENT_TILT_TOL 0.01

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
 * everywhere, and the choice below is then the largest trilinear weight.  With heights
 * (volbake.wCode side+height: rgba16f, rgba32f), |w| = 0.5 + (16 sc + hc) / 2048: the
 * side sc / 32 (63: far, 2) and the height hc * 4 / 15 - 2 texels (src/core/border.h);
 * *height is NAN when unknown. */
static double coherent_side(float w, int heights, double* height)
{
    double m = fabs((double)w);
    m = m > 1.0 ? 1.0 : (m < 0.5 ? 0.5 : m);
    *height = NAN;
    if (heights && m < 1.0) {
        int code = (int)lrint((m - 0.5) * 2048.0);
        int sc = code >> COHERENT_HEIGHT_BITS, hc = code & COHERENT_HEIGHT_CODES;
        *height = hc * COHERENT_HEIGHT_STEP - COHERENT_HEIGHT_MAX;
        return sc * COHERENT_SIDE_MAX / COHERENT_SIDE_CODES;
    }
    return (m - 0.5) * 2.0 * COHERENT_SIDE_MAX;
}

/* The seam-aware fetch the README ships (shaders/volbake_tangent.glsl), from the 8
 * corner texels of the trilinear footprint and their weights, knowing only the shading
 * normal n.  Corners of one chart hold nearly the same tangent (a few degrees a texel);
 * corners of unrelated charts do not, and a mirrored chart has the other sign of w.  So:
 * each corner's tangent is projected onto n's plane (a corner on another sheet or
 * another surface, COHERENT_SHEET_TOL and COHERENT_TILT_TOL, is left out unless all
 * are); corner k's cluster is the non-empty corners j with the same sign of w whose
 * projected tangent is within COHERENT_COS of k's.  The cluster whose side score, sum of weight * side over its corners minus the
 * same over the other non-empty corners, is largest wins (the first corner on a tie):
 * that score is the trilinear blend of the signed distance to the chart border, exact
 * where the border is straight and the surface flat, so its sign says which side of the
 * border the point is on (src/core/border.c).  The winner's weighted mean, weights
 * renormalized, is the result.  In a chart's interior every corner is in every cluster:
 * the result is the plain trilinear fetch.  Returns 0 when no corner has a tangent off
 * the normal. */
static int coherent_fetch(const float corner[8][4], const double wt[8], const double n[3], int heights,
                          const double dk[8][3], const double nu[3], double curv, double out[4])
{
    double p[8][3], side[8], h[8];
    int ok[8], same_sheet = 0;
    for (int k = 0; k < 8; ++k) {
        double t[3] = {corner[k][0], corner[k][1], corner[k][2]};
        ok[k] = corner[k][3] != 0.0f && orthonormalize(t, n, p[k]);
        side[k] = coherent_side(corner[k][3], heights, &h[k]);
        /* another sheet: the corner's own surface is not the fragment's plane */
        double dn = dot3(dk[k], nu), rho2 = fmax(dot3(dk[k], dk[k]) - dn * dn, 0.0);
        if (ok[k] && !isnan(h[k]) && fabs(dn - h[k]) > COHERENT_SHEET_TOL + curv * rho2)
            ok[k] = 2;
        /* another surface: the corner's tangent leaves the fragment's plane */
        if (ok[k] && fabs(dot3(t, n)) > (COHERENT_TILT_TOL + curv * sqrt(rho2)) * sqrt(dot3(t, t)))
            ok[k] = 2;
        same_sheet |= ok[k] == 1;
    }
    for (int k = 0; k < 8; ++k) /* all on other sheets: the test says nothing, keep them all */
        ok[k] = same_sheet ? ok[k] == 1 : ok[k] != 0;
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

/* The coherent fetch's curvature allowance (COHERENT_SHEET_TOL's comment): the Frobenius norm of
 * the derivative of the unit shading normal along the surface, in radians a texel, as a
 * shader takes it from dFdx / dFdy of n and of the texel-space position (any two
 * independent directions in the plane give the same norm: kappa^2 = tr(Jn G^-1 Jn^T), Jn
 * the normal's derivatives along them, G the Gram matrix of the directions).  Here the
 * directions are the triangle's edges px, py (texel units) and the normal's derivatives
 * along them (I - n n^T) dN / |N|, dN the edges' change of the interpolated vertex normal
 * N.  Not capped; COHERENT_SHEET_CURV_UNKNOWN when undefined (degenerate edges). */
static double coherent_curvature(const double px[3], const double py[3], const double dnx[3], const double dny[3],
                                 const double n[3], double len_n)
{
    double gx[3], gy[3];
    double ax = dot3(dnx, n), ay = dot3(dny, n);
    for (int a = 0; a < 3; ++a) {
        gx[a] = (dnx[a] - ax * n[a]) / len_n;
        gy[a] = (dny[a] - ay * n[a]) / len_n;
    }
    double g11 = dot3(px, px), g12 = dot3(px, py), g22 = dot3(py, py), det = g11 * g22 - g12 * g12;
    double k2 = (g22 * dot3(gx, gx) - 2.0 * g12 * dot3(gx, gy) + g11 * dot3(gy, gy)) / det;
    if (!(det > 0.0) || !(k2 >= 0.0) || !isfinite(k2))
        return COHERENT_SHEET_CURV_UNKNOWN;
    return sqrt(k2);
}

void vb__eval_point(const eval_ctx* c, uint32_t tri, const double b[3], int vertex, sample_out* o)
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
    double len_n = sqrt(dot3(n, n)); /* |N|, N the interpolated vertex normal */
    int face_normal = !normalize3(n);
    if (face_normal) { /* opposite vertex normals: the face normal */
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
    double acc[4] = {0, 0, 0, 0}, corner_w[8], corner_d[8][3];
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
        corner_d[k][0] = (double)(x - i0[0]) - f[0]; /* the corner's centre - p, index units */
        corner_d[k][1] = (double)(y - i0[1]) - f[1];
        corner_d[k][2] = (double)(z - i0[2]) - f[2];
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

    /* ---- coherent: the README's seam-aware fetch, from the same 8 texels.  Its plane test
     * uses the geometric normal (a shader's cross(dFdx(p), dFdy(p))), on the shading
     * normal's side, as the bake's heights (src/core/border.c), in index units: nu = A^-T ng
     * for A = diag(dims) M's linear part, by cofactors (A^-T = [a1 x a2 | a2 x a0 |
     * a0 x a1] / det A; det's sign kept). */
    double ax[3][3], cf[3][3], nu[3] = {0, 0, 0}, ng[3], e1[3], e2[3];
    for (int a = 0; a < 3; ++a) {
        e1[a] = P[1][a] - P[0][a];
        e2[a] = P[2][a] - P[0][a];
    }
    cross3(e1, e2, ng);
    if (dot3(ng, n) < 0.0)
        for (int a = 0; a < 3; ++a)
            ng[a] = -ng[a];
    for (int j = 0; j < 3; ++j)
        for (int r = 0; r < 3; ++r)
            ax[j][r] = (double)tex->dims[r] * M[4 * j + r];
    cross3(ax[1], ax[2], cf[0]);
    cross3(ax[2], ax[0], cf[1]);
    cross3(ax[0], ax[1], cf[2]);
    double det = dot3(ax[0], cf[0]);
    for (int j = 0; j < 3; ++j)
        for (int r = 0; r < 3; ++r)
            nu[r] += (det < 0.0 ? -ng[j] : ng[j]) * cf[j][r];
    int plane = normalize3(nu);        /* 0: no geometric normal, rho is then |d| */
    int heights = c->heights && plane; /* volbake.wCode side+height (eval.c) */
    double px[3] = {0, 0, 0}, py[3] = {0, 0, 0}, dnx[3], dny[3];
    for (int r = 0; r < 3; ++r)
        for (int a = 0; a < 3; ++a) {
            px[r] += ax[a][r] * e1[a];
            py[r] += ax[a][r] * e2[a];
        }
    for (int a = 0; a < 3; ++a) {
        dnx[a] = (double)m->normals[3 * (size_t)idx[1] + a] - (double)m->normals[3 * (size_t)idx[0] + a];
        dny[a] = (double)m->normals[3 * (size_t)idx[2] + a] - (double)m->normals[3 * (size_t)idx[0] + a];
    }
    double curv = face_normal ? COHERENT_SHEET_CURV_UNKNOWN : coherent_curvature(px, py, dnx, dny, n, len_n);
    double ct[4];
    if (coherent_fetch(corner_t, corner_w, n, heights, corner_d, nu, curv, ct) && orthonormalize(ct, n, t)) {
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
    } else if (wsum > 0.0 && sqrt(dot3(zacc, zacc)) > 0.0) {
        /* The zone's texels hold a tangent along this point's normal (a sheet across it, a
         * thin plate's other face): the fetch has no direction in the plane, which a shader
         * normalizes to whatever rounding leaves.  That is a wrong tangent, not an absent one:
         * scored ZONE_ALONG_NORMAL_DEG (the mean angle of a direction taken at random in the
         * plane) and measured, so that it weighs in the mean instead of a NaN count. */
        if (!(o->flags & S_REF_UNDEF))
            o->zone_deg = ZONE_ALONG_NORMAL_DEG;
        if (sign_of(zacc[3]) == ref_w)
            o->flags |= S_ZONE_W_OK;
    } else {
        o->flags |= S_ZONE_NAN;
    }
}
