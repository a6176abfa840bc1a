/* This file is part of volbake; see vb.h for version/license details */
/* The numerical stress suite (issue 5).  Each case asserts a defined output (no NaN/Inf,
 * counts) and, where the math gives one, the exact tangent: for a linear uv field the
 * central and second-order one-sided differences are exact, whatever the transform.
 * `make stress` runs it at full size (VB_STRESS_FULL=1: a million-triangle mesh, larger
 * grids); `make test` at the quick size.  Every case prints one line of the stress table. */
#define _POSIX_C_SOURCE 200809L /* pthread_barrier_t, fork, waitpid */
#include "unit.h"
#include "core/vb_internal.h" /* vb__heap_give_back */

#include <pthread.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define RAD2DEG (180.0 / 3.14159265358979323846)

static int full_size(void)
{
    const char* e = getenv("VB_STRESS_FULL");
    return e && *e == '1';
}

static void table(const char* which, const char* outcome) { print_message("| %s | %s |\n", which, outcome); }

/* the bytes of a brick's normals: 3 floats an active texel (vb_brick_normal) */
static size_t normal_bytes(const vb_brick* b)
{
    size_t n = 0;
    for (int w = 0; w < VB_BRICK_TEXELS / 64; ++w)
        n += (size_t)__builtin_popcountll(b->active[w]);
    return 3 * n * sizeof(float);
}

typedef struct linear_field {
    double a[3], b[3]; /* world gradients of u and v */
    double cu, cv;     /* values at the world origin (offsets) */
} linear_field;

typedef int32_t (*zone_fn)(int i, int j, int k);
static int32_t one_zone(int i, int j, int k)
{
    (void)i, (void)j, (void)k;
    return 1;
}

/* n^3 texels from index (-n/2) up, the field sampled at texel centres (world = A i + b). */
static vb_volume* make_linear(const vb_affine* xf, const linear_field* f, int n, zone_fn zone)
{
    vb_volume* vol;
    assert_int_equal(vb_volume_create(xf, &vol, NULL), VB_OK);
    for (int k = -n / 2; k < n - n / 2; ++k)
        for (int j = -n / 2; j < n - n / 2; ++j)
            for (int i = -n / 2; i < n - n / 2; ++i) {
                int32_t z = zone(i, j, k);
                if (!z)
                    continue;
                double idx[3] = {i, j, k}, w[3];
                vb_affine_apply(xf, idx, w);
                double u = f->cu, v = f->cv;
                for (int c = 0; c < 3; ++c)
                    u += f->a[c] * w[c], v += f->b[c] * w[c];
                assert_true(vb_volume_set(vol, i, j, k, (float)u, (float)v, z));
            }
    return vol;
}

/* normalized dP/du of a linear map (SPEC §4 dpdu) */
static void exact_dpdu(const linear_field* f, double t[3])
{
    double aa = 0, bb = 0, ab = 0;
    for (int c = 0; c < 3; ++c)
        aa += f->a[c] * f->a[c], bb += f->b[c] * f->b[c], ab += f->a[c] * f->b[c];
    double l = 0;
    for (int c = 0; c < 3; ++c) {
        t[c] = bb * f->a[c] - ab * f->b[c];
        l += t[c] * t[c];
    }
    for (int c = 0; c < 3; ++c)
        t[c] /= sqrt(l);
}

typedef struct bake_result {
    float* t; /* 4 floats a slot */
    vb_bake_stats stats;
    double max_deg; /* over baked texels with a tangent, against exact (when given) */
    uint64_t with_tangent, zero, nonfinite;
} bake_result;

static void bake_all(vb_volume* vol, const vb_bake_options* opt, const double exact[3], bake_result* r)
{
    memset(r, 0, sizeof(*r));
    r->t = malloc(vb_tangents_size(vol) * sizeof(float) + 16);
    vb_bake_options o = opt ? *opt : (vb_bake_options){0};
    assert_int_equal(vb_tangents_bake(vol, &o, r->t, &r->stats, NULL), VB_OK);
    for (size_t b = 0; b < vb_volume_brick_count(vol); ++b) {
        const vb_brick* br = vb_volume_brick_const(vol, b);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            const float* t = unit_tangent(vol, r->t, b, s);
            for (int c = 0; c < 4; ++c)
                r->nonfinite += !isfinite(t[c]);
            if (!br->zone[s] || !((br->active[s >> 6] >> (s & 63)) & 1))
                continue;
            if (t[0] == 0 && t[1] == 0 && t[2] == 0 && t[3] == 0) {
                r->zero++;
                continue;
            }
            r->with_tangent++;
            if (exact) {
                double d[3] = {t[0], t[1], t[2]};
                r->max_deg = fmax(r->max_deg, unit_angle_deg(d, exact));
            }
        }
    }
}

static vb_affine scaled(double h)
{
    vb_affine xf = {{h, 0, 0, 0, h, 0, 0, 0, h}, {0.37 * h, -0.21 * h, 0.11 * h}};
    return xf;
}

/* a field with the same per-texel steps at any voxel size h */
static linear_field field_for(double h)
{
    linear_field f = {{0.011 / h, 0.004 / h, -0.003 / h}, {-0.002 / h, 0.009 / h, 0.005 / h}, 0.3, 0.6};
    return f;
}

static void stress_voxel_sizes_and_transforms(void** state)
{
    (void)state;
    const int n = full_size() ? 48 : 16;
    const double sizes[] = {1e-6, 1e-3, 1.0, 1e3, 1e6};
    char line[256];
    for (size_t i = 0; i < sizeof(sizes) / sizeof(sizes[0]); ++i) {
        vb_affine xf = scaled(sizes[i]);
        linear_field f = field_for(sizes[i]);
        vb_volume* vol = make_linear(&xf, &f, n, one_zone);
        vb_volume_activate_all(vol);
        double t[3];
        exact_dpdu(&f, t);
        bake_result r;
        bake_all(vol, NULL, t, &r);
        assert_int_equal(r.nonfinite, 0);
        assert_int_equal(r.with_tangent, (uint64_t)n * n * n);
        assert_true(r.max_deg < 2e-3); /* float32 input rounding only */
        snprintf(line, sizeof(line), "exact, max %.2g deg over %llu texels", r.max_deg,
                 (unsigned long long)r.with_tangent);
        char which[64];
        snprintf(which, sizeof(which), "voxel size %g", sizes[i]);
        table(which, line);
        free(r.t);
        vb_volume_free(vol);
    }
    /* anisotropy 1:1000, rotation + shear: the A^-T of SPEC §4 */
    const vb_affine shapes[2] = {
        {{1e-3, 0, 0, 0, 1e-3, 0, 0, 0, 1.0}, {0, 0, 0}},
        {{0.8, 0.3, -0.2, -0.25, 0.9, 0.4, 0.1, -0.35, 1.1}, {0.5, -0.25, 2.0}},
    };
    const char* names[2] = {"anisotropy 1:1000", "rotated + sheared"};
    for (int i = 0; i < 2; ++i) {
        /* per-texel steps of 0.02 to 0.04 along every axis of either grid */
        linear_field f = {{40.0, 25.0, 0.03}, {-10.0, 35.0, 0.02}, 0.25, 0.5};
        if (i == 1)
            f = (linear_field){{0.02, -0.01, 0.015}, {0.005, 0.03, -0.01}, 0.25, 0.5};
        vb_volume* vol = make_linear(&shapes[i], &f, n, one_zone);
        vb_volume_activate_all(vol);
        double t[3];
        exact_dpdu(&f, t);
        bake_result r;
        bake_all(vol, NULL, t, &r);
        snprintf(line, sizeof(line), "exact, max %.2g deg", r.max_deg);
        table(names[i], line);
        assert_int_equal(r.nonfinite, 0);
        assert_true(r.max_deg < 2e-3);
        free(r.t);
        vb_volume_free(vol);
    }
}

/* A constant uv offset costs float32 bits: the bake matches the offset-free grid within
 * what the remaining bits allow (error ~ 2^-bits rad), and the precision is reported. */
static void stress_uv_offsets(void** state)
{
    (void)state;
    const int n = full_size() ? 40 : 16;
    vb_affine xf = scaled(1.0);
    linear_field f = {{0.011, 0.004, -0.003}, {-0.002, 0.009, 0.005}, 0.0, 0.0};
    double t[3];
    exact_dpdu(&f, t);
    const double offsets[] = {0.0, 1e2, 1e4, 1e6};
    char line[256], which[64];
    for (size_t i = 0; i < sizeof(offsets) / sizeof(offsets[0]); ++i) {
        f.cu = f.cv = offsets[i];
        vb_volume* vol = make_linear(&xf, &f, n, one_zone);
        vb_uv_precision p;
        assert_true(vb_volume_uv_precision(vol, &p));
        vb_volume_activate_all(vol);
        bake_result r;
        bake_all(vol, NULL, t, &r);
        assert_int_equal(r.nonfinite, 0);
        if (p.bits > 2.0) /* a central difference spans 2 steps; rounding of both ends */
            assert_true(r.max_deg <= 4.0 * pow(2.0, -p.bits) * RAD2DEG + 2e-3);
        if (offsets[i] >= 1e4)
            assert_true(p.bits < VB_UV_MIN_BITS); /* bake warns */
        else
            assert_true(p.bits >= VB_UV_MIN_BITS);
        snprintf(which, sizeof(which), "uv offset %g", offsets[i]);
        snprintf(line, sizeof(line), "%.1f bits of the step%s; max %.3g deg, %llu texels without a tangent", p.bits,
                 p.bits < VB_UV_MIN_BITS ? " (warned)" : "", r.max_deg, (unsigned long long)r.zero);
        table(which, line);
        free(r.t);
        vb_volume_free(vol);
    }
}

static int32_t checker(int i, int j, int k) { return 1 + ((i + j + k) & 1); }
static int32_t slab(int i, int j, int k)
{
    (void)i, (void)j;
    return k == 0 ? 2 : 1;
}
static int32_t isolated(int i, int j, int k) { return i == 0 && j == 0 && k == 0 ? 7 : 1; }
static int32_t halves_max_id(int i, int j, int k)
{
    (void)j, (void)k;
    return i < 0 ? INT32_MAX : 1;
}

static void stress_zone_patterns(void** state)
{
    (void)state;
    const int n = full_size() ? 32 : 12;
    vb_affine xf = scaled(0.1);
    linear_field f = {{0.11, 0.04, 0.0}, {-0.02, 0.09, 0.0}, 0.3, 0.6}; /* no z gradient: the slab is exact */
    double t[3];
    exact_dpdu(&f, t);
    char line[256];

    /* checkerboard: no texel has a same-zone axis neighbour: every one degenerate, written 0 */
    vb_volume* vol = make_linear(&xf, &f, n, checker);
    vb_volume_activate_all(vol);
    bake_result r;
    bake_all(vol, NULL, NULL, &r);
    assert_int_equal(r.nonfinite, 0);
    assert_int_equal(r.with_tangent, 0);
    assert_int_equal(r.stats.unresolved, (uint64_t)n * n * n);
    snprintf(line, sizeof(line), "all %llu texels unresolved, written (0,0,0,0)", (unsigned long long)r.zero);
    table("checkerboard zones", line);
    free(r.t);
    vb_volume_free(vol);

    /* a one-texel-thick zone: its missing z differences filled, exact here */
    vol = make_linear(&xf, &f, n, slab);
    vb_volume_activate_all(vol);
    bake_all(vol, NULL, t, &r);
    assert_int_equal(r.nonfinite, 0);
    assert_int_equal(r.with_tangent, (uint64_t)n * n * n);
    assert_true(r.max_deg < 2e-3);
    assert_true(r.stats.filled >= (uint64_t)n * n);
    snprintf(line, sizeof(line), "exact, %llu texels filled", (unsigned long long)r.stats.filled);
    table("one-texel-thick zone", line);
    free(r.t);
    vb_volume_free(vol);

    /* a one-texel zone: no difference at all, unresolved; its neighbours stay exact */
    vol = make_linear(&xf, &f, n, isolated);
    vb_volume_activate_all(vol);
    bake_all(vol, NULL, t, &r);
    assert_int_equal(r.nonfinite, 0);
    assert_int_equal(r.stats.unresolved, 1);
    assert_int_equal(r.with_tangent, (uint64_t)n * n * n - 1);
    assert_true(r.max_deg < 2e-3);
    table("one-texel zone", "that texel unresolved (0,0,0,0), the rest exact");
    free(r.t);
    vb_volume_free(vol);

    /* zone ids up to 2^31 - 1, a cut between them, and the box's faces: one-sided, exact */
    vol = make_linear(&xf, &f, n, halves_max_id);
    vb_volume_stats st;
    vb_volume_compute_stats(vol, &st);
    assert_int_equal(st.zones, 2);
    vb_volume_activate_all(vol);
    bake_all(vol, NULL, t, &r);
    assert_int_equal(r.nonfinite, 0);
    assert_int_equal(r.with_tangent, (uint64_t)n * n * n);
    assert_true(r.max_deg < 2e-3);
    assert_true(r.stats.one_sided > 0);
    table("zone id 2^31-1 next to 1; zones touching the box", "exact (second-order one-sided differences)");
    free(r.t);
    vb_volume_free(vol);
}

static void stress_invalid_and_constant(void** state)
{
    (void)state;
    const int n = 12;
    vb_affine xf = scaled(0.1);
    linear_field f = {{0.11, 0.04, 0.0}, {-0.02, 0.09, 0.0}, 0.3, 0.6};
    vb_volume* vol = make_linear(&xf, &f, n, one_zone);
    float u, v;
    assert_int_equal(vb_volume_get(vol, 0, 0, 0, &u, &v), 1);
    assert_true(vb_volume_set(vol, 0, 0, 0, NAN, v, 1));
    assert_true(vb_volume_set(vol, 1, 2, 3, u, INFINITY, 1));
    assert_true(vb_volume_set(vol, 2, 2, 2, -INFINITY, NAN, 1));
    assert_int_equal(vb_volume_drop_invalid(vol), 3);
    vb_volume_activate_all(vol);
    bake_result r;
    double t[3];
    exact_dpdu(&f, t);
    bake_all(vol, NULL, t, &r);
    assert_int_equal(r.nonfinite, 0);
    assert_int_equal(r.with_tangent, (uint64_t)n * n * n - 3);
    assert_true(r.max_deg < 2e-3); /* the holes only make their neighbours one-sided */
    table("NaN / Inf u or v", "3 texels dropped as empty (texels.invalid), the rest exact");
    free(r.t);
    vb_volume_free(vol);

    linear_field c = {{0, 0, 0}, {0, 0, 0}, 0.5, 0.5};
    vol = make_linear(&xf, &c, n, one_zone);
    vb_uv_precision p;
    assert_true(vb_volume_uv_precision(vol, &p));
    assert_near(p.bits, 24.0, 0.0);
    vb_volume_activate_all(vol);
    bake_all(vol, NULL, NULL, &r);
    assert_int_equal(r.nonfinite, 0);
    assert_int_equal(r.with_tangent, 0);
    assert_int_equal(r.stats.degenerate, (uint64_t)n * n * n);
    assert_int_equal(r.stats.unresolved, (uint64_t)n * n * n);
    table("constant uv (zero gradient)", "every texel degenerate and unresolved, (0,0,0,0)");
    free(r.t);
    vb_volume_free(vol);
}

/* A flat two-triangle mesh at z = 0.05 facing +z or -z over a grid of u = sx x, v = sy y. */
static vb_mesh* flat_mesh(int facing_up, double extra_outside)
{
    vb_mesh* m;
    assert_int_equal(vb_mesh_create(4, 2, 1, 0, 0, &m, NULL), VB_OK);
    const float p[12] = {-1, -1, 0.05f, 1, -1, 0.05f, 1, 1, 0.05f, -1, 1, 0.05f};
    memcpy(m->positions, p, sizeof(p));
    for (int v = 0; v < 4; ++v)
        m->positions[3 * v] += (float)extra_outside;
    const uint32_t up[6] = {0, 1, 2, 0, 2, 3}, down[6] = {0, 2, 1, 0, 3, 2};
    memcpy(m->indices, facing_up ? up : down, sizeof(up));
    m->primitives[0].triangle_count = 2;
    m->primitives[0].flags = VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED;
    vb_mesh_compute_normals(m);
    return m;
}

static void stress_handedness_octants(void** state)
{
    (void)state;
    const int n = 10;
    vb_affine xf = scaled(0.1);
    char line[128];
    int cases = 0;
    for (int oct = 0; oct < 8; ++oct) {
        int sx = oct & 1 ? -1 : 1, sy = oct & 2 ? -1 : 1, sn = oct & 4 ? -1 : 1;
        linear_field f = {{0.1 * sx, 0, 0}, {0, 0.1 * sy, 0}, 0.5, 0.5};
        vb_volume* vol = make_linear(&xf, &f, n, one_zone);
        vb_mesh* m = flat_mesh(sn > 0, 0.0);
        vb_active_options ao = {0};
        vb_active_stats as;
        assert_int_equal(vb_active_set_compute(vol, m, &ao, &as, NULL), VB_OK);
        bake_result r;
        bake_all(vol, NULL, NULL, &r);
        /* SPEC §4: w = sign(dot(cross(n, t), B)), B = -g_v; t = (sx,0,0), n = (0,0,sn) */
        const float want = (float)(-sn * sx * sy);
        uint64_t right = 0, wrong = 0;
        for (size_t b = 0; b < vb_volume_brick_count(vol); ++b)
            for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
                float w = unit_tangent(vol, r.t, b, s)[3];
                if (w != 0.0f)
                    *(w == want ? &right : &wrong) += 1;
            }
        assert_int_equal(wrong, 0);
        assert_true(right > 50);
        assert_int_equal(r.nonfinite, 0);
        cases++;
        free(r.t);
        vb_mesh_free(m);
        vb_volume_free(vol);
    }
    snprintf(line, sizeof(line), "w = -sign(n.z * du/dx * dv/dy) in all %d octants", cases);
    table("mirrored uv, every octant", line);
}

static void stress_bad_triangles_and_outside(void** state)
{
    (void)state;
    const int n = 10;
    vb_affine xf = scaled(0.1);
    linear_field f = {{0.1, 0, 0}, {0, 0.1, 0}, 0.5, 0.5};
    vb_volume* vol = make_linear(&xf, &f, n, one_zone);
    /* degenerate (a point, a line), duplicate and NaN triangles among good ones */
    vb_mesh* m;
    assert_int_equal(vb_mesh_create(7, 6, 1, 0, 0, &m, NULL), VB_OK);
    const float p[21] = {-0.4f, -0.4f, 0.05f, 0.4f,  -0.4f, 0.05f, 0.4f,  0.4f, 0.05f, -0.4f, 0.4f,
                         0.05f, 0.1f,  0.1f,  0.05f, 0.2f,  0.2f,  0.05f, NAN,  0,     0};
    memcpy(m->positions, p, sizeof(p));
    const uint32_t idx[18] = {0, 1, 2, 0, 2, 3, 0, 1, 2, 4, 4, 4, 4, 5, 4, 0, 1, 6};
    memcpy(m->indices, idx, sizeof(idx));
    m->primitives[0].triangle_count = 6;
    m->primitives[0].flags = VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED;
    vb_mesh_compute_normals(m);
    vb_active_options ao = {0};
    vb_active_stats as;
    assert_int_equal(vb_active_set_compute(vol, m, &ao, &as, NULL), VB_OK);
    assert_int_equal(as.degenerate_triangles, 3);
    bake_result r;
    bake_all(vol, NULL, NULL, &r);
    assert_int_equal(r.nonfinite, 0);
    assert_true(r.with_tangent > 0);
    table("degenerate, duplicate and NaN triangles", "3 skipped and counted, the duplicate harmless, no NaN");
    free(r.t);
    vb_mesh_free(m);

    /* a mesh wholly outside the grid: every triangle counted outside, nothing active */
    m = flat_mesh(1, 50.0);
    assert_int_equal(vb_active_set_compute(vol, m, &ao, &as, NULL), VB_OK);
    assert_int_equal(as.triangles_outside, as.triangles);
    assert_int_equal(as.active, 0);
    table("mesh wholly outside the grid", "100% of triangles outside (bake warns; --strict: exit 3), 0 active");
    vb_mesh_free(m);
    vb_volume_free(vol);
}

static void stress_million_triangles(void** state)
{
    (void)state;
    /* synth torus: 2 * segments * segments/2 triangles */
    const int segments = full_size() ? 1120 : 300; /* 1,003,520 triangles at full size */
    vb_synth_options so = {.shape = VB_SHAPE_TORUS, .resolution = full_size() ? 256 : 64, .mesh_segments = segments};
    vb_mesh* m;
    vb_volume* vol;
    assert_int_equal(vb_synth_build(&so, &m, &vol, NULL, NULL), VB_OK);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    vb_active_options ao = {0};
    vb_active_stats as;
    assert_int_equal(vb_active_set_compute(vol, m, &ao, &as, NULL), VB_OK);
    bake_result r;
    bake_all(vol, NULL, NULL, &r);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    assert_int_equal(r.nonfinite, 0);
    assert_int_equal(as.triangles_outside, 0);
    assert_true(r.stats.baked > 0 && r.stats.unresolved == 0);
    char which[64], line[160];
    snprintf(which, sizeof(which), "mesh of %zu triangles", m->triangle_count);
    snprintf(line, sizeof(line), "%llu texels baked, active set + bake %.2f s", (unsigned long long)r.stats.baked,
             (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec));
    table(which, line);
    free(r.t);
    vb_mesh_free(m);
    vb_volume_free(vol);
}

/* The active set's pass 1 runs brick by brick in parallel (src/core/active_set.c): its
 * bits must be those of the plain definition (every corner of every voxel a selected
 * triangle overlaps, SPEC §2), and its bits, normals and counts the same for any thread
 * count, on a rotated grid with charts and mirroring and on a grid of scattered bricks. */
static void brute_active(const vb_volume* vol, const vb_mesh* m, uint64_t* bits)
{
    vb_affine w2i;
    assert_true(vb_affine_invert(vb_volume_transform(vol), &w2i));
    int32_t lo[3], hi[3];
    vb_volume_index_bounds(vol, lo, hi);
    static const double half[3] = {0.5, 0.5, 0.5};
    for (size_t t = 0; t < m->triangle_count; ++t) {
        double v[3][3], mn[3] = {1e300, 1e300, 1e300}, mx[3] = {-1e300, -1e300, -1e300};
        for (int k = 0; k < 3; ++k) {
            const float* p = &m->positions[3 * (size_t)m->indices[3 * t + (size_t)k]];
            const double wp[3] = {p[0], p[1], p[2]};
            vb_affine_apply(&w2i, wp, v[k]);
            for (int c = 0; c < 3; ++c)
                mn[c] = v[k][c] < mn[c] ? v[k][c] : mn[c], mx[c] = v[k][c] > mx[c] ? v[k][c] : mx[c];
        }
        int64_t a[3], b[3];
        for (int c = 0; c < 3; ++c) {
            a[c] = (int64_t)floor(mn[c]), b[c] = (int64_t)floor(mx[c]);
            a[c] = a[c] < lo[c] - 1 ? lo[c] - 1 : a[c], b[c] = b[c] > hi[c] ? hi[c] : b[c];
        }
        for (int64_t z = a[2]; z <= b[2]; ++z)
            for (int64_t y = a[1]; y <= b[1]; ++y)
                for (int64_t x = a[0]; x <= b[0]; ++x) {
                    const double c[3] = {(double)x + 0.5, (double)y + 0.5, (double)z + 0.5};
                    if (!vb_triangle_box_overlap(c, half, v[0], v[1], v[2]))
                        continue;
                    for (int k = 0; k < 8; ++k) {
                        const int32_t i = (int32_t)(x + (k & 1)), j = (int32_t)(y + ((k >> 1) & 1)),
                                      l = (int32_t)(z + (k >> 2));
                        const vb_brick* br = vb_volume_brick_find(vol, i, j, l);
                        if (!br)
                            continue;
                        const int s = (i - br->origin[0]) + 8 * ((j - br->origin[1]) + 8 * (l - br->origin[2]));
                        if (br->zone[s])
                            bits[8 * vb_volume_brick_index(vol, br) + (size_t)(s >> 6)] |= (uint64_t)1 << (s & 63);
                    }
                }
    }
}

static void stress_active_set_threads(void** state)
{
    (void)state;
    vb_synth_options cases[2] = {{.shape = VB_SHAPE_TORUS, .resolution = 40, .zones = 4, .mirror = 1, .rotate = 1},
                                 {.shape = VB_SHAPE_SPHERE, .resolution = 48, .band = 1}};
    for (int ci = 0; ci < 2; ++ci) {
        vb_mesh* m;
        vb_volume* vol;
        assert_int_equal(vb_synth_build(&cases[ci], &m, &vol, NULL, NULL), VB_OK);
        for (size_t p = 0; p < m->primitive_count; ++p)
            m->primitives[p].flags |= VB_PRIM_SELECTED;
        if (ci == 1) { /* scattered bricks: a copy with every third brick */
            vb_volume* sparse;
            assert_int_equal(vb_volume_create(vb_volume_transform(vol), &sparse, NULL), VB_OK);
            for (size_t bi = 0; bi < vb_volume_brick_count(vol); bi += 3) {
                const vb_brick* b = vb_volume_brick_const(vol, bi);
                vb_brick* c = vb_volume_brick_at(sparse, b->origin[0], b->origin[1], b->origin[2], 1);
                assert_non_null(c);
                memcpy(c->u, b->u, sizeof(b->u));
                memcpy(c->v, b->v, sizeof(b->v));
                memcpy(c->zone, b->zone, sizeof(b->zone));
            }
            vb_volume_free(vol);
            vol = sparse;
        }
        const size_t nb = vb_volume_brick_count(vol);
        uint64_t* want = (uint64_t*)calloc(8 * nb + 1, sizeof(uint64_t));
        uint64_t* bits1 = (uint64_t*)calloc(8 * nb + 1, sizeof(uint64_t));
        float* n1 = (float*)calloc(3 * VB_BRICK_TEXELS * nb + 1, sizeof(float));
        assert_non_null(want);
        assert_non_null(bits1);
        assert_non_null(n1);
        brute_active(vol, m, want);
        vb_active_stats s1;
        const int threads[4] = {1, 2, 3, 7};
        for (int ti = 0; ti < 4; ++ti) {
            vb_active_options ao = {0};
            ao.threads = threads[ti];
            vb_active_stats as;
            assert_int_equal(vb_active_set_compute(vol, m, &ao, &as, NULL), VB_OK);
            for (size_t bi = 0; bi < nb; ++bi) {
                const vb_brick* b = vb_volume_brick_const(vol, bi);
                if (ti == 0) {
                    memcpy(bits1 + 8 * bi, b->active, sizeof(b->active));
                    if (b->normal) /* 3 floats an active texel */
                        memcpy(n1 + 3 * VB_BRICK_TEXELS * bi, b->normal, normal_bytes(b));
                    assert_memory_equal(b->active, want + 8 * bi, sizeof(b->active));
                } else {
                    assert_memory_equal(b->active, bits1 + 8 * bi, sizeof(b->active));
                    if (b->normal)
                        assert_memory_equal(b->normal, n1 + 3 * VB_BRICK_TEXELS * bi, normal_bytes(b));
                }
            }
            if (ti == 0) {
                s1 = as;
                assert_true(as.active > 0 && as.voxels > 0);
            } else {
                assert_int_equal(as.active, s1.active);
                assert_int_equal(as.voxels, s1.voxels);
                assert_int_equal(as.triangles_outside, s1.triangles_outside);
            }
        }
        free(want), free(bits1), free(n1);
        vb_mesh_free(m);
        vb_volume_free(vol);
    }
    table("active set, 1/2/3/7 threads, rotated and scattered grids", "bits = the plain definition, all identical");
}

/* A batch's jobs give the heap back at once (bake.c). Under an interposed allocator (ASan,
 * jemalloc) glibc's malloc_trim initialises its arenas on its first call, and two threads
 * doing that at once crashed in mtrim (1 child in 10 before the fix). A fresh child per
 * try: the state the race needs exists only before the process's first call. */
static pthread_barrier_t give_back_start;
static void* give_back_at_once(void* arg)
{
    (void)arg;
    pthread_barrier_wait(&give_back_start);
    vb__heap_give_back();
    return NULL;
}

static void stress_heap_give_back_threads(void** state)
{
    (void)state;
    enum { tries = 64, threads = 4 };
    int crashed = 0;
    for (int t = 0; t < tries && !crashed; ++t) {
        const pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            pthread_t th[threads];
            pthread_barrier_init(&give_back_start, NULL, threads);
            for (int i = 0; i < threads; ++i)
                if (pthread_create(&th[i], NULL, give_back_at_once, NULL) != 0)
                    _exit(2);
            for (int i = 0; i < threads; ++i)
                pthread_join(th[i], NULL);
            _exit(0);
        }
        /* the race can also hang a child (a thread dead inside an arena's lock): 10 s */
        int status = 0, waited_ms = 0;
        pid_t r;
        while ((r = waitpid(pid, &status, WNOHANG)) == 0 && waited_ms < 10000) {
            const struct timespec ms = {0, 1000000};
            nanosleep(&ms, NULL);
            ++waited_ms;
        }
        if (r == 0) {
            kill(pid, SIGKILL);
            r = waitpid(pid, &status, 0);
        }
        assert_int_equal(r, pid);
        crashed += !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    }
    assert_int_equal(crashed, 0);
    table("heap give-back from 4 threads at once, 64 fresh processes", "none crashed");
}

int main(void)
{
    print_message("| stress case | outcome |\n|---|---|\n");
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(stress_heap_give_back_threads), /* first: before any give-back here */
        cmocka_unit_test(stress_voxel_sizes_and_transforms),
        cmocka_unit_test(stress_uv_offsets),
        cmocka_unit_test(stress_zone_patterns),
        cmocka_unit_test(stress_invalid_and_constant),
        cmocka_unit_test(stress_handedness_octants),
        cmocka_unit_test(stress_bad_triangles_and_outside),
        cmocka_unit_test(stress_million_triangles),
        cmocka_unit_test(stress_active_set_threads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
