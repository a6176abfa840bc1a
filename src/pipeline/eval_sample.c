/* This file is part of volbake; see vb.h for version/license details */
/* The eval job's surface samples (src/pipeline/eval.c, SPEC §6 `eval`): area-uniform points
 * over the parts of the triangles inside the texture's box, or the vertices. */
#define _POSIX_C_SOURCE 200809L
#include "eval_internal.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* splitmix64 (Steele, Lea, Flood 2014): a counter-based stream per sample */
static uint64_t splitmix64(uint64_t* state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static double unit_double(uint64_t* state) { return (double)(splitmix64(state) >> 11) * 0x1p-53; }

/* ------------------------------------------------------------------ samples */

void vb__eval_item(void* p, size_t item, int thread)
{
    (void)thread;
    const eval_ctx* c = (const eval_ctx*)p;
    uint64_t begin = (uint64_t)item * SAMPLES_PER_ITEM, end = begin + SAMPLES_PER_ITEM;
    if (end > c->total)
        end = c->total;
    for (uint64_t i = begin; i < end; ++i) {
        double b[3];
        uint32_t tri;
        if (i < c->area_samples) {
            uint64_t state = c->seed ^ (i * 0xd1342543de82ef95ull);
            double r0 = unit_double(&state), r1 = unit_double(&state), r2 = unit_double(&state);
            /* the first triangle whose cumulative area exceeds r0 * area */
            double target = r0 * c->area;
            size_t lo = 0, hi = c->tri_count - 1;
            while (lo < hi) {
                size_t mid = lo + (hi - lo) / 2;
                if (c->cum[mid] > target)
                    hi = mid;
                else
                    lo = mid + 1;
            }
            tri = c->tris[lo];
            double su = sqrt(r1); /* Osada et al. 2002, §4.2: uniform over the triangle */
            if (c->clip[lo] < 0) {
                b[0] = 1.0 - su;
                b[1] = su * (1.0 - r2);
                b[2] = su * r2;
            } else {
                /* uniform over the part inside the box: the fan triangle from where r0 fell
                 * within this triangle's share, then uniform within it */
                const clip_poly* q = &c->polys[c->clip[lo]];
                double before = lo ? c->cum[lo - 1] : 0.0, share = c->cum[lo] - before;
                double f = share > 0.0 ? (target - before) / share : 0.0;
                double at = f * q->fan_cum[q->n - 3];
                int fan = 0;
                while (fan < q->n - 3 && q->fan_cum[fan] <= at)
                    ++fan;
                const double *p0 = q->p[0], *p1 = q->p[fan + 1], *p2 = q->p[fan + 2];
                double w0 = 1.0 - su, w1 = su * (1.0 - r2), w2 = su * r2;
                b[1] = w0 * p0[0] + w1 * p1[0] + w2 * p2[0];
                b[2] = w0 * p0[1] + w1 * p1[1] + w2 * p2[1];
                b[0] = 1.0 - b[1] - b[2];
            }
        } else {
            uint64_t j = i - c->area_samples;
            tri = c->vert_tri[j];
            b[0] = b[1] = b[2] = 0.0;
            b[c->vert_corner[j]] = 1.0;
        }
        vb__eval_point(c, tri, b, i >= c->area_samples, &c->out[i]);
    }
}

/* The part of triangle idx inside the texture's box [0,1]^3 (c = M p, SPEC §5), by
 * Sutherland-Hodgman against its six faces in the triangle's own barycentrics (an affine
 * map keeps area ratios within a plane, so the fraction is the same in world space).
 * Returns the fraction of the area inside (0: wholly outside, 1: wholly inside); for a
 * triangle in between, *poly gets the part and its fan.  Samples follow what overlaps the
 * texture: an outlier vertex or a node scaled by 1e30 cannot take them all. */
double vb__eval_inside_part(const double* M, const vb_mesh* mesh, const uint32_t idx[3], clip_poly* poly)
{
    double tc[3][3];
    for (int k = 0; k < 3; ++k) {
        const float* p = &mesh->positions[3 * (size_t)idx[k]];
        for (int r = 0; r < 3; ++r)
            tc[k][r] = M[r] * p[0] + M[4 + r] * p[1] + M[8 + r] * p[2] + M[12 + r];
    }
    int inside = 1;
    for (int k = 0; k < 3; ++k)
        for (int r = 0; r < 3; ++r)
            inside &= tc[k][r] >= 0.0 && tc[k][r] <= 1.0;
    if (inside)
        return 1.0;
    double cur[CLIP_MAX + 1][2] = {{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}}, next[CLIP_MAX + 1][2];
    int n = 3;
    for (int plane = 0; plane < 6 && n > 0; ++plane) {
        const int r = plane >> 1;
        const double sgn = plane & 1 ? -1.0 : 1.0, off = plane & 1 ? 1.0 : 0.0; /* sgn * (c_r - off) >= 0 */
        double f[CLIP_MAX + 1];
        for (int i = 0; i < n; ++i) {
            double c = tc[0][r] + cur[i][0] * (tc[1][r] - tc[0][r]) + cur[i][1] * (tc[2][r] - tc[0][r]);
            f[i] = sgn * (c - off);
            if (!isfinite(f[i]))
                return 0.0; /* coordinates past double's range: nothing to measure there */
        }
        int m = 0;
        for (int i = 0; i < n && m < CLIP_MAX; ++i) {
            int j = (i + 1) % n;
            if (f[i] >= 0.0)
                next[m][0] = cur[i][0], next[m][1] = cur[i][1], ++m;
            if ((f[i] >= 0.0) != (f[j] >= 0.0) && m < CLIP_MAX) {
                double t = f[i] / (f[i] - f[j]);
                next[m][0] = cur[i][0] + t * (cur[j][0] - cur[i][0]);
                next[m][1] = cur[i][1] + t * (cur[j][1] - cur[i][1]);
                ++m;
            }
        }
        memcpy(cur, next, sizeof(next[0]) * (size_t)m);
        n = m;
    }
    if (n < 3)
        return 0.0;
    double total = 0.0;
    for (int i = 1; i + 1 < n; ++i) {
        double fan = 0.5 * fabs((cur[i][0] - cur[0][0]) * (cur[i + 1][1] - cur[0][1]) -
                                (cur[i + 1][0] - cur[0][0]) * (cur[i][1] - cur[0][1]));
        total += fan;
        poly->fan_cum[i - 1] = total;
    }
    poly->n = n;
    memcpy(poly->p, cur, sizeof(cur[0]) * (size_t)n);
    double fraction = 2.0 * total; /* the whole triangle is 1/2 in (b1, b2) */
    return fraction > 1.0 ? 1.0 : fraction;
}
