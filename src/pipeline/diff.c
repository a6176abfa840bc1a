/* This file is part of volbake; see vb.h for version/license details */
/* The diff job: two tangent textures, any containers and packings, compared texel by
 * texel in index space (SPEC §6 `diff`).
 *
 * Decisions, written down where SPEC is silent:
 * - Texels are matched by grid index (texel (x,y,z) is index_min + (x,y,z)); outside
 *   its box a texture is empty.  So a .vdb (box of the baked texels) and a .ktx2 of the
 *   same bake (box of the present texels) compare equal although their boxes differ.
 * - Present means w != 0 (SPEC §5).  Texels present in both are "compared"; a compared
 *   texel is "identical" when its decoded (x,y,z,w) are equal (==, so -0 == +0).
 * - The angle is atan2(|a x b|, a . b) in double (acos loses digits near 0).  A zero
 *   vector against a non-zero one, and any non-finite component, count as 180°: no
 *   direction can match them.
 * - Percentiles are exact, by sorting: nearest rank, the value at rank ceil(p * n).
 * - Verdict: with --max-angle/--mean-angle, a figure above its threshold fails; without
 *   either, any compared texel that is not identical fails.  In both modes texels
 *   present in only one texture fail unless allow_missing, and handedness mismatches
 *   and non-finite texels always fail (allow_missing is about coverage only: a flipped
 *   w is a wrong bitangent wherever it is).
 * - Differing transforms or tangent definitions are flagged (the CLI warns), not failed:
 *   the texels are still what a shader would fetch at the same index. */
#include "../vb.h"
#include "../io/io_internal.h"
#include "../core/stats.h"
#include "../core/settings.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

static int is_finite4(const float t[4]) { return isfinite(t[0]) && isfinite(t[1]) && isfinite(t[2]) && isfinite(t[3]); }

static double angle_deg(const float a[4], const float b[4])
{
    if (!is_finite4(a) || !is_finite4(b))
        return 180.0;
    double da[3] = {a[0], a[1], a[2]}, db[3] = {b[0], b[1], b[2]};
    double la = da[0] * da[0] + da[1] * da[1] + da[2] * da[2], lb = db[0] * db[0] + db[1] * db[1] + db[2] * db[2];
    if (la == 0.0 || lb == 0.0)
        return la == lb ? 0.0 : 180.0;
    return vb__angle_deg(da, db);
}

static int in_box(const vb_texture* t, int64_t i, int64_t j, int64_t k, size_t* offset)
{
    int64_t x = i - t->index_min[0], y = j - t->index_min[1], z = k - t->index_min[2];
    if (x < 0 || y < 0 || z < 0 || x >= t->dims[0] || y >= t->dims[1] || z >= t->dims[2])
        return 0;
    *offset = ((size_t)z * t->dims[1] + (size_t)y) * t->dims[0] + (size_t)x;
    return 1;
}

static void tangent_of(const char* kv, char out[8])
{
    char v[16];
    vb_setting_value t;
    const vb_setting* s = vb_setting_get(VB_SET_TANGENT);
    out[0] = 0;
    if (vb_kv_lookup(kv, s->meta_key, v, sizeof(v)) && vb_setting_parse(s, v, &t, NULL, 0))
        snprintf(out, 8, "%s", vb_setting_name_of(s, t.i)); /* at most "gradu" */
}

static int affine_close(const vb_affine* x, const vb_affine* y)
{
    double scale = 0.0;
    for (int i = 0; i < 9; ++i)
        scale = fmax(scale, fmax(fabs(x->a[i]), fabs(y->a[i])));
    for (int i = 0; i < 3; ++i)
        scale = fmax(scale, fmax(fabs(x->b[i]), fabs(y->b[i])));
    for (int i = 0; i < 9; ++i)
        if (!(fabs(x->a[i] - y->a[i]) <= 1e-9 * scale))
            return 0;
    for (int i = 0; i < 3; ++i)
        if (!(fabs(x->b[i] - y->b[i]) <= 1e-9 * scale))
            return 0;
    return 1;
}

/* Keeps the VB_DIFF_WORST largest angles, largest first; ties keep scan order. */
static void keep_worst(vb_diff_report* rep, const int32_t idx[3], double angle, const float a[4], const float b[4])
{
    size_t n = rep->worst_count;
    if (n == VB_DIFF_WORST && !(angle > rep->worst[n - 1].angle_deg))
        return;
    size_t pos = n < VB_DIFF_WORST ? n : n - 1;
    while (pos > 0 && angle > rep->worst[pos - 1].angle_deg) {
        rep->worst[pos] = rep->worst[pos - 1];
        --pos;
    }
    vb_diff_texel* w = &rep->worst[pos];
    memcpy(w->index, idx, sizeof(w->index));
    w->angle_deg = angle;
    memcpy(w->a, a, sizeof(w->a));
    memcpy(w->b, b, sizeof(w->b));
    if (n < VB_DIFF_WORST)
        rep->worst_count = n + 1;
}

static void describe_side(const vb_texture* t, const char* kv, vb_diff_side* s)
{
    s->format = t->format;
    memcpy(s->dims, t->dims, sizeof(s->dims));
    memcpy(s->index_min, t->index_min, sizeof(s->index_min));
    tangent_of(kv, s->tangent);
}

static void add_failure(vb_diff_report* rep, const char* fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void add_failure(vb_diff_report* rep, const char* fmt, ...)
{
    size_t len = strlen(rep->failures);
    if (len && len + 2 < sizeof(rep->failures))
        len += (size_t)snprintf(rep->failures + len, sizeof(rep->failures) - len, "; ");
    if (len >= sizeof(rep->failures) - 1)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(rep->failures + len, sizeof(rep->failures) - len, fmt, ap);
    va_end(ap);
}

vb_result vb_diff_textures(const vb_texture* a, const char* kv_a, const vb_texture* b, const char* kv_b,
                           const vb_diff_job* job, vb_diff_report* rep, vb_error* err)
{
    memset(rep, 0, sizeof(*rep));
    const vb_format_info* fa = a ? vb_format_get(a->format) : NULL;
    const vb_format_info* fb = b ? vb_format_get(b->format) : NULL;
    if (!fa || !fb || !job)
        return vb_error_set(err, VB_E_USAGE, "diff: missing texture or job");
    describe_side(a, kv_a, &rep->a);
    describe_side(b, kv_b, &rep->b);
    for (int c = 0; c < 3; ++c) {
        rep->dims_differ |= a->dims[c] != b->dims[c];
        rep->boxes_differ |= a->dims[c] != b->dims[c] || a->index_min[c] != b->index_min[c];
        int64_t lo = a->index_min[c] > b->index_min[c] ? a->index_min[c] : b->index_min[c];
        int64_t hi_a = (int64_t)a->index_min[c] + a->dims[c], hi_b = (int64_t)b->index_min[c] + b->dims[c];
        int64_t hi = hi_a < hi_b ? hi_a : hi_b;
        rep->common_min[c] = (int32_t)lo;
        rep->common_dims[c] = hi > lo ? (uint32_t)(hi - lo) : 0;
    }
    if (!rep->common_dims[0] || !rep->common_dims[1] || !rep->common_dims[2])
        rep->common_dims[0] = rep->common_dims[1] = rep->common_dims[2] = 0;
    rep->transforms_differ = !affine_close(&a->index_to_world, &b->index_to_world);
    rep->tangents_differ = rep->a.tangent[0] && rep->b.tangent[0] && strcmp(rep->a.tangent, rep->b.tangent);

    /* angles of the compared texels, grown as needed: memory follows them, not the box */
    size_t cap = 0;
    double* angles = NULL;
    double sum = 0.0, max = 0.0;
    const float empty[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    /* pass 0: every texel of a (with b's texel at the same index, or empty);
     * pass 1: b's texels outside a's box */
    for (int pass = 0; pass < 2; ++pass) {
        const vb_texture* t = pass ? b : a;
        const vb_texture* o = pass ? a : b;
        const vb_format_info* ft = pass ? fb : fa;
        const vb_format_info* fo = pass ? fa : fb;
        for (uint32_t z = 0; z < t->dims[2]; ++z)
            for (uint32_t y = 0; y < t->dims[1]; ++y)
                for (uint32_t x = 0; x < t->dims[0]; ++x) {
                    const int32_t idx[3] = {(int32_t)(t->index_min[0] + (int64_t)x),
                                            (int32_t)(t->index_min[1] + (int64_t)y),
                                            (int32_t)(t->index_min[2] + (int64_t)z)};
                    size_t ot;
                    int in_other = in_box(o, idx[0], idx[1], idx[2], &ot);
                    if (pass == 1 && in_other)
                        continue; /* compared in pass 0 */
                    size_t it = ((size_t)z * t->dims[1] + y) * t->dims[0] + x;
                    float tv[4], ov[4];
                    vb_unpack_texel(t->format, t->data + it * ft->bytes, tv);
                    if (in_other)
                        vb_unpack_texel(o->format, o->data + ot * fo->bytes, ov);
                    else
                        memcpy(ov, empty, sizeof(ov));
                    /* NaN w counts as present: it is no empty texel */
                    int tp = tv[3] != 0.0f, op = ov[3] != 0.0f;
                    int in_a = pass ? op : tp, in_b = pass ? tp : op;
                    rep->a.present += (uint64_t)in_a;
                    rep->b.present += (uint64_t)in_b;
                    if (in_a != in_b) {
                        rep->only_a += (uint64_t)in_a;
                        rep->only_b += (uint64_t)in_b;
                        continue;
                    }
                    if (!in_a)
                        continue;
                    /* present in both (only in pass 0) */
                    double ang = angle_deg(tv, ov);
                    if (rep->compared == cap) {
                        size_t ncap = cap ? 2 * cap : 4096;
                        double* na = (double*)vb_realloc(angles, cap * sizeof(double), ncap * sizeof(double));
                        if (!na) {
                            vb_free(angles);
                            return vb_error_set(err, VB_E_NOMEM, "diff: out of memory for %zu angles", ncap);
                        }
                        angles = na;
                        cap = ncap;
                    }
                    angles[rep->compared++] = ang;
                    sum += ang;
                    if (ang > max)
                        max = ang;
                    int finite = is_finite4(tv) && is_finite4(ov);
                    rep->nonfinite += !finite;
                    if (finite && (tv[3] > 0.0f) != (ov[3] > 0.0f))
                        rep->handedness_mismatch++;
                    int same = tv[0] == ov[0] && tv[1] == ov[1] && tv[2] == ov[2] && tv[3] == ov[3];
                    rep->identical += same;
                    if (!same)
                        keep_worst(rep, idx, ang, tv, ov);
                }
    }

    if (rep->compared) {
        qsort(angles, rep->compared, sizeof(double), vb__cmp_double);
        rep->angle_mean = sum / (double)rep->compared;
        rep->angle_p50 = vb__percentile(angles, rep->compared, 0.50);
        rep->angle_p95 = vb__percentile(angles, rep->compared, 0.95);
        rep->angle_p99 = vb__percentile(angles, rep->compared, 0.99);
        rep->angle_max = max;
    } else {
        rep->angle_mean = rep->angle_p50 = rep->angle_p95 = rep->angle_p99 = rep->angle_max = NAN;
    }
    vb_free(angles);

    /* the verdict */
    rep->identical_all = rep->identical == rep->compared && rep->only_a == 0 && rep->only_b == 0;
    if (job->has_max_angle && rep->compared && rep->angle_max > job->max_angle_deg)
        add_failure(rep, "max angle %.6g deg > %.6g", rep->angle_max, job->max_angle_deg);
    if (job->has_mean_angle && rep->compared && rep->angle_mean > job->mean_angle_deg)
        add_failure(rep, "mean angle %.6g deg > %.6g", rep->angle_mean, job->mean_angle_deg);
    if (!job->has_max_angle && !job->has_mean_angle && rep->identical != rep->compared)
        add_failure(rep, "%llu of %llu compared texels differ", (unsigned long long)(rep->compared - rep->identical),
                    (unsigned long long)rep->compared);
    if (rep->handedness_mismatch)
        add_failure(rep, "%llu handedness mismatches", (unsigned long long)rep->handedness_mismatch);
    if (rep->nonfinite)
        add_failure(rep, "%llu texels with NaN or Inf", (unsigned long long)rep->nonfinite);
    if (!job->allow_missing && rep->only_a)
        add_failure(rep, "%llu texels only in A", (unsigned long long)rep->only_a);
    if (!job->allow_missing && rep->only_b)
        add_failure(rep, "%llu texels only in B", (unsigned long long)rep->only_b);
    rep->pass = rep->failures[0] == 0;
    return VB_OK;
}

vb_result vb_diff_run(const vb_diff_job* job, vb_diff_report* rep, vb_error* err)
{
    memset(rep, 0, sizeof(*rep));
    if (!job || !job->path_a || !job->path_b)
        return vb_error_set(err, VB_E_USAGE, "diff: two textures are needed");
    vb_texture *a = NULL, *b = NULL;
    char *kv_a = NULL, *kv_b = NULL;
    vb_result r = vb_texture_read(job->path_a, &a, &kv_a, err);
    if (r == VB_OK)
        r = vb_texture_read(job->path_b, &b, &kv_b, err);
    if (r == VB_OK)
        r = vb_diff_textures(a, kv_a, b, kv_b, job, rep, err);
    vb_texture_free(a);
    vb_texture_free(b);
    vb_free(kv_a);
    vb_free(kv_b);
    return r;
}
