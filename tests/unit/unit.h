/* This file is part of volbake; see vb.h for version/license details */
/* Shared by the unit tests: cmocka plus a few helpers. */
#ifndef VB_UNIT_H
#define VB_UNIT_H
#undef NDEBUG
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vb.h"

/* Angle in degrees between two 3-vectors (0 if either is zero). */
static inline double unit_angle_deg(const double a[3], const double b[3])
{
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    double s = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    return atan2(s, d) * (180.0 / 3.14159265358979323846);
}

#define assert_near(a, b, eps)                                                                                         \
    do {                                                                                                               \
        double unit_a_ = (double)(a), unit_b_ = (double)(b);                                                           \
        if (!(fabs(unit_a_ - unit_b_) <= (eps))) {                                                                     \
            print_error("%s = %.9g, expected %.9g (+- %g)\n", #a, unit_a_, unit_b_, (double)(eps));                    \
            fail();                                                                                                    \
        }                                                                                                              \
    } while (0)

/* A scratch directory under build/ for tests that write files. */
static inline const char* unit_tmpdir(void)
{
    static char dir[512];
    if (!dir[0]) {
        const char* base = getenv("VB_TEST_TMP");
        snprintf(dir, sizeof(dir), "%s", base && *base ? base : "/tmp");
    }
    return dir;
}
#endif
