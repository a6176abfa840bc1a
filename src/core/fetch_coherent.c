/* This file is part of volbake; see vb.h for version/license details */
/* The seam-aware fetch the README ships (fetch_coherent.h; shaders/volbake_tangent.glsl). */
#include "fetch_coherent.h"
#include "vec3.h"

#include <math.h>

/* |t - n(n.t)| below this fraction of |t|: t is along the normal, its direction undefined */
#define ALONG_NORMAL_EPS 1e-6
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
 * stores by default (the seam fit's texels may leave that plane: seam_fit.c fits them through
 * this test) (--no-orthogonalize leaves them in the face plane, up to the facet's
 * angle off n: such a texture loses its own surface's corners here).  Before, such corners took part in the side score, and a sub-texel strip's side
 * (0.1 texel) lost to its neighbour across the crease (issue 14: DamagedHelmet at 256,
 * near-seam 1.73 -> 1.29 deg, interior 0.43 unchanged). */
#define COHERENT_TILT_TOL 0.01

/* t made orthogonal to the unit normal n and normalized; 0 when undefined (zero, NaN,
 * or along n), as the bake's degenerate test (SPEC §4). */
int vb_coherent_orthonormalize(const double t[3], const double n[3], double out[3])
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

/* The seam side a texel's |w| carries (src/core/border.c): |w| in [0.5, 1] is 0..2 texels
 * inside its chart, measured across the chart border.  A w of exactly +-1 (rgb10a2,
 * rgba8u, textures baked before the side existed, the seed's options) reads as 2
 * everywhere, and the choice below is then the largest trilinear weight.  With heights
 * (volbake.wCode side+height: rgba16f, rgba32f), |w| = 0.5 + (16 sc + hc) / 2048: the
 * side sc / 32 (63: far, 2) and the height hc * 4 / 15 - 2 texels (src/core/border.h);
 * *height is NAN when unknown. */
double vb_coherent_side(float w, int heights, double* height)
{
    double m = fabs((double)w);
    m = m > 1.0 ? 1.0 : (m < 0.5 ? 0.5 : m);
    *height = NAN;
    if (heights && m < 1.0) {
        int code = (int)lrint((m - 0.5) * 2048.0);
        /* |w| past the last code (0.5 + 1023 / 2048) reads as it, not as side code 32 (2.06
         * texels, past the side's range; a float texture's w of 1 - 2^-24, fuzz_coherent) */
        const int last = (int)COHERENT_SIDE_CODES << COHERENT_HEIGHT_BITS | COHERENT_HEIGHT_CODES;
        code = code < last ? code : last;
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
int vb_coherent_fetch(const float corner[8][4], const double wt[8], const double n[3], int heights,
                      const double dk[8][3], const double nu[3], double curv, double out[4], unsigned* set_out)
{
    double p[8][3], side[8], h[8];
    int ok[8], same_sheet = 0;
    for (int k = 0; k < 8; ++k) {
        double t[3] = {corner[k][0], corner[k][1], corner[k][2]};
        ok[k] = corner[k][3] != 0.0f && vb_coherent_orthonormalize(t, n, p[k]);
        side[k] = vb_coherent_side(corner[k][3], heights, &h[k]);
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
    /* the clusters: corner k's is group[k] (the relation is symmetric: each pair tested once) */
    unsigned group[8] = {0};
    for (int k = 0; k < 8; ++k) {
        if (!ok[k])
            continue;
        group[k] |= 1u << k;
        for (int j = k + 1; j < 8; ++j)
            if (ok[j] && (corner[j][3] < 0.0f) == (corner[k][3] < 0.0f) && dot3(p[j], p[k]) >= COHERENT_COS) {
                group[k] |= 1u << j;
                group[j] |= 1u << k;
            }
    }
    int best = -1;
    double best_w = -INFINITY;
    unsigned best_set = 0;
    for (int k = 0; k < 8; ++k) {
        if (!ok[k])
            continue;
        unsigned set = group[k];
        int seen = 0; /* an earlier corner's cluster: the same score, which cannot win a tie */
        for (int i = 0; i < k && !seen; ++i)
            seen = ok[i] && group[i] == set;
        if (seen)
            continue;
        double sum = 0.0;
        for (int j = 0; j < 8; ++j) {
            if (!ok[j])
                continue;
            if ((set >> j) & 1)
                sum += wt[j] * side[j];
            else
                sum -= wt[j] * side[j];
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
    if (set_out)
        *set_out = best_set;
    if (!(wsum > 0.0)) { /* the winner's corners all have weight 0: the winner alone */
        if (set_out)
            *set_out = 1u << best;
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

int vb_coherent_frame(const double P[3][3], const double N[3][3], const double n[3], double len_n, int face_normal,
                      const double ax[3][3], double nu[3], double* curv)
{
    /* the geometric normal (a shader's cross(dFdx(p), dFdy(p))), on the shading normal's
     * side, as the bake's heights (src/core/border.c), in index units: nu = A^-T ng for A the
     * world -> index map, by cofactors (A^-T = [a1 x a2 | a2 x a0 | a0 x a1] / det A; det's
     * sign kept) */
    double cf[3][3], ng[3], e1[3], e2[3];
    for (int a = 0; a < 3; ++a) {
        e1[a] = P[1][a] - P[0][a];
        e2[a] = P[2][a] - P[0][a];
        nu[a] = 0.0;
    }
    cross3(e1, e2, ng);
    if (dot3(ng, n) < 0.0)
        for (int a = 0; a < 3; ++a)
            ng[a] = -ng[a];
    cross3(ax[1], ax[2], cf[0]);
    cross3(ax[2], ax[0], cf[1]);
    cross3(ax[0], ax[1], cf[2]);
    double det = dot3(ax[0], cf[0]);
    for (int j = 0; j < 3; ++j)
        for (int r = 0; r < 3; ++r)
            nu[r] += (det < 0.0 ? -ng[j] : ng[j]) * cf[j][r];
    int plane = normalize3(nu); /* 0: no geometric normal, rho is then |d| */
    double px[3] = {0, 0, 0}, py[3] = {0, 0, 0}, dnx[3], dny[3];
    for (int r = 0; r < 3; ++r)
        for (int a = 0; a < 3; ++a) {
            px[r] += ax[a][r] * e1[a];
            py[r] += ax[a][r] * e2[a];
        }
    for (int a = 0; a < 3; ++a) {
        dnx[a] = N[1][a] - N[0][a];
        dny[a] = N[2][a] - N[0][a];
    }
    *curv = face_normal ? COHERENT_SHEET_CURV_UNKNOWN : coherent_curvature(px, py, dnx, dny, n, len_n);
    return plane;
}
