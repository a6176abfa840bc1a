/* This file is part of volbake; see vb.h for version/license details */
/* Accuracy against exact references (SPEC §7): synth torus at 64, 128, 256 texels
 * across, rgba32f tangents at the active texels vs the analytic dP/du. */
#include "unit.h"

typedef struct accuracy {
    double interior_mean, interior_max, seam_mean, seam_max;
    uint64_t interior, seam, wrong_w;
} accuracy;

/* Interior: every axis has its central difference (no zone cut or band edge within
 * one texel); near seam: the others. */
static int is_interior(const vb_volume* vol, int32_t i, int32_t j, int32_t k, int32_t z)
{
    static const int off[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int n = 0; n < 6; ++n)
        if (vb_volume_get(vol, i + off[n][0], j + off[n][1], k + off[n][2], NULL, NULL) != z)
            return 0;
    return 1;
}

static accuracy measure(int resolution, vb_tangent_def def, double skew)
{
    vb_synth_options so;
    memset(&so, 0, sizeof(so));
    so.shape = VB_SHAPE_TORUS;
    so.resolution = resolution;
    so.skew = skew;
    /* the mesh is refined with the grid: with a fixed mesh, its faceted shading normals
     * (orthogonalization is on) floor the error near 0.01 deg and hide the convergence */
    so.mesh_segments = 4 * resolution;
    vb_mesh* mesh = NULL;
    vb_volume* vol = NULL;
    vb_synth_report rep;
    assert_int_equal(vb_synth_build(&so, &mesh, &vol, &rep, NULL), VB_OK);
    vb_active_stats ast;
    assert_int_equal(vb_active_set_compute(vol, mesh, NULL, &ast, NULL), VB_OK);
    assert_true(ast.active > 0);
    float* out = (float*)malloc(vb_tangents_size(vol) * sizeof(float));
    vb_bake_options bo;
    memset(&bo, 0, sizeof(bo));
    bo.tangent = def;
    vb_bake_stats bs;
    assert_int_equal(vb_tangents_bake(vol, &bo, out, &bs, NULL), VB_OK);
    assert_int_equal(bs.unresolved, 0);

    accuracy a;
    memset(&a, 0, sizeof(a));
    const vb_affine* xf = vb_volume_transform(vol);
    for (size_t b = 0; b < vb_volume_brick_count(vol); ++b) {
        const vb_brick* br = vb_volume_brick_const(vol, b);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            const float* t = &out[4 * (512 * b + (size_t)s)];
            if (t[3] == 0.0f)
                continue;
            int32_t i = br->origin[0] + (s & 7), j = br->origin[1] + ((s >> 3) & 7), k = br->origin[2] + (s >> 6);
            double idx[3] = {i, j, k}, p[3], ex[4], n[3];
            vb_affine_apply(xf, idx, p);
            if (vb_synth_exact(&so, p, ex, n) == 0)
                continue;
            double got[3] = {t[0], t[1], t[2]};
            double deg = unit_angle_deg(got, ex);
            a.wrong_w += (t[3] > 0) != (ex[3] > 0);
            if (is_interior(vol, i, j, k, br->zone[s])) {
                a.interior++;
                a.interior_mean += deg;
                a.interior_max = fmax(a.interior_max, deg);
            } else {
                a.seam++;
                a.seam_mean += deg;
                a.seam_max = fmax(a.seam_max, deg);
            }
        }
    }
    a.interior_mean /= (double)(a.interior ? a.interior : 1);
    a.seam_mean /= (double)(a.seam ? a.seam : 1);
    print_message("torus res %d %s skew %g: interior %llu texels mean %.4f max %.4f deg; near seam %llu texels "
                  "mean %.4f max %.4f deg; w wrong %llu\n",
                  resolution, def == VB_TANGENT_DPDU ? "dpdu" : "gradu", skew, (unsigned long long)a.interior,
                  a.interior_mean, a.interior_max, (unsigned long long)a.seam, a.seam_mean, a.seam_max,
                  (unsigned long long)a.wrong_w);
    free(out);
    vb_mesh_free(mesh);
    vb_volume_free(vol);
    return a;
}

/* SPEC §7: interior mean <= 0.05 deg, max <= 0.5 deg at 64 texels across; error / >= 3.5
 * per x2 resolution; seams <= 3x the interior max; handedness always right. */
static void torus_convergence(void** state)
{
    (void)state;
    accuracy a64 = measure(64, VB_TANGENT_DPDU, 0.0);
    accuracy a128 = measure(128, VB_TANGENT_DPDU, 0.0);
    accuracy a256 = measure(256, VB_TANGENT_DPDU, 0.0);
    assert_true(a64.interior > 1000);
    assert_true(a64.interior_mean <= 0.05);
    assert_true(a64.interior_max <= 0.5);
    assert_true(a64.seam_max <= 3.0 * a64.interior_max);
    double r1 = a64.interior_mean / a128.interior_mean, r2 = a128.interior_mean / a256.interior_mean;
    print_message("convergence of the interior mean: x%.2f (64->128), x%.2f (128->256)\n", r1, r2);
    assert_true(r1 >= 3.5);
    assert_true(r2 >= 3.5);
    assert_int_equal(a64.wrong_w + a128.wrong_w + a256.wrong_w, 0);
}

/* A skewed uv map: dP/du stays exact, grad u is off by the skew angle. */
static void skew_dpdu_vs_gradu(void** state)
{
    (void)state;
    accuracy d = measure(64, VB_TANGENT_DPDU, 0.5);
    accuracy g = measure(64, VB_TANGENT_GRADU, 0.5);
    assert_true(d.interior_mean <= 0.05);
    assert_true(g.interior_mean > 5.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(torus_convergence),
        cmocka_unit_test(skew_dpdu_vs_gradu),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
