/* This file is part of volbake; see vb.h for version/license details */
/* Small 3-vector helpers (double) shared by core and the pipeline: the coherent fetch
 * (fetch_coherent.c), the seam fit (seam_fit.c) and eval (src/pipeline/eval_internal.h);
 * core cannot include the pipeline's headers, so they live here once. */
#ifndef VB_CORE_VEC3_H
#define VB_CORE_VEC3_H

#include <math.h>

static inline double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static inline void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* v made unit; 0 (v unchanged) when its length is 0 or not finite.  A v whose square
 * under- or overflows (components past 2^-500 or 2^500: a sliver triangle's geometric normal
 * in index units, vb_coherent_frame) is scaled by a power of two first, exactly: its square
 * in subnormals gave a length 1e-4 off, and "unit" normals that were not (fuzz_coherent). */
static inline int normalize3(double v[3])
{
    const double m = fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2])));
    const double scale = m < 0x1p-500 ? 0x1p+600 : m > 0x1p+500 ? 0x1p-600 : 1.0;
    const double w[3] = {v[0] * scale, v[1] * scale, v[2] * scale};
    double len = sqrt(dot3(w, w));
    if (!(len > 0.0) || !isfinite(len))
        return 0;
    for (int a = 0; a < 3; ++a)
        v[a] = w[a] / len;
    return 1;
}

#endif
