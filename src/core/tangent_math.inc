/* This file is part of volbake; see vb.h for version/license details */
/* The per-texel formulas of SPEC §4 over one scalar type TM_T (sqrt: TM_SQRT, names:
 * TM(name)); included only by tangent_math.h, once for double and once for float.
 * Keep every expression's order: both paths' output bits depend on it. */

static inline TM_T TM(dot3)(const TM_T a[3], const TM_T b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static inline void TM(cross3)(const TM_T a[3], const TM_T b[3], TM_T r[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

/* The central difference of f along an axis from its two neighbours (SPEC §4). */
static inline TM_T TM(central)(TM_T f_prev, TM_T f_next) { return (f_next - f_prev) * (TM_T)0.5; }
/* One-sided differences, first order ((f(c+e) - f(c)) forward) and second order
 * ((-3 f(c) + 4 f(c+e) - f(c+2e)) / 2, SPEC §4 --seam-order 2); backward ones are the
 * same with e -> -e and the sign turned. */
static inline TM_T TM(forward1)(TM_T f0, TM_T f1) { return f1 - f0; }
static inline TM_T TM(backward1)(TM_T f0, TM_T f_1) { return f0 - f_1; }
static inline TM_T TM(forward2)(TM_T f0, TM_T f1, TM_T f2) { return ((TM_T)-3.0 * f0 + (TM_T)4.0 * f1 - f2) * (TM_T)0.5; }
static inline TM_T TM(backward2)(TM_T f0, TM_T f_1, TM_T f_2) { return ((TM_T)3.0 * f0 - (TM_T)4.0 * f_1 + f_2) * (TM_T)0.5; }

/* The world gradient g = A^-T d of the index-space differences d (m row-major). */
static inline void TM(gradient)(const TM_T m[9], const TM_T d[3], TM_T g[3])
{
    g[0] = m[0] * d[0] + m[1] * d[1] + m[2] * d[2];
    g[1] = m[3] * d[0] + m[4] * d[1] + m[5] * d[2];
    g[2] = m[6] * d[0] + m[7] * d[1] + m[8] * d[2];
}

/* dP/du up to a positive factor: |g_v|^2 g_u - (g_u.g_v) g_v (SPEC §4; the common
 * 1/det only scales).  With gvv = 1, guv = 0 it is g_u (the fast path's --tangent gradu,
 * branch-free; it differs from a plain copy of g_u only in the sign of a zero). */
static inline void TM(tangent_dpdu)(const TM_T gu[3], const TM_T gv[3], TM_T gvv, TM_T guv, TM_T t[3])
{
    for (int c = 0; c < 3; ++c)
        t[c] = gvv * gu[c] - guv * gv[c];
}

/* dP/du is defined: sin^2(g_u, g_v) = det / (|g_u|^2 |g_v|^2) > margin * 1e-6. */
static inline int TM(dpdu_defined)(TM_T det, TM_T guu, TM_T gvv, TM_T margin)
{
    return det > margin * (TM_T)VB_TM_DPDU_PARALLEL_SIN2 * guu * gvv;
}

/* t minus its component along the unit normal n (contract: |n| = 1); returns |t|^2 after. */
static inline TM_T TM(orthogonalize)(TM_T t[3], const TM_T n[3])
{
    assert(fabs((double)TM(dot3)(n, n) - 1.0) <= VB_TM_UNIT_TOL);
    TM_T tn = TM(dot3)(t, n);
    for (int c = 0; c < 3; ++c)
        t[c] -= tn * n[c];
    return TM(dot3)(t, t);
}

/* t is not parallel to n: |t_orth|^2 > margin * 1e-6 |t|^2. */
static inline int TM(ortho_defined)(TM_T to, TM_T tt, TM_T margin)
{
    return to > margin * (TM_T)VB_TM_ORTHO_PARALLEL_SIN2 * tt;
}

/* The handedness w = sign(dot(cross(n, t), B)), B = -g_v for the top-left uv origin
 * (glTF), +g_v for bottom-left (SPEC §4); +1 when the dot is 0. */
static inline TM_T TM(handedness)(const TM_T n[3], const TM_T t[3], const TM_T gv[3], int top_left)
{
    TM_T b[3];
    TM(cross3)(n, t, b);
    TM_T s = TM(dot3)(b, gv);
    if (top_left)
        s = -s;
    return s < (TM_T)0.0 ? (TM_T)-1.0 : (TM_T)1.0;
}

/* 1 / |t| from |t|^2. */
static inline TM_T TM(inv_length)(TM_T tt) { return (TM_T)1.0 / TM_SQRT(tt); }
