/* This file is part of volbake; see vb.h for version/license details */
/* encode (issue 4): charts, the uv rules on an exact linear field, the synth torus against
 * its analytic grid, thread independence, and w = -1 on the blob's mirrored chart. */
#include "unit.h"

#include <pthread.h>

static vb_mesh* make_mesh(size_t nv, size_t nt, const float* pos, const float* uv, const uint32_t* idx)
{
    vb_mesh* m;
    assert_int_equal(vb_mesh_create(nv, nt, 1, 1, 0, &m, NULL), VB_OK);
    memcpy(m->positions, pos, 3 * nv * sizeof(float));
    memcpy(m->texcoords, uv, 2 * nv * sizeof(float));
    memcpy(m->indices, idx, 3 * nt * sizeof(uint32_t));
    m->primitives[0].triangle_count = (uint32_t)nt;
    m->primitives[0].flags = VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED;
    vb_mesh_compute_normals(m);
    return m;
}

/* The unit square (z = 0) as two CCW triangles; uv = (x, 1 - y) gives w = +1. */
static const float g_square_pos[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
static const uint32_t g_square_idx[] = {0, 1, 2, 0, 2, 3};

static void charts_join_split_mirror(void** state)
{
    (void)state;
    vb_charts ch;
    /* shared edge, same uvs: one chart, not mirrored */
    const float uv[] = {0, 1, 1, 1, 1, 0, 0, 0};
    vb_mesh* m = make_mesh(4, 2, g_square_pos, uv, g_square_idx);
    assert_int_equal(vb_mesh_charts(m, NULL, &ch, NULL), VB_OK);
    assert_int_equal(ch.count, 1);
    assert_int_equal(ch.triangles[0], 2);
    assert_int_equal(ch.mirrored[0], 0);
    assert_true(isinf(ch.self_seam_jump[0]) && isinf(ch.self_seam_jump[1]));
    vb_charts_free(&ch);
    vb_mesh_free(m);

    /* the second triangle with its own copies of the edge's vertices at other uvs: a seam */
    const float pos2[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0};
    const float uv2[] = {0, 1, 1, 1, 1, 0, 0.5f, 1, 0.5f, 0, 0, 0};
    const uint32_t idx2[] = {0, 1, 2, 3, 4, 5};
    m = make_mesh(6, 2, pos2, uv2, idx2);
    assert_int_equal(vb_mesh_charts(m, NULL, &ch, NULL), VB_OK);
    assert_int_equal(ch.count, 2);
    assert_int_equal(ch.triangle_chart[0], 0);
    assert_int_equal(ch.triangle_chart[1], 1);
    vb_charts_free(&ch);
    vb_mesh_free(m);

    /* mirror line: the edge (0,2) keeps its uvs on both sides, vertex 3 is reflected
     * across it in uv, so the second triangle's uv winding flips: two charts, one mirrored */
    const float uv3[] = {0, 1, 1, 1, 1, 0, 1, 1};
    m = make_mesh(4, 2, g_square_pos, uv3, g_square_idx);
    assert_int_equal(vb_mesh_charts(m, NULL, &ch, NULL), VB_OK);
    assert_int_equal(ch.count, 2);
    assert_int_equal(ch.mirrored[0], 0);
    assert_int_equal(ch.mirrored[1], 1);
    vb_charts_free(&ch);

    /* triangles left out are in no chart */
    const uint8_t use[2] = {1, 0};
    assert_int_equal(vb_mesh_charts(m, use, &ch, NULL), VB_OK);
    assert_int_equal(ch.count, 1);
    assert_int_equal(ch.triangle_chart[1], VB_CHART_NONE);
    vb_charts_free(&ch);
    vb_mesh_free(m);
}

/* An open cylinder unwrapped into one rectangle: one chart that meets itself across the
 * u = 0 / u = 1 seam, a jump of exactly 1 in u. */
static vb_mesh* cylinder(int n)
{
    size_t nv = 2 * (size_t)(n + 1), nt = 2 * (size_t)n;
    float* pos = calloc(3 * nv, sizeof(float));
    float* uv = calloc(2 * nv, sizeof(float));
    uint32_t* idx = calloc(3 * nt, sizeof(uint32_t));
    for (int i = 0; i <= n; ++i) {
        double a = 2.0 * 3.14159265358979323846 * (i % n) / n; /* the last column repeats the first's positions */
        for (int r = 0; r < 2; ++r) {
            size_t v = 2 * (size_t)i + r;
            pos[3 * v] = (float)cos(a), pos[3 * v + 1] = (float)sin(a), pos[3 * v + 2] = (float)r;
            uv[2 * v] = (float)i / (float)n, uv[2 * v + 1] = 1.0f - (float)r;
        }
    }
    for (int i = 0; i < n; ++i) {
        uint32_t a = 2 * (uint32_t)i, b = a + 2;
        uint32_t t[6] = {a, b, b + 1, a, b + 1, a + 1};
        memcpy(&idx[6 * (size_t)i], t, sizeof(t));
    }
    vb_mesh* m = make_mesh(nv, nt, pos, uv, idx);
    free(pos);
    free(uv);
    free(idx);
    return m;
}

static void charts_self_seam(void** state)
{
    (void)state;
    vb_mesh* m = cylinder(16);
    vb_charts ch;
    assert_int_equal(vb_mesh_charts(m, NULL, &ch, NULL), VB_OK);
    assert_int_equal(ch.count, 1);
    assert_near(ch.self_seam_jump[0], 1.0, 0.0); /* along u */
    assert_true(isinf(ch.self_seam_jump[1]));
    assert_int_equal(ch.mirrored[0], 0);
    vb_charts_free(&ch);

    /* encode cuts it once, across u (issue 14): both sides of the seam get other zones */
    vb_affine xf = {{0.05, 0, 0, 0, 0.05, 0, 0, 0, 0.05}, {0.025, 0.025, 0.025}};
    vb_band_texel* band;
    size_t count;
    assert_int_equal(vb_vdb_mesh_band(m, NULL, &xf, 3.0, 0, &band, &count, NULL), VB_OK);
    assert_true(count > 1000);
    assert_int_equal(vb_mesh_charts(m, NULL, &ch, NULL), VB_OK);
    vb_volume* vol;
    vb_encode_stats st;
    assert_int_equal(vb_encode_volume(m, &ch, &xf, band, count, VB_UV_RULE_CLOSEST, 0, &vol, NULL, &st, NULL), VB_OK);
    assert_int_equal(st.charts_split, 1);
    assert_int_equal(st.zones, 2);
    assert_int_equal(st.texels, count);
    /* no two face neighbours of one zone differ by more than a few texels' worth of u */
    uint64_t pairs = 0;
    for (size_t b = 0; b < vb_volume_brick_count(vol); ++b) {
        const vb_brick* br = vb_volume_brick_const(vol, b);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            if (!br->zone[s])
                continue;
            int32_t i = br->origin[0] + (s & 7), j = br->origin[1] + ((s >> 3) & 7), k = br->origin[2] + (s >> 6);
            float u, v;
            if (vb_volume_get(vol, i + 1, j, k, &u, &v) == br->zone[s]) {
                assert_true(fabs(u - br->u[s]) < 0.05);
                ++pairs;
            }
        }
    }
    assert_true(pairs > count / 2);
    vb_volume_free(vol);
    vb_free(band);
    vb_charts_free(&ch);
    vb_mesh_free(m);
}

/* The same cylinder as an exporter writes it unwelded: four vertices a quad, every uv with
 * noise of +-noise (issue 14).  Positions of the copies are bit-identical. */
static vb_mesh* noisy_cylinder(int n, double noise)
{
    size_t nv = 4 * (size_t)n, nt = 2 * (size_t)n;
    float* pos = calloc(3 * nv, sizeof(float));
    float* uv = calloc(2 * nv, sizeof(float));
    uint32_t* idx = calloc(3 * nt, sizeof(uint32_t));
    uint32_t rng = 12345;
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < 4; ++k) { /* corners (i, 0) (i+1, 0) (i+1, 1) (i, 1) */
            int col = i + (k == 1 || k == 2), r = k >= 2;
            double a = 2.0 * 3.14159265358979323846 * (col % n) / n;
            size_t v = 4 * (size_t)i + k;
            pos[3 * v] = (float)cos(a), pos[3 * v + 1] = (float)sin(a), pos[3 * v + 2] = (float)r;
            for (int c = 0; c < 2; ++c) {
                rng = rng * 1664525u + 1013904223u;
                double e = noise * ((rng >> 8) / 8388608.0 - 1.0);
                uv[2 * v + c] = (float)((c ? 1.0 - r : (double)col / n) + e);
            }
        }
    for (int i = 0; i < n; ++i) {
        uint32_t b = 4 * (uint32_t)i, t[6] = {b, b + 1, b + 2, b, b + 2, b + 3};
        memcpy(&idx[6 * (size_t)i], t, sizeof(t));
    }
    vb_mesh* m = make_mesh(nv, nt, pos, uv, idx);
    free(pos);
    free(uv);
    free(idx);
    return m;
}

/* No two face neighbours of one zone differ by more than a few texels' worth of u: no
 * difference across the seam.  Returns the number of same-zone neighbour pairs. */
static uint64_t same_zone_pairs_without_jump(const vb_volume* vol)
{
    uint64_t pairs = 0;
    for (size_t b = 0; b < vb_volume_brick_count(vol); ++b) {
        const vb_brick* br = vb_volume_brick_const(vol, b);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            if (!br->zone[s])
                continue;
            int32_t i = br->origin[0] + (s & 7), j = br->origin[1] + ((s >> 3) & 7), k = br->origin[2] + (s >> 6);
            for (int a = 0; a < 3; ++a) {
                float u, v;
                if (vb_volume_get(vol, i + (a == 0), j + (a == 1), k + (a == 2), &u, &v) == br->zone[s]) {
                    assert_true(fabs(u - br->u[s]) < 0.1);
                    ++pairs;
                }
            }
        }
    }
    return pairs;
}

/* issue 14: a noisy unwelded cylinder is one chart (exact joins made it 32), cut once: two
 * zones at every resolution, and no zone spans the seam. */
static void charts_noisy_seam_welded(void** state)
{
    (void)state;
    vb_mesh* m = noisy_cylinder(32, 1e-4);
    vb_charts ch;
    assert_int_equal(vb_mesh_charts(m, NULL, &ch, NULL), VB_OK); /* exact: every quad alone */
    assert_true(ch.count >= 16);
    vb_charts_free(&ch);
    uint32_t zones[2];
    const double voxel[2] = {2.6 / 64, 2.6 / 256};
    for (int r = 0; r < 2; ++r) {
        assert_int_equal(vb_mesh_charts_welded(m, NULL, 0.5 / 2048.0, &ch, NULL), VB_OK);
        assert_int_equal(ch.count, 1);
        assert_true(ch.uv_welded > 0);
        double h = voxel[r];
        vb_affine xf = {{h, 0, 0, 0, h, 0, 0, 0, h}, {0.5 * h, 0.5 * h, 0.5 * h}};
        vb_band_texel* band;
        size_t count;
        assert_int_equal(vb_vdb_mesh_band(m, NULL, &xf, 3.0, 0, &band, &count, NULL), VB_OK);
        vb_volume* vol;
        vb_encode_stats st;
        assert_int_equal(vb_encode_volume(m, &ch, &xf, band, count, VB_UV_RULE_CLOSEST, 0, &vol, NULL, &st, NULL),
                         VB_OK);
        zones[r] = st.zones;
        assert_true(st.zones <= 2);
        assert_true(same_zone_pairs_without_jump(vol) > count);
        vb_chart_zones cz;
        assert_int_equal(vb_encode_zone_plan(&ch, h, &cz, NULL), VB_OK);
        assert_int_equal(cz.cuts[0], 1);
        assert_int_equal(cz.cuts[1], 0);
        assert_true(cz.seams > 0 && cz.seams_narrow == 0);
        vb_volume_free(vol);
        vb_free(band);
        vb_charts_free(&ch);
    }
    assert_int_equal(zones[0], zones[1]);
    vb_mesh_free(m);
}

/* ------------------------------------------------------------------ charts on two threads
 * The weld sorts with qsort, whose comparator finds the mesh through a file-scope context:
 * two threads building charts at once (two jobs of a batch, a library caller's threads)
 * must each sort by their own mesh.  A grid of n x n quads as an unwelded triangle soup
 * (every triangle its own three vertices, shared uvs): one chart when welded right.  The
 * second mesh lists the same triangles in reverse, so sorted by the other mesh's positions
 * a mesh's equal vertices are no longer neighbours and the grid falls apart into charts.
 * Under make config=tsan the shared context is reported whatever the timing; in a release
 * build the 2 x 24 overlapping sorts of 24576 vertices break some welds (3 of 24 runs on a
 * loaded 2-core machine before the fix). */
typedef struct charts_thread {
    vb_mesh* mesh;
    int wrong; /* runs whose chart count was not 1 */
} charts_thread;

#define SOUP_QUADS 64
#define SOUP_RUNS 24

static vb_mesh* make_soup(int reversed)
{
    const size_t n = SOUP_QUADS, nt = 2 * n * n;
    vb_mesh* m;
    assert_int_equal(vb_mesh_create(3 * nt, nt, 1, 1, 0, &m, NULL), VB_OK);
    static const int corner[6][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
    for (size_t t = 0; t < nt; ++t) {
        const size_t q = reversed ? (nt - 1 - t) / 2 : t / 2, half = reversed ? (nt - 1 - t) % 2 : t % 2;
        for (int k = 0; k < 3; ++k) {
            const size_t v = 3 * t + (size_t)k;
            const float x = (float)(q % n + (size_t)corner[3 * half + (size_t)k][0]) / (float)n;
            const float y = (float)(q / n + (size_t)corner[3 * half + (size_t)k][1]) / (float)n;
            m->positions[3 * v] = x, m->positions[3 * v + 1] = y, m->positions[3 * v + 2] = 0;
            m->texcoords[2 * v] = x, m->texcoords[2 * v + 1] = 1 - y;
            m->indices[v] = (uint32_t)v;
        }
    }
    m->primitives[0].triangle_count = (uint32_t)nt;
    m->primitives[0].flags = VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED;
    vb_mesh_compute_normals(m);
    return m;
}

static void* charts_runs(void* p)
{
    charts_thread* t = p;
    for (int i = 0; i < SOUP_RUNS; ++i) {
        vb_charts ch;
        if (vb_mesh_charts(t->mesh, NULL, &ch, NULL) != VB_OK) {
            t->wrong++;
            continue;
        }
        t->wrong += ch.count != 1;
        vb_charts_free(&ch);
    }
    return NULL;
}

static void charts_two_threads(void** state)
{
    (void)state;
    charts_thread t[2] = {{make_soup(0), 0}, {make_soup(1), 0}};
    charts_runs(&t[0]); /* alone: both meshes are one chart */
    charts_runs(&t[1]);
    assert_int_equal(t[0].wrong + t[1].wrong, 0);
    pthread_t other;
    const int started = pthread_create(&other, NULL, charts_runs, &t[1]) == 0;
    charts_runs(&t[0]);
    if (started)
        pthread_join(other, NULL); /* bounded: SOUP_RUNS runs, no wait on the other thread */
    else
        print_message("charts_two_threads: no second thread, checked on one\n");
    assert_int_equal(t[0].wrong, 0);
    assert_int_equal(t[1].wrong, 0);
    vb_mesh_free(t[0].mesh);
    vb_mesh_free(t[1].mesh);
}

/* issue 14: two triangles whose shared edge's copies differ by noise are one chart once
 * welded; a real uv seam (a jump of 0.1) stays two. */
static void charts_weld_noise_joins(void** state)
{
    (void)state;
    const float pos[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0};
    const uint32_t idx[] = {0, 1, 2, 3, 4, 5};
    const float uv_noise[] = {0, 0, 1, 0, 1, 1, 0.0001f, -0.0001f, 1.0001f, 1, 0, 1};
    const float uv_seam[] = {0, 0, 1, 0, 1, 1, 0.1f, 0, 1.1f, 1, 0.1f, 1};
    vb_charts ch;
    vb_mesh* m = make_mesh(6, 2, pos, uv_noise, idx);
    assert_int_equal(vb_mesh_charts(m, NULL, &ch, NULL), VB_OK);
    assert_int_equal(ch.count, 2);
    vb_charts_free(&ch);
    assert_int_equal(vb_mesh_charts_welded(m, NULL, 0.5 / 2048.0, &ch, NULL), VB_OK);
    assert_int_equal(ch.count, 1);
    assert_int_equal(ch.uv_welded, 4); /* both copies of both shared corners moved to their mean */
    assert_near(ch.uv[2 * 3], 0.00005, 1e-7);
    vb_charts_free(&ch);
    vb_mesh_free(m);
    m = make_mesh(6, 2, pos, uv_seam, idx);
    assert_int_equal(vb_mesh_charts_welded(m, NULL, 0.5 / 2048.0, &ch, NULL), VB_OK);
    assert_int_equal(ch.count, 2);
    vb_charts_free(&ch);
    vb_mesh_free(m);
}

/* A linear uv field on a flat mesh: the plane rule reproduces it exactly at every texel;
 * the closest rule wherever the texel projects inside the mesh. */
static double lin_u(double x, double y) { return 0.25 * x + 0.1 * y + 0.5; }
static double lin_v(double x, double y) { return -0.2 * x + 0.3 * y + 0.25; }

static void encode_linear_field_exact(void** state)
{
    (void)state;
    float uv[8];
    for (int v = 0; v < 4; ++v) {
        uv[2 * v] = (float)lin_u(g_square_pos[3 * v], g_square_pos[3 * v + 1]);
        uv[2 * v + 1] = (float)lin_v(g_square_pos[3 * v], g_square_pos[3 * v + 1]);
    }
    vb_mesh* m = make_mesh(4, 2, g_square_pos, uv, g_square_idx);
    vb_charts ch;
    assert_int_equal(vb_mesh_charts(m, NULL, &ch, NULL), VB_OK);
    vb_affine xf = {{0.03, 0, 0, 0, 0.03, 0, 0, 0, 0.03}, {0.0101, 0.0203, -0.0049}};
    vb_band_texel* band;
    size_t count;
    assert_int_equal(vb_vdb_mesh_band(m, NULL, &xf, 3.0, 0, &band, &count, NULL), VB_OK);
    vb_volume *plane, *closest;
    vb_encode_stats st;
    assert_int_equal(vb_encode_volume(m, &ch, &xf, band, count, VB_UV_RULE_PLANE, 0, &plane, &closest, &st, NULL),
                     VB_OK);
    assert_int_equal(st.zones, 1);
    uint64_t inside = 0, outside = 0;
    for (size_t b = 0; b < vb_volume_brick_count(plane); ++b) {
        const vb_brick* p = vb_volume_brick_const(plane, b);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            if (!p->zone[s])
                continue;
            double idx[3] = {p->origin[0] + (s & 7), p->origin[1] + ((s >> 3) & 7), p->origin[2] + (s >> 6)}, w[3];
            vb_affine_apply(&xf, idx, w);
            /* float32 storage: half an ulp of values below 1 */
            assert_near(p->u[s], lin_u(w[0], w[1]), 1.2e-7);
            assert_near(p->v[s], lin_v(w[0], w[1]), 1.2e-7);
            float cu, cv;
            assert_int_equal(vb_volume_get(closest, (int32_t)idx[0], (int32_t)idx[1], (int32_t)idx[2], &cu, &cv), 1);
            if (w[0] >= 0 && w[0] <= 1 && w[1] >= 0 && w[1] <= 1) {
                assert_near(cu, lin_u(w[0], w[1]), 1.2e-7);
                assert_near(cv, lin_v(w[0], w[1]), 1.2e-7);
                ++inside;
            } else { /* clamped: the uv of a point of the square */
                double x = fmin(fmax(w[0], 0.0), 1.0), y = fmin(fmax(w[1], 0.0), 1.0);
                assert_near(cu, lin_u(x, y), 1e-6);
                ++outside;
            }
        }
    }
    assert_true(inside > 1000 && outside > 100);
    /* the fidelity of an exact linear grid: trilinear reproduces it */
    vb_fidelity f;
    assert_int_equal(vb_encode_fidelity(m, &ch, plane, NULL, &f, NULL, NULL), VB_OK);
    assert_int_equal(f.vertices, 4);
    assert_int_equal(f.unreconstructed, 0);
    assert_true(f.max < 1e-3); /* texels of 2048^2 */
    vb_volume_free(plane);
    vb_volume_free(closest);
    vb_free(band);
    vb_charts_free(&ch);
    vb_mesh_free(m);
}

static int volumes_equal(vb_volume* a, vb_volume* b)
{
    if (vb_volume_brick_count(a) != vb_volume_brick_count(b))
        return 0;
    vb_volume_sort_bricks(a);
    vb_volume_sort_bricks(b);
    for (size_t i = 0; i < vb_volume_brick_count(a); ++i) {
        const vb_brick *x = vb_volume_brick_const(a, i), *y = vb_volume_brick_const(b, i);
        if (memcmp(x->origin, y->origin, sizeof(x->origin)) || memcmp(x->u, y->u, sizeof(x->u)) ||
            memcmp(x->v, y->v, sizeof(x->v)) || memcmp(x->zone, y->zone, sizeof(x->zone)))
            return 0;
    }
    return 1;
}

/* The synth torus's mesh encoded on the synth grid's own lattice, against synth's analytic
 * uv (a closed-form closest point): the difference is the mesh's faceting. */
static void encode_torus_against_analytic(void** state)
{
    (void)state;
    vb_synth_options so = {.shape = VB_SHAPE_TORUS, .resolution = 48};
    vb_mesh* m;
    vb_volume* ref;
    assert_int_equal(vb_synth_build(&so, &m, &ref, NULL, NULL), VB_OK);
    vb_charts ch;
    assert_int_equal(vb_mesh_charts(m, NULL, &ch, NULL), VB_OK);
    assert_int_equal(ch.count, 1); /* uv continuous across synth's sectors: one chart, cut at u and v wraps */
    assert_near(ch.self_seam_jump[0], 1.0, 0.0);
    assert_near(ch.self_seam_jump[1], 1.0, 0.0);
    const vb_affine* xf = vb_volume_transform(ref);
    vb_band_texel* band;
    size_t count;
    assert_int_equal(vb_vdb_mesh_band(m, NULL, xf, 3.0, 0, &band, &count, NULL), VB_OK);
    vb_volume *vol, *vol1;
    vb_encode_stats st;
    assert_int_equal(vb_encode_volume(m, &ch, xf, band, count, VB_UV_RULE_CLOSEST, 2, &vol, NULL, &st, NULL), VB_OK);
    assert_int_equal(st.zones, 4); /* cells of half the jump: quadrants of the uv square */
    /* the same grid on one thread */
    assert_int_equal(vb_encode_volume(m, &ch, xf, band, count, VB_UV_RULE_CLOSEST, 1, &vol1, NULL, &st, NULL), VB_OK);
    assert_true(volumes_equal(vol, vol1));
    vb_volume_free(vol1);

    double sum = 0.0, worst = 0.0;
    uint64_t n = 0, over4 = 0;
    for (size_t b = 0; b < vb_volume_brick_count(vol); ++b) {
        const vb_brick* p = vb_volume_brick_const(vol, b);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            float ru, rv;
            int32_t i = p->origin[0] + (s & 7), j = p->origin[1] + ((s >> 3) & 7), k = p->origin[2] + (s >> 6);
            if (!p->zone[s] || !vb_volume_get(ref, i, j, k, &ru, &rv))
                continue;
            double du = fabs(p->u[s] - ru), dv = fabs(p->v[s] - rv);
            du = fmin(du, fabs(1.0 - du)); /* u and v wrap */
            dv = fmin(dv, fabs(1.0 - dv));
            double e = hypot(du, dv) * 2048.0;
            sum += e;
            worst = fmax(worst, e);
            over4 += e > 4.0;
            ++n;
        }
    }
    print_message("torus 48: %llu texels, uv against the analytic grid: mean %.3f, %.2f%% over 4, max %.3f\n",
                  (unsigned long long)n, sum / (double)n, 100.0 * (double)over4 / (double)n, worst);
    /* measured: mean 1.72, 8.8% over 4 texels, max 36.5: the mesh's 192 x 96 facets seen from
     * texels up to 3 texels (0.18) off a tube of radius 0.4 */
    assert_true(n > 20000);
    assert_true(sum / (double)n < 2.2);
    assert_true((double)over4 < 0.12 * (double)n);
    assert_true(worst < 50.0);

    vb_fidelity f;
    assert_int_equal(vb_encode_fidelity(m, &ch, vol, NULL, &f, NULL, NULL), VB_OK);
    assert_int_equal(f.vertices, m->vertex_count);
    assert_int_equal(f.unreconstructed, 0);
    print_message("torus 48: fidelity mean %.3f p99 %.3f max %.3f\n", f.mean, f.p99, f.max);
    assert_true(f.mean < 2.5 && f.max < 40.0);
    vb_volume_free(vol);
    vb_volume_free(ref);
    vb_free(band);
    vb_charts_free(&ch);
    vb_mesh_free(m);
}

/* The blob's mirrored chart bakes to w = -1, every other chart to +1. */
static void encode_blob_mirrored_handedness(void** state)
{
    (void)state;
    vb_mesh* m;
    assert_int_equal(vb_synth_blob_build(12, &m, NULL), VB_OK);
    vb_charts ch;
    assert_int_equal(vb_mesh_charts(m, NULL, &ch, NULL), VB_OK);
    assert_int_equal(ch.count, 6);
    for (uint32_t c = 0; c < 6; ++c) {
        assert_int_equal(ch.mirrored[c], c == 1); /* the -X face */
        assert_true(isinf(ch.self_seam_jump[2 * c]) && isinf(ch.self_seam_jump[2 * c + 1]));
        assert_int_equal(ch.triangles[c], 2 * 12 * 12);
    }
    vb_affine xf = {{0.04, 0, 0, 0, 0.04, 0, 0, 0, 0.04}, {-0.02, -0.02, -0.02}};
    vb_band_texel* band;
    size_t count;
    assert_int_equal(vb_vdb_mesh_band(m, NULL, &xf, 3.0, 0, &band, &count, NULL), VB_OK);
    vb_volume* vol;
    vb_encode_stats st;
    assert_int_equal(vb_encode_volume(m, &ch, &xf, band, count, VB_UV_RULE_CLOSEST, 0, &vol, NULL, &st, NULL), VB_OK);
    assert_int_equal(st.zones, 6);
    vb_active_options ao = {0};
    vb_active_stats as;
    assert_int_equal(vb_active_set_compute(vol, m, &ao, &as, NULL), VB_OK);
    float* t = malloc(vb_tangents_size(vol) * sizeof(float));
    vb_bake_options bo = {0};
    vb_bake_stats bs;
    assert_int_equal(vb_tangents_bake(vol, &bo, t, &bs, NULL), VB_OK);
    uint64_t per_zone[7][2] = {{0}};
    for (size_t b = 0; b < vb_volume_brick_count(vol); ++b) {
        const vb_brick* p = vb_volume_brick_const(vol, b);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            float w = unit_tangent(vol, t, b, s)[3];
            if (p->zone[s] && w != 0.0f)
                per_zone[p->zone[s]][w < 0.0f]++;
        }
    }
    for (int z = 1; z <= 6; ++z) {
        int mirrored = z == 2; /* zone = chart + 1 */
        assert_true(per_zone[z][mirrored] > 100);
        assert_int_equal(per_zone[z][!mirrored], 0);
    }
    assert_int_equal(bs.handedness_negative, per_zone[2][1]);
    free(t);
    vb_volume_free(vol);
    vb_free(band);
    vb_charts_free(&ch);
    vb_mesh_free(m);
}

/* The two-chart cases below (issue 14): a mesh of two uv charts on a grid of step h (texel
 * (i, j, k) at ((i - 1/2) h, (j - 1/2) h, (k - 1/2) h)), its band of 3 texels and the plane
 * rule's volume, encoded at -j2 and at -j1: the same volume for any thread count. */
typedef struct two_charts {
    vb_mesh* mesh;
    vb_charts charts;
    vb_band_texel* band;
    vb_volume* vol;
    vb_encode_stats stats; /* of the -j2 encode */
} two_charts;

static void two_charts_encode(two_charts* c, vb_mesh* m, double h)
{
    c->mesh = m;
    assert_int_equal(vb_mesh_charts(m, NULL, &c->charts, NULL), VB_OK);
    assert_int_equal(c->charts.count, 2);
    vb_affine xf = {{h, 0, 0, 0, h, 0, 0, 0, h}, {-0.5 * h, -0.5 * h, -0.5 * h}};
    size_t count;
    assert_int_equal(vb_vdb_mesh_band(m, NULL, &xf, 3.0, 0, &c->band, &count, NULL), VB_OK);
    vb_volume* vol1;
    vb_encode_stats st1;
    assert_int_equal(
        vb_encode_volume(m, &c->charts, &xf, c->band, count, VB_UV_RULE_PLANE, 2, &c->vol, NULL, &c->stats, NULL),
        VB_OK);
    assert_int_equal(vb_encode_volume(m, &c->charts, &xf, c->band, count, VB_UV_RULE_PLANE, 1, &vol1, NULL, &st1, NULL),
                     VB_OK);
    assert_true(volumes_equal(c->vol, vol1));
    assert_int_equal(st1.zones, c->stats.zones);
    assert_int_equal(st1.owned_by_cover, c->stats.owned_by_cover);
    vb_volume_free(vol1);
}

static void two_charts_free(two_charts* c)
{
    vb_volume_free(c->vol);
    vb_free(c->band);
    vb_charts_free(&c->charts);
    vb_mesh_free(c->mesh);
}

/* issue 14: a chart smaller than a texel keeps a texel.  A flat sheet at z = 0.1 h (chart A,
 * a 3 x 3 grid of quads) with a 0.6 x 0.6 texel quad of its own uv island in the middle
 * (chart B, [0.75 h, 1.35 h] x [0.65 h, 1.25 h]); the texels sit at ((i - 1/2) h, ...), so
 * none projects onto B and none is closest to it: before, B had no texel (1 zone).  Now B
 * takes the corner of its one cell (1, 1, 0) where its surface weighs most: B's centre is at
 * index (1.55, 1.45, 0.6), so the corner (2, 1, 1), with B's exact affine uv there. */
static void encode_sliver_chart_keeps_a_texel(void** state)
{
    (void)state;
    const double h = 1.0 / 16;
    const double xs[4] = {-2.0, 0.75 * h, 1.35 * h, 2.0}, ys[4] = {-2.0, 0.65 * h, 1.25 * h, 2.0}, z = 0.1 * h;
    float pos[20 * 3], uv[20 * 2];
    uint32_t idx[18 * 3];
    int nv = 0, nt = 0;
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i, ++nv) { /* chart A: vertex 4 j + i */
            pos[3 * nv] = (float)xs[i], pos[3 * nv + 1] = (float)ys[j], pos[3 * nv + 2] = (float)z;
            uv[2 * nv] = (float)(0.1 + 0.1 * xs[i]), uv[2 * nv + 1] = (float)(0.1 + 0.1 * ys[j]);
        }
    for (int j = 1; j < 3; ++j) /* chart B: its own 4 vertices, 16..19 */
        for (int i = 1; i < 3; ++i, ++nv) {
            pos[3 * nv] = (float)xs[i], pos[3 * nv + 1] = (float)ys[j], pos[3 * nv + 2] = (float)z;
            uv[2 * nv] = (float)(0.6 + 0.1 * (i - 1)), uv[2 * nv + 1] = (float)(0.6 + 0.1 * (j - 1));
        }
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
            uint32_t a = (uint32_t)(4 * j + i), b = a + 1, c = a + 5, d = a + 4;
            if (i == 1 && j == 1)
                a = 16, b = 17, c = 19, d = 18;
            idx[3 * nt] = a, idx[3 * nt + 1] = b, idx[3 * nt + 2] = c, ++nt;
            idx[3 * nt] = a, idx[3 * nt + 1] = c, idx[3 * nt + 2] = d, ++nt;
        }
    two_charts fx;
    two_charts_encode(&fx, make_mesh((size_t)nv, (size_t)nt, pos, uv, idx), h);
    const uint32_t chart_b = fx.charts.triangle_chart[8]; /* the middle quad's triangles are 8, 9 */
    vb_volume* vol = fx.vol;
    assert_int_equal(fx.stats.zones, 2);
    assert_int_equal(fx.stats.owned_by_cover, 1);
    float u, v;
    const int32_t zone_b = (int32_t)chart_b + 1; /* no self seam: zone = 1 + chart */
    assert_int_equal(vb_volume_get(vol, 2, 1, 1, &u, &v), zone_b);
    /* B's affine map at the texel's projection (x, y) = (1.5 h, 0.5 h): exact in float */
    assert_near(u, 0.6 + 0.1 * (1.5 * h - xs[1]) / (xs[2] - xs[1]), 2e-7);
    assert_near(v, 0.6 + 0.1 * (0.5 * h - ys[1]) / (ys[2] - ys[1]), 2e-7);
    uint64_t of_b = 0;
    for (size_t b = 0; b < vb_volume_brick_count(vol); ++b) {
        const vb_brick* p = vb_volume_brick_const(vol, b);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s)
            of_b += p->zone[s] == zone_b;
    }
    assert_int_equal(of_b, 1); /* A keeps every other texel */
    vb_fidelity f;
    assert_int_equal(vb_encode_fidelity(fx.mesh, &fx.charts, vol, NULL, &f, NULL, NULL), VB_OK);
    assert_int_equal(f.unreconstructed, 0); /* before: B's 4 vertices */
    two_charts_free(&fx);
}

/* issue 14: a wall standing on a plate at a 90 deg crease keeps a corner in every cell of its
 * foot, and the bake gives that corner the wall's normal.  Plate (chart A): z = 0.15 h; wall
 * (chart B, its own uv island): x = 0.9 h, z >= 0.15 h; texel (i, j, k) sits at
 * ((i - 1/2) h, (j - 1/2) h, (k - 1/2) h), so in index units the plate is at z = 0.65 and the
 * wall at x = 1.4.  Every corner of a foot cell (1, j, 0) is closer to the plate (0.35 and 0.65
 * texel) than to the wall (0.4 .. 0.88): before, the wall's foot had no corner of its own and
 * was shaded with the plate's tangent.  Now it takes its heaviest corner, (1, j or j + 1, 1),
 * and the plate keeps a corner in every cell it crosses.  That texel's closest triangle is the
 * plate's (0.35 against 0.4 texel): its normal is the wall's (+-x), whose uv it holds, not the
 * plate's +z, which would turn the wall's vertical tangent horizontal. */
static void encode_crease_foot_keeps_a_corner(void** state)
{
    (void)state;
    const double h = 1.0 / 16, zp = 0.15 * h, xw = 0.9 * h;
    const float pos[8 * 3] = {-1,        -1, (float)zp, 1,         -1, (float)zp,
                              1,         1,  (float)zp, -1,        1,  (float)zp, /* plate */
                              (float)xw, -1, (float)zp, (float)xw, 1,  (float)zp,
                              (float)xw, 1,  1,         (float)xw, -1, 1};
    float uv[8 * 2];
    for (int k = 0; k < 4; ++k) {
        uv[2 * k] = 0.1f + 0.1f * pos[3 * k], uv[2 * k + 1] = 0.1f + 0.1f * pos[3 * k + 1];
        uv[2 * (k + 4)] = 0.6f + 0.1f * pos[3 * (k + 4) + 1], uv[2 * (k + 4) + 1] = 0.6f + 0.1f * pos[3 * (k + 4) + 2];
    }
    const uint32_t idx[4 * 3] = {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
    two_charts fx;
    two_charts_encode(&fx, make_mesh(8, 4, pos, uv, idx), h);
    const int32_t zone_a = (int32_t)fx.charts.triangle_chart[0] + 1, zone_b = (int32_t)fx.charts.triangle_chart[2] + 1;
    vb_volume* vol = fx.vol;
    assert_int_equal(fx.stats.zones, 2);
    int taken = 0;
    for (int j = -8; j < 8; ++j) { /* foot cells well inside the wall's y range */
        int of_a = 0, of_b = 0;
        for (int c = 0; c < 8; ++c) {
            int32_t z = vb_volume_get(vol, 1 + (c & 1), j + ((c >> 1) & 1), c >> 2, NULL, NULL);
            of_a += z == zone_a, of_b += z == zone_b;
        }
        assert_true(of_b >= 1); /* before: 0 */
        assert_true(of_a >= 1);
        for (int dy = 0; dy < 2; ++dy) {
            float u, v;
            if (vb_volume_get(vol, 1, j + dy, 1, &u, &v) != zone_b)
                continue;
            /* B's affine uv at the texel's projection (y, z) = ((j + dy - 1/2) h, h / 2) */
            assert_near(u, 0.6 + 0.1 * (j + dy - 0.5) * h, 2e-7);
            assert_near(v, 0.6 + 0.1 * 0.5 * h, 2e-7);
        }
        for (int c = 0; c < 8; ++c) /* only the heaviest corners are taken */
            if (vb_volume_get(vol, 1 + (c & 1), j + ((c >> 1) & 1), c >> 2, NULL, NULL) == zone_b)
                assert_true((c & 1) == 0 && (c >> 2) == 1);
    }
    vb_active_stats ast;
    assert_int_equal(vb_active_set_compute(vol, fx.mesh, NULL, &ast, NULL), VB_OK);
    for (int j = -8; j <= 8; ++j) {
        if (vb_volume_get(vol, 1, j, 1, NULL, NULL) != zone_b)
            continue;
        const vb_brick* b = vb_volume_brick_find(vol, 1, j, 1);
        const int slot = (1 - b->origin[0]) + VB_BRICK_DIM * ((j - b->origin[1]) + VB_BRICK_DIM * (1 - b->origin[2]));
        const float* n = vb_brick_normal(b, slot);
        assert_non_null(n);
        assert_near(fabs(n[0]), 1.0, 1e-6); /* before: (0, 0, 1), the plate's */
        assert_near(n[2], 0.0, 1e-6);
        ++taken;
    }
    assert_true(taken >= 8); /* every foot cell's taken corner is one of these 17 */
    two_charts_free(&fx);
}

/* issue 14: the zones of a chart do not depend on the grid.  One chart (1 x 1 in space,
 * 0.25 x 0.25 in uv) meeting itself across seams of several jumps, planned at voxel sizes
 * from 1/32 to 1/1024 (uv steps of 16 down to 0.5 texels of 2048^2): a jump of 1.36 texels
 * (DamagedHelmet's chart 0) was whole at 128 and cut at 256 by the old rule (a quarter of a
 * grid texel's uv step); now whole at every size, and real seams are cut at every size.
 * Two seams whose intervals overlap share one cut at every size (the margins, which shrink
 * with the voxel, no longer decide the grouping). */
static void zone_plan_resolution_independent(void** state)
{
    (void)state;
    const double texel = 1.0 / 2048.0;
    const struct {
        double jump_texels;
        uint32_t zones;
    } cases[] = {{0.3, 1}, {1.36, 1}, {1.9, 1}, {2.0, 2}, {3.0, 2}, {49.0, 2}, {500.0, 2}};
    for (size_t k = 0; k < sizeof(cases) / sizeof(cases[0]); ++k) {
        for (int narrow = 0; narrow < 2; ++narrow) {
            double area[2] = {1.0, 0.0625};
            double j = cases[k].jump_texels * texel;
            struct vb_chart_seam seams[2] = {{0, 0, 0.1, 0.1 + j, j}, {0, 0, 0.1 + 0.5 * j, 0.1 + 1.5 * j, j}};
            vb_charts ch;
            memset(&ch, 0, sizeof(ch));
            ch.count = 1;
            ch.area = area;
            ch.seams = seams;
            ch.seam_count = narrow ? 2 : 1;
            for (int r = 5; r <= 10; ++r) {
                vb_chart_zones cz;
                assert_int_equal(vb_encode_zone_plan(&ch, 1.0 / (double)(1 << r), &cz, NULL), VB_OK);
                if (cz.zones != cases[k].zones)
                    fail_msg("jump %g texels, voxel 1/%d: %u zones, want %u", cases[k].jump_texels, 1 << r, cz.zones,
                             cases[k].zones);
                assert_int_equal(cz.cuts[1], 0);
                if (cases[k].zones > 1) {
                    assert_true(cz.first_cut[0] > 0.1 && cz.first_cut[0] < 0.1 + j); /* between the sides */
                    assert_int_equal(cz.seams, ch.seam_count);
                }
            }
        }
    }
}

static void uv_rule_names(void** state)
{
    (void)state;
    for (int r = 0; r < VB_UV_RULE_COUNT; ++r)
        assert_int_equal(vb_uv_rule_parse(vb_uv_rule_name((vb_uv_rule)r)), r);
    assert_int_equal(vb_uv_rule_parse("nearest"), VB_UV_RULE_COUNT);
    assert_string_equal(vb_uv_rule_name(VB_UV_RULE_CLOSEST), "closest");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(charts_join_split_mirror),
        cmocka_unit_test(charts_self_seam),
        cmocka_unit_test(charts_noisy_seam_welded),
        cmocka_unit_test(charts_weld_noise_joins),
        cmocka_unit_test(charts_two_threads),
        cmocka_unit_test(encode_linear_field_exact),
        cmocka_unit_test(encode_torus_against_analytic),
        cmocka_unit_test(encode_blob_mirrored_handedness),
        cmocka_unit_test(uv_rule_names),
        cmocka_unit_test(zone_plan_resolution_independent),
        cmocka_unit_test(encode_sliver_chart_keeps_a_texel),
        cmocka_unit_test(encode_crease_foot_keeps_a_corner),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
