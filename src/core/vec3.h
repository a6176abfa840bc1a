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

/* v made unit; 0 (v unchanged) when its length is 0 or not finite */
static inline int normalize3(double v[3])
{
    double len = sqrt(dot3(v, v));
    if (!(len > 0.0) || !isfinite(len))
        return 0;
    for (int a = 0; a < 3; ++a)
        v[a] /= len;
    return 1;
}

#endif
