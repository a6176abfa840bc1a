/* This file is part of volbake; see vb.h for version/license details */
/* The closest point of a triangle, inline: the active set's shading normals and the seam
 * sides (src/core/border.c) call it per texel and triangle, where the call and the
 * triangle's edges (loop-invariant once inlined) cost a third of the search (issue 13).
 * vb__closest_barycentric (active_set.c) is the same code out of line. */
#ifndef VB_CLOSEST_H
#define VB_CLOSEST_H

static inline double cb_dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline void cb_sub3(const double a[3], const double b[3], double r[3])
{
    r[0] = a[0] - b[0], r[1] = a[1] - b[1], r[2] = a[2] - b[2];
}

/* Closest point of triangle (a,b,c) to p as barycentric weights (Ericson §5.1.5). */
static inline void vb__closest_barycentric_inline(const double p[3], const double a[3], const double b[3],
                                                  const double c[3], double w[3])
{
    double ab[3], ac[3], ap[3], bp[3], cp[3];
    cb_sub3(b, a, ab);
    cb_sub3(c, a, ac);
    cb_sub3(p, a, ap);
    double d1 = cb_dot3(ab, ap), d2 = cb_dot3(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) {
        w[0] = 1, w[1] = 0, w[2] = 0;
        return;
    }
    cb_sub3(p, b, bp);
    double d3 = cb_dot3(ab, bp), d4 = cb_dot3(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) {
        w[0] = 0, w[1] = 1, w[2] = 0;
        return;
    }
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
        double t = d1 / (d1 - d3);
        w[0] = 1 - t, w[1] = t, w[2] = 0;
        return;
    }
    cb_sub3(p, c, cp);
    double d5 = cb_dot3(ab, cp), d6 = cb_dot3(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) {
        w[0] = 0, w[1] = 0, w[2] = 1;
        return;
    }
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
        double t = d2 / (d2 - d6);
        w[0] = 1 - t, w[1] = 0, w[2] = t;
        return;
    }
    double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
        double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        w[0] = 0, w[1] = 1 - t, w[2] = t;
        return;
    }
    double denom = 1.0 / (va + vb + vc);
    w[1] = vb * denom;
    w[2] = vc * denom;
    w[0] = 1.0 - w[1] - w[2];
}

/* The squared distance from p to triangle (a,b,c). */
static inline double vb__tri_dist2(const double p[3], const double a[3], const double b[3], const double c[3])
{
    double w[3], d2 = 0.0;
    vb__closest_barycentric_inline(p, a, b, c, w);
    for (int k = 0; k < 3; ++k) {
        double q = w[0] * a[k] + w[1] * b[k] + w[2] * c[k] - p[k];
        d2 += q * q;
    }
    return d2;
}

#endif
