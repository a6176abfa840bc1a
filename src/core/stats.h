/* This file is part of volbake; see vb.h for version/license details */
/* Small statistics helpers, once for every layer (src/core/stats.c; not part of the API).
 * Reports depend on their exact bits: keep each expression's order. */
#ifndef VB_STATS_H
#define VB_STATS_H

#include <stddef.h>

/* degrees a radian (the same double as 57.295779513082320876798154814105) */
#define VB_RAD_TO_DEG (180.0 / 3.14159265358979323846)

/* qsort comparator of doubles, ascending (a NaN compares equal to anything). */
int vb__cmp_double(const void* a, const void* b);

/* Nearest-rank percentile of n sorted values (exact, no interpolation): the value at rank
 * r = ceil(q * n), i.e. the smallest value with at least a share q of the values at or
 * below it.  The one clamping rule: the rank is clamped to [1, n], so q <= 1/n (and
 * q <= 0) gives the least value and q >= 1 the largest; a NaN q gives the least value;
 * n == 0 gives NaN. */
double vb__percentile(const double* sorted, size_t n, double q);

/* The angle between two vectors in degrees, atan2(|a x b|, a.b): accurate near 0 and 180
 * and independent of their lengths; 0 when either is (0,0,0). */
double vb__angle_deg(const double a[3], const double b[3]);

#endif
