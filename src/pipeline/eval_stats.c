/* This file is part of volbake; see vb.h for version/license details */
/* The eval job's figures (src/pipeline/eval.c, SPEC §6 `eval`): per variant and class. */
#define _POSIX_C_SOURCE 200809L
#include "eval_internal.h"
#include "../core/stats.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------ figures */

/* cls: 0 all, 1 interior, 2 near seam; var: V_GPU .. V_COH */
void vb__eval_figures(const sample_out* out, uint64_t total, int cls, int var, double* buf, vb_eval_stats* s)
{
    memset(s, 0, sizeof(*s));
    static const uint32_t nan_flags[V_COUNT] = {S_GPU_NAN, S_ZONE_NAN, S_BASE_NAN, S_COH_NAN};
    static const uint32_t w_flags[V_COUNT] = {S_GPU_W_OK, S_ZONE_W_OK, S_BASE_W_OK, S_COH_W_OK};
    uint32_t nan_flag = nan_flags[var], w_flag = w_flags[var];
    uint64_t agree = 0;
    size_t n = 0;
    double sum = 0.0;
    for (uint64_t i = 0; i < total; ++i) {
        uint32_t fl = out[i].flags;
        if ((fl & S_OUTSIDE) || (cls == 1 && (fl & S_NEAR_SEAM)) || (cls == 2 && !(fl & S_NEAR_SEAM)))
            continue;
        s->samples++;
        if (fl & nan_flag) {
            s->nan++;
            continue;
        }
        if (fl & S_REF_UNDEF) {
            s->ref_undefined++;
            continue;
        }
        double d = var == V_GPU    ? out[i].gpu_deg
                   : var == V_ZONE ? out[i].zone_deg
                   : var == V_BASE ? out[i].base_deg
                                   : out[i].coh_deg;
        buf[n++] = d;
        sum += d; /* in sample order: the same for any thread count */
        agree += (fl & w_flag) != 0;
    }
    s->measured = n;
    if (n == 0) {
        s->mean_deg = s->p50_deg = s->p95_deg = s->p99_deg = s->max_deg = s->handedness_agreement = NAN;
        return;
    }
    qsort(buf, n, sizeof(double), vb__cmp_double);
    s->mean_deg = sum / (double)n;
    s->p50_deg = vb__percentile(buf, n, 0.50);
    s->p95_deg = vb__percentile(buf, n, 0.95);
    s->p99_deg = vb__percentile(buf, n, 0.99);
    s->max_deg = buf[n - 1];
    s->handedness_agreement = (double)agree / (double)n;
}
