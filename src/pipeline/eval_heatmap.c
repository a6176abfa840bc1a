/* This file is part of volbake; see vb.h for version/license details */
/* The eval job's heatmap (src/pipeline/eval.c, SPEC §6 `eval`): the gpu error over the uv map. */
#define _POSIX_C_SOURCE 200809L
#include "eval_internal.h"

#include <math.h>
#include <stdint.h>

/* ------------------------------------------------------------------ heatmap */

/* A dark-blue -> blue -> green -> yellow -> red ramp over [0, 1]. */
static void ramp(double x, uint8_t rgb[3])
{
    static const double stops[5][3] = {{40, 20, 90}, {40, 110, 240}, {30, 200, 120}, {250, 210, 40}, {215, 30, 30}};
    x = x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
    double s = x * 4.0;
    int k = s >= 4.0 ? 3 : (int)s;
    double f = s - k;
    for (int a = 0; a < 3; ++a)
        rgb[a] = (uint8_t)lround(stops[k][a] + f * (stops[k + 1][a] - stops[k][a]));
}

/* Each sample splatted as a disc at its (wrapped) uv; a pixel shows the largest error
 * splatted on it, so isolated bad samples stay visible.  Undefined: magenta. */
vb_result vb__eval_heatmap(const eval_ctx* c, const vb_eval_options* opt, vb_error* err)
{
    uint32_t size = opt->heatmap_size ? opt->heatmap_size : DEFAULT_HEATMAP_SIZE;
    double top = opt->heatmap_max_deg > 0.0 ? opt->heatmap_max_deg : DEFAULT_HEATMAP_MAX_DEG;
    float* px = (float*)vb_malloc((size_t)size * size * sizeof(float));
    if (!px)
        return vb_error_set(err, VB_E_NOMEM, "eval: out of memory for a %u x %u heatmap", size, size);
    for (size_t i = 0; i < (size_t)size * size; ++i)
        px[i] = -1.0f; /* no sample */
    /* disc radius from the sample density over the uv area, so that discs cover it */
    const vb_mesh* m = c->mesh;
    double uv_area = 0.0;
    for (size_t t = 0; t < c->tri_count; ++t) {
        const uint32_t* idx = &m->indices[3 * (size_t)c->tris[t]];
        const float *a = &m->texcoords[2 * (size_t)idx[0]], *b = &m->texcoords[2 * (size_t)idx[1]],
                    *d = &m->texcoords[2 * (size_t)idx[2]];
        uv_area +=
            0.5 * fabs(((double)b[0] - a[0]) * ((double)d[1] - a[1]) - ((double)d[0] - a[0]) * ((double)b[1] - a[1]));
    }
    double per_pixel = (double)c->total / (fmin(fmax(uv_area, 1e-9), 1.0) * (double)size * size);
    int radius = (int)ceil(1.5 * sqrt(1.0 / (3.14159265358979323846 * per_pixel)));
    radius = radius < 1 ? 1 : (radius > 16 ? 16 : radius);
    for (uint64_t i = 0; i < c->total; ++i) {
        const sample_out* o = &c->out[i];
        if (!(o->flags & S_HAS_UV) || !isfinite(o->uv[0]) || !isfinite(o->uv[1]))
            continue;
        /* the fetch the README ships, as eval's headline figures */
        float val = (o->flags & (S_OUTSIDE | S_COH_NAN | S_REF_UNDEF)) ? INFINITY : (float)o->coh_deg;
        double u = o->uv[0] - floor(o->uv[0]), v = o->uv[1] - floor(o->uv[1]); /* REPEAT wrapping */
        int64_t cx = (int64_t)(u * size), cy = (int64_t)(v * size);            /* v grows down, like image rows */
        for (int dy = -radius; dy <= radius; ++dy)
            for (int dx = -radius; dx <= radius; ++dx) {
                if (dx * dx + dy * dy > radius * radius)
                    continue;
                int64_t x = ((cx + dx) % size + size) % size, y = ((cy + dy) % size + size) % size;
                float* dst = &px[(size_t)y * size + (size_t)x];
                if (val > *dst)
                    *dst = val;
            }
    }
    uint8_t* rgb = opt->heatmap_rgb;
    for (size_t i = 0; i < (size_t)size * size; ++i) {
        if (px[i] < 0.0f) {
            rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = 24;
        } else if (isinf(px[i])) {
            rgb[3 * i] = 255, rgb[3 * i + 1] = 0, rgb[3 * i + 2] = 255;
        } else {
            ramp((double)px[i] / top, &rgb[3 * i]);
        }
    }
    vb_free(px);
    return VB_OK;
}
