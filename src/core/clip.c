/* This file is part of volbake; see vb.h for version/license details */
/* Sutherland-Hodgman clipping of a convex polygon to a slab of one axis: encode walks a
 * triangle's voxels with it (pipeline/encode.c) and integrates the trilinear weights of a
 * chart's surface over each cell (core/encode.c). */
#include "vb_internal.h"

#include <string.h>

int vb_clip_convex_axis(double (*p)[3], int n, int axis, double lo, double hi, int min_corners, int cap,
                        double (*out)[3])
{
    double tmp[VB_CLIP_MAX_CORNERS][3];
    if (cap > VB_CLIP_MAX_CORNERS)
        cap = VB_CLIP_MAX_CORNERS;
    double(*src)[3] = p;
    int count = n;
    for (int side = 0; side < 2; ++side) {
        double(*dst)[3] = side ? out : tmp;
        int m = 0;
        for (int i = 0; i < count; ++i) {
            const double *a = src[i], *b = src[(i + 1) % count];
            double da = side ? hi - a[axis] : a[axis] - lo;
            double db = side ? hi - b[axis] : b[axis] - lo;
            if (da >= 0.0 && m < cap)
                memcpy(dst[m++], a, sizeof(double[3]));
            if ((da >= 0.0) != (db >= 0.0) && m < cap) {
                double f = da / (da - db);
                for (int k = 0; k < 3; ++k)
                    dst[m][k] = a[k] + f * (b[k] - a[k]);
                ++m;
            }
        }
        src = dst;
        count = m;
        if (count < min_corners)
            return 0;
    }
    return count;
}
