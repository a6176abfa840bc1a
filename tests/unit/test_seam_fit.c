/* This file is part of volbake; see vb.h for version/license details */
/* The seam fit's least squares (src/core/seam_fit.c, issue 14): its optimum where the math
 * gives it in closed form, a value free in 3D (one value serving both faces of a bevel, which a
 * value held orthogonal to its texel's normal cannot), unit results, and a coupled problem's
 * objective falling (tests/cli/bake/seam_fit.sh: the bake's bytes for any thread count). */
#include "unit.h"

#include "core/seam_fit.h"

#include <math.h>
#include <string.h>

/* the residuals are floats (seam_fit.c): the optimum within their rounding */
#define TOL 1e-6

static double uniform(uint32_t* seed) { return unit_lcg(seed) / 4294967296.0; }

/* The set-up the one-variable tests share: one variable, prior +x, that each of ns samples
 * fetches alone (a = 1, at its corner `corner`); t: the solve's result. */
enum { ONE_VAR_MAX_NS = 8 };
static void solve_one_var(int ns, const float* area, const float* nrm, const float* ref, const float* fix, int corner,
                          double t[3])
{
    float a[8 * ONE_VAR_MAX_NS];
    int32_t var[8 * ONE_VAR_MAX_NS];
    assert_true(ns <= ONE_VAR_MAX_NS);
    for (int s = 0; s < ns; ++s)
        for (int k = 0; k < 8; ++k) {
            var[8 * s + k] = k == corner ? 0 : -1;
            a[8 * s + k] = k == corner ? 1.0f : 0.0f;
        }
    double t0[3] = {1, 0, 0}, acc[4];
    t[0] = 1, t[1] = 0, t[2] = 0;
    vb_seam_fit_problem pb = {(size_t)ns, 1, area, nrm, ref, fix, var, a, t0};
    vb__seam_fit_solve(&pb, 80, 1, t, acc);
}

/* One variable (normal +z, prior +x), samples that fetch it alone (a = 1) with reference +y:
 * every term but the prior wants +y, so the optimum over unit t in the plane is
 * normalize(y + PRIOR x) (b of seam_fit.c does not depend on t: e + a P t = ref - fix). */
static void single_var_closed_form(void** state)
{
    (void)state;
    enum { NS = 5 };
    float area[NS], nrm[3 * NS], ref[3 * NS], fix[3 * NS];
    for (int s = 0; s < NS; ++s) {
        area[s] = 1.0f + 0.5f * (float)s;
        nrm[3 * s] = 0.0f, nrm[3 * s + 1] = 0.0f, nrm[3 * s + 2] = 1.0f;
        ref[3 * s] = 0.0f, ref[3 * s + 1] = 1.0f, ref[3 * s + 2] = 0.0f;
        fix[3 * s] = fix[3 * s + 1] = fix[3 * s + 2] = 0.0f;
    }
    double t[3];
    solve_one_var(NS, area, nrm, ref, fix, 3, t);
    double l = sqrt(1.0 + VB_SEAM_FIT_PRIOR_DEFAULT * VB_SEAM_FIT_PRIOR_DEFAULT);
    assert_true(fabs(t[0] - VB_SEAM_FIT_PRIOR_DEFAULT / l) < TOL);
    assert_true(fabs(t[1] - 1.0 / l) < TOL);
    assert_true(fabs(t[2]) < 1e-15);
}

/* A fixed corner's part: one sample (normal +z), a = 1/2 for the variable and fix = u / 2 (u =
 * +y, a fixed corner), reference r = (cos 60, sin 60, 0), a prior t0 off the sample's plane: the
 * step is normalize(b), b = (r - fix) + PRIOR t0 (area a = 1; b does not depend on t), a free 3D
 * direction: its normal part, the prior's, is kept, not projected away. */
static void fixed_part(void** state)
{
    (void)state;
    float area[1] = {2.0f}, nrm[3] = {0, 0, 1}, ref[3] = {0.5f, (float)(sqrt(3.0) / 2.0), 0}, fix[3] = {0, 0.5f, 0};
    float a[8] = {0.5f, 0.5f, 0, 0, 0, 0, 0, 0};
    int32_t var[8] = {0, -1, -1, -1, -1, -1, -1, -1};
    double c = cos(0.3), sn = sin(0.3);
    double t0[3] = {c, 0, -sn}, t[3] = {c, 0, -sn}, acc[4];
    vb_seam_fit_problem pb = {1, 1, area, nrm, ref, fix, var, a, t0};
    vb__seam_fit_solve(&pb, 80, 1, t, acc);
    double b[3];
    for (int k = 0; k < 3; ++k)
        b[k] = ((double)ref[k] - (double)fix[k]) + VB_SEAM_FIT_PRIOR_DEFAULT * t0[k];
    double l = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    for (int k = 0; k < 3; ++k)
        assert_true(fabs(t[k] - b[k] / l) < TOL);
}

/* A bevel narrower than a texel: one texel (normal +z, prior +x) fetched alone by samples on
 * two faces, normals +z wanting +x and +x wanting -z.  A value orthogonal to the texel's normal
 * is +x, which projects to nothing on the +x face (90 deg off there); a free value near
 * (1, 0, -1) projects onto both faces' wanted directions (the fetch normalizes): within 0.1 deg
 * on both, and unit. */
static void bevel_two_faces(void** state)
{
    (void)state;
    enum { NS = 6 };
    float area[NS], nrm[3 * NS], ref[3 * NS], fix[3 * NS] = {0};
    for (int s = 0; s < NS; ++s) {
        int side = s & 1; /* 0: the +z face, 1: the +x face */
        area[s] = 1.0f + 0.25f * (float)s;
        nrm[3 * s] = side ? 1.0f : 0.0f, nrm[3 * s + 1] = 0.0f, nrm[3 * s + 2] = side ? 0.0f : 1.0f;
        ref[3 * s] = side ? 0.0f : 1.0f, ref[3 * s + 1] = 0.0f, ref[3 * s + 2] = side ? -1.0f : 0.0f;
    }
    double t[3];
    solve_one_var(NS, area, nrm, ref, fix, 5, t);
    assert_true(fabs(t[0] * t[0] + t[1] * t[1] + t[2] * t[2] - 1.0) < 1e-12);
    for (int s = 0; s < 2; ++s) { /* the fetch on each face: t projected, normalized */
        const float* n = &nrm[3 * s];
        double d = t[0] * n[0] + t[1] * n[1] + t[2] * n[2], p[3], l = 0.0, cs = 0.0;
        for (int k = 0; k < 3; ++k) {
            p[k] = t[k] - d * n[k];
            l += p[k] * p[k];
        }
        for (int k = 0; k < 3; ++k)
            cs += p[k] / sqrt(l) * ref[3 * s + k];
        assert_true(l > 0.25 && cs > cos(0.1 * 3.14159265358979323846 / 180.0));
    }
}

/* The objective of vb__seam_fit_solve (seam_fit.h) at t. */
static double objective(const vb_seam_fit_problem* pb, const double* t)
{
    double sum = 0.0, m[3 * 700] = {0};
    for (size_t s = 0; s < pb->samples; ++s) {
        double f[3] = {pb->fix[3 * s], pb->fix[3 * s + 1], pb->fix[3 * s + 2]};
        for (int k = 0; k < 8; ++k)
            for (int c = 0; c < 3 && pb->var[8 * s + k] >= 0; ++c)
                f[c] += pb->a[8 * s + k] * t[3 * pb->var[8 * s + k] + c];
        const float* n = &pb->nrm[3 * s];
        double d = f[0] * n[0] + f[1] * n[1] + f[2] * n[2];
        for (int c = 0; c < 3; ++c) {
            double r = f[c] - d * n[c] - pb->ref[3 * s + c];
            sum += pb->area[s] * r * r;
        }
        for (int k = 0; k < 8; ++k)
            if (pb->var[8 * s + k] >= 0)
                m[pb->var[8 * s + k]] += pb->area[s] * pb->a[8 * s + k];
    }
    for (size_t j = 0; j < pb->vars; ++j)
        for (int c = 0; c < 3; ++c)
            sum += VB_SEAM_FIT_PRIOR_DEFAULT * m[j] * (t[3 * j + c] - pb->t0[3 * j + c]) *
                   (t[3 * j + c] - pb->t0[3 * j + c]);
    return sum;
}

/* A random coupled problem (8 neighbouring variables a sample, references within 43 deg of
 * +x, priors orthogonal to normals near +z): every result unit, and the objective falls from
 * the prior's. */
static void coupled(void** state)
{
    (void)state;
    enum { NS = 9000, NV = 700 };
    float* area = (float*)test_malloc(NS * sizeof(float));
    float* nrm = (float*)test_malloc(3 * NS * sizeof(float));
    float* ref = (float*)test_malloc(3 * NS * sizeof(float));
    float* fix = (float*)test_calloc(3 * NS, sizeof(float));
    float* a = (float*)test_malloc(8 * NS * sizeof(float));
    int32_t* var = (int32_t*)test_malloc(8 * NS * sizeof(int32_t));
    double* t0 = (double*)test_malloc(3 * NV * sizeof(double));
    double* t = (double*)test_malloc(3 * NV * sizeof(double));
    double* acc = (double*)test_malloc(4 * NV * sizeof(double));
    uint32_t seed = 7;
    for (int j = 0; j < NV; ++j) { /* normals near +z, priors along x in their planes */
        double n[3] = {0.3 * (uniform(&seed) - 0.5), 0.3 * (uniform(&seed) - 0.5), 1.0}, tn[3];
        double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int k = 0; k < 3; ++k)
            tn[k] = n[k] / l;
        double x[3] = {1.0 - tn[0] * tn[0], -tn[0] * tn[1], -tn[0] * tn[2]};
        l = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        for (int k = 0; k < 3; ++k)
            t0[3 * j + k] = x[k] / l;
    }
    for (int s = 0; s < NS; ++s) {
        double ang = 1.5 * (uniform(&seed) - 0.5), sum = 0.0, w[8];
        area[s] = (float)(0.1 + uniform(&seed));
        nrm[3 * s] = 0, nrm[3 * s + 1] = 0, nrm[3 * s + 2] = 1;
        ref[3 * s] = (float)cos(ang), ref[3 * s + 1] = (float)sin(ang), ref[3 * s + 2] = 0;
        int base = (int)(uniform(&seed) * (NV - 8));
        for (int k = 0; k < 8; ++k)
            sum += (w[k] = uniform(&seed));
        for (int k = 0; k < 8; ++k) {
            var[8 * s + k] = base + k;
            a[8 * s + k] = (float)(w[k] / sum);
        }
    }
    vb_seam_fit_problem pb = {NS, NV, area, nrm, ref, fix, var, a, t0};
    memcpy(t, t0, 3 * NV * sizeof(double));
    double before = objective(&pb, t);
    vb__seam_fit_solve(&pb, 12, 1, t, acc);
    assert_true(objective(&pb, t) < 0.9 * before);
    for (int j = 0; j < NV; ++j) {
        const double* tj = &t[3 * j];
        assert_true(fabs(tj[0] * tj[0] + tj[1] * tj[1] + tj[2] * tj[2] - 1.0) < 1e-12);
    }
    /* the same bits on 2, 3 and 7 threads (each variable's sums in the samples' order) */
    double* tp = (double*)test_malloc(3 * NV * sizeof(double));
    for (int threads = 2; threads <= 7; threads += threads == 3 ? 4 : 1) {
        memcpy(tp, t0, 3 * NV * sizeof(double));
        vb__seam_fit_solve(&pb, 12, threads, tp, acc);
        assert_memory_equal(tp, t, 3 * NV * sizeof(double));
    }
    test_free(tp);
    test_free(area), test_free(nrm), test_free(ref), test_free(fix), test_free(a), test_free(var);
    test_free(t0), test_free(t), test_free(acc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(single_var_closed_form),
        cmocka_unit_test(fixed_part),
        cmocka_unit_test(bevel_two_faces),
        cmocka_unit_test(coupled),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
