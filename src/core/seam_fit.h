/* This file is part of volbake; see vb.h for version/license details */
/* The seam fit (--seam-fit, issue 14; src/core/seam_fit.c). */
#ifndef VB_SEAM_FIT_H
#define VB_SEAM_FIT_H

#include "../vb.h"

/* After the bake's tangents and the seam sides in |w| (vb_border_sides), every active texel
 * within VB_SIDE_MAX texels of another chart (its side below it) takes the value that, through
 * the README's coherent fetch (fetch_coherent.h), best gives the mesh's exact per-triangle
 * tangent at surface samples of its own (a fixed lattice on each triangle) that fetch it: a
 * unit 3D direction, not held orthogonal to its shading normal (the fetch projects it onto each
 * fragment's plane: one value can serve both faces of a bevel), w unchanged (SPEC §4).  heights: |w| holds side and height
 * (rgba16f, rgba32f).  Needs mesh->texcoords and the texels' normals; does nothing without
 * them.  Frees the volume's normals once it has the border texels' (what a bake reads after
 * the fit needs none).  The same bytes for any thread count. */
vb_result vb_seam_fit(vb_volume* vol, const vb_mesh* mesh, const vb_bake_options* opt, int all_primitives, int heights,
                      float* tangents, vb_seam_fit_stats* stats, vb_error* err);

/* The fit's least squares (seam_fit.c), exposed for the tests: samples s with area[s] (0: left
 * out), unit normal nrm[3 s], reference ref[3 s] (unit, in that plane), the fixed corners' part
 * of the fetch fix[3 s] and corner variables var[8 s + k] (-1: none) of weight a[8 s + k];
 * variables j with prior t0[3 j] (unit: the bake's value, orthogonal to the texel's normal). */
typedef struct vb_seam_fit_problem {
    size_t samples, vars;
    const float *area, *nrm, *ref, *fix;
    const int32_t* var;
    const float* a;
    const double* t0;
} vb_seam_fit_problem;

/* the prior's weight against the samples' (seam_fit.c) */
#define VB_SEAM_FIT_PRIOR_DEFAULT 0.1

/* Minimises sum_s area_s |P_s (fix_s + sum_k a_sk t_var) - ref_s|^2 + VB_SEAM_FIT_PRIOR
 * sum_j m_j |t_j - t0_j|^2 (P_s: the projection onto sample s's plane, as the fetch projects
 * every corner; m_j = sum_s area_s a_sj) over unit t_j, free 3D directions (not held orthogonal
 * to any normal), by `sweeps` damped Jacobi sweeps from t (3 a variable, updated in place; acc:
 * 4 a variable, scratch): each sweep takes every variable's step from the previous
 * sweep's values, so the result does not depend on any order of work; `threads` (0: all cores)
 * share the variables, each variable's sums in the samples' order. */
void vb__seam_fit_solve(const vb_seam_fit_problem* pb, int sweeps, int threads, double* t, double* acc);

#endif
