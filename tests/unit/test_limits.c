/* This file is part of volbake; see vb.h for version/license details */
/* Resource bounds in the core (issue 10): index arithmetic at the int32 limits (no
 * signed overflow: run under UBSan with `make config=asan`), and active-set work that
 * follows what overlaps the grid, whatever the size of a triangle. */
#include "unit.h"

/* uv from the texel's offset to base, so the values stay small near the limits */
static void fill_corner(vb_volume* vol, int64_t base, int dir, int n)
{
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                int64_t p[3] = {base + dir * i, base + dir * j, base + dir * k};
                /* an isolated zone every few texels: degenerate texels, filled from rings */
                int32_t z = (i + 2 * j + 3 * k) % 7 == 0 ? 2 : 1;
                assert_true(vb_volume_set(vol, (int32_t)p[0], (int32_t)p[1], (int32_t)p[2], 0.1f * i + 0.02f * j,
                                          0.1f * j + 0.03f * k, z));
            }
}

static void bake_at_int32_limits(void** state)
{
    (void)state;
    const vb_affine id = {{1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}};
    vb_volume* vol = NULL;
    assert_int_equal(vb_volume_create(&id, &vol, NULL), VB_OK);
    fill_corner(vol, INT32_MAX, -1, 12);
    fill_corner(vol, INT32_MIN, 1, 12);
    vb_volume_sort_bricks(vol);
    vb_volume_activate_all(vol);
    size_t n = vb_tangents_size(vol);
    float* out = (float*)malloc(n * sizeof(float));
    vb_bake_options opt = {0};
    vb_bake_stats st;
    assert_int_equal(vb_tangents_bake(vol, &opt, out, &st, NULL), VB_OK);
    for (size_t i = 0; i < n; ++i)
        assert_true(isfinite(out[i]));
    free(out);
    vb_volume_free(vol);
}

/* The grid's index box touches INT32_MAX (a translation maps world 0 near it): the
 * active set and its dilation stay in range. */
static void active_set_at_int32_limits(void** state)
{
    (void)state;
    const vb_affine xf = {{1, 0, 0, 0, 1, 0, 0, 0, 1}, {-2147483640.0, -2147483640.0, -2147483640.0}};
    vb_volume* vol = NULL;
    assert_int_equal(vb_volume_create(&xf, &vol, NULL), VB_OK);
    fill_corner(vol, INT32_MAX, -1, 12);
    vb_volume_sort_bricks(vol);
    const float pos[3][3] = {{-8, -8, 4.5f}, {40, -8, 4.5f}, {-8, 40, 4.5f}};
    const uint32_t idx[3] = {0, 1, 2};
    vb_mesh* m = unit_mesh(pos, 3, idx, 1);
    vb_active_options opt = {0};
    opt.pad = 3;
    vb_active_stats st;
    assert_int_equal(vb_active_set_compute(vol, m, &opt, &st, NULL), VB_OK);
    assert_true(st.active > 0);
    assert_int_equal(st.triangles_outside, 0);
    vb_mesh_free(m);
    vb_volume_free(vol);
}

/* A huge triangle off the grid (its box spans 2^31 texels in two axes) changes nothing:
 * the active set, its stats and the normals are those without it.  One near FLT_MAX
 * whose box holds the grid ends fast with finite normals (its plane x + y + 2z = 20 misses
 * the grid, but at 3e38 doubles cannot place it to a texel, so it may touch some). */
static void huge_triangles_cost_nothing(void** state)
{
    (void)state;
    const vb_affine xf = {{0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1}, {0, 0, 0}};
    const float pos[9][3] = {{0.1f, 0.1f, 0.85f},    {1.5f, 0.2f, 0.8f},     {0.2f, 1.5f, 0.9f},
                             {-1e30f, 5.0f, -1e30f}, {1e30f, 5.0f, -1e30f},  {0.0f, 5.0f, 1e30f},
                             {3e38f, -3e38f, 10.0f}, {-3e38f, 3e38f, 10.0f}, {3e38f, 3e38f, -3e38f}};
    const uint32_t idx[9] = {0, 1, 2, 3, 4, 5, 6, 7, 8};
    vb_active_stats st[3];
    float normal[3][3] = {{0}};
    for (int run = 0; run < 3; ++run) {
        vb_volume* vol = NULL;
        assert_int_equal(vb_volume_create(&xf, &vol, NULL), VB_OK);
        for (int k = 0; k < 16; ++k)
            for (int j = 0; j < 16; ++j)
                for (int i = 0; i < 16; ++i)
                    assert_true(vb_volume_set(vol, i, j, k, 0.1f * i, 0.1f * j, 1));
        vb_volume_sort_bricks(vol);
        vb_mesh* m = unit_mesh(pos, 9, idx, (size_t)run + 1);
        vb_active_options opt = {0};
        opt.pad = 1;
        assert_int_equal(vb_active_set_compute(vol, m, &opt, &st[run], NULL), VB_OK);
        const vb_brick* b = vb_volume_brick_find(vol, 8, 8, 8);
        assert_non_null(b);
        assert_non_null(vb_brick_normal(b, 0));
        memcpy(normal[run], vb_brick_normal(b, 0), sizeof(normal[run]));
        for (size_t bi = 0; bi < vb_volume_brick_count(vol); ++bi)
            for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
                const float* n = vb_brick_normal(vb_volume_brick_const(vol, bi), s);
                for (int c = 0; n && c < 3; ++c)
                    assert_true(isfinite(n[c]));
            }
        vb_mesh_free(m);
        vb_volume_free(vol);
    }
    assert_true(st[0].active > 0);
    assert_int_equal(st[0].active, st[1].active);
    assert_int_equal(st[0].voxels, st[1].voxels);
    assert_int_equal(st[1].triangles_outside, st[0].triangles_outside + 1);
    assert_memory_equal(normal[0], normal[1], sizeof(normal[0]));
    assert_true(st[2].active >= st[0].active);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bake_at_int32_limits),
        cmocka_unit_test(active_set_at_int32_limits),
        cmocka_unit_test(huge_triangles_cost_nothing),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
