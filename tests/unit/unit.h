/* This file is part of volbake; see vb.h for version/license details */
/* Shared by the unit tests: cmocka plus a few helpers. */
#ifndef VB_UNIT_H
#define VB_UNIT_H
#undef NDEBUG
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vb.h"

/* Angle in degrees between two 3-vectors (0 if either is zero). */
static inline double unit_angle_deg(const double a[3], const double b[3])
{
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    double s = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    return atan2(s, d) * (180.0 / 3.14159265358979323846);
}

#define assert_near(a, b, eps)                                                                                         \
    do {                                                                                                               \
        double unit_a_ = (double)(a), unit_b_ = (double)(b);                                                           \
        if (!(fabs(unit_a_ - unit_b_) <= (eps))) {                                                                     \
            print_error("%s = %.9g, expected %.9g (+- %g)\n", #a, unit_a_, unit_b_, (double)(eps));                    \
            fail();                                                                                                    \
        }                                                                                                              \
    } while (0)

/* Slot s of brick bi's tangent in a vb_tangents_bake result (vb_brick_tangent), the
 * (0,0,0,0) of the texels that are not active: they have no room. */
static inline float* unit_tangent(const vb_volume* vol, const float* tangents, size_t bi, int s)
{
    static float none[4];
    float* t = vb_brick_tangent(tangents, vb_volume_brick_const(vol, bi), s);
    if (t)
        return t;
    memset(none, 0, sizeof(none));
    return none;
}

/* A scratch directory under build/ for tests that write files. */
static inline const char* unit_tmpdir(void)
{
    static char dir[512];
    if (!dir[0]) {
        const char* base = getenv("VB_TEST_TMP");
        snprintf(dir, sizeof(dir), "%s", base && *base ? base : "/tmp");
    }
    return dir;
}

/* A small deterministic generator (numerical recipes' LCG; the top 24 bits). */
static inline uint32_t unit_lcg(uint32_t* st)
{
    *st = *st * 1664525u + 1013904223u;
    return *st >> 8;
}

/* A mesh of nv positions and nt triangles (no uv), its one primitive selected, with its
 * normals computed. */
static inline vb_mesh* unit_mesh(const float (*pos)[3], size_t nv, const uint32_t* idx, size_t nt)
{
    vb_mesh* m = NULL;
    assert_int_equal(vb_mesh_create(nv, nt, 1, 0, 0, &m, NULL), VB_OK);
    memcpy(m->positions, pos, nv * 3 * sizeof(float));
    memcpy(m->indices, idx, nt * 3 * sizeof(uint32_t));
    m->primitives[0].triangle_count = (uint32_t)nt;
    m->primitives[0].flags = VB_PRIM_SELECTED;
    vb_mesh_compute_normals(m);
    return m;
}

/* The triangles of an HF x HF vertex lattice (vertex i + HF*j), one diagonal of each quad
 * chosen at random, in a random mesh order (searches must not depend on it), as the one
 * selected primitive of MESH (its index array holds 6 (HF-1)^2 entries). */
static inline void unit_lattice_triangles(vb_mesh* mesh, int hf, uint32_t* st)
{
    uint32_t* tri = mesh->indices;
    for (int j = 0; j + 1 < hf; ++j)
        for (int i = 0; i + 1 < hf; ++i) {
            uint32_t a = (uint32_t)(i + hf * j), b = a + 1, c = a + (uint32_t)hf, d = c + 1;
            uint32_t q[6] = {a, b, d, a, d, c}, r[6] = {a, b, c, b, d, c};
            memcpy(tri, unit_lcg(st) & 1 ? q : r, sizeof(q));
            tri += 6;
        }
    const size_t nt = 2 * (size_t)(hf - 1) * (size_t)(hf - 1);
    for (size_t t = nt - 1; t > 0; --t) {
        size_t o = unit_lcg(st) % (t + 1);
        uint32_t tmp[3];
        memcpy(tmp, &mesh->indices[3 * t], sizeof(tmp));
        memcpy(&mesh->indices[3 * t], &mesh->indices[3 * o], sizeof(tmp));
        memcpy(&mesh->indices[3 * o], tmp, sizeof(tmp));
    }
    mesh->primitives[0].triangle_count = (uint32_t)nt;
    mesh->primitives[0].material = -1;
    mesh->primitives[0].flags = VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED;
}
#endif
