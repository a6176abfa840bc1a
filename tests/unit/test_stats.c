/* This file is part of volbake; see vb.h for version/license details */
/* src/core/stats.c: the percentile rule, the angle and the comparator, exact values. */
#include "unit.h"

#include "core/stats.h"

static void percentile_nearest_rank(void** state)
{
    (void)state;
    double v[10] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
    assert_true(vb__percentile(v, 10, 0.50) == 5.0);  /* rank ceil(5.0) = 5 */
    assert_true(vb__percentile(v, 10, 0.51) == 6.0);  /* rank ceil(5.1) = 6 */
    assert_true(vb__percentile(v, 10, 0.95) == 10.0); /* rank ceil(9.5) = 10 */
    assert_true(vb__percentile(v, 10, 0.99) == 10.0);
    assert_true(vb__percentile(v, 10, 0.10) == 1.0); /* 0.1 * 10 == 1.0 in double: rank 1 */
    assert_true(vb__percentile(v, 10, 0.11) == 2.0);
    double w[100];
    for (int i = 0; i < 100; ++i)
        w[i] = i;
    assert_true(vb__percentile(w, 100, 0.99) == 98.0); /* rank 99 */
    assert_true(vb__percentile(w, 100, 0.95) == 94.0);
    assert_true(vb__percentile(w, 100, 0.50) == 49.0);
    double u[150];
    for (int i = 0; i < 150; ++i)
        u[i] = i;
    assert_true(vb__percentile(u, 150, 0.99) == 148.0); /* rank ceil(148.5) = 149 */
    double one = 42.0;
    assert_true(vb__percentile(&one, 1, 0.5) == 42.0);
    assert_true(vb__percentile(&one, 1, 0.0) == 42.0);
}

/* the one clamping rule: rank clamped to [1, n]; NaN q -> the least; n == 0 -> NaN */
static void percentile_clamping(void** state)
{
    (void)state;
    double v[4] = {-3, 0.5, 7, 9};
    assert_true(vb__percentile(v, 4, 0.0) == -3.0);
    assert_true(vb__percentile(v, 4, -1.0) == -3.0);
    assert_true(vb__percentile(v, 4, -INFINITY) == -3.0);
    assert_true(vb__percentile(v, 4, 1.0) == 9.0);
    assert_true(vb__percentile(v, 4, 1.5) == 9.0);
    assert_true(vb__percentile(v, 4, INFINITY) == 9.0);
    assert_true(vb__percentile(v, 4, NAN) == -3.0);
    assert_true(isnan(vb__percentile(v, 0, 0.5)));
    assert_true(isnan(vb__percentile(NULL, 0, 0.5)));
}

static void angle_exact(void** state)
{
    (void)state;
    double x[3] = {1, 0, 0}, y[3] = {0, 1, 0}, xy[3] = {1, 1, 0}, nx[3] = {-2, 0, 0}, z0[3] = {0, 0, 0};
    assert_true(vb__angle_deg(x, y) == 90.0);
    assert_true(vb__angle_deg(x, xy) == 45.0);
    assert_true(vb__angle_deg(x, nx) == 180.0);
    assert_true(vb__angle_deg(x, x) == 0.0);
    assert_true(vb__angle_deg(x, z0) == 0.0);
    double big[3] = {3e150, 4e150, 0}, tiny[3] = {3e-150, 4e-150, 0};
    assert_true(vb__angle_deg(big, big) == 0.0);
    /* accurate near 0: 1e-9 rad is 5.7295779513e-8 degrees (acos would give 0) */
    double e[3] = {1, 1e-9, 0};
    assert_near(vb__angle_deg(x, e), 1e-9 * VB_RAD_TO_DEG, 1e-20);
    assert_near(vb__angle_deg(tiny, y), 36.86989764584402, 1e-12);
    assert_true(VB_RAD_TO_DEG == 57.295779513082320876798154814105);
}

static void cmp_double_order(void** state)
{
    (void)state;
    double a = 1.0, b = 2.0, n = NAN;
    assert_int_equal(vb__cmp_double(&a, &b), -1);
    assert_int_equal(vb__cmp_double(&b, &a), 1);
    assert_int_equal(vb__cmp_double(&a, &a), 0);
    assert_int_equal(vb__cmp_double(&a, &n), 0);
    double v[6] = {3, -1, 2.5, 0, -7, 2.5};
    qsort(v, 6, sizeof(double), vb__cmp_double);
    static const double sorted[6] = {-7, -1, 0, 2.5, 2.5, 3};
    for (int i = 0; i < 6; ++i)
        assert_true(v[i] == sorted[i]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(percentile_nearest_rank),
        cmocka_unit_test(percentile_clamping),
        cmocka_unit_test(angle_exact),
        cmocka_unit_test(cmp_double_order),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
