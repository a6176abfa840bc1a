/* This file is part of volbake; see vb.h for version/license details */
/* The active set's voxel test (src/core/active_set.c, issue 13): vb__tri_sat_overlap, set up
 * once a triangle, gives exactly vb_triangle_box_overlap's answer for every voxel, on
 * triangles that touch voxel faces, edges and corners exactly or within rounding of them
 * (lattice vertices, nudged by a few ulps), on thin and axis-aligned ones, and far from the
 * origin. */
#include "unit.h"

#include "core/vb_internal.h"

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint64_t next_u64(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}
static double uniform(void) { return (double)(next_u64() >> 11) * (1.0 / 9007199254740992.0); }

/* a coordinate near [0, 6): on the lattice of halves, nudged by a few ulps, or anywhere */
static double coordinate(double offset)
{
    const uint64_t kind = next_u64() % 4;
    double x = offset + (double)(next_u64() % 13) * 0.5;
    if (kind == 1)
        x = nextafter(x, (next_u64() & 1) ? INFINITY : -INFINITY);
    else if (kind == 2)
        x += (uniform() - 0.5) * 1e-13 * (fabs(offset) + 8.0);
    else if (kind == 3)
        x = offset + 6.0 * uniform();
    return x;
}

static int sweep(double offset, int triangles)
{
    int tested = 0;
    for (int t = 0; t < triangles; ++t) {
        double v[3][3];
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < 3; ++c)
                v[k][c] = coordinate(offset);
        if (next_u64() % 4 == 0) /* axis-aligned: a shared coordinate */
            v[1][next_u64() % 3] = v[0][0], v[2][0] = v[0][0];
        vb_tri_sat sat;
        vb__tri_sat_init(&sat, v[0], v[1], v[2]);
        static const double half[3] = {0.5, 0.5, 0.5};
        for (int z = -1; z < 8; ++z)
            for (int y = -1; y < 8; ++y)
                for (int x = -1; x < 8; ++x) {
                    const double c[3] = {floor(offset) + x + 0.5, floor(offset) + y + 0.5, floor(offset) + z + 0.5};
                    const int exact = vb_triangle_box_overlap(c, half, v[0], v[1], v[2]);
                    const int fast = vb__tri_sat_overlap(&sat, c);
                    if (exact != fast) {
                        print_error(
                            "triangle (%.17g %.17g %.17g) (%.17g %.17g %.17g) (%.17g %.17g %.17g), voxel "
                            "(%g %g %g): exact %d, fast %d\n",
                            v[0][0], v[0][1], v[0][2], v[1][0], v[1][1], v[1][2], v[2][0], v[2][1], v[2][2], c[0], c[1],
                            c[2], exact, fast);
                        return -1;
                    }
                    tested += exact;
                }
    }
    return tested;
}

static void sat_matches_exact_test(void** state)
{
    (void)state;
    /* near the origin, and at 1e5 (rounding at the scale of the coordinates, not the voxel) */
    int near = sweep(0.0, 4000), far = sweep(100000.0, 2000);
    assert_true(near > 1000);
    assert_true(far > 500);
}

/* an unusable set-up (bounds past double's range) falls back to the exact test */
static void sat_huge_coordinates(void** state)
{
    (void)state;
    const double v0[3] = {1e300, 0.5, 0.5}, v1[3] = {-1e300, 0.5, 0.5}, v2[3] = {0.5, 1e300, 0.5};
    vb_tri_sat sat;
    vb__tri_sat_init(&sat, v0, v1, v2);
    static const double half[3] = {0.5, 0.5, 0.5};
    for (int x = -2; x < 3; ++x) {
        const double c[3] = {x + 0.5, 0.5, 0.5};
        assert_int_equal(vb__tri_sat_overlap(&sat, c), vb_triangle_box_overlap(c, half, v0, v1, v2));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sat_matches_exact_test),
        cmocka_unit_test(sat_huge_coordinates),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
