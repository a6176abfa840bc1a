/* This file is part of volbake; see vb.h for version/license details */
/* Hostile-input audit, session 12: the shapes the newest core code meets least.  The bake's
 * vector kernels (src/core/tangent.c, tangent_rows.inc: SIMD, AVX2, AVX-512) on 1-texel grids,
 * one brick, rows that end mid-vector (1 to 17 texels), bricks at the index limits, and uv
 * values that are huge, denormal, Inf or NaN: every kernel gives the scalar reference's bytes,
 * and the tangents have no NaN or Inf (SPEC §4).  The active set's marks and dilation at the
 * ends of the int32 index space (src/core/active_set.c). */
#include "unit.h"
#include "core/vb_internal.h"

#include <limits.h>

static vb_volume* empty_volume(void)
{
    vb_affine xf;
    memset(&xf, 0, sizeof(xf));
    vb_volume* vol = NULL;
    const double m[12] = {0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.01, 0, 0, 0};
    memcpy(&xf, m, sizeof(m));
    assert_int_equal(vb_volume_create(&xf, &vol, NULL), VB_OK);
    return vol;
}

/* every kernel against the scalar one, and finite tangents, for each option set */
static void check_kernels(vb_volume* vol)
{
    vb_volume_sort_bricks(vol);
    vb_volume_activate_all(vol);
    const size_t size = vb_tangents_size(vol);
    float* ref = (float*)malloc((size + 1) * sizeof(float));
    float* got = (float*)malloc((size + 1) * sizeof(float));
    assert_non_null(ref);
    assert_non_null(got);
    for (int v = 0; v < 8; ++v) {
        vb_bake_options o = {0};
        o.threads = 1 + (v & 1);
        o.tangent = v & 2 ? VB_TANGENT_GRADU : VB_TANGENT_DPDU;
        o.fill = v & 4 ? VB_FILL_NONE : VB_FILL_NEIGHBORS;
        vb_bake_stats sr, sk;
        assert_int_equal(vb__tangents_bake_kernel(vol, &o, ref, &sr, VB__KERNEL_SCALAR, NULL), VB_OK);
        for (size_t i = 0; i < size; ++i)
            assert_true(isfinite(ref[i]));
        for (int k = VB__KERNEL_SIMD; k <= VB__KERNEL_BEST; ++k) {
            if (!vb__kernel_available(k))
                continue;
            memset(got, 0xa5, size * sizeof(float));
            assert_int_equal(vb__tangents_bake_kernel(vol, &o, got, &sk, k, NULL), VB_OK);
            assert_memory_equal(&sk, &sr, sizeof(sr));
            assert_memory_equal(got, ref, size * sizeof(float));
        }
    }
    free(ref);
    free(got);
    vb_volume_free(vol);
}

/* a row of n texels along x at (x0, y, z), u = a + x * s, v = b + y * s */
static void put_row(vb_volume* vol, int32_t x0, int32_t y, int32_t z, int n, float a, float b, float s)
{
    for (int i = 0; i < n; ++i)
        assert_true(vb_volume_set(vol, x0 + i, y, z, a + (float)i * s, b + (float)y * s, 1));
}

static void one_texel(void** state)
{
    (void)state;
    const int32_t at[][3] = {{0, 0, 0}, {7, 7, 7}, {-1, -1, -1}, {3, 0, 5}};
    for (size_t c = 0; c < sizeof(at) / sizeof(at[0]); ++c) {
        vb_volume* vol = empty_volume();
        assert_true(vb_volume_set(vol, at[c][0], at[c][1], at[c][2], 0.25f, 0.75f, 1));
        check_kernels(vol);
    }
}

static void rows_mid_vector(void** state)
{
    (void)state;
    for (int n = 1; n <= 17; ++n)
        for (int x0 = 0; x0 < 8; x0 += 3) {
            vb_volume* vol = empty_volume();
            put_row(vol, x0, 0, 0, n, 0.1f, 0.2f, 0.01f);
            put_row(vol, x0, 1, 0, n > 1 ? n - 1 : 1, 0.1f, 0.2f, 0.01f); /* the row pair of AVX-512 */
            put_row(vol, x0, 2, 1, n, 0.1f, 0.2f, 0.01f);
            check_kernels(vol);
        }
}

/* one whole brick (the one-zone rows), one with two zones, at the ends of the index space */
static void bricks_at_limits(void** state)
{
    (void)state;
    const int32_t o[][3] = {{0, 0, 0},
                            {INT32_MAX - 7, INT32_MAX - 7, INT32_MAX - 7},
                            {INT32_MIN, INT32_MIN, INT32_MIN},
                            {INT32_MIN, 0, INT32_MAX - 7}};
    for (size_t c = 0; c < sizeof(o) / sizeof(o[0]); ++c)
        for (int zones = 1; zones <= 2; ++zones) {
            vb_volume* vol = empty_volume();
            for (int k = 0; k < 8; ++k)
                for (int j = 0; j < 8; ++j)
                    for (int i = 0; i < 8; ++i)
                        assert_true(vb_volume_set(vol, o[c][0] + i, o[c][1] + j, o[c][2] + k, 0.1f * (float)i,
                                                  0.05f * (float)j + 0.01f * (float)k, zones == 2 && i > 4 ? 2 : 1));
            check_kernels(vol);
        }
}

/* huge, tiny and non-finite uv values in a brick, mixed with ordinary ones */
static void hostile_uv_values(void** state)
{
    (void)state;
    const float odd[] = {3.0e38f, -3.0e38f, 1.0e30f, 1.0e-40f, -0.0f, 16777216.0f, INFINITY, -INFINITY, NAN};
    const int count = (int)(sizeof(odd) / sizeof(odd[0]));
    for (int c = 0; c < count; ++c)
        for (int pattern = 0; pattern < 3; ++pattern) {
            vb_volume* vol = empty_volume();
            for (int k = 0; k < 8; ++k)
                for (int j = 0; j < 8; ++j)
                    for (int i = 0; i < 11; ++i) {
                        float u = 0.1f * (float)i, v = 0.05f * (float)j + 0.01f * (float)k;
                        const int s = i + 11 * (j + 8 * k);
                        if (pattern == 0 || (pattern == 1 && s % 7 == 0) || (pattern == 2 && i == 3 && j == 4))
                            u = odd[c];
                        if (pattern == 0 && (s & 1))
                            v = odd[c];
                        assert_true(vb_volume_set(vol, i, j, k, u, v, 1));
                    }
            check_kernels(vol);
        }
}

/* The active set's marks and dilation where the index space ends (src/core/active_set.c:
 * the corners of a voxel at the last brick fall in a brick past INT32_MAX, a dilation step
 * past INT32_MIN): the same texels as the same grid and mesh 2^20 texels inside, where the
 * bricks past the grid's box are absent too.  n texels a side from the corner. */
static vb_volume* corner_grid(int64_t base, int dir, int n, int64_t shift)
{
    const vb_affine xf = {{1, 0, 0, 0, 1, 0, 0, 0, 1},
                          {-(double)(base + shift), -(double)(base + shift), -(double)(base + shift)}};
    vb_volume* vol = NULL;
    assert_int_equal(vb_volume_create(&xf, &vol, NULL), VB_OK);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                assert_true(vb_volume_set(vol, (int32_t)(base + shift + dir * i), (int32_t)(base + shift + dir * j),
                                          (int32_t)(base + shift + dir * k), 0.1f * (float)i, 0.1f * (float)j, 1));
    vb_volume_sort_bricks(vol);
    return vol;
}

static void active_set_at_index_ends(void** state)
{
    (void)state;
    /* world = index - base: the corner texel at world 0, the grid towards +dir */
    const struct {
        int64_t base;
        int dir;
    } ends[] = {{INT32_MAX, -1}, {INT32_MIN, 1}};
    const int n = 12;
    for (size_t e = 0; e < 2; ++e)
        for (int pad = 0; pad <= 3; pad += 3)
            for (int tri = 0; tri < 2; ++tri) {
                /* a triangle through the corner voxels (tri 0), or one a texel outside the
                 * grid, past the index limit, whose dilation alone reaches it (tri 1) */
                const float d = (float)ends[e].dir, off = tri ? -0.5f * d : 2.5f * d;
                const float pos[3][3] = {{-8 * d, -8 * d, off}, {40 * d, -8 * d, off}, {-8 * d, 40 * d, off}};
                const uint32_t idx[3] = {0, 1, 2};
                vb_mesh* m = unit_mesh(pos, 3, idx, 1);
                vb_active_options opt = {0};
                opt.pad = pad;
                vb_active_stats st[2];
                vb_volume* vol[2];
                for (int s = 0; s < 2; ++s) {
                    vol[s] = corner_grid(ends[e].base, ends[e].dir, n, s ? ends[e].dir * (INT64_C(1) << 30) : 0);
                    assert_int_equal(vb_active_set_compute(vol[s], m, &opt, &st[s], NULL), VB_OK);
                }
                assert_int_equal(st[0].active, st[1].active);
                assert_int_equal(st[0].voxels, st[1].voxels);
                assert_int_equal(st[0].triangles_outside, st[1].triangles_outside);
                const int64_t shift = ends[e].dir * (INT64_C(1) << 30);
                for (int k = 0; k < n; ++k)
                    for (int j = 0; j < n; ++j)
                        for (int i = 0; i < n; ++i) {
                            int64_t p[3] = {ends[e].base + ends[e].dir * i, ends[e].base + ends[e].dir * j,
                                            ends[e].base + ends[e].dir * k};
                            int a[2];
                            for (int s = 0; s < 2; ++s) {
                                const int64_t q[3] = {p[0] + s * shift, p[1] + s * shift, p[2] + s * shift};
                                const vb_brick* b = NULL;
                                for (size_t bi = 0; bi < vb_volume_brick_count(vol[s]) && !b; ++bi) {
                                    const vb_brick* c = vb_volume_brick_const(vol[s], bi);
                                    if (c->origin[0] == (q[0] & ~7) && c->origin[1] == (q[1] & ~7) &&
                                        c->origin[2] == (q[2] & ~7))
                                        b = c;
                                }
                                assert_non_null(b);
                                const int slot = (int)(q[0] & 7) + 8 * ((int)(q[1] & 7) + 8 * (int)(q[2] & 7));
                                a[s] = (int)((b->active[slot >> 6] >> (slot & 63)) & 1);
                            }
                            assert_int_equal(a[0], a[1]);
                        }
                if (tri == 0 || pad)
                    assert_true(st[0].active > 0);
                vb_volume_free(vol[0]);
                vb_volume_free(vol[1]);
                vb_mesh_free(m);
            }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(one_texel),
        cmocka_unit_test(rows_mid_vector),
        cmocka_unit_test(bricks_at_limits),
        cmocka_unit_test(hostile_uv_values),
        cmocka_unit_test(active_set_at_index_ends),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
