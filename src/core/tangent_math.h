/* This file is part of volbake; see vb.h for version/license details */
/* The per-texel formulas of SPEC §4, stated once (private to src/core/tangent.c and its
 * tests).  src/core/tangent_math.inc holds them as static inline functions over one
 * scalar type; this header instantiates it twice:
 *   vb__tm_*_d (double): the general path (bake_texel: any zone layout, seams, fills)
 *   vb__tm_*_f (float):  the fast path (bake_row_fast: a zone's interior, 8 lanes)
 * so both paths run the same expressions in the same order; only the precision and the
 * acceptance tests around them differ (see VB_TM_FAST_MARGIN).
 *
 * Contracts (what the callers guarantee; checked where noted):
 *  - inputs u, v are finite (vb_volume_drop_invalid; a NaN only makes a texel degenerate);
 *  - the matrix is A^-T scaled by a power of two (vb_tangents_bake), finite;
 *  - a shading normal (vb_brick.normal) is (0,0,0) = none, or unit: |dot(n,n) - 1| <=
 *    VB_TM_UNIT_TOL.  t -= (t.n) n is a projection only then: with |n| = 2 the two paths
 *    were 71.6 degrees apart on one probe (the double path normalized, the float one did
 *    not).  Debug builds assert it in both paths (tangent_from_diffs, orthogonalize).  In
 *    release the double path divides n by its length (which for a unit n only refines
 *    float's rounding) and the fast path takes a lane only when vb__tm_unit_or_none_f
 *    holds, handing any other to the double path: the paths agree on any normal.  The
 *    active set stores n / |n| rounded to float: |dot(n,n) - 1| <= 1.2e-7, so no lane of
 *    a real bake changes path for it. */
#ifndef VB_TANGENT_MATH_H
#define VB_TANGENT_MATH_H

#include <assert.h>
#include <math.h>

/* sin^2 of the angle between g_u and g_v below which dP/du is undefined (0.06 deg) */
#define VB_TM_DPDU_PARALLEL_SIN2 1e-6
/* |t_orth|^2 / |t|^2 below which t is parallel to n (0.06 deg) */
#define VB_TM_ORTHO_PARALLEL_SIN2 1e-6
/* How far dot(n, n) of a shading normal may be from 1 (8x float's rounding of n / |n|). */
#define VB_TM_UNIT_TOL 1e-6
/* The fast path's margin on both sin^2 tests (it asks for sin^2 > 2e-6 where the double
 * path asks for > 1e-6).  In float, det = |g_u|^2 |g_v|^2 - (g_u.g_v)^2 cancels: its
 * rounding error is at most about 13 float ulps (2^-24 each) of |g_u|^2 |g_v|^2, i.e.
 * 7.8e-7 of sin^2 (|t_orth|^2 / |t|^2 errs far less: 1e-9).  With the margin, a texel
 * the float test accepts has sin^2 > 2e-6 - 7.8e-7 > 1e-6 exactly, so the double path
 * would accept it too: the fast path never keeps a texel that the double path would send
 * to the g_u fallback or call parallel to n; texels in the band between are redone by
 * the double path, which decides them.  Any margin above 1.8 would do; 2 is the value the
 * outputs have always been made with (another one moves texels between the paths, and so
 * changes float rounding in some output bits). */
#define VB_TM_FAST_MARGIN 2.0f

/* a shading normal is present when not (0,0,0) (SPEC §4) */
static inline int vb__tm_has_normal(const float* n) { return n && (n[0] != 0.0f || n[1] != 0.0f || n[2] != 0.0f); }

/* n is (0,0,0) or unit within VB_TM_UNIT_TOL, tested in float, branch-free (float's
 * rounding of dot(n, n), 2.4e-7 at most, stays well inside the tolerance for a normal
 * from the active set). */
static inline int vb__tm_unit_or_none_f(const float* n)
{
    float nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    return (fabsf(nn - 1.0f) <= (float)VB_TM_UNIT_TOL) | ((n[0] == 0.0f) & (n[1] == 0.0f) & (n[2] == 0.0f));
}

#define TM_T double
#define TM_SQRT sqrt
#define TM(name) vb__tm_##name##_d
#include "tangent_math.inc"
#undef TM_T
#undef TM_SQRT
#undef TM

#define TM_T float
#define TM_SQRT sqrtf
#define TM(name) vb__tm_##name##_f
#include "tangent_math.inc"
#undef TM_T
#undef TM_SQRT
#undef TM

#endif
