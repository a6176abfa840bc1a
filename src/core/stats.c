/* This file is part of volbake; see vb.h for version/license details */
/* Small statistics helpers shared by core, pipeline and the tests (stats.h). */
#include "stats.h"

#include <math.h>

int vb__cmp_double(const void* a, const void* b)
{
    double x = *(const double*)a, y = *(const double*)b;
    return x < y ? -1 : (x > y);
}

double vb__percentile(const double* sorted, size_t n, double q)
{
    if (n == 0)
        return NAN;
    double r = ceil(q * (double)n);
    size_t k = !(r >= 1.0) ? 0 : (r >= (double)n ? n - 1 : (size_t)r - 1);
    return sorted[k];
}

double vb__angle_deg(const double a[3], const double b[3])
{
    double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    return atan2(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), d) * VB_RAD_TO_DEG;
}
