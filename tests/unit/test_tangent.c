/* This file is part of volbake; see vb.h for version/license details */
/* The bake kernel (SPEC §4) on hand-computed tiny grids. */
#ifdef NDEBUG /* the library's asserts are off in this build (unit.h turns the test's on) */
#define LIB_NDEBUG 1
#endif
#include "unit.h"

typedef double (*field_fn)(const double p[3], int which, void* user);

#include "core/vb_internal.h" /* vb__tangents_bake_general, vb__tangents_bake_kernel */

int vb__volume_alloc_normals(vb_volume* vol); /* core-internal */

static const vb_affine identity = {{1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}};

/* A volume over [0,n)^3 with uv = f(world position of the texel), zone from zone_fn. */
static vb_volume* make_volume(const vb_affine* xf, int n, field_fn f, void* user, int32_t (*zone_fn)(int, int, int))
{
    vb_volume* vol = NULL;
    assert_int_equal(vb_volume_create(xf, &vol, NULL), VB_OK);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                double idx[3] = {i, j, k}, p[3];
                vb_affine_apply(xf, idx, p);
                int32_t z = zone_fn ? zone_fn(i, j, k) : 1;
                assert_true(vb_volume_set(vol, i, j, k, (float)f(p, 0, user), (float)f(p, 1, user), z));
            }
    vb_volume_sort_bricks(vol);
    vb_volume_activate_all(vol);
    return vol;
}

/* n = +z at every active texel (the normals follow the active bits: set after them) */
static void set_up_normals(vb_volume* vol)
{
    assert_true(vb__volume_alloc_normals(vol));
    for (size_t b = 0; b < vb_volume_brick_count(vol); ++b)
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            float* n = vb_brick_normal(vb_volume_brick(vol, b), s);
            if (n)
                n[2] = 1.0f;
        }
}

static const float* texel(const vb_volume* vol, const float* out, int i, int j, int k)
{
    size_t bi = SIZE_MAX;
    for (size_t b = 0; b < vb_volume_brick_count(vol); ++b) {
        const vb_brick* br = vb_volume_brick_const(vol, b);
        if (br->origin[0] == (i & ~7) && br->origin[1] == (j & ~7) && br->origin[2] == (k & ~7))
            bi = b;
    }
    assert_true(bi != SIZE_MAX);
    return unit_tangent(vol, out, bi, (i & 7) + 8 * ((j & 7) + 8 * (k & 7)));
}

static float* bake(const vb_volume* vol, const vb_bake_options* opt, vb_bake_stats* st)
{
    float* out = (float*)malloc(vb_tangents_size(vol) * sizeof(float));
    vb_bake_stats local;
    assert_int_equal(vb_tangents_bake(vol, opt, out, st ? st : &local, NULL), VB_OK);
    return out;
}

static void assert_dir(const float* t, const double e[3], double max_deg)
{
    double a[3] = {t[0], t[1], t[2]};
    double len = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    assert_near(len, 1.0, 1e-6);
    double deg = unit_angle_deg(a, e);
    if (!(deg <= max_deg)) {
        print_error("tangent (%g %g %g) vs expected (%g %g %g): %g deg\n", a[0], a[1], a[2], e[0], e[1], e[2], deg);
        fail();
    }
}

/* ---- linear fields: every rule (central, one-sided 1st/2nd order) is exact */
typedef struct linear {
    double a[3], b[3], a0, b0;
} linear;

static double linear_field(const double p[3], int which, void* user)
{
    const linear* l = (const linear*)user;
    const double* c = which ? l->b : l->a;
    return c[0] * p[0] + c[1] * p[1] + c[2] * p[2] + (which ? l->b0 : l->a0);
}

static void expected_dpdu(const linear* l, double t[3])
{
    double aa = 0, bb = 0, ab = 0;
    for (int c = 0; c < 3; ++c)
        aa += l->a[c] * l->a[c], bb += l->b[c] * l->b[c], ab += l->a[c] * l->b[c];
    for (int c = 0; c < 3; ++c)
        t[c] = bb * l->a[c] - ab * l->b[c];
}

static void linear_one_zone(void** state)
{
    (void)state;
    linear l = {{0.5, 0.0, 0.0}, {0.0, 0.25, 0.0}, 0.0, 0.0};
    vb_volume* vol = make_volume(&identity, 6, linear_field, &l, NULL);
    vb_bake_stats st;
    float* out = bake(vol, NULL, &st);
    assert_int_equal(st.baked, 216);
    assert_int_equal(st.degenerate, 0);
    /* the 4^3 interior texels are central on every axis; the rest one-sided */
    assert_int_equal(st.one_sided, 216 - 64);
    for (int k = 0; k < 6; ++k)
        for (int j = 0; j < 6; ++j)
            for (int i = 0; i < 6; ++i) {
                const float* t = texel(vol, out, i, j, k);
                assert_near(t[0], 1.0, 1e-7);
                assert_near(t[1], 0.0, 1e-7);
                assert_near(t[2], 0.0, 1e-7);
                assert_true(t[3] == 1.0f); /* no mesh: w = +1 */
            }
    free(out);
    vb_volume_free(vol);
}

/* Anisotropic, rotated and sheared transforms: g = A^-T d must give the exact world
 * gradient of a linear field, for gradu and dpdu. */
static void transforms_exact(void** state)
{
    (void)state;
    const double c30 = cos(0.5236), s30 = sin(0.5236);
    vb_affine xfs[3] = {
        {{0.1, 0, 0, 0, 2.0, 0, 0, 0, 0.7}, {1, -2, 3}},                               /* anisotropic */
        {{c30 * 0.3, -s30 * 0.5, 0, s30 * 0.3, c30 * 0.5, 0, 0, 0, 0.2}, {0.5, 0, 0}}, /* rotated + scaled */
        {{1, 0.6, 0.2, 0, 1, -0.4, 0, 0, 1.5}, {0, 0, 0}},                             /* sheared */
    };
    linear l = {{0.3, -0.2, 0.9}, {0.1, 0.8, -0.3}, 17.0, -3.0};
    for (int x = 0; x < 3; ++x) {
        vb_volume* vol = make_volume(&xfs[x], 7, linear_field, &l, NULL);
        vb_bake_options gradu = {0};
        gradu.tangent = VB_TANGENT_GRADU;
        float* out_g = bake(vol, &gradu, NULL);
        float* out_d = bake(vol, NULL, NULL);
        double tg[3] = {l.a[0], l.a[1], l.a[2]}, td[3];
        expected_dpdu(&l, td);
        for (int k = 0; k < 7; k += 3)
            for (int j = 0; j < 7; j += 2)
                for (int i = 0; i < 7; ++i) {
                    /* exact up to the float32 rounding of the stored uv (~1e-7 relative
                     * to values of ~17, differences of ~0.03: a few 1e-3 degrees) */
                    assert_dir(texel(vol, out_g, i, j, k), tg, 5e-3);
                    assert_dir(texel(vol, out_d, i, j, k), td, 5e-3);
                }
        free(out_g);
        free(out_d);
        vb_volume_free(vol);
    }
}

/* ---- zones: differences never cross a zone border */
static int32_t g_axis;
static int32_t split_zone(int i, int j, int k)
{
    int c[3] = {i, j, k};
    return c[g_axis] < 3 ? 1 : 2;
}

typedef struct two_fields {
    linear z1, z2;
    int axis;
} two_fields;

static double split_field(const double p[3], int which, void* user)
{
    const two_fields* f = (const two_fields*)user;
    return linear_field(p, which, p[f->axis] < 3 ? (void*)&f->z1 : (void*)&f->z2);
}

static void seam_each_axis(void** state)
{
    (void)state;
    for (int axis = 0; axis < 3; ++axis) {
        /* zone 1 has u growing along +x, zone 2 along -y: unrelated maps, a cut at 3 */
        two_fields f = {{{1, 0, 0}, {0, 0, 1}, 0, 0}, {{0, -1, 0}, {1, 0, 0}, 50, 50}, axis};
        g_axis = axis;
        vb_volume* vol = make_volume(&identity, 6, split_field, &f, split_zone);
        for (int order = 1; order <= 2; ++order) {
            vb_bake_options opt = {0};
            opt.seam_order = order;
            vb_bake_stats st;
            float* out = bake(vol, &opt, &st);
            assert_int_equal(st.degenerate, 0);
            for (int k = 0; k < 6; ++k)
                for (int j = 0; j < 6; ++j)
                    for (int i = 0; i < 6; ++i) {
                        int c[3] = {i, j, k};
                        double e1[3] = {1, 0, 0}, e2[3] = {0, -1, 0};
                        /* exact on both sides, right up to the cut */
                        assert_dir(texel(vol, out, i, j, k), c[axis] < 3 ? e1 : e2, 1e-4);
                    }
            free(out);
        }
        vb_volume_free(vol);
    }
}

/* The zone-unaware baseline differences across the cut and gets it wrong there. */
static void zone_unaware_is_wrong_at_seams(void** state)
{
    (void)state;
    two_fields f = {{{1, 0, 0}, {0, 0, 1}, 0, 0}, {{0, -1, 0}, {1, 0, 0}, 50, 50}, 0};
    g_axis = 0;
    vb_volume* vol = make_volume(&identity, 6, split_field, &f, split_zone);
    vb_bake_options opt = {0};
    opt.zone_unaware = 1;
    float* out = bake(vol, &opt, NULL);
    double e1[3] = {1, 0, 0};
    const float* t = texel(vol, out, 2, 2, 2);
    double a[3] = {t[0], t[1], t[2]};
    assert_true(unit_angle_deg(a, e1) > 10.0);
    free(out);
    vb_volume_free(vol);
}

/* Second order one-sided differences are exact on quadratics; first order is not. */
static int32_t wall_zone(int i, int j, int k)
{
    (void)j, (void)k;
    return i < 4 ? 1 : 2;
}

/* u = a + 0.05 a^2 + b along axis a (b the next axis), v = the third axis, a wall across
 * a at a = 3.5: the direction of grad u at the two seam texels (a = 3: backward only,
 * a = 4: forward only) depends on du/da.  --seam-order 2 is exact on the quadratic at both,
 * first order is off by 0.05 * 1 = 0.05 in du/da (1.1 degrees); on every axis. */
typedef struct quad_axis {
    int a;
} quad_axis;

static double quad_axis_field(const double p[3], int which, void* user)
{
    int a = ((const quad_axis*)user)->a;
    return which ? p[(a + 2) % 3] : p[a] + 0.05 * p[a] * p[a] + p[(a + 1) % 3];
}

static int g_wall_axis;
static int32_t wall_zone_axis(int i, int j, int k)
{
    int c[3] = {i, j, k};
    return c[g_wall_axis] < 4 ? 1 : 2;
}

static void seam_order_on_quadratic(void** state)
{
    (void)state;
    for (int a = 0; a < 3; ++a) {
        quad_axis q = {a};
        g_wall_axis = a;
        vb_volume* vol = make_volume(&identity, 8, quad_axis_field, &q, wall_zone_axis);
        vb_bake_options o1 = {0}, o2 = {0};
        o1.seam_order = 1;
        o2.seam_order = 2;
        o1.tangent = o2.tangent = VB_TANGENT_GRADU;
        float* t1 = bake(vol, &o1, NULL);
        float* t2 = bake(vol, &o2, NULL);
        for (int side = 0; side < 2; ++side) {
            int x = 3 + side; /* 3: backward (last of zone 1), 4: forward (first of zone 2) */
            int ijk[3] = {4, 4, 4};
            ijk[a] = x;
            double exact[3] = {0, 0, 0}, first[3] = {0, 0, 0};
            exact[a] = 1.0 + 0.1 * x;
            /* first order: u(3) - u(2) = 1 + 0.05 * (9 - 4) backward at 3,
             * u(5) - u(4) = 1 + 0.05 * (25 - 16) forward at 4 */
            first[a] = side ? 1.0 + 0.05 * 9 : 1.0 + 0.05 * 5;
            exact[(a + 1) % 3] = first[(a + 1) % 3] = 1.0;
            assert_dir(texel(vol, t2, ijk[0], ijk[1], ijk[2]), exact, 1e-4);
            assert_dir(texel(vol, t1, ijk[0], ijk[1], ijk[2]), first, 1e-4);
            assert_true(unit_angle_deg(exact, first) > 0.5); /* the two rules are 0.9 to 1.1 degrees apart */
        }
        free(t1);
        free(t2);
        vb_volume_free(vol);
    }
}

/* u = x + 0.05 x^2 + y: the direction of grad u at a seam texel depends on du/dx, so
 * the first-order one-sided error shows and the second-order one is exact. */
static double quad_mix(const double p[3], int which, void* user)
{
    (void)user;
    return which ? p[2] : p[0] + 0.05 * p[0] * p[0] + p[1];
}

static void seam_order_accuracy(void** state)
{
    (void)state;
    vb_volume* vol = make_volume(&identity, 8, quad_mix, NULL, wall_zone);
    vb_bake_options o1 = {0}, o2 = {0};
    o1.seam_order = 1;
    o2.seam_order = 2;
    o1.tangent = o2.tangent = VB_TANGENT_GRADU;
    float* a = bake(vol, &o1, NULL);
    float* b = bake(vol, &o2, NULL);
    double exact[3] = {1.0 + 0.1 * 3, 1.0, 0.0};        /* grad u at x = 3 */
    double first[3] = {1.0 + 0.05 * (9 - 4), 1.0, 0.0}; /* u(3) - u(2) = 1 + 0.05*(9-4) */
    assert_dir(texel(vol, b, 3, 4, 4), exact, 1e-4);
    assert_dir(texel(vol, a, 3, 4, 4), first, 1e-4);
    /* the interior (central) is exact for a quadratic in both */
    double exact2[3] = {1.0 + 0.1 * 2, 1.0, 0.0};
    assert_dir(texel(vol, a, 2, 4, 4), exact2, 1e-4);
    free(a);
    free(b);
    vb_volume_free(vol);
}

/* ---- missing components, one-texel zones, checkerboards */
static int32_t slab_zone(int i, int j, int k)
{
    (void)i, (void)j;
    return k == 2 ? 1 : 0; /* a one-texel-thick slab: the z difference is missing */
}

static double tilted_field(const double p[3], int which, void* user)
{
    (void)user;
    return which ? p[1] : p[0] + 0.5 * p[2];
}

static void missing_component(void** state)
{
    (void)state;
    vb_volume* vol = make_volume(&identity, 5, tilted_field, NULL, slab_zone);
    vb_bake_options fill = {0}, none = {0};
    none.fill = VB_FILL_NONE;
    fill.tangent = none.tangent = VB_TANGENT_GRADU;
    vb_bake_stats st;
    float* a = bake(vol, &fill, &st);
    assert_int_equal(st.baked, 25);
    assert_int_equal(st.filled, 25);
    /* no texel of the slab has a z difference: the fill finds none and uses 0 */
    double ex[3] = {1, 0, 0};
    assert_dir(texel(vol, a, 2, 2, 2), ex, 1e-5);
    float* b = bake(vol, &none, NULL);
    assert_dir(texel(vol, b, 2, 2, 2), ex, 1e-5);
    free(a);
    free(b);
    vb_volume_free(vol);
}

/* A z difference missing in a one-texel column gets the mean of its same-zone
 * neighbours that have it (SPEC §4 --fill neighbors). */
static int32_t notch_zone(int i, int j, int k)
{
    /* zone 1 everywhere in a 5^3 box except the texels above and below (2,2,2) */
    if (i == 2 && j == 2 && (k == 1 || k == 3))
        return 2;
    return 1;
}

static void fill_from_neighbours(void** state)
{
    (void)state;
    vb_volume* vol = make_volume(&identity, 5, tilted_field, NULL, notch_zone);
    vb_bake_options fill = {0}, none = {0};
    none.fill = VB_FILL_NONE;
    fill.tangent = none.tangent = VB_TANGENT_GRADU;
    float* a = bake(vol, &fill, NULL);
    float* b = bake(vol, &none, NULL);
    double with_z[3] = {1, 0, 0.5}, without_z[3] = {1, 0, 0};
    assert_dir(texel(vol, a, 2, 2, 2), with_z, 1e-5);
    assert_dir(texel(vol, b, 2, 2, 2), without_z, 1e-5);
    free(a);
    free(b);
    vb_volume_free(vol);
}

static int32_t checker_zone(int i, int j, int k) { return 1 + ((i + j + k) & 1); }
static int32_t each_own_zone(int i, int j, int k) { return 1 + i + 5 * (j + 5 * k); }

static void isolated_zones_unresolved(void** state)
{
    (void)state;
    int32_t (*fns[2])(int, int, int) = {checker_zone, each_own_zone};
    for (int f = 0; f < 2; ++f) {
        vb_volume* vol = make_volume(&identity, 5, tilted_field, NULL, fns[f]);
        vb_bake_stats st;
        float* out = bake(vol, NULL, &st);
        /* every texel is a one-texel zone (checkerboard: no 6-neighbour shares its zone):
         * all components missing, g_u = 0, no same-zone neighbour: (0,0,0,0) */
        assert_int_equal(st.baked, 125);
        assert_int_equal(st.degenerate, 125);
        if (f == 1)
            assert_int_equal(st.unresolved, 125);
        const size_t n = vb_tangents_size(vol); /* a pass over every brick: once */
        for (size_t i = 0; i < n; ++i)
            assert_true(isfinite(out[i]));
        const float* t = texel(vol, out, 2, 2, 2);
        if (f == 1)
            assert_true(t[0] == 0 && t[1] == 0 && t[2] == 0 && t[3] == 0);
        free(out);
        vb_volume_free(vol);
    }
}

/* ---- zero gradient: u = max(x - 5, 0) is flat for x <= 4.  Texels with g_u = 0 take
 * the mean of same-zone neighbours ring by ring (up to 3 rings), else (0,0,0,0). */
static double ramp_field(const double p[3], int which, void* user)
{
    (void)user;
    return which ? p[1] : (p[0] > 5 ? p[0] - 5 : 0.0);
}

static void zero_gradient_fallback(void** state)
{
    (void)state;
    vb_volume* vol = make_volume(&identity, 9, ramp_field, NULL, NULL);
    vb_bake_options opt = {0};
    opt.tangent = VB_TANGENT_GRADU;
    opt.seam_order = 2; /* the rings of --seam-order 1 and 2 */
    vb_bake_stats st;
    float* out = bake(vol, &opt, &st);
    double ex[3] = {1, 0, 0};
    /* x = 4: ring 1 reaches x = 5; x = 3: ring 2; x = 2: ring 3; x <= 1: unresolved */
    for (int x = 2; x <= 8; ++x)
        assert_dir(texel(vol, out, x, 4, 4), ex, 1e-5);
    const float* t1 = texel(vol, out, 1, 4, 4);
    assert_true(t1[0] == 0 && t1[1] == 0 && t1[2] == 0 && t1[3] == 0);
    assert_int_equal(st.degenerate, 5 * 81); /* x = 0..4 */
    assert_int_equal(st.unresolved, 2 * 81); /* x = 0, 1 */
    free(out);
    /* --seam-order lsq (the default) extends the fill across the zone: none is left */
    opt.seam_order = 0;
    out = bake(vol, &opt, &st);
    for (int x = 0; x <= 8; ++x)
        assert_dir(texel(vol, out, x, 4, 4), ex, 1e-5);
    assert_int_equal(st.degenerate, 5 * 81);
    assert_int_equal(st.unresolved, 0);
    free(out);
    vb_volume_free(vol);
}

/* ---- NaN/Inf uv are empty texels (SPEC §4) */
static void nan_inf_are_empty(void** state)
{
    (void)state;
    linear l = {{1, 0, 0}, {0, 1, 0}, 0, 0};
    vb_volume* vol = make_volume(&identity, 6, linear_field, &l, NULL);
    vb_volume_set(vol, 3, 3, 3, NAN, 0.0f, 1);
    vb_volume_set(vol, 2, 3, 3, 0.0f, INFINITY, 1);
    assert_int_equal(vb_volume_drop_invalid(vol), 2);
    assert_int_equal(vb_volume_get(vol, 3, 3, 3, NULL, NULL), 0);
    vb_volume_activate_all(vol);
    vb_bake_stats st;
    float* out = bake(vol, NULL, &st);
    assert_int_equal(st.baked, 216 - 2);
    const size_t n = vb_tangents_size(vol); /* a pass over every brick: once */
    for (size_t i = 0; i < n; ++i)
        assert_true(isfinite(out[i]));
    double ex[3] = {1, 0, 0};
    assert_dir(texel(vol, out, 4, 3, 3), ex, 1e-5); /* one-sided next to the hole */
    free(out);
    vb_volume_free(vol);
}

/* ---- handedness with a shading normal: glTF convention, B = -g_v (SPEC §4) */
static void handedness_mirror(void** state)
{
    (void)state;
    for (int mirror = 0; mirror < 2; ++mirror)
        for (int origin = 0; origin < 2; ++origin) {
            linear l = {{mirror ? -1.0 : 1.0, 0, 0}, {0, 1, 0}, 0, 0};
            vb_volume* vol = make_volume(&identity, 4, linear_field, &l, NULL);
            set_up_normals(vol); /* n = +z */
            vb_bake_options opt = {0};
            opt.uv_origin = origin ? VB_UV_BOTTOM_LEFT : VB_UV_TOP_LEFT;
            vb_bake_stats st;
            float* out = bake(vol, &opt, &st);
            const float* t = texel(vol, out, 1, 1, 1);
            /* t = +-x, cross(z, t) = +-y; top-left: B = -g_v = -y */
            float expect = (mirror ? 1.0f : -1.0f) * (origin ? -1.0f : 1.0f);
            assert_true(t[3] == expect);
            assert_int_equal(st.orthogonalized, 64);
            free(out);
            vb_volume_free(vol);
        }
}

/* t is made orthogonal to n; t parallel to n is degenerate */
static void orthogonalize(void** state)
{
    (void)state;
    linear l = {{1, 0, 1}, {0, 1, 0}, 0, 0};
    vb_volume* vol = make_volume(&identity, 4, linear_field, &l, NULL);
    set_up_normals(vol);
    vb_bake_options on = {0}, off = {0};
    off.orthogonalize = VB_ORTHO_OFF;
    on.tangent = off.tangent = VB_TANGENT_GRADU;
    float* a = bake(vol, &on, NULL);
    float* b = bake(vol, &off, NULL);
    double ex_on[3] = {1, 0, 0}, ex_off[3] = {1, 0, 1};
    assert_dir(texel(vol, a, 1, 1, 1), ex_on, 1e-5);
    assert_dir(texel(vol, b, 1, 1, 1), ex_off, 1e-5);
    free(a);
    free(b);
    vb_volume_free(vol);
}

/* ---- byte-identical output for any thread count */
static double wavy(const double p[3], int which, void* user)
{
    (void)user;
    return which ? sin(0.3 * p[1]) + 0.1 * p[2] : cos(0.2 * p[0]) + 0.3 * p[1] * p[2] * 0.01;
}
static int32_t stripes(int i, int j, int k) { return 1 + ((i / 5 + j / 7 + k / 3) % 3); }

static void deterministic_threads(void** state)
{
    (void)state;
    vb_volume* vol = make_volume(&identity, 40, wavy, NULL, stripes);
    vb_bake_options o1 = {0}, o2 = {0}, o8 = {0};
    o1.threads = 1;
    o2.threads = 2;
    o8.threads = 8;
    float* a = bake(vol, &o1, NULL);
    float* b = bake(vol, &o2, NULL);
    float* c = bake(vol, &o8, NULL);
    const size_t bytes = vb_tangents_size(vol) * sizeof(float);
    assert_memory_equal(a, b, bytes);
    assert_memory_equal(a, c, bytes);
    free(a);
    free(b);
    free(c);
    vb_volume_free(vol);
}

/* ---- offset and voxel-size invariance (SPEC §4) */
static void offset_and_scale_invariance(void** state)
{
    (void)state;
    linear l = {{0.01, 0.003, 0}, {0, 0.01, 0.002}, 0, 0};
    vb_volume* base = make_volume(&identity, 8, linear_field, &l, NULL);
    float* ref = bake(base, NULL, NULL);
    /* a uv offset exactly representable next to the values (powers of two) */
    linear lo = l;
    lo.a0 = 4.0;
    lo.b0 = -8.0;
    vb_volume* off = make_volume(&identity, 8, linear_field, &lo, NULL);
    float* o = bake(off, NULL, NULL);
    /* voxel sizes 1e-30 and 1e30: the grid is the same in index space */
    vb_affine tiny = {{1e-30, 0, 0, 0, 1e-30, 0, 0, 0, 1e-30}, {0, 0, 0}};
    vb_affine huge = {{1e30, 0, 0, 0, 1e30, 0, 0, 0, 1e30}, {0, 0, 0}};
    linear lt = {{0.01e30, 0.003e30, 0}, {0, 0.01e30, 0.002e30}, 0, 0};
    linear lh = {{0.01e-30, 0.003e-30, 0}, {0, 0.01e-30, 0.002e-30}, 0, 0};
    vb_volume* vt = make_volume(&tiny, 8, linear_field, &lt, NULL);
    vb_volume* vh = make_volume(&huge, 8, linear_field, &lh, NULL);
    float* t = bake(vt, NULL, NULL);
    float* h = bake(vh, NULL, NULL);
    const size_t n = vb_tangents_size(base); /* a pass over every brick: once */
    for (size_t i = 0; i < n; ++i) {
        /* the offset costs input precision: ulp(4..8) / (0.01 per texel) ~ 1e-4 */
        assert_near(o[i], ref[i], 3e-4);
        assert_near(t[i], ref[i], 2e-5);
        assert_near(h[i], ref[i], 2e-5);
    }
    free(ref), free(o), free(t), free(h);
    vb_volume_free(base), vb_volume_free(off), vb_volume_free(vt), vb_volume_free(vh);
}

/* ---- dP/du vs grad u on a skewed (non-orthogonal) uv map, and the parallel fallback */
static void dpdu_vs_gradu(void** state)
{
    (void)state;
    linear l = {{1, 0.5, 0}, {0, 1, 0}, 0, 0}; /* u = x + 0.5y, v = y: dP/du = +x */
    vb_volume* vol = make_volume(&identity, 5, linear_field, &l, NULL);
    vb_bake_options g = {0};
    g.tangent = VB_TANGENT_GRADU;
    float* a = bake(vol, NULL, NULL);
    float* b = bake(vol, &g, NULL);
    double dpdu[3] = {1, 0, 0}, gradu[3] = {1, 0.5, 0};
    assert_dir(texel(vol, a, 2, 2, 2), dpdu, 1e-5);
    assert_dir(texel(vol, b, 2, 2, 2), gradu, 1e-5);
    free(a);
    free(b);
    vb_volume_free(vol);
    /* u and v parallel: dP/du undefined, grad u used and counted */
    linear p = {{1, 0, 0}, {2, 0, 0}, 0, 0};
    vol = make_volume(&identity, 4, linear_field, &p, NULL);
    vb_bake_stats st;
    a = bake(vol, NULL, &st);
    assert_int_equal(st.dpdu_fallback, 64);
    double ex[3] = {1, 0, 0};
    assert_dir(texel(vol, a, 1, 1, 1), ex, 1e-5);
    free(a);
    vb_volume_free(vol);
}

/* inactive texels are (0,0,0,0) and are not counted */
static void inactive_skipped(void** state)
{
    (void)state;
    linear l = {{1, 0, 0}, {0, 1, 0}, 0, 0};
    vb_volume* vol = make_volume(&identity, 4, linear_field, &l, NULL);
    vb_volume_clear_active(vol);
    vb_brick* b = vb_volume_brick(vol, 0);
    b->active[0] = 1; /* texel (0,0,0) only */
    vb_bake_stats st;
    float none[4];
    assert_int_equal(vb_tangents_bake(vol, NULL, none, &st, NULL), VB_E_USAGE); /* bits changed in place */
    vb__volume_rank_tangents(vol);
    float* out = bake(vol, NULL, &st);
    assert_int_equal(st.baked, 1);
    const float* t = texel(vol, out, 1, 1, 1);
    assert_true(t[0] == 0 && t[3] == 0);
    free(out);
    vb_volume_free(vol);
}

/* ---- the float fast path against the double path (src/core/tangent_math.h)
 * Random smooth nonlinear fields (sums of sines on a linear part), zones cut by smooth
 * surfaces, random anisotropic transforms and smooth unit normals: vb_tangents_bake
 * (fast path on every interior row) against vb__tangents_bake_general (every texel in
 * double).  They must agree: the same counts (the fast path's margin means it never keeps
 * a texel the double path would decide otherwise), the same handedness everywhere, and
 * directions within float rounding: at most FAST_TOL_DEG anywhere (the float bound next
 * to the sin^2 thresholds, where it keeps texels down to sin = 1.4e-3: 13 float ulps /
 * 1.4e-3 rad = 0.031 degrees; 0.002 measured), and no more than one texel in 1000 over
 * 1e-4 degrees (122 of 663552 measured: the ill-conditioned ones).  A change to one
 * path's formula (a difference, the dP/du combination, the projection, the sign of w)
 * moves most texels by far more. */
#define FAST_TOL_DEG 0.05

static uint64_t g_rng;
static double rnd(void) /* [-1, 1) */
{
    g_rng = g_rng * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(g_rng >> 11) * 0x1p-52 - 1.0;
}

typedef struct smooth_field {
    double lin[2][3];
    double amp[2][4], freq[2][4][3], phase[2][4];
    double zone_freq[3], zone_phase;
} smooth_field;

static double smooth_eval(const double p[3], int which, void* user)
{
    const smooth_field* f = (const smooth_field*)user;
    double r = f->lin[which][0] * p[0] + f->lin[which][1] * p[1] + f->lin[which][2] * p[2];
    for (int k = 0; k < 4; ++k)
        r += f->amp[which][k] * sin(f->freq[which][k][0] * p[0] + f->freq[which][k][1] * p[1] +
                                    f->freq[which][k][2] * p[2] + f->phase[which][k]);
    return r;
}

static smooth_field g_field;
static int32_t smooth_zone(int i, int j, int k)
{
    /* 4 zones: two smooth cuts (an irregular seam layout, with one-sided texels) */
    double a = sin(g_field.zone_freq[0] * i + g_field.zone_phase) + 0.3 * cos(g_field.zone_freq[1] * j);
    double b = cos(g_field.zone_freq[2] * k + 0.5 * g_field.zone_phase) + 0.2 * sin(0.3 * i);
    return 1 + (a > 0.2) + 2 * (b > 0.0);
}

static void random_case(int n, vb_affine* xf)
{
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            xf->a[3 * r + c] = (r == c ? 1.0 : 0.0) + 0.35 * rnd();
    for (int c = 0; c < 3; ++c)
        xf->b[c] = 10.0 * rnd();
    double s = 0.5 + 0.4 * rnd();
    for (int i = 0; i < 9; ++i)
        xf->a[i] *= s;
    for (int w = 0; w < 2; ++w) {
        for (int c = 0; c < 3; ++c)
            g_field.lin[w][c] = rnd() * 0.2 + (c == w ? 0.1 : 0.0);
        for (int k = 0; k < 4; ++k) {
            g_field.amp[w][k] = 0.5 * rnd();
            for (int c = 0; c < 3; ++c)
                g_field.freq[w][k][c] = 0.3 * rnd() * 8.0 / n * 2.0;
            g_field.phase[w][k] = 3.0 * rnd();
        }
    }
    for (int c = 0; c < 3; ++c)
        g_field.zone_freq[c] = 0.25 + 0.1 * rnd();
    g_field.zone_phase = 3.0 * rnd();
}

/* smooth unit normals, rounded to float as the active set stores them (scale 1), or
 * scaled (scale != 1: outside the contract) */
static void set_normals(vb_volume* vol, double scale)
{
    assert_true(vb__volume_alloc_normals(vol));
    for (size_t bi = 0; bi < vb_volume_brick_count(vol); ++bi) {
        vb_brick* b = vb_volume_brick(vol, bi);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            double p[3] = {b->origin[0] + (s & 7), b->origin[1] + ((s >> 3) & 7), b->origin[2] + (s >> 6)};
            double nv[3] = {sin(0.2 * p[1]) + 0.3, cos(0.15 * p[2]) - 0.2, 0.8 + 0.4 * sin(0.1 * p[0])};
            double l = sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
            float* n = vb_brick_normal(b, s); /* the active texels' */
            for (int c = 0; n && c < 3; ++c)
                n[c] = (float)(scale * (float)(nv[c] / l));
        }
    }
}

/* the largest angle between the two bakes, asserting equal counts and handedness */
static uint64_t g_over_1e4; /* texels more than 1e-4 degrees apart */
static double compare_paths(const vb_volume* vol, const vb_bake_options* o, uint64_t* bits_differ)
{
    size_t size = vb_tangents_size(vol);
    float* fast = (float*)malloc(size * sizeof(float));
    float* gen = (float*)malloc(size * sizeof(float));
    vb_bake_stats sf, sg;
    assert_int_equal(vb_tangents_bake(vol, o, fast, &sf, NULL), VB_OK);
    assert_int_equal(vb__tangents_bake_general(vol, o, gen, &sg, NULL), VB_OK);
    assert_int_equal(sf.baked, sg.baked);
    assert_int_equal(sf.one_sided, sg.one_sided);
    assert_int_equal(sf.degenerate, sg.degenerate);
    assert_int_equal(sf.dpdu_fallback, sg.dpdu_fallback);
    assert_int_equal(sf.orthogonalized, sg.orthogonalized);
    assert_int_equal(sf.handedness_negative, sg.handedness_negative);
    double worst = 0.0;
    for (size_t i = 0; i < size; i += 4) {
        assert_true(fast[i + 3] == gen[i + 3]);
        if (gen[i + 3] == 0.0f)
            continue;
        double a[3] = {fast[i], fast[i + 1], fast[i + 2]}, b[3] = {gen[i], gen[i + 1], gen[i + 2]};
        double d = unit_angle_deg(a, b);
        worst = d > worst ? d : worst;
        g_over_1e4 += d > 1e-4;
        *bits_differ += memcmp(&fast[i], &gen[i], 3 * sizeof(float)) != 0;
    }
    free(fast);
    free(gen);
    return worst;
}

static void fast_path_agrees(void** state)
{
    (void)state;
    g_rng = 20261215;
    double worst = 0.0;
    uint64_t differ = 0, texels = 0;
    for (int c = 0; c < 6; ++c) {
        int n = 24;
        vb_affine xf;
        random_case(n, &xf);
        vb_volume* vol = make_volume(&xf, n, smooth_eval, &g_field, smooth_zone);
        if (c & 1)
            set_normals(vol, 1.0);
        for (int v = 0; v < 8; ++v) {
            vb_bake_options o = {0};
            o.threads = 2;
            o.tangent = v & 1 ? VB_TANGENT_GRADU : VB_TANGENT_DPDU;
            o.uv_origin = v & 2 ? VB_UV_BOTTOM_LEFT : VB_UV_TOP_LEFT;
            o.orthogonalize = v & 4 ? VB_ORTHO_OFF : VB_ORTHO_AUTO;
            o.seam_order = 1 + (c + v) % 3;
            double d = compare_paths(vol, &o, &differ);
            worst = d > worst ? d : worst;
            texels += (uint64_t)n * n * n;
        }
        vb_volume_free(vol);
    }
    print_message("fast vs double path: %g deg at most, %llu texels over 1e-4 deg, %llu of %llu not bit-equal\n", worst,
                  (unsigned long long)g_over_1e4, (unsigned long long)differ, (unsigned long long)texels);
    assert_true(worst <= FAST_TOL_DEG);
    assert_true(g_over_1e4 <= texels / 1000);
    assert_true(differ > texels / 100); /* the fast path did run: float rounding shows */
}

#ifdef LIB_NDEBUG
/* Outside the contract (a normal of length 2 or 0.5; debug builds assert instead): the
 * fast path hands such lanes to the double path, which normalizes, so the two agree (they
 * were 71.6 degrees apart on one probe). */
static void fast_path_non_unit_normal(void** state)
{
    (void)state;
    g_rng = 7;
    static const double scales[2] = {2.0, 0.5};
    for (int c = 0; c < 2; ++c) {
        vb_affine xf;
        random_case(16, &xf);
        vb_volume* vol = make_volume(&xf, 16, smooth_eval, &g_field, smooth_zone);
        set_normals(vol, scales[c]);
        vb_bake_options o = {0};
        uint64_t differ = 0;
        double worst = compare_paths(vol, &o, &differ);
        print_message("non-unit normals (x%g): %g deg at most, %llu texels not bit-equal\n", scales[c], worst,
                      (unsigned long long)differ);
        assert_true(worst <= FAST_TOL_DEG);
        vb_volume_free(vol);
    }
}
#endif

/* ---- every kernel against the scalar reference, bit for bit (issue 13)
 * vb__tangents_bake_kernel runs the bake with each kernel (vb_internal.h): the scalar
 * reference (bake_row_fast), the vector one for the baseline ISA, the AVX2 one where the
 * CPU has it, and the default.  Random smooth and staircase fields (exact zero and -0
 * differences), 4 zones with seams, holes (absent texels) and inactive texels, grids not
 * a multiple of 8 (absent neighbour bricks), random anisotropic transforms, unit normals
 * on some texels only or non-unit ones, every option, 1 and 2 threads: the tangents, the
 * counts and every packing's bytes must be identical. */
static double g_step; /* > 0: the field rounded to multiples of it (staircase) */
static double step_eval(const double p[3], int which, void* user)
{
    double r = smooth_eval(p, which, user);
    if (g_step > 0.0) {
        r = floor(r / g_step) * g_step;
        if (r == 0.0 && which == 0)
            r = -0.0; /* the sign of a zero must come through every path the same */
    }
    return r;
}

/* The scalar reference kernel's tangents (ref) and counts (sr) of vol under o; every other
 * kernel this CPU has must give the same bytes and counts (and, with packed, the same packed
 * bytes in every format). */
static void kernels_match_reference(const vb_volume* vol, const vb_bake_options* o, float* ref, float* got, size_t size,
                                    vb_bake_stats* sr, int packed)
{
    assert_int_equal(vb__tangents_bake_kernel(vol, o, ref, sr, VB__KERNEL_SCALAR, NULL), VB_OK);
    for (int k = VB__KERNEL_SIMD; k <= VB__KERNEL_BEST; ++k) {
        if (!vb__kernel_available(k))
            continue;
        vb_bake_stats sk;
        memset(got, 0xa5, size * sizeof(float));
        assert_int_equal(vb__tangents_bake_kernel(vol, o, got, &sk, k, NULL), VB_OK);
        assert_memory_equal(&sk, sr, sizeof(*sr));
        assert_memory_equal(got, ref, size * sizeof(float));
        for (size_t i = 0; packed && i < size; i += 4)
            for (int f = 0; f < VB_FORMAT_COUNT; ++f) {
                uint8_t pr[16], pk[16];
                vb_pack_texel((vb_format)f, &ref[i], pr);
                vb_pack_texel((vb_format)f, &got[i], pk);
                assert_memory_equal(pr, pk, vb_format_get((vb_format)f)->bytes);
            }
    }
}

static void kernels_bit_identical(void** state)
{
    (void)state;
    g_rng = 13;
    uint64_t texels = 0, baked = 0;
    for (int c = 0; c < 24; ++c) {
        int n = (int[]){13, 24, 21, 17}[c % 4];
        vb_affine xf;
        random_case(n, &xf);
        g_step = c % 3 == 2 ? 0.02 : 0.0;
        vb_volume* vol = make_volume(&xf, n, step_eval, &g_field, c % 5 == 4 ? NULL : smooth_zone);
        /* holes, inactive texels, no normal (the normals follow the active bits: set after) */
        const size_t nb = vb_volume_brick_count(vol);
        uint64_t* no_normal = (uint64_t*)calloc(8 * nb + 1, sizeof(uint64_t));
        for (size_t bi = 0; bi < nb; ++bi) {
            vb_brick* b = vb_volume_brick(vol, bi);
            for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
                double r = rnd();
                if ((bi + (size_t)c) % 3 == 0)
                    continue; /* a third of the bricks whole: the kernels' one-zone bricks (uniform_rows) */
                if (r > 0.97)
                    b->zone[s] = 0;
                else if (r < -0.95)
                    b->active[s >> 6] &= ~((uint64_t)1 << (s & 63));
                else if (r < -0.9)
                    no_normal[8 * bi + (s >> 6)] |= (uint64_t)1 << (s & 63);
            }
        }
        if (c % 4 != 0)
#ifdef LIB_NDEBUG
            set_normals(vol, c % 8 == 7 ? 2.0 : 1.0); /* outside the contract: release builds only */
#else
            set_normals(vol, 1.0); /* debug builds assert the contract (unit normals) */
#endif
        for (size_t bi = 0; bi < nb; ++bi)
            for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
                float* n = vb_brick_normal(vb_volume_brick(vol, bi), s);
                if (n && ((no_normal[8 * bi + (s >> 6)] >> (s & 63)) & 1))
                    n[0] = n[1] = n[2] = 0.0f;
            }
        free(no_normal);
        vb__volume_rank_tangents(vol); /* the active bits changed in place */
        size_t size = vb_tangents_size(vol);
        float* ref = (float*)malloc(size * sizeof(float));
        float* got = (float*)malloc(size * sizeof(float));
        for (int v = 0; v < 6; ++v) {
            vb_bake_options o = {0};
            uint64_t bits = g_rng >> 20;
            o.threads = 1 + (int)(bits & 1);
            o.tangent = bits & 2 ? VB_TANGENT_GRADU : VB_TANGENT_DPDU;
            o.uv_origin = bits & 4 ? VB_UV_BOTTOM_LEFT : VB_UV_TOP_LEFT;
            o.orthogonalize = bits & 8 ? VB_ORTHO_OFF : VB_ORTHO_AUTO;
            o.fill = bits & 16 ? VB_FILL_NONE : VB_FILL_NEIGHBORS;
            o.zone_unaware = (bits & 0xe0) == 0xe0;
            o.seam_order = (int[]){1, 2, VB_SEAM_LSQ}[(bits >> 8) % 3];
            rnd();
            vb_bake_stats sr;
            kernels_match_reference(vol, &o, ref, got, size, &sr, 1);
            texels += (uint64_t)n * n * n;
            baked += sr.baked;
        }
        free(ref);
        free(got);
        vb_volume_free(vol);
    }
    g_step = 0.0;
    print_message("kernels: %llu texels, %llu baked, bit-identical to the scalar reference (avx2: %s, avx512: %s)\n",
                  (unsigned long long)texels, (unsigned long long)baked,
                  vb__kernel_available(VB__KERNEL_AVX2) ? "run" : "not on this CPU",
                  vb__kernel_available(VB__KERNEL_AVX512) ? "run" : "not on this CPU");
}

/* One-zone bricks (the kernels' uniform_rows, which tests a row's lanes 0 and 7 against
 * bit masks of the x neighbours' facing columns) between x neighbours whose facing columns
 * x = 0 and x = 7 hold, texel by texel at random, the zone, another zone or a hole, and
 * whose y and z faces do the same: every kernel must give the scalar reference's bytes and
 * counts, zone-aware and zone-unaware, for every row of every slice. */
static int32_t g_column_seed;
static int32_t column_zone(int i, int j, int k)
{
    const int bx = i >> 3, x = i & 7;
    if (!(bx & 1) || (x != 0 && x != 7 && (j & 7) != 0 && (j & 7) != 7 && (k & 7) != 0 && (k & 7) != 7))
        return 1; /* the uniform bricks (even bx), and the odd ones' inside */
    uint32_t h =
        ((uint32_t)i * 73856093u) ^ ((uint32_t)j * 19349663u) ^ ((uint32_t)k * 83492791u) ^ (uint32_t)g_column_seed;
    h *= 2654435761u;
    const uint32_t r = h >> 28; /* 0..15: mostly the zone, now and then another or none */
    return r < 11 ? 1 : r < 14 ? 2 : 0;
}

static void kernels_uniform_bricks_columns(void** state)
{
    (void)state;
    g_rng = 2026;
    uint64_t uniform_texels = 0;
    for (int c = 0; c < 6; ++c) {
        const int n = 40; /* 5 bricks along x: uniform ones at bx 0, 2, 4 */
        vb_affine xf;
        random_case(n, &xf);
        g_column_seed = (int32_t)(g_rng >> 33);
        vb_volume* vol = make_volume(&xf, n, smooth_eval, &g_field, column_zone);
        if (c & 1)
            set_normals(vol, 1.0);
        size_t size = vb_tangents_size(vol);
        float* ref = (float*)malloc(size * sizeof(float));
        float* got = (float*)malloc(size * sizeof(float));
        for (int v = 0; v < 4; ++v) {
            vb_bake_options o = {0};
            o.threads = 1 + (v & 1);
            o.zone_unaware = v >> 1;
            o.tangent = c & 2 ? VB_TANGENT_GRADU : VB_TANGENT_DPDU;
            vb_bake_stats sr;
            kernels_match_reference(vol, &o, ref, got, size, &sr, 0);
        }
        uniform_texels += (uint64_t)3 * 8 * n * n;
        free(ref);
        free(got);
        vb_volume_free(vol);
    }
    print_message("uniform bricks beside random x columns: %llu texels, bit-identical\n",
                  (unsigned long long)uniform_texels);
}

/* The normals are 3 floats an active texel (vb_brick_normal): a grown active set moves
 * them to their new ranks (new texels (0,0,0)); bricks without an active texel come last,
 * each part in its order, and keep their normals; the zeroed bake equals the plain one. */
static void normals_follow_active_ranks(void** state)
{
    (void)state;
    vb_volume* vol = NULL;
    assert_int_equal(vb_volume_create(&identity, &vol, NULL), VB_OK);
    for (int k = 0; k < 24; ++k) /* 3 bricks along z; the middle one gets no active texel */
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i)
                assert_true(vb_volume_set(vol, i, j, k, 0.1f * (float)i, 0.1f * (float)j + 0.01f * (float)k, 1));
    vb_volume_sort_bricks(vol);
    for (size_t bi = 0; bi < 3; bi += 2)
        for (int s = 0; s < VB_BRICK_TEXELS; s += 3)
            VB_ACTIVE_SET(vb_volume_brick(vol, bi), s);
    assert_true(vb__volume_alloc_normals(vol));
    assert_null(vb_volume_brick(vol, 1)->normal);
    assert_null(vb_brick_normal(vb_volume_brick(vol, 0), 1)); /* not active */
    for (size_t bi = 0; bi < 3; bi += 2)
        for (int s = 0; s < VB_BRICK_TEXELS; s += 3)
            vb_brick_normal(vb_volume_brick(vol, bi), s)[2] = 1.0f + (float)s; /* tells the slot */
    uint64_t grow[8] = {0};
    for (int s = 1; s < VB_BRICK_TEXELS; s += 5)
        grow[s >> 6] |= (uint64_t)1 << (s & 63);
    assert_true(vb__volume_grow_active(vol, 0, grow));
    vb__volume_rank_tangents(vol);
    const vb_brick* b = vb_volume_brick_const(vol, 0);
    for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
        const float* n = vb_brick_normal(b, s);
        if (s % 3 == 0)
            assert_true(n && n[2] == 1.0f + (float)s);
        else if (s % 5 == 1)
            assert_true(n && n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f);
        else
            assert_null(n);
    }
    vb_bake_options opt = {0};
    float* plain = bake(vol, &opt, NULL);
    const vb_brick *first = vb_volume_brick_const(vol, 0), *last = vb_volume_brick_const(vol, 2);
    float* before = (float*)calloc(4 * 3 * VB_BRICK_TEXELS, sizeof(float)); /* in slot order */
    for (size_t bi = 0; bi < 3; ++bi)
        for (int s = 0; s < VB_BRICK_TEXELS; ++s)
            memcpy(&before[4 * (VB_BRICK_TEXELS * bi + (size_t)s)], unit_tangent(vol, plain, bi, s), 4 * sizeof(float));
    assert_true(vb__volume_sort_active_first(vol));
    assert_ptr_equal(vb_volume_brick_const(vol, 0), first);
    assert_ptr_equal(vb_volume_brick_const(vol, 1), last);
    assert_int_equal(vb_volume_brick_const(vol, 2)->origin[2], 8);
    assert_ptr_equal(vb_volume_brick_find(vol, 0, 0, 20), last);
    assert_true(vb_brick_normal(last, 3) && vb_brick_normal(last, 3)[2] == 4.0f);
    const size_t n = vb_tangents_size(vol);
    float* zeroed = (float*)calloc(n, sizeof(float));
    vb_bake_stats st;
    assert_int_equal(vb__tangents_bake_zeroed(vol, &opt, zeroed, &st, NULL), VB_OK);
    /* the same texels, the bricks reordered: 0 -> 0, 2 -> 1, 1 (none) -> 2, without room */
    static const size_t was[3] = {0, 2, 1};
    for (size_t bi = 0; bi < 3; ++bi)
        for (int s = 0; s < VB_BRICK_TEXELS; ++s)
            assert_memory_equal(unit_tangent(vol, zeroed, bi, s), &before[4 * (VB_BRICK_TEXELS * was[bi] + (size_t)s)],
                                4 * sizeof(float));
    assert_true(n == 4 * (vb_volume_brick_const(vol, 1)->tangent_base + (VB_BRICK_TEXELS + 2) / 3));
    free(before);
    free(zeroed);
    free(plain);
    vb_volume_free(vol);
}

/* The tangents are 4 floats an active texel, brick after brick, each brick's in slot order
 * (vb_brick_tangent, issue 13): whole, empty and partly active bricks (random bits, rows of
 * every kind); the bake writes exactly that room (a guard past it stays), no texel that is
 * not active has any, the row accessor agrees with the texel one, the kernels agree. */
static void tangents_follow_active_ranks(void** state)
{
    (void)state;
    linear l = {{1, 0.2, 0}, {0, 1, 0.3}, 0, 0};
    vb_volume* vol = make_volume(&identity, 32, linear_field, &l, NULL);
    g_rng = 99;
    const size_t nb = vb_volume_brick_count(vol);
    for (size_t bi = 0; bi < nb; ++bi) {
        vb_brick* b = vb_volume_brick(vol, bi);
        const int kind = (int)(bi % 4); /* 0 whole, 1 empty, 2 and 3 random */
        for (int w = 0; w < VB_BRICK_TEXELS / 64; ++w)
            b->active[w] = kind == 0 ? ~(uint64_t)0 : 0;
        for (int s = 0; kind >= 2 && s < VB_BRICK_TEXELS; ++s)
            if (rnd() > (kind == 2 ? 0.6 : -0.6))
                b->active[s >> 6] |= (uint64_t)1 << (s & 63);
    }
    vb__volume_rank_tangents(vol);
    const size_t n = vb_tangents_size(vol);
    float* t = (float*)malloc((n + 4) * sizeof(float));
    const float guard[4] = {-7.0f, -7.0f, -7.0f, -7.0f};
    memcpy(t + n, guard, sizeof(guard));
    vb_bake_stats st;
    assert_int_equal(vb_tangents_bake(vol, NULL, t, &st, NULL), VB_OK);
    assert_memory_equal(t + n, guard, sizeof(guard));
    size_t rank = 0;
    for (size_t bi = 0; bi < nb; ++bi) {
        const vb_brick* b = vb_volume_brick_const(vol, bi);
        for (int s0 = 0; s0 < VB_BRICK_TEXELS; s0 += VB_BRICK_DIM) {
            float row[4 * VB_BRICK_DIM];
            const float* r = vb_brick_row_tangents(t, b, s0, row);
            assert_true(!r == !((b->active[s0 >> 6] >> (s0 & 63)) & 0xffu));
            for (int s = s0; s < s0 + VB_BRICK_DIM; ++s) {
                const float* ts = vb_brick_tangent(t, b, s);
                if (!VB_ACTIVE_GET(b, s)) {
                    assert_null(ts);
                    if (r)
                        assert_true(r[4 * (s - s0)] == 0.0f && r[4 * (s - s0) + 3] == 0.0f);
                    continue;
                }
                assert_ptr_equal(ts, t + 4 * rank++);
                assert_true(ts[3] == 1.0f || ts[3] == -1.0f); /* every active texel baked */
                assert_memory_equal(&r[4 * (s - s0)], ts, 4 * sizeof(float));
            }
        }
    }
    assert_true(4 * rank == n && st.baked == rank);
    float* ref = (float*)malloc((n + 4) * sizeof(float));
    assert_int_equal(vb__tangents_bake_general(vol, NULL, ref, &st, NULL), VB_OK);
    for (size_t i = 0; i < n; ++i)
        assert_near(ref[i], t[i], 1e-5);
    free(ref);
    free(t);
    vb_volume_free(vol);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(linear_one_zone),
        cmocka_unit_test(transforms_exact),
        cmocka_unit_test(seam_each_axis),
        cmocka_unit_test(zone_unaware_is_wrong_at_seams),
        cmocka_unit_test(seam_order_on_quadratic),
        cmocka_unit_test(seam_order_accuracy),
        cmocka_unit_test(missing_component),
        cmocka_unit_test(fill_from_neighbours),
        cmocka_unit_test(isolated_zones_unresolved),
        cmocka_unit_test(zero_gradient_fallback),
        cmocka_unit_test(nan_inf_are_empty),
        cmocka_unit_test(handedness_mirror),
        cmocka_unit_test(orthogonalize),
        cmocka_unit_test(deterministic_threads),
        cmocka_unit_test(offset_and_scale_invariance),
        cmocka_unit_test(dpdu_vs_gradu),
        cmocka_unit_test(inactive_skipped),
        cmocka_unit_test(fast_path_agrees),
        cmocka_unit_test(kernels_bit_identical),
        cmocka_unit_test(kernels_uniform_bricks_columns),
#ifdef LIB_NDEBUG
        cmocka_unit_test(fast_path_non_unit_normal),
        cmocka_unit_test(normals_follow_active_ranks),
        cmocka_unit_test(tangents_follow_active_ranks),
#endif
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
