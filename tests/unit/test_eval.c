/* This file is part of volbake; see vb.h for version/license details */
/* vb_eval_memory (SPEC §6 `eval`) on hand-made inputs whose answer is known: a flat
 * quad inside an 8x8x4 grid with index = world, textures filled per texel. */
#include "unit.h"
#include "core/border.h"

#define NX 8
#define NY 8
#define NZ 4
#define PLANE_Z 1.5 /* between texel layers 1 and 2: the points' voxels are layer 1 */
#define DEG (180.0 / 3.14159265358979323846)

typedef void (*texel_fn)(int i, int j, int k, float t[4]);
typedef int32_t (*zone_fn)(int i, int j, int k);

static int32_t zone_one(int i, int j, int k)
{
    (void)i, (void)j, (void)k;
    return 1;
}

/* zone 1 for i < 4, zone 2 for i >= 4: a cut on the voxel mid-plane x = 3.5 */
static int32_t zone_halves(int i, int j, int k)
{
    (void)j, (void)k;
    return i < 4 ? 1 : 2;
}

static vb_volume* make_grid(zone_fn zone)
{
    vb_affine id = {{1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}};
    vb_volume* vol = NULL;
    assert_int_equal(vb_volume_create(&id, &vol, NULL), VB_OK);
    for (int k = 0; k < NZ; ++k)
        for (int j = 0; j < NY; ++j)
            for (int i = 0; i < NX; ++i)
                assert_true(vb_volume_set(vol, i, j, k, (float)i / NX, 1.0f - (float)j / NY, zone(i, j, k)));
    vb_volume_sort_bricks(vol);
    return vol;
}

static vb_texture* make_texture(vb_format f, texel_fn fill)
{
    vb_texture* tex = (vb_texture*)vb_calloc(1, sizeof(vb_texture));
    assert_non_null(tex);
    const vb_format_info* fi = vb_format_get(f);
    tex->format = f;
    tex->dims[0] = NX, tex->dims[1] = NY, tex->dims[2] = NZ;
    tex->data_bytes = (size_t)NX * NY * NZ * fi->bytes;
    tex->data = (uint8_t*)vb_malloc(tex->data_bytes);
    assert_non_null(tex->data);
    tex->index_to_world = (vb_affine){{1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}};
    assert_true(vb_world_to_texture(&tex->index_to_world, tex->index_min, tex->dims, tex->world_to_texture));
    for (int k = 0; k < NZ; ++k)
        for (int j = 0; j < NY; ++j)
            for (int i = 0; i < NX; ++i) {
                float t[4];
                fill(i, j, k, t);
                vb_pack_texel(f, t, tex->data + ((size_t)(k * NY + j) * NX + i) * fi->bytes);
            }
    return tex;
}

typedef struct quad {
    double x0, x1;    /* x range; y in [1.25, 5.75] */
    float tangent[4]; /* TANGENT of its four vertices */
    int mirror_uv;    /* u = 1 - x/8 instead of x/8 */
    double skew;      /* u += skew * y / 8 */
} quad;

/* Quads at z = PLANE_Z facing +z, each two triangles with its own four vertices, uv
 * u = x/8 (+ skew y/8), v = 1 - y/8 (glTF: v grows down, y up). */
static vb_mesh* make_mesh(const quad* q, int count)
{
    vb_mesh* m = NULL;
    assert_int_equal(vb_mesh_create(4 * (size_t)count, 2 * (size_t)count, 1, 1, 1, &m, NULL), VB_OK);
    for (int n = 0; n < count; ++n) {
        double xs[4] = {q[n].x0, q[n].x1, q[n].x1, q[n].x0}, ys[4] = {1.25, 1.25, 5.75, 5.75};
        for (int v = 0; v < 4; ++v) {
            size_t i = 4 * (size_t)n + v;
            m->positions[3 * i] = (float)xs[v];
            m->positions[3 * i + 1] = (float)ys[v];
            m->positions[3 * i + 2] = (float)PLANE_Z;
            m->normals[3 * i + 2] = 1.0f;
            double u = xs[v] / 8.0;
            m->texcoords[2 * i] = (float)((q[n].mirror_uv ? 1.0 - u : u) + q[n].skew * ys[v] / 8.0);
            m->texcoords[2 * i + 1] = (float)(1.0 - ys[v] / 8.0);
            memcpy(&m->tangents[4 * i], q[n].tangent, sizeof(q[n].tangent));
        }
        uint32_t b = 4 * (uint32_t)n, tri[6] = {b, b + 1, b + 2, b, b + 2, b + 3};
        memcpy(&m->indices[6 * (size_t)n], tri, sizeof(tri));
    }
    m->primitives[0].triangle_count = 2 * (uint32_t)count;
    m->primitives[0].flags = VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED;
    return m;
}

static vb_eval_report run(const vb_mesh* m, const vb_volume* g, const vb_texture* t, const vb_eval_options* opt)
{
    vb_eval_report rep;
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_eval_memory(m, g, t, opt, &rep, &err);
    if (r != VB_OK)
        print_error("vb_eval_memory: %s\n", err.msg);
    assert_int_equal(r, VB_OK);
    return rep;
}

static vb_eval_options options(uint64_t samples)
{
    vb_eval_options o;
    memset(&o, 0, sizeof(o));
    o.samples = samples;
    o.threads = 2;
    return o;
}

static void fill_x(int i, int j, int k, float t[4])
{
    (void)i, (void)j, (void)k;
    t[0] = 1, t[1] = 0, t[2] = 0, t[3] = 1;
}

static void fill_rotated(int i, int j, int k, float t[4]) /* 3 degrees about z */
{
    (void)i, (void)j, (void)k;
    t[0] = (float)cos(3.0 / DEG), t[1] = (float)sin(3.0 / DEG), t[2] = 0, t[3] = 1;
}

static void fill_tilted(int i, int j, int k, float t[4]) /* (1,0,1)/sqrt 2: x once made orthogonal to +z */
{
    (void)i, (void)j, (void)k;
    t[0] = (float)(1 / sqrt(2.0)), t[1] = 0, t[2] = (float)(1 / sqrt(2.0)), t[3] = 1;
}

static void fill_normal(int i, int j, int k, float t[4]) /* along the shading normal: undefined */
{
    (void)i, (void)j, (void)k;
    t[0] = 0, t[1] = 0, t[2] = 1, t[3] = 1;
}

static void fill_mirror(int i, int j, int k, float t[4]) /* +x, w = +1 in zone 1; -x, w = -1 in zone 2 */
{
    (void)j, (void)k;
    float s = i < 4 ? 1.0f : -1.0f;
    t[0] = s, t[1] = 0, t[2] = 0, t[3] = s;
}

static const quad g_plain = {1.25, 5.75, {1, 0, 0, 1}, 0, 0.0};

/* The texture holds the reference itself: every figure is 0, everything interior. */
static void constant_field_exact(void** state)
{
    (void)state;
    vb_volume* g = make_grid(zone_one);
    vb_mesh* m = make_mesh(&g_plain, 1);
    for (int f = 0; f < VB_FORMAT_COUNT; ++f) {
        vb_texture* t = make_texture((vb_format)f, fill_x);
        vb_eval_options o = options(5000);
        vb_eval_report r = run(m, g, t, &o);
        assert_int_equal(r.samples, 5000); /* area samples only (the default) */
        assert_int_equal(r.area_samples, 5000);
        assert_int_equal(r.vertex_samples, 0);
        assert_int_equal(r.outside, 0);
        assert_int_equal(r.gpu.interior.samples, 5000);
        assert_int_equal(r.gpu.near_seam.samples, 0);
        assert_int_equal(r.gpu.all.measured, 5000);
        /* rgb10a2 has no exact 0 (UNORM c / 1023 * 2 - 1): 0.08 deg off +x; rgba8u
         * (c / 255 * 2 - 1): atan(sqrt(2) / 255) = 0.32 deg */
        double tol = f == VB_FORMAT_RGB10A2 ? 0.1 : (f == VB_FORMAT_RGBA8U ? 0.33 : 1e-6);
        assert_true(r.gpu.all.max_deg < tol);
        assert_true(r.zone_aware.all.max_deg < tol);
        assert_true(r.gpu.all.handedness_agreement == 1.0);
        assert_int_equal(r.gpu.all.nan, 0);
        assert_true(isnan(r.gpu.near_seam.mean_deg)); /* no sample: undefined, not 0 */
        assert_near(r.area, 4.5 * 4.5, 1e-9);
        assert_true(r.coherent.all.max_deg < tol); /* one chart: the trilinear fetch */
        assert_int_equal(r.has_baseline, 0);       /* --ref tangents: no baseline row */
        vb_eval_options ov = o;
        ov.sample_vertices = 1; /* one sample a vertex, no area samples */
        vb_eval_report rv = run(m, g, t, &ov);
        assert_int_equal(rv.samples, 4);
        assert_int_equal(rv.area_samples, 0);
        assert_int_equal(rv.vertex_samples, 4);
        vb_texture_free(t);
    }
    vb_mesh_free(m);
    vb_volume_free(g);
}

/* A texture rotated by 3 degrees reads 3 degrees at every sample, p50 to max. */
static void known_angle(void** state)
{
    (void)state;
    vb_volume* g = make_grid(zone_one);
    vb_mesh* m = make_mesh(&g_plain, 1);
    vb_texture* t = make_texture(VB_FORMAT_RGBA32F, fill_rotated);
    vb_eval_options o = options(2000);
    vb_eval_report r = run(m, g, t, &o);
    assert_near(r.gpu.all.mean_deg, 3.0, 1e-5);
    assert_near(r.gpu.all.p50_deg, 3.0, 1e-5);
    assert_near(r.gpu.all.p99_deg, 3.0, 1e-5);
    assert_near(r.gpu.all.max_deg, 3.0, 1e-5);
    assert_near(r.zone_aware.all.mean_deg, 3.0, 1e-5);
    vb_texture_free(t);
    vb_mesh_free(m);
    vb_volume_free(g);
}

/* SPEC §6: the evaluated tangent is made orthogonal to the shading normal first;
 * a tangent along the normal is undefined: counted as nan, never a crash.  The zone-aware
 * variant scores it 90 deg instead (a wrong tangent it fetched, issue 14: eval_fetch.c). */
static void orthogonalized_and_nan(void** state)
{
    (void)state;
    vb_volume* g = make_grid(zone_one);
    vb_mesh* m = make_mesh(&g_plain, 1);
    vb_texture* t = make_texture(VB_FORMAT_RGBA16F, fill_tilted);
    vb_eval_options o = options(1000);
    vb_eval_report r = run(m, g, t, &o);
    assert_true(r.gpu.all.max_deg < 1e-3);
    vb_texture_free(t);
    t = make_texture(VB_FORMAT_RGBA32F, fill_normal);
    r = run(m, g, t, &o);
    assert_int_equal(r.gpu.all.nan, r.samples);
    assert_int_equal(r.zone_aware.all.nan, 0);
    assert_int_equal(r.zone_aware.all.measured, r.samples);
    assert_near(r.zone_aware.all.mean_deg, 90.0, 1e-12);
    assert_int_equal(r.gpu.all.measured, 0);
    assert_true(isnan(r.gpu.all.mean_deg) && isnan(r.gpu.all.handedness_agreement));
    vb_texture_free(t);
    vb_mesh_free(m);
    vb_volume_free(g);
}

/* Area outside the texture box is not sampled but reported (area_outside); points inside
 * but near the grid's edge are near_seam (their voxel's face neighbour is a gap voxel). */
static void outside_and_edges(void** state)
{
    (void)state;
    vb_volume* g = make_grid(zone_one);
    quad q = {1.25, 12.0, {1, 0, 0, 1}, 0, 0.0}; /* the texture ends at x = 8 (texel 7 + 0.5 clamp) */
    vb_mesh* m = make_mesh(&q, 1);
    vb_texture* t = make_texture(VB_FORMAT_RGBA8, fill_x);
    vb_eval_options o = options(20000);
    vb_eval_report r = run(m, g, t, &o);
    /* texture coordinates run to (7 + 0.5) / 8 * 8 = x 7.5: outside is x in (7.5, 12], a
     * share of the area known exactly (the clip is exact), and no sample falls there */
    double expect = (12.0 - 7.5) / (12.0 - 1.25);
    assert_near(r.area_outside / (r.area + r.area_outside), expect, 1e-9);
    assert_int_equal(r.outside, 0);
    assert_int_equal(r.gpu.interior.samples + r.gpu.near_seam.samples, r.samples);
    /* x in [6, 7.5]: voxel 6 has face neighbour 7, whose corners 8 are absent */
    assert_near((double)r.gpu.near_seam.samples / (double)r.area_samples, (7.5 - 6.0) / (7.5 - 1.25), 0.02);
    assert_true(r.gpu.all.max_deg < 1e-6);
    vb_texture_free(t);
    vb_mesh_free(m);
    vb_volume_free(g);
}

/* A mirror cut on the voxel mid-plane x = 3.5 (+x, w = +1 | -x, w = -1).  One trilinear
 * fetch blends exactly opposite tangents there, which stays along +-x with the right
 * sign except on the cut itself (the duplicated vertices: zero, so nan); the zone-aware
 * variant is exact everywhere, also at those vertices (same position, opposite w: each
 * goes to its triangle's side). */
static void mirror_zones(void** state)
{
    (void)state;
    vb_volume* g = make_grid(zone_halves);
    quad q[2] = {{1.25, 3.5, {1, 0, 0, 1}, 0, 0.0}, {3.5, 5.75, {-1, 0, 0, -1}, 1, 0.0}};
    vb_mesh* m = make_mesh(q, 2);
    vb_texture* t = make_texture(VB_FORMAT_RGBA32F, fill_mirror);
    vb_eval_options o = options(20000);
    o.sample_vertices = 1;
    vb_eval_report r = run(m, g, t, &o);
    assert_int_equal(r.vertex_samples, 8);
    assert_true(r.zone_aware.all.max_deg < 1e-6);
    assert_true(r.zone_aware.all.handedness_agreement == 1.0);
    assert_int_equal(r.zone_aware.all.nan, 0);
    assert_true(r.gpu.all.max_deg < 1e-6);
    assert_int_equal(r.gpu.all.nan, 4);
    assert_int_equal(r.gpu.near_seam.nan, 4);
    o.sample_vertices = 0; /* area samples from here on */
    r = run(m, g, t, &o);
    /* the coherent fetch keeps one side of the cut: exact, right handedness */
    assert_true(r.coherent.all.max_deg < 1e-6);
    assert_true(r.coherent.all.handedness_agreement == 1.0);
    /* voxel 3 (x in [3, 4)) is the gap voxel: near seam is x in [2, 5) */
    assert_near((double)r.gpu.near_seam.samples / (double)r.samples, 3.0 / 4.5, 0.02);
    /* --ref uv on the same mesh: each half's exact dP/du and w from its uv */
    o.ref = VB_EVAL_REF_UV;
    vb_eval_report u = run(m, g, t, &o);
    assert_true(u.zone_aware.all.max_deg < 1e-4);
    assert_true(u.zone_aware.all.handedness_agreement == 1.0);
    /* the baseline row: the mesh's TANGENT (+-x, w = +-1, as its uvs say) against --ref uv */
    assert_int_equal(u.has_baseline, 1);
    assert_true(u.baseline.all.max_deg < 1e-4);
    assert_true(u.baseline.all.handedness_agreement == 1.0);
    assert_int_equal(u.baseline.all.measured, u.gpu.all.measured);
    vb_texture_free(t);
    vb_mesh_free(m);
    vb_volume_free(g);
}

/* Three charts cut at x = 2.3 and x = 4.8, off the voxel mid-planes (+x | +y | -x with
 * w = -1), each texel holding its chart's tangent and, in |w| (src/core/border.c), its
 * distance to the nearest cut (clamped at 2 texels).  The coherent fetch's side score is
 * then the trilinear blend of an affine function, the signed distance to the cut, so it
 * keeps the right chart up to the cut: exact everywhere.  With w = +-1 (no side, as
 * before the side existed) it keeps the largest trilinear weight, which puts the border
 * on the voxel mid-planes x = 2.5 and 4.5: 90 degrees wrong on x in (2.3, 2.5) and
 * (4.5, 4.8). */
#define CUT_A 2.3
#define CUT_B 4.8
static int32_t zone_cuts(int i, int j, int k)
{
    (void)j, (void)k;
    return i < CUT_A ? 1 : (i < CUT_B ? 2 : 3);
}

static int g_cut_heights; /* rgba16f / rgba32f: the side with the height (layer k - PLANE_Z) */

static void cut_texel(int i, int k, int with_side, float t[4])
{
    int32_t z = zone_cuts(i, 0, 0);
    double s = fmin(fmin(fabs(i - CUT_A), fabs(i - CUT_B)), 2.0);
    float w = !with_side      ? 1.0f
              : g_cut_heights ? vb_side_height_to_w_magnitude((float)s, (float)(k - PLANE_Z))
                              : (float)(0.5 + 0.25 * s);
    t[0] = z == 1 ? 1.0f : (z == 3 ? -1.0f : 0.0f);
    t[1] = z == 2 ? 1.0f : 0.0f;
    t[2] = 0.0f;
    t[3] = z == 3 ? -w : w;
}

static void fill_cuts_side(int i, int j, int k, float t[4])
{
    (void)j;
    cut_texel(i, k, 1, t);
}

static void fill_cuts_plain(int i, int j, int k, float t[4])
{
    (void)j;
    cut_texel(i, k, 0, t);
}

static void seam_side_exact(void** state)
{
    (void)state;
    vb_volume* g = make_grid(zone_cuts);
    quad q[3] = {{1.25, CUT_A, {1, 0, 0, 1}, 0, 0.0},
                 {CUT_A, CUT_B, {0, 1, 0, 1}, 0, 0.0},
                 {CUT_B, 5.75, {-1, 0, 0, -1}, 0, 0.0}};
    vb_mesh* m = make_mesh(q, 3);
    const vb_format formats[3] = {VB_FORMAT_RGBA32F, VB_FORMAT_RGBA16F, VB_FORMAT_RGBA8};
    for (int f = 0; f < 4; ++f) {
        /* f = 3: rgba32f with the side alone, as rgba8 writes it (no height decoded) */
        g_cut_heights = f < 2;
        vb_texture* t = make_texture(f == 3 ? VB_FORMAT_RGBA32F : formats[f], fill_cuts_side);
        g_cut_heights = 0;
        vb_eval_options o = options(20000);
        o.heights = f < 2; /* volbake.wCode side+height; f = 3 as a texture whose key says side */
        vb_eval_report r = run(m, g, t, &o);
        assert_int_equal(r.heights, o.heights);
        /* rgba8 quantizes the side to 1/127 of |w| (1/32 texel), rgba16f and rgba32f to
         * 2/31 texel: the border moves by at most 1/31 texel, a sample landing there is 90
         * degrees off (2 cuts: at most 90 * 2 / 31 / 4.5 = 1.3 deg mean) */
        assert_true(r.coherent.all.mean_deg < 90.0 * 2.0 / 31.0 / 4.5);
        assert_true(r.coherent.all.handedness_agreement > 0.98);
        assert_int_equal(r.coherent.all.nan, 0);
        /* the plain trilinear fetch is unchanged by |w|: far off near the cuts */
        assert_true(r.gpu.near_seam.max_deg > 45.0);
        vb_texture_free(t);
    }
    vb_texture* t = make_texture(VB_FORMAT_RGBA32F, fill_cuts_plain);
    vb_eval_options o = options(20000);
    vb_eval_report r = run(m, g, t, &o);
    assert_true(r.coherent.all.max_deg > 80.0); /* the largest weight: the mid-planes */
    /* the share of samples in (2.3, 2.5) and (4.5, 4.8), 0.5 of 4.5 texels */
    assert_true(r.coherent.all.mean_deg > 0.5 * 90.0 * 0.5 / 4.5);
    vb_texture_free(t);
    vb_mesh_free(m);
    vb_volume_free(g);
}

/* Another sheet within a texel: the quad (chart 1, +x) at z = 1.5 and, above it, a sheet
 * of another chart (+y) at z = 2.2 that owns texel layers 2 and 3 (closer to it: 0.2
 * against 0.5); layers 0 and 1 are the quad's.  Every texel says side 2 (no border in
 * its plane), so the side alone cannot tell the sheets apart (an older eval read the
 * height code as a side a hair larger for the sheet's layer 2, and chose the sheet: 90
 * degrees off everywhere).  With heights (rgba16f, rgba32f: each texel's height over its
 * own plane, src/core/border.h) the coherent fetch drops the corners whose plane misses
 * the sample, |(corner - p) . n - h| > half a height step: layer 2's plane is 0.7 off,
 * layer 1's 0 (up to the step's quantization): exact, for any sample on the quad.  rgba8
 * has no room for the height: a tie, broken by rounding. */
#define SHEET_Z 2.2
static void fill_sheets(vb_format f, int i, int j, int k, float t[4])
{
    (void)i, (void)j;
    int quad = k <= 1;
    double h = quad ? k - PLANE_Z : k - SHEET_Z;
    float w = f == VB_FORMAT_RGBA8 ? vb_side_to_w_magnitude(2.0f) : vb_side_height_to_w_magnitude(2.0f, (float)h);
    t[0] = quad ? 1.0f : 0.0f, t[1] = quad ? 0.0f : 1.0f, t[2] = 0.0f, t[3] = w;
}
static void fill_sheets8(int i, int j, int k, float t[4]) { fill_sheets(VB_FORMAT_RGBA8, i, j, k, t); }
static void fill_sheets16(int i, int j, int k, float t[4]) { fill_sheets(VB_FORMAT_RGBA16F, i, j, k, t); }

static int32_t zone_sheets(int i, int j, int k)
{
    (void)i, (void)j;
    return k <= 1 ? 1 : 2;
}

static void sheet_height_exact(void** state)
{
    (void)state;
    vb_volume* g = make_grid(zone_sheets);
    vb_mesh* m = make_mesh(&g_plain, 1);
    const vb_format formats[3] = {VB_FORMAT_RGBA32F, VB_FORMAT_RGBA16F, VB_FORMAT_RGBA8};
    for (int f = 0; f < 3; ++f) {
        vb_texture* t = make_texture(formats[f], f == 2 ? fill_sheets8 : fill_sheets16);
        vb_eval_options o = options(20000);
        o.heights = f < 2; /* volbake.wCode side+height */
        vb_eval_report r = run(m, g, t, &o);
        assert_int_equal(r.coherent.all.nan, 0);
        if (f < 2) {
            assert_true(r.coherent.all.max_deg < 1e-4);
        } else {
            assert_true(r.coherent.all.mean_deg > 10.0); /* measured 20 */
        }
        assert_true(r.gpu.all.mean_deg > 30.0); /* the plain fetch blends both */
        vb_texture_free(t);
    }
    vb_mesh_free(m);
    vb_volume_free(g);
}

/* A thin shell over a flat surface near its chart border (issue 14, the largest cause of
 * DamagedHelmet's near-seam tail): the quad (chart 1, +x, 1 texel from its border: side 1)
 * at z = 1.5 and a sheet of another chart (+y, side 2) 0.15 texel above it, at z = 1.65,
 * owning layers 2 and 3.  Layer 2's plane misses the quad's samples by 0.15 texel (0.18
 * after the height's quantization).  The plane test's curvature allowance was a fixed
 * rho^2 / 4 (a sphere of 2 texels): it kept layer 2's corners more than 0.6 texel away
 * along the plane, and where they weigh more than half the sheet's side score won (90
 * degrees off there).  Now the allowance follows the shading normal's turn,
 * 0 on this flat quad: only half a height step, and layer 2 is dropped: exact. */
#define SHELL_Z 1.65
static void fill_shell(int i, int j, int k, float t[4])
{
    (void)i, (void)j;
    int quad = k <= 1;
    double h = quad ? k - PLANE_Z : k - SHELL_Z;
    float w = vb_side_height_to_w_magnitude(quad ? 1.0f : 2.0f, (float)h);
    t[0] = quad ? 1.0f : 0.0f, t[1] = quad ? 0.0f : 1.0f, t[2] = 0.0f, t[3] = w;
}

static void thin_shell_flat(void** state)
{
    (void)state;
    vb_volume* g = make_grid(zone_sheets);
    vb_mesh* m = make_mesh(&g_plain, 1);
    const vb_format formats[2] = {VB_FORMAT_RGBA32F, VB_FORMAT_RGBA16F};
    for (int f = 0; f < 2; ++f) {
        vb_texture* t = make_texture(formats[f], fill_shell);
        vb_eval_options o = options(20000);
        o.heights = 1; /* volbake.wCode side+height */
        vb_eval_report r = run(m, g, t, &o);
        assert_int_equal(r.coherent.all.nan, 0);
        assert_true(r.coherent.all.max_deg < 1e-4);
        assert_true(r.gpu.all.mean_deg > 30.0); /* the plain fetch blends both */
        vb_texture_free(t);
    }
    vb_mesh_free(m);
    vb_volume_free(g);
}

/* A crease (issue 14: DamagedHelmet's near-seam flips, bevels and folds narrower than a
 * texel): the quad (chart 1, +x) ends at x = 3.5, where a wall of another chart rises
 * (the plane x = 3.5, tangent (0, 0.6, 0.8), owning the texels i >= 4).  The quad's texels
 * have side 0.5 (i = 3) and 1.5 (i = 2) to the crease, the wall's 2; heights over their own
 * planes.  The wall's layer-2 corners lie 0.5 over the quad's plane and 0.5 from the wall:
 * they pass the plane test, and from x = 3.33 on their side outweighs the quad's (the
 * fetch took the wall's tangent, 90 degrees off).  Their tangent leaves the quad's plane
 * (|t.n| = 0.8, the quad is flat): another surface, dropped: exact, heights or not. */
static void fill_crease(vb_format f, int i, int j, int k, float t[4])
{
    (void)j;
    int quad = i < 4;
    double side = quad ? (i == 3 ? 0.5 : (i == 2 ? 1.5 : 2.0)) : 2.0, h = quad ? k - PLANE_Z : i - 3.5;
    float w = f == VB_FORMAT_RGBA8 ? vb_side_to_w_magnitude((float)side)
                                   : vb_side_height_to_w_magnitude((float)side, (float)h);
    t[0] = quad ? 1.0f : 0.0f, t[1] = quad ? 0.0f : 0.6f, t[2] = quad ? 0.0f : 0.8f, t[3] = w;
}
static void fill_crease8(int i, int j, int k, float t[4]) { fill_crease(VB_FORMAT_RGBA8, i, j, k, t); }
static void fill_crease16(int i, int j, int k, float t[4]) { fill_crease(VB_FORMAT_RGBA16F, i, j, k, t); }

static void crease_tilt_exact(void** state)
{
    (void)state;
    vb_volume* g = make_grid(zone_halves);
    const quad q = {1.25, 3.5, {1, 0, 0, 1}, 0, 0.0};
    vb_mesh* m = make_mesh(&q, 1);
    const vb_format formats[3] = {VB_FORMAT_RGBA32F, VB_FORMAT_RGBA16F, VB_FORMAT_RGBA8};
    for (int f = 0; f < 3; ++f) {
        vb_texture* t = make_texture(formats[f], f == 2 ? fill_crease8 : fill_crease16);
        vb_eval_options o = options(20000);
        o.heights = f < 2; /* volbake.wCode side+height */
        vb_eval_report r = run(m, g, t, &o);
        assert_int_equal(r.coherent.all.nan, 0);
        assert_true(r.coherent.all.max_deg < 1e-4);
        assert_true(r.coherent.all.handedness_agreement == 1.0);
        assert_true(r.gpu.all.max_deg > 30.0); /* the plain fetch blends both */
        vb_texture_free(t);
    }
    vb_mesh_free(m);
    vb_volume_free(g);
}

static void fill_turn(int i, int j, int k, float t[4]) /* +x in zone 1, +y in zone 2 */
{
    (void)j, (void)k;
    t[0] = i < 4 ? 1.0f : 0.0f, t[1] = i < 4 ? 0.0f : 1.0f, t[2] = 0, t[3] = 1;
}

/* A chart cut where the tangent turns by 90 degrees: the fetch blends across it (up to
 * 45 degrees off at the cut), the zone-aware variant does not; interior is exact. */
static void chart_cut_blend(void** state)
{
    (void)state;
    vb_volume* g = make_grid(zone_halves);
    quad q[2] = {{1.25, 3.5, {1, 0, 0, 1}, 0, 0.0}, {3.5, 5.75, {0, 1, 0, 1}, 0, 0.0}};
    vb_mesh* m = make_mesh(q, 2);
    vb_texture* t = make_texture(VB_FORMAT_RGBA8, fill_turn);
    vb_eval_options o = options(20000);
    vb_eval_report r = run(m, g, t, &o);
    assert_true(r.gpu.interior.max_deg < 1e-6);
    assert_near(r.gpu.near_seam.max_deg, 45.0, 0.5);
    assert_true(r.gpu.near_seam.mean_deg > 5.0);
    assert_true(r.zone_aware.all.max_deg < 1e-6);
    assert_true(r.gpu.all.handedness_agreement == 1.0);
    vb_texture_free(t);
    vb_mesh_free(m);
    vb_volume_free(g);
}

/* --ref uv on a skewed uv map u = x/8 + 0.5 y/8: dP/du stays +x, grad u turns by
 * atan(0.5) = 26.565 deg; a bottom-left origin flips the reference w. */
static void ref_uv_definitions(void** state)
{
    (void)state;
    vb_volume* g = make_grid(zone_one);
    quad q = {1.25, 5.75, {1, 0, 0, 1}, 0, 0.5};
    vb_mesh* m = make_mesh(&q, 1);
    vb_texture* t = make_texture(VB_FORMAT_RGBA32F, fill_x);
    vb_eval_options o = options(2000);
    o.ref = VB_EVAL_REF_UV;
    vb_eval_report r = run(m, g, t, &o);
    assert_true(r.gpu.all.max_deg < 1e-4);
    assert_true(r.gpu.all.handedness_agreement == 1.0);
    o.tangent = VB_TANGENT_GRADU;
    r = run(m, g, t, &o);
    assert_near(r.gpu.all.mean_deg, atan(0.5) * DEG, 1e-3);
    o.tangent = VB_TANGENT_DPDU;
    o.uv_origin = VB_UV_BOTTOM_LEFT;
    r = run(m, g, t, &o);
    assert_true(r.gpu.all.handedness_agreement == 0.0);
    vb_texture_free(t);
    vb_mesh_free(m);
    vb_volume_free(g);
}

/* The same figures for any thread count; another seed, other points. */
static void deterministic(void** state)
{
    (void)state;
    vb_volume* g = make_grid(zone_halves);
    quad q[2] = {{1.25, 3.5, {1, 0, 0, 1}, 0, 0.0}, {3.5, 5.75, {-1, 0, 0, -1}, 1, 0.0}};
    vb_mesh* m = make_mesh(q, 2);
    vb_texture* t = make_texture(VB_FORMAT_RGB10A2, fill_mirror);
    vb_eval_options o = options(30000);
    o.threads = 1;
    vb_eval_report a = run(m, g, t, &o);
    o.threads = 7;
    vb_eval_report b = run(m, g, t, &o);
    assert_memory_equal(&a.gpu, &b.gpu, sizeof(a.gpu));
    assert_memory_equal(&a.zone_aware, &b.zone_aware, sizeof(a.zone_aware));
    o.seed = 12345;
    vb_eval_report c = run(m, g, t, &o);
    assert_true(c.gpu.near_seam.mean_deg != a.gpu.near_seam.mean_deg);
    vb_texture_free(t);
    vb_mesh_free(m);
    vb_volume_free(g);
}

/* The heatmap: 1 deg of 2 is the middle of the ramp; no undefined (magenta) pixel. */
static void heatmap_pixels(void** state)
{
    (void)state;
    vb_volume* g = make_grid(zone_one);
    vb_mesh* m = make_mesh(&g_plain, 1);
    vb_texture* t = make_texture(VB_FORMAT_RGBA32F, fill_rotated);
    enum { S = 32 };
    uint8_t rgb[S * S * 3];
    memset(rgb, 0xee, sizeof(rgb));
    vb_eval_options o = options(20000);
    o.heatmap_rgb = rgb;
    o.heatmap_size = S;
    o.heatmap_max_deg = 6.0; /* 3 of 6 deg: the middle stop */
    run(m, g, t, &o);
    int mid = 0, background = 0, magenta = 0, other = 0;
    for (int i = 0; i < S * S; ++i) {
        const uint8_t* p = &rgb[3 * i];
        if (p[0] == 30 && p[1] == 200 && p[2] == 120)
            mid++;
        else if (p[0] == 24 && p[1] == 24 && p[2] == 24)
            background++;
        else if (p[0] == 255 && p[1] == 0 && p[2] == 255)
            magenta++;
        else
            other++;
    }
    /* uv covers u in [0.16, 0.72], v in [0.28, 0.84]: about 31% of the image */
    assert_true(mid > S * S / 5 && background > S * S / 2);
    assert_int_equal(magenta + other, 0);
    vb_texture_free(t);
    vb_mesh_free(m);
    vb_volume_free(g);
}

/* Bad calls fail with a message, never crash. */
static void errors(void** state)
{
    (void)state;
    vb_volume* g = make_grid(zone_one);
    vb_mesh* m = make_mesh(&g_plain, 1);
    vb_texture* t = make_texture(VB_FORMAT_RGBA8, fill_x);
    vb_eval_report r;
    vb_error err = {VB_OK, {0}};
    assert_int_equal(vb_eval_memory(NULL, g, t, NULL, &r, &err), VB_E_USAGE);
    m->primitives[0].flags = 0; /* nothing selected */
    err.code = VB_OK, err.msg[0] = 0;
    assert_int_equal(vb_eval_memory(m, g, t, NULL, &r, &err), VB_E_INPUT);
    assert_non_null(strstr(err.msg, "--all-primitives"));
    vb_eval_options o = options(100);
    o.all_primitives = 1;
    r = run(m, g, t, &o);
    assert_int_equal(r.samples, 100);
    vb_free(m->tangents);
    m->tangents = NULL;
    err.code = VB_OK, err.msg[0] = 0;
    assert_int_equal(vb_eval_memory(m, g, t, &o, &r, &err), VB_E_INPUT);
    vb_texture_free(t);
    vb_mesh_free(m);
    vb_volume_free(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(constant_field_exact),   cmocka_unit_test(known_angle),
        cmocka_unit_test(orthogonalized_and_nan), cmocka_unit_test(outside_and_edges),
        cmocka_unit_test(mirror_zones),           cmocka_unit_test(seam_side_exact),
        cmocka_unit_test(sheet_height_exact),     cmocka_unit_test(thin_shell_flat),
        cmocka_unit_test(crease_tilt_exact),      cmocka_unit_test(chart_cut_blend),
        cmocka_unit_test(ref_uv_definitions),     cmocka_unit_test(deterministic),
        cmocka_unit_test(heatmap_pixels),         cmocka_unit_test(errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
