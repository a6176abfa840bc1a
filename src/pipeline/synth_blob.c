/* This file is part of volbake; see vb.h for version/license details */
/* `volbake synth blob`: a UV-atlased mesh like an artist's, for `encode` (issue 4).
 *
 *   Surface: a cube-sphere.  Face f has an outward axis and a right-handed frame (U, V, N);
 *   (a, b) in [-1, 1]^2 gives the cube point q = N + a U + b V, the direction d = q / |q|
 *   and P = r(d) * S d with bumps r(d) = 1 + 0.12 sin(3 d.x) sin(2 d.y + 1) cos(2 d.z) and
 *   the scale S = diag(1.2, 1.0, 0.8).  Smooth, so the normals are continuous across the
 *   cube's edges while the uvs are not.
 *   UV atlas: six charts of 0.30 x 0.30 in a 3 x 2 layout (u = x0 + 0.3 (a+1)/2,
 *   v = y0 + 0.3 (1 - (b+1)/2), w = +1), except face 1 (-X), mirrored (u flipped, w = -1),
 *   and face 2 (+Y), turned a quarter (its a runs along v).  uvs are rounded to multiples
 *   of 2^-16, so that an .obj (whose v is 1 - v) holds them exactly.
 *   TANGENT: normalized dP/du of the analytic surface (dP/da, dP/db by central differences
 *   of step 1e-5 in double, through the inverse of the atlas map), w as in SPEC §4.
 *   The cube's edge vertices are computed from the same numbers on both faces, so the
 *   positions of the two sides of every seam are bit-identical. */
#include "../vb.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHART_SIZE 0.30
#define UV_QUANTUM (1.0 / 65536.0)

typedef struct face {
    double n[3], u[3], v[3]; /* right-handed: cross(u, v) = n */
    double x0, y0;           /* chart origin in the atlas */
    int mirrored, rotated;
} face;

static const face g_faces[6] = {
    {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 0.025, 0.05, 0, 0}, {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}, 0.35, 0.05, 1, 0},
    {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}, 0.675, 0.05, 0, 1}, {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}, 0.025, 0.55, 0, 0},
    {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}, 0.35, 0.55, 0, 0},  {{0, 0, -1}, {0, 1, 0}, {1, 0, 0}, 0.675, 0.55, 0, 0},
};

/* |q| with the squares summed in a fixed order of magnitude, so that a point shared by
 * two faces (its coordinates permuted) gets the same length to the last bit */
static double length3(const double q[3])
{
    double s[3] = {q[0] * q[0], q[1] * q[1], q[2] * q[2]};
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2 - i; ++j)
            if (s[j] > s[j + 1]) {
                double t = s[j];
                s[j] = s[j + 1];
                s[j + 1] = t;
            }
    return sqrt((s[0] + s[1]) + s[2]);
}

static void surface(const face* f, double a, double b, double P[3])
{
    double q[3];
    for (int k = 0; k < 3; ++k)
        q[k] = f->n[k] + a * f->u[k] + b * f->v[k];
    double l = length3(q), d[3] = {q[0] / l, q[1] / l, q[2] / l};
    double r = 1.0 + 0.12 * sin(3.0 * d[0]) * sin(2.0 * d[1] + 1.0) * cos(2.0 * d[2]);
    const double scale[3] = {1.2, 1.0, 0.8};
    for (int k = 0; k < 3; ++k)
        P[k] = r * scale[k] * d[k];
}

/* The atlas map (a, b) -> (u, v) is affine: uv = o + J (a, b). */
static void atlas(const face* f, double a, double b, double uv[2], double J[4])
{
    double s = (a + 1.0) / 2.0, t = (b + 1.0) / 2.0;
    double ja[2] = {CHART_SIZE / 2.0, 0.0}, jb[2] = {0.0, -CHART_SIZE / 2.0};
    double x = s, y = 1.0 - t;
    if (f->mirrored) {
        x = 1.0 - s;
        ja[0] = -ja[0];
    }
    if (f->rotated) { /* a along v, b along u */
        x = t, y = s;
        ja[0] = 0.0, ja[1] = CHART_SIZE / 2.0;
        jb[0] = CHART_SIZE / 2.0, jb[1] = 0.0;
    }
    uv[0] = f->x0 + CHART_SIZE * x;
    uv[1] = f->y0 + CHART_SIZE * y;
    J[0] = ja[0], J[1] = jb[0], J[2] = ja[1], J[3] = jb[1]; /* row-major [du/da du/db; dv/da dv/db] */
}

static int normalize3(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(l > 0.0))
        return 0;
    v[0] /= l, v[1] /= l, v[2] /= l;
    return 1;
}

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* normal, and TANGENT = (normalized dP/du, w) at (a, b) */
static void frame(const face* f, double a, double b, double N[3], double T[4])
{
    const double h = 1e-5;
    double pa[3], ma[3], pb[3], mb[3], Pa[3], Pb[3], uv[2], J[4];
    surface(f, a + h, b, pa);
    surface(f, a - h, b, ma);
    surface(f, a, b + h, pb);
    surface(f, a, b - h, mb);
    for (int k = 0; k < 3; ++k)
        Pa[k] = (pa[k] - ma[k]) / (2 * h), Pb[k] = (pb[k] - mb[k]) / (2 * h);
    cross3(Pa, Pb, N);
    normalize3(N);
    atlas(f, a, b, uv, J);
    /* [da/du da/dv; db/du db/dv] = J^-1 */
    double det = J[0] * J[3] - J[1] * J[2];
    double dadu = J[3] / det, dbdu = -J[2] / det, dadv = -J[1] / det, dbdv = J[0] / det;
    double Pu[3], Pv[3], c[3];
    for (int k = 0; k < 3; ++k)
        Pu[k] = Pa[k] * dadu + Pb[k] * dbdu, Pv[k] = Pa[k] * dadv + Pb[k] * dbdv;
    normalize3(Pu);
    cross3(N, Pu, c);
    /* glTF's top-left uv origin: the bitangent points towards -dP/dv */
    double w = -(c[0] * Pv[0] + c[1] * Pv[1] + c[2] * Pv[2]);
    T[0] = Pu[0], T[1] = Pu[1], T[2] = Pu[2], T[3] = w < 0.0 ? -1.0 : 1.0;
}

static double grid_coord(int i, int n) { return (double)(2 * i - n) / (double)n; } /* exact, odd in i */

vb_result vb_synth_blob_build(int segments, vb_mesh** out, vb_error* err)
{
    *out = NULL;
    const int n = segments ? segments : 24;
    if (n < 2 || n > 1024)
        return vb_error_set(err, VB_E_USAGE, "synth blob: %d segments a face edge out of range [2, 1024]", n);
    const size_t per_face_v = (size_t)(n + 1) * (n + 1), per_face_t = 2 * (size_t)n * n;
    vb_mesh* m;
    vb_result r = vb_mesh_create(6 * per_face_v, 6 * per_face_t, 6, 1, 1, &m, err);
    if (r != VB_OK)
        return r;
    size_t vi = 0, ti = 0;
    for (int fi = 0; fi < 6; ++fi) {
        const face* f = &g_faces[fi];
        uint32_t base = (uint32_t)vi;
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i, ++vi) {
                double a = grid_coord(i, n), b = grid_coord(j, n), P[3], N[3], T[4], uv[2], J[4];
                surface(f, a, b, P);
                frame(f, a, b, N, T);
                atlas(f, a, b, uv, J);
                for (int k = 0; k < 3; ++k) {
                    m->positions[3 * vi + k] = (float)P[k];
                    m->normals[3 * vi + k] = (float)N[k];
                }
                for (int k = 0; k < 2; ++k)
                    m->texcoords[2 * vi + k] = (float)(nearbyint(uv[k] / UV_QUANTUM) * UV_QUANTUM);
                for (int k = 0; k < 4; ++k)
                    m->tangents[4 * vi + k] = (float)T[k];
            }
        vb_primitive* p = &m->primitives[fi];
        p->first_triangle = (uint32_t)ti;
        p->triangle_count = (uint32_t)per_face_t;
        p->material = 0;
        p->mesh = 0;
        p->node = 0;
        p->flags = VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED;
        p->texcoord_set = 0;
        const uint32_t row = (uint32_t)n + 1;
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                /* counter-clockwise seen from outside: (U, V, N) is right-handed */
                uint32_t q = base + (uint32_t)j * row + (uint32_t)i;
                uint32_t* idx = &m->indices[3 * ti];
                idx[0] = q, idx[1] = q + 1, idx[2] = q + row + 1;
                idx[3] = q, idx[4] = q + row + 1, idx[5] = q + row;
                ti += 2;
            }
    }
    *out = m;
    return VB_OK;
}
