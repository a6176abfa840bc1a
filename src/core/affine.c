/* This file is part of volbake; see vb.h for version/license details */
/* Affine maps and the world->texture matrix of SPEC §5. */
#include "vb_internal.h"

#include <math.h>
#include <string.h>

void vb_affine_apply(const vb_affine* m, const double p[3], double out[3])
{
    double r[3];
    for (int i = 0; i < 3; ++i)
        r[i] = m->a[3 * i] * p[0] + m->a[3 * i + 1] * p[1] + m->a[3 * i + 2] * p[2] + m->b[i];
    memcpy(out, r, sizeof(r));
}

int vb_affine_invert(const vb_affine* m, vb_affine* inv)
{
    const double* a = m->a;
    double c[9] = {
        a[4] * a[8] - a[5] * a[7], a[2] * a[7] - a[1] * a[8], a[1] * a[5] - a[2] * a[4],
        a[5] * a[6] - a[3] * a[8], a[0] * a[8] - a[2] * a[6], a[2] * a[3] - a[0] * a[5],
        a[3] * a[7] - a[4] * a[6], a[1] * a[6] - a[0] * a[7], a[0] * a[4] - a[1] * a[3],
    };
    double det = a[0] * c[0] + a[1] * c[3] + a[2] * c[6];
    if (!(det != 0.0) || !isfinite(det))
        return 0;
    vb_affine r;
    for (int i = 0; i < 9; ++i) {
        r.a[i] = c[i] / det;
        if (!isfinite(r.a[i]))
            return 0;
    }
    for (int i = 0; i < 3; ++i)
        r.b[i] = -(r.a[3 * i] * m->b[0] + r.a[3 * i + 1] * m->b[1] + r.a[3 * i + 2] * m->b[2]);
    *inv = r;
    return 1;
}

/* 1 for voxels (s = |det|^(-1/3), w2i the world -> index map) from about 2^-32 to 2^32, where a
 * float holds every world distance squared and area a bake compares or weighs; past them a power
 * of two near 1 / s^2, so that such a square times it is about texels squared (at a voxel of
 * 1e20 a world square overflowed FLT_MAX: SPEC §4, results do not depend on the voxel size).  A
 * power of two scales exactly: the comparisons built on it are those at any other scale. */
double vb__affine_area_unit(const vb_affine* w2i)
{
    const double* l = w2i->a;
    double det =
        l[0] * (l[4] * l[8] - l[5] * l[7]) - l[1] * (l[3] * l[8] - l[5] * l[6]) + l[2] * (l[3] * l[7] - l[4] * l[6]);
    int k = isnormal(det) ? ilogb(det) / 3 : 0; /* about -log2 s */
    return k > -32 && k < 32 ? 1.0 : ldexp(1.0, 2 * k);
}

void vb_affine_to_mat4(const vb_affine* m, double out[16])
{
    /* column-major: out[4*col + row] */
    memset(out, 0, 16 * sizeof(double));
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            out[4 * c + r] = m->a[3 * r + c];
        out[12 + r] = m->b[r];
    }
    out[15] = 1.0;
}

int vb_world_to_texture(const vb_affine* index_to_world, const int32_t index_min[3], const uint32_t dims[3],
                        double m[16])
{
    vb_affine w2i;
    if (!vb_affine_invert(index_to_world, &w2i))
        return 0;
    /* M = S * T(-imin + 0.5) * (world->index), S = diag(1/n)  (SPEC §5) */
    vb_affine t = w2i;
    for (int r = 0; r < 3; ++r) {
        double s = 1.0 / (double)dims[r];
        for (int c = 0; c < 3; ++c)
            t.a[3 * r + c] *= s;
        t.b[r] = (t.b[r] - (double)index_min[r] + 0.5) * s;
    }
    vb_affine_to_mat4(&t, m);
    return 1;
}
