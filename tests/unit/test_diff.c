/* This file is part of volbake; see vb.h for version/license details */
/* The diff comparison in memory (vb_diff_textures): matching by index across boxes and
 * packings, exact nearest-rank percentiles, the verdict rules, non-finite input, and
 * the texel statistics of info. */
#include "unit.h"

/* A dense texture of the given packing, all empty. */
static vb_texture* make_texture(vb_format f, int nx, int ny, int nz, int ix, int iy, int iz)
{
    vb_texture* t = (vb_texture*)vb_calloc(1, sizeof(vb_texture));
    assert_non_null(t);
    t->format = f;
    t->dims[0] = (uint32_t)nx, t->dims[1] = (uint32_t)ny, t->dims[2] = (uint32_t)nz;
    t->index_min[0] = ix, t->index_min[1] = iy, t->index_min[2] = iz;
    t->index_to_world.a[0] = t->index_to_world.a[4] = t->index_to_world.a[8] = 1.0;
    assert_true(vb_world_to_texture(&t->index_to_world, t->index_min, t->dims, t->world_to_texture));
    uint32_t bytes = vb_format_get(f)->bytes;
    t->data_bytes = (size_t)nx * ny * nz * bytes;
    t->data = (uint8_t*)vb_malloc(t->data_bytes);
    assert_non_null(t->data);
    const float empty[4] = {0, 0, 0, 0};
    for (size_t i = 0; i < (size_t)nx * ny * nz; ++i)
        vb_pack_texel(f, empty, t->data + i * bytes);
    return t;
}

/* Sets the texel at grid index (i,j,k), packing t. */
static void set_texel(vb_texture* tex, int i, int j, int k, const float t[4])
{
    int x = i - tex->index_min[0], y = j - tex->index_min[1], z = k - tex->index_min[2];
    assert_true(x >= 0 && y >= 0 && z >= 0 && x < (int)tex->dims[0] && y < (int)tex->dims[1] && z < (int)tex->dims[2]);
    size_t s = ((size_t)z * tex->dims[1] + (size_t)y) * tex->dims[0] + (size_t)x;
    vb_pack_texel(tex->format, t, tex->data + s * vb_format_get(tex->format)->bytes);
}

static void unit_at_angle(double deg, float w, float out[4])
{
    double r = deg * (3.14159265358979323846 / 180.0);
    out[0] = (float)cos(r), out[1] = (float)sin(r), out[2] = 0.0f, out[3] = w;
}

static vb_diff_report run(const vb_texture* a, const vb_texture* b, const vb_diff_job* job)
{
    vb_diff_report rep;
    vb_error err = {VB_OK, {0}};
    assert_int_equal(vb_diff_textures(a, "volbake.tangent=dpdu\n", b, NULL, job, &rep, &err), VB_OK);
    return rep;
}

static void identical_across_boxes(void** state)
{
    (void)state;
    /* a's box contains b's; the same three texels in both */
    vb_texture* a = make_texture(VB_FORMAT_RGBA32F, 6, 5, 4, -3, -2, -1);
    vb_texture* b = make_texture(VB_FORMAT_RGBA32F, 2, 2, 2, 0, 0, 0);
    float t[4];
    unit_at_angle(30, 1, t);
    set_texel(a, 0, 0, 0, t), set_texel(b, 0, 0, 0, t);
    set_texel(a, 1, 1, 1, t), set_texel(b, 1, 1, 1, t);
    unit_at_angle(-70, -1, t);
    set_texel(a, 1, 0, 1, t), set_texel(b, 1, 0, 1, t);
    vb_diff_job job;
    memset(&job, 0, sizeof(job));
    vb_diff_report r = run(a, b, &job);
    assert_int_equal(r.compared, 3);
    assert_int_equal(r.identical, 3);
    assert_int_equal(r.only_a + r.only_b + r.handedness_mismatch, 0);
    assert_true(r.identical_all && r.pass && r.boxes_differ && r.dims_differ && !r.transforms_differ);
    assert_int_equal(r.common_dims[0], 2);
    assert_int_equal(r.common_min[0], 0);
    assert_true(r.angle_max == 0.0 && r.angle_mean == 0.0);
    assert_string_equal(r.a.tangent, "dpdu");
    assert_string_equal(r.b.tangent, "");
    assert_int_equal(r.worst_count, 0);
    vb_texture_free(a);
    vb_texture_free(b);
}

static void percentiles_nearest_rank(void** state)
{
    (void)state;
    /* 100 texels at angles 1..100 degrees from b's: p50 = 50, p95 = 95, p99 = 99 */
    vb_texture* a = make_texture(VB_FORMAT_RGBA32F, 100, 1, 1, 0, 0, 0);
    vb_texture* b = make_texture(VB_FORMAT_RGBA32F, 100, 1, 1, 0, 0, 0);
    for (int i = 0; i < 100; ++i) {
        float ta[4], tb[4];
        unit_at_angle(i + 1, 1, ta);
        unit_at_angle(0, 1, tb);
        set_texel(a, 99 - i, 0, 0, ta); /* reversed: the order must not matter */
        set_texel(b, 99 - i, 0, 0, tb);
    }
    vb_diff_job job;
    memset(&job, 0, sizeof(job));
    job.has_max_angle = 1;
    job.max_angle_deg = 100.0001;
    vb_diff_report r = run(a, b, &job);
    assert_int_equal(r.compared, 100);
    assert_near(r.angle_p50, 50, 1e-4);
    assert_near(r.angle_p95, 95, 1e-4);
    assert_near(r.angle_p99, 99, 1e-4);
    assert_near(r.angle_max, 100, 1e-4);
    assert_near(r.angle_mean, 50.5, 1e-4);
    assert_true(r.pass && !r.identical_all);
    /* the worst list: largest first, at most VB_DIFF_WORST */
    assert_int_equal(r.worst_count, VB_DIFF_WORST);
    assert_near(r.worst[0].angle_deg, 100, 1e-4);
    assert_int_equal(r.worst[0].index[0], 0);
    assert_near(r.worst[VB_DIFF_WORST - 1].angle_deg, 100 - (VB_DIFF_WORST - 1), 1e-4);
    job.max_angle_deg = 99.9;
    r = run(a, b, &job);
    assert_false(r.pass);
    job.has_max_angle = 0, job.has_mean_angle = 1, job.mean_angle_deg = 50.4;
    r = run(a, b, &job);
    assert_false(r.pass);
    job.mean_angle_deg = 50.6;
    r = run(a, b, &job);
    assert_true(r.pass);
    vb_texture_free(a);
    vb_texture_free(b);
}

static void missing_and_handedness(void** state)
{
    (void)state;
    vb_texture* a = make_texture(VB_FORMAT_RGBA8, 4, 4, 4, 0, 0, 0);
    vb_texture* b = make_texture(VB_FORMAT_RGB10A2, 4, 4, 4, 2, 0, 0); /* overlaps a on x = 2, 3 */
    float t[4], tn[4];
    unit_at_angle(10, 1, t);
    unit_at_angle(10, -1, tn);
    set_texel(a, 0, 0, 0, t); /* only in a (outside b's box) */
    set_texel(a, 2, 1, 1, t); /* only in a (inside b's box) */
    set_texel(b, 5, 3, 3, t); /* only in b (outside a's box) */
    set_texel(a, 3, 2, 2, t); /* in both, w flipped */
    set_texel(b, 3, 2, 2, tn);
    vb_diff_job job;
    memset(&job, 0, sizeof(job));
    job.has_max_angle = 1;
    job.max_angle_deg = 1.0;
    vb_diff_report r = run(a, b, &job);
    assert_int_equal(r.only_a, 2);
    assert_int_equal(r.only_b, 1);
    assert_int_equal(r.compared, 1);
    assert_int_equal(r.handedness_mismatch, 1);
    assert_int_equal(r.a.present, 3);
    assert_int_equal(r.b.present, 2);
    assert_false(r.pass);
    /* allow_missing forgives coverage, never a flipped w */
    job.allow_missing = 1;
    r = run(a, b, &job);
    assert_false(r.pass);
    assert_null(strstr(r.failures, "only in"));
    assert_non_null(strstr(r.failures, "handedness"));
    set_texel(b, 3, 2, 2, t);
    r = run(a, b, &job);
    assert_true(r.pass); /* rgba8 vs rgb10a2 of one direction: well within 1 degree */
    assert_true(r.angle_max > 0.0 && r.angle_max < 0.5);
    vb_texture_free(a);
    vb_texture_free(b);
}

static void nonfinite_input(void** state)
{
    (void)state;
    vb_texture* a = make_texture(VB_FORMAT_RGBA32F, 2, 1, 1, 0, 0, 0);
    vb_texture* b = make_texture(VB_FORMAT_RGBA32F, 2, 1, 1, 0, 0, 0);
    float t[4], bad[4] = {NAN, 0.0f, 0.0f, 1.0f};
    unit_at_angle(0, 1, t);
    set_texel(a, 0, 0, 0, t), set_texel(b, 0, 0, 0, t);
    /* vb_pack_texel would not write a NaN: poke the bits of a hostile file */
    memcpy(b->data + 16, bad, sizeof(bad));
    set_texel(a, 1, 0, 0, t);
    vb_diff_job job;
    memset(&job, 0, sizeof(job));
    job.has_max_angle = 1;
    job.max_angle_deg = 180;
    vb_diff_report r = run(a, b, &job);
    assert_int_equal(r.compared, 2);
    assert_int_equal(r.nonfinite, 1);
    assert_true(isfinite(r.angle_mean) && r.angle_max == 180.0);
    assert_false(r.pass);
    vb_texture_stats s;
    vb_texture_compute_stats(b, &s);
    assert_int_equal(s.present, 2);
    assert_int_equal(s.nonfinite, 1);
    assert_int_equal(s.positive, 2);
    vb_texture_free(a);
    vb_texture_free(b);
}

static void texture_stats(void** state)
{
    (void)state;
    vb_texture* t = make_texture(VB_FORMAT_RGB10A2, 3, 3, 3, 10, 20, 30);
    float p[4], n[4];
    unit_at_angle(45, 1, p);
    unit_at_angle(45, -1, n);
    set_texel(t, 11, 20, 31, p);
    set_texel(t, 12, 22, 30, n);
    vb_texture_stats s;
    vb_texture_compute_stats(t, &s);
    assert_int_equal(s.texels, 27);
    assert_int_equal(s.present, 2); /* rgb10a2's empty texel (512,512,512,0) is not present */
    assert_int_equal(s.positive, 1);
    assert_int_equal(s.negative, 1);
    assert_int_equal(s.zero_vector + s.nonfinite, 0);
    assert_int_equal(s.present_min[0], 11);
    assert_int_equal(s.present_max[1], 22);
    assert_int_equal(s.present_min[2], 30);
    assert_true(s.length_min > 0.5 && s.length_max < 1.5); /* the length is free in quantized packings */
    vb_texture_free(t);
}

static void kv_lookup(void** state)
{
    (void)state;
    char v[8];
    const char* lines = "a=1\nvolbake.tangent=gradu\nvolbake.tangentX=no\nlast=x";
    assert_true(vb_kv_lookup(lines, "volbake.tangent", v, sizeof(v)));
    assert_string_equal(v, "gradu");
    assert_true(vb_kv_lookup(lines, "last", v, sizeof(v)));
    assert_string_equal(v, "x");
    assert_false(vb_kv_lookup(lines, "volbake", v, sizeof(v)));
    assert_false(vb_kv_lookup(NULL, "a", v, sizeof(v)));
    assert_true(vb_kv_lookup("long=0123456789\n", "long", v, sizeof(v)));
    assert_string_equal(v, "0123456"); /* truncated to the buffer */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(identical_across_boxes), cmocka_unit_test(percentiles_nearest_rank),
        cmocka_unit_test(missing_and_handedness), cmocka_unit_test(nonfinite_input),
        cmocka_unit_test(texture_stats),          cmocka_unit_test(kv_lookup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
