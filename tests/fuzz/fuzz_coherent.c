/* This file is part of volbake; see vb.h for version/license details */
/* libFuzzer target: the coherent fetch (src/core/fetch_coherent.h), which eval and the seam
 * fit run on the texels of a user's texture and the triangles of a user's mesh.  The input
 * (zero-padded to its full length, little-endian floats of any bits, NaN and Inf included):
 *   byte 0      bit 0 heights, bit 1 face_normal, bit 2 set = NULL
 *   floats      corner[8][4], the fragment's fraction f[3] in the footprint (clamped to
 *               [0, 1]: the trilinear weights and dk = corner offset - f, as eval takes
 *               them), n[3] (normalized; not unit: skipped, the callers never pass one),
 *               len_n, P[3][3], N[3][3], ax[3][3]
 * Runs vb_coherent_side on every w, vb_coherent_orthonormalize on every corner,
 * vb_coherent_frame on (P, N, n, len_n, ax), and vb_coherent_fetch twice: with the frame's
 * nu and curv, and with nu = ax[0] and curv = |len_n| as they come.  Contract (abort()
 * when broken): a side is in [0, 2] and a height NaN or in [-2, 2] for a non-NaN w; an
 * orthonormalized tangent is unit and orthogonal to n; curv is finite and >= 0 and nu is
 * unit when the frame returns 1; a fetch returns 0 or 1, and on 1 its set is a non-empty
 * subset of the corners, out is finite when every corner is, and each component of out
 * lies between the smallest and largest of the set's corners (a convex combination). */
#include "vb.h"
#include "core/fetch_coherent.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

enum { COH_FLOATS = 32 + 3 + 3 + 1 + 27, COH_BYTES = 1 + 4 * COH_FLOATS };

static void require(int ok)
{
    if (!ok)
        abort();
}

static float take(const uint8_t* in, size_t* pos)
{
    uint32_t u =
        (uint32_t)in[*pos] | (uint32_t)in[*pos + 1] << 8 | (uint32_t)in[*pos + 2] << 16 | (uint32_t)in[*pos + 3] << 24;
    float f;
    memcpy(&f, &u, sizeof(f));
    *pos += 4;
    return f;
}

static void take3(const uint8_t* in, size_t* pos, double v[3])
{
    for (int a = 0; a < 3; ++a)
        v[a] = take(in, pos);
}

static void check_fetch(const float corner[8][4], const double wt[8], const double n[3], int heights,
                        const double dk[8][3], const double nu[3], double curv, int want_set, int all_finite)
{
    double out[4];
    unsigned set = 0xdeadu;
    int r = vb_coherent_fetch(corner, wt, n, heights, dk, nu, curv, out, want_set ? &set : NULL);
    require(r == 0 || r == 1);
    if (!r)
        return;
    if (want_set)
        require(set != 0 && set <= 0xffu);
    for (int a = 0; a < 4; ++a) {
        if (all_finite)
            require(isfinite(out[a]));
        if (!want_set || !isfinite(out[a]))
            continue;
        double lo = INFINITY, hi = -INFINITY;
        for (int k = 0; k < 8; ++k)
            if ((set >> k) & 1) {
                lo = fmin(lo, corner[k][a]);
                hi = fmax(hi, corner[k][a]);
            }
        double slack = 1e-9 * fmax(fabs(lo), fabs(hi));
        require(out[a] >= lo - slack && out[a] <= hi + slack);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    uint8_t in[COH_BYTES] = {0};
    memcpy(in, data, size < sizeof(in) ? size : sizeof(in));
    int heights = in[0] & 1, face_normal = (in[0] >> 1) & 1, want_set = !((in[0] >> 2) & 1);
    size_t pos = 1;

    float corner[8][4];
    int all_finite = 1;
    for (int k = 0; k < 8; ++k)
        for (int a = 0; a < 4; ++a) {
            corner[k][a] = take(in, &pos);
            all_finite &= isfinite(corner[k][a]);
        }
    double f[3], n[3], P[3][3], N[3][3], ax[3][3];
    take3(in, &pos, f);
    take3(in, &pos, n);
    double len_n = take(in, &pos);
    for (int v = 0; v < 3; ++v)
        take3(in, &pos, P[v]);
    for (int v = 0; v < 3; ++v)
        take3(in, &pos, N[v]);
    for (int j = 0; j < 3; ++j)
        take3(in, &pos, ax[j]);

    /* the trilinear footprint of a fragment at fraction f (eval_fetch.c) */
    double wt[8], dk[8][3];
    for (int a = 0; a < 3; ++a)
        f[a] = f[a] >= 0.0 ? fmin(f[a], 1.0) : 0.0; /* NaN -> 0 */
    for (int k = 0; k < 8; ++k) {
        wt[k] = 1.0;
        for (int a = 0; a < 3; ++a) {
            int o = (k >> a) & 1;
            wt[k] *= o ? f[a] : 1.0 - f[a];
            dk[k][a] = o - f[a];
        }
    }

    for (int k = 0; k < 8; ++k) {
        double h;
        double s = vb_coherent_side(corner[k][3], heights, &h);
        if (!isnan(corner[k][3])) {
            require(s >= 0.0 && s <= 2.0);
            require(isnan(h) || (h >= -2.0 && h <= 2.0));
        }
    }

    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0.0) || !isfinite(len))
        return 0;
    for (int a = 0; a < 3; ++a)
        n[a] /= len;

    for (int k = 0; k < 8; ++k) {
        double t[3] = {corner[k][0], corner[k][1], corner[k][2]}, o[3];
        if (vb_coherent_orthonormalize(t, n, o)) {
            double oo = o[0] * o[0] + o[1] * o[1] + o[2] * o[2], on = o[0] * n[0] + o[1] * n[1] + o[2] * n[2];
            require(fabs(oo - 1.0) < 1e-9 && fabs(on) < 1e-6);
        }
    }

    double nu[3], curv;
    int plane = vb_coherent_frame((const double(*)[3])P, (const double(*)[3])N, n, len_n, face_normal,
                                  (const double(*)[3])ax, nu, &curv);
    require(plane == 0 || plane == 1);
    require(isfinite(curv) && curv >= 0.0);
    if (plane)
        require(fabs(nu[0] * nu[0] + nu[1] * nu[1] + nu[2] * nu[2] - 1.0) < 1e-9);
    check_fetch((const float(*)[4])corner, wt, n, heights && plane, (const double(*)[3])dk, nu, curv, want_set,
                all_finite);
    check_fetch((const float(*)[4])corner, wt, n, heights, (const double(*)[3])dk, ax[0], fabs(len_n), want_set,
                all_finite);
    return 0;
}
