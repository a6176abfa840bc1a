/* This file is part of volbake; see vb.h for version/license details */
/* `volbake bench`: run time against error, every timing a median over repeats and every
 * comparison a ratio against a baseline run in the same process (SPEC §7):
 *   1. kernel: dense two-zone grids vs memcpy of the same bytes, a naive scalar
 *      kernel, and openvdb::tools::gradient;
 *   2. scene: synth assets with their mesh over resolutions (cost follows the surface);
 *   3. run time against error: options and packings on analytic assets;
 *   4. quantization alone;
 *   5. encode: the blob's UV atlas at up to 100k triangles, each stage against the
 *      OpenVDB meshToVolume it is built on;
 *   6. batch: 100 small assets in one `bake --batch` process against 100 separate
 *      `volbake bake` processes, and the up-to-date skip path;
 *   7. start-up: commands that touch no .vdb (and an up-to-date bake) against /bin/true,
 *      interleaved in the same run (issue 13: <= 3x), and what a .vdb read adds;
 *   8. stages: whole bakes (synth torus 128 and 256, --asset at 256) one process a run,
 *      each stage against its floor, and each bake's peak RSS (issue 13). */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE /* wait4: the peak RSS of one bake process (table 8) */
#include "../vb.h"
#include "job.h"
#include "../core/stats.h"
#include "../core/vb_internal.h" /* vb__tangents_bake_kernel: the scalar reference */
#include "../io/io_internal.h"   /* vb__file_sink_write: the write floor */

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <spawn.h>
#include <stdio.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif
#include <sys/wait.h>
#include <time.h>

extern char** environ;

static double median(double* v, int n)
{
    qsort(v, (size_t)n, sizeof(double), vb__cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Peak RSS of one in-process run (table 2): getrusage's ru_maxrss is the process's running
 * maximum (every scene showed the largest one's), so the high-water mark is reset before the
 * run (/proc/self/clear_refs "5", Linux >= 4.0: VmHWM becomes the current RSS) and read
 * after it (VmHWM).  -1 when /proc cannot do it. */
static int rss_reset(void)
{
    vb__heap_give_back(); /* the pages an earlier scene freed: else the start counts them (sphere32 after torus512) */
    FILE* f = fopen("/proc/self/clear_refs", "w");
    if (!f)
        return 0;
    int ok = fputs("5", f) >= 0;
    return (fclose(f) == 0) & ok;
}

static double rss_hwm_mb(void)
{
    FILE* f = fopen("/proc/self/status", "r");
    char line[256];
    double kb = -1;
    while (f && fgets(line, sizeof(line), f))
        if (!strncmp(line, "VmHWM:", 6))
            kb = strtod(line + 6, NULL);
    if (f)
        fclose(f);
    return kb < 0 ? -1.0 : kb / 1024.0;
}

typedef struct bench {
    const vb_bench_options* opt;
    int repeats, threads;
    vb_sb md, csv, plot;
    uint32_t pass, miss;
} bench;

/* RFC 4180: a case name with a comma or a quote is quoted, its quotes doubled */
static void csv_field(vb_sb* sb, const char* s)
{
    if (!strpbrk(s, ",\"\n")) {
        vb_sb_printf(sb, "%s,", s);
        return;
    }
    vb_sb_printf(sb, "\"");
    for (; *s; ++s)
        vb_sb_printf(sb, "%s%c", *s == '"' ? "\"" : "", *s);
    vb_sb_printf(sb, "\",");
}

static void csv_row(bench* b, const char* table, const char* name, const char* metric, double v)
{
    csv_field(&b->csv, table);
    csv_field(&b->csv, name);
    csv_field(&b->csv, metric);
    vb_sb_printf(&b->csv, "%.9g\n", v);
}

static void target(bench* b, const char* what, double measured, const char* op, double bound)
{
    int ok = !strcmp(op, "<=") ? measured <= bound : measured >= bound;
    ok ? b->pass++ : b->miss++;
    vb_sb_printf(&b->md, "| %s | %.3g | %s %.3g | %s |\n", what, measured, op, bound, ok ? "PASS" : "MISS");
}

static void progress(bench* b, const char* stage, double f)
{
    if (b->opt->hooks.progress)
        b->opt->hooks.progress(b->opt->hooks.user, stage, f);
}

/* ------------------------------------------------------------ 1. kernel */

static vb_volume* dense_volume(int n)
{
    vb_affine xf = {{1.0 / n, 0, 0, 0, 1.0 / n, 0, 0, 0, 1.0 / n}, {0, 0, 0}};
    vb_volume* vol = NULL;
    if (vb_volume_create(&xf, &vol, NULL) != VB_OK)
        return NULL;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                double x = (double)i / n, y = (double)j / n, z = (double)k / n;
                /* two zones split at x = 1/2, smooth unrelated maps in each */
                int zone = i < n / 2 ? 1 : 2;
                float u = (float)(zone == 1 ? x + 0.2 * sin(3 * y) + 0.1 * z : 0.5 * y - 0.3 * z * z);
                float v = (float)(zone == 1 ? y + 0.1 * cos(2 * z) : x + 0.2 * z);
                if (!vb_volume_set(vol, i, j, k, u, v, zone)) {
                    vb_volume_free(vol);
                    return NULL;
                }
            }
    vb_volume_sort_bricks(vol);
    vb_volume_activate_all(vol);
    return vol;
}

/* The obvious scalar loop, kept here only as a baseline: one hash lookup per
 * neighbour, first-order one-sided differences, grad u, no fill. */
static void naive_kernel(const vb_volume* vol, const vb_affine* inv, float* out)
{
    size_t nb = vb_volume_brick_count(vol);
    for (size_t bi = 0; bi < nb; ++bi) {
        const vb_brick* b = vb_volume_brick_const(vol, bi);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            float* t = vb_brick_tangent(out, b, s); /* NULL: not active, no room */
            if (!t)
                continue;
            t[0] = t[1] = t[2] = t[3] = 0.0f;
            int32_t z = b->zone[s];
            if (!z)
                continue;
            int32_t p[3] = {b->origin[0] + (s & 7), b->origin[1] + ((s >> 3) & 7), b->origin[2] + (s >> 6)};
            double d[3];
            for (int a = 0; a < 3; ++a) {
                int32_t q[3] = {p[0], p[1], p[2]}, r[3] = {p[0], p[1], p[2]};
                q[a]++;
                r[a]--;
                float fu, bu;
                int f = vb_volume_get(vol, q[0], q[1], q[2], &fu, NULL) == z;
                int bw = vb_volume_get(vol, r[0], r[1], r[2], &bu, NULL) == z;
                float cu = b->u[s];
                d[a] = f && bw ? 0.5 * (fu - bu) : f ? fu - cu : bw ? cu - bu : 0.0;
            }
            double g[3], len = 0;
            for (int r = 0; r < 3; ++r) {
                g[r] = inv->a[r] * d[0] + inv->a[3 + r] * d[1] + inv->a[6 + r] * d[2];
                len += g[r] * g[r];
            }
            len = sqrt(len);
            if (len > 0)
                t[0] = (float)(g[0] / len), t[1] = (float)(g[1] / len), t[2] = (float)(g[2] / len), t[3] = 1.0f;
        }
    }
}

static vb_result table_kernel(bench* b, vb_error* err)
{
    int sizes_full[3] = {64, 128, 256}, sizes_quick[2] = {32, 64};
    const int* sizes = b->opt->quick ? sizes_quick : sizes_full;
    int count = b->opt->quick ? 2 : 3;
    vb_sb_printf(&b->md,
                 "## 1. Kernel: dense grids, two zones (median of %d; the %s kernel)\n\n"
                 "| grid | texels | bake 1 thread | bake %d threads | ns/texel (%d thr) | 1 thr/%d thr | memcpy "
                 "| bake/memcpy | scalar ref 1 thr | ref/bake(1) | naive 1 thr | naive/bake(1) | vdb gradient "
                 "| gradient/bake |\n"
                 "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
                 b->repeats, vb__kernel_best_name(), b->threads, b->threads, b->threads);
    double last_ratio_memcpy = 0, last_ratio_vdb = 0, last_ratio_threads = 0;
    size_t differ = 0; /* texel slots where the kernel's bytes are not the scalar reference's */
    for (int si = 0; si < count; ++si) {
        int n = sizes[si];
        progress(b, "kernel", (double)si / count);
        vb_volume* vol = dense_volume(n);
        if (!vol)
            return vb_error_set(err, VB_E_NOMEM, "bench: out of memory for a %d^3 grid", n);
        size_t texels = (size_t)n * n * n;
        float* out = (float*)vb_malloc(vb_tangents_size(vol) * sizeof(float));
        /* memcpy of the kernel's input + output bytes: u, v, zone in; 4 floats out */
        size_t bytes = texels * (3 * 4 + 4 * 4);
        uint8_t* src = (uint8_t*)vb_malloc(bytes);
        uint8_t* dst = (uint8_t*)vb_malloc(bytes);
        float* u = (float*)vb_malloc(texels * sizeof(float));
        float* ref = (float*)vb_malloc(vb_tangents_size(vol) * sizeof(float));
        if (!out || !src || !dst || !u || !ref) {
            vb_free(out), vb_free(src), vb_free(dst), vb_free(u), vb_free(ref);
            vb_volume_free(vol);
            return vb_error_set(err, VB_E_NOMEM, "bench: out of memory for a %d^3 grid", n);
        }
        memset(src, 1, bytes);
        memset(dst, 0, bytes);
        double t1[32], tn[32], tm[32], tv = 0, tnaive[32], tref[32];
        vb_bake_options o1, on;
        memset(&o1, 0, sizeof(o1));
        o1.threads = 1;
        on = o1;
        on.threads = b->threads;
        vb_bake_stats st;
        vb_affine inv;
        vb_affine_invert(vb_volume_transform(vol), &inv);
        int naive_repeats = b->repeats < 3 ? b->repeats : 3;
        for (int r = 0; r < b->repeats; ++r) {
            double t = vb__now_seconds();
            vb_tangents_bake(vol, &o1, out, &st, NULL);
            t1[r] = vb__now_seconds() - t;
            t = vb__now_seconds();
            vb_tangents_bake(vol, &on, out, &st, NULL);
            tn[r] = vb__now_seconds() - t;
            t = vb__now_seconds();
            memcpy(dst, src, bytes);
            tm[r] = vb__now_seconds() - t;
            src[r] ^= dst[bytes - 1 - r]; /* keep the copy observable */
            /* the scalar reference kernel (issue 13: every fast path is byte-identical to it) */
            t = vb__now_seconds();
            vb__tangents_bake_kernel(vol, &o1, ref, &st, VB__KERNEL_SCALAR, NULL);
            tref[r] = vb__now_seconds() - t;
            if (r == 0) {
                const size_t floats = vb_tangents_size(vol); /* a count over every brick: once, not a texel */
                for (size_t i = 0; i < floats; i += 4)
                    differ += memcmp(&ref[i], &out[i], 4 * sizeof(float)) != 0;
            }
            if (r < naive_repeats) {
                t = vb__now_seconds();
                naive_kernel(vol, &inv, out);
                tnaive[r] = vb__now_seconds() - t;
            }
        }
        for (int k = 0; k < n; ++k)
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i)
                    vb_volume_get(vol, i, j, k, &u[(size_t)i + (size_t)n * ((size_t)j + (size_t)n * k)], NULL);
        vb_result r = vb_vdb_bench_gradient(u, n, b->repeats, &tv, err);
        double m1 = median(t1, b->repeats), mn = median(tn, b->repeats), mm = median(tm, b->repeats);
        double mnaive = median(tnaive, naive_repeats), mref = median(tref, b->repeats);
        vb_sb_printf(&b->md,
                     "| %d^3 | %zu | %.4f s | %.4f s | %.2f | %.2f | %.4f s | %.2f | %.4f s | %.2f | %.4f s | %.1f "
                     "| %.4f s | %.1f |\n",
                     n, texels, m1, mn, 1e9 * mn / (double)texels, m1 / mn, mm, mn / mm, mref, mref / m1, mnaive,
                     mnaive / m1, tv, tv / mn);
        char name[32];
        snprintf(name, sizeof(name), "dense%d", n);
        csv_row(b, "kernel", name, "bake_1thread_s", m1);
        csv_row(b, "kernel", name, "bake_all_s", mn);
        csv_row(b, "kernel", name, "memcpy_s", mm);
        csv_row(b, "kernel", name, "naive_s", mnaive);
        csv_row(b, "kernel", name, "scalar_reference_s", mref);
        csv_row(b, "kernel", name, "vdb_gradient_s", tv);
        last_ratio_memcpy = mn / mm;
        last_ratio_vdb = tv / mn;
        last_ratio_threads = m1 / mn;
        vb_free(out), vb_free(src), vb_free(dst), vb_free(u), vb_free(ref);
        vb_volume_free(vol);
        if (r != VB_OK)
            return r;
    }
    vb_sb_printf(&b->md, "\n| target (largest grid) | measured | bound | |\n|---|---|---|---|\n");
    target(b, "bake kernel / memcpy of the same bytes", last_ratio_memcpy, "<=", 2.0);
    target(b, "openvdb::tools::gradient / bake kernel (per texel)", last_ratio_vdb, ">=", 5.0);
    if (b->threads >= 2) {
        char what[64];
        snprintf(what, sizeof(what), "bake kernel 1 thread / %d threads", b->threads);
        target(b, what, last_ratio_threads, ">=", 1.8);
    }
    target(b, "texels whose bytes differ from the scalar reference kernel (every grid)", (double)differ, "<=", 0.0);
    vb_sb_printf(&b->md, "\n");
    return VB_OK;
}

/* ------------------------------------------------------------ 2. scene */

typedef struct scene_row {
    double t_active, t_bake, t_pack;
    uint64_t box, present, active, baked;
    double rss_mb, rss_start_mb, rss_bound_mb;
} scene_row;

/* The pack as the bake does it for .ktx2 and .raw (write_output): the box slab by slab into
 * one slab buffer (vb__slab_reader, the writers' own), never the dense box whole.  Table 2
 * packed the whole box before (vb_texture_pack, only a flipbook's path): a fresh 562 MB
 * buffer at sphere512 whose first touch of each page cost more than the packing (1.05 s
 * against 0.02 s at 256, a time growth of 6.3 per 2x resolution). */
static vb_result pack_slabs(const vb_volume* vol, const float* tangents, const vb_volume_stats* vs, int threads,
                            vb_error* err)
{
    vb_texture plan;
    vb_texture_slabs* slabs = NULL;
    vb_result r = vb_texture_plan(vol, VB_FORMAT_RGBA8, vs->index_min, vs->index_max, 0, &plan, err);
    if (r == VB_OK)
        r = vb_texture_slabs_create(vol, tangents, &plan, threads, &slabs, err);
    vb_slab_reader sr;
    if (r == VB_OK && !vb__slab_reader_init(&sr, &plan, slabs))
        r = vb_error_set(err, VB_E_NOMEM, "bench: out of memory for a slab");
    if (r == VB_OK) {
        volatile uint8_t sink = 0; /* keep the packing observable */
        size_t n;
        for (const uint8_t* p; (p = vb__slab_reader_next(&sr, &n)) != NULL;)
            sink ^= p[n / 2];
        (void)sink;
        vb_free(sr.buf);
    }
    vb_texture_slabs_free(slabs);
    return r;
}

static vb_result run_scene(bench* b, vb_synth_shape shape, int res, scene_row* row, vb_error* err)
{
    vb_synth_options so;
    memset(&so, 0, sizeof(so));
    so.shape = shape;
    so.resolution = res;
    vb_mesh* mesh = NULL;
    vb_volume* vol = NULL;
    vb_synth_report srep;
    const int rss_ok = rss_reset();
    const double rss_start = rss_ok ? rss_hwm_mb() : -1.0; /* the bench's own pages: libraries, table 1 */
    vb_result r = vb_synth_build(&so, &mesh, &vol, &srep, err);
    if (r != VB_OK)
        return r;
    double ta[32], tb[32], tp[32];
    vb_active_options ao;
    memset(&ao, 0, sizeof(ao));
    ao.threads = b->threads;
    vb_bake_options bo;
    memset(&bo, 0, sizeof(bo));
    bo.threads = b->threads;
    float* out = NULL; /* 4 floats an active texel: sized once the active set is known */
    vb_active_stats as;
    vb_bake_stats bs;
    vb_volume_stats vs;
    for (int k = 0; r == VB_OK && k < b->repeats; ++k) {
        double t = vb__now_seconds();
        r = vb_active_set_compute(vol, mesh, &ao, &as, err);
        ta[k] = vb__now_seconds() - t;
        if (r == VB_OK && !out && !(out = (float*)vb_malloc((vb_tangents_size(vol) + 4) * sizeof(float))))
            r = vb_error_set(err, VB_E_NOMEM, "bench: out of memory");
        t = vb__now_seconds();
        if (r == VB_OK)
            r = vb_tangents_bake(vol, &bo, out, &bs, err);
        tb[k] = vb__now_seconds() - t;
        vb_volume_compute_stats(vol, &vs);
        t = vb__now_seconds();
        if (r == VB_OK)
            r = pack_slabs(vol, out, &vs, b->threads, err);
        tp[k] = vb__now_seconds() - t;
    }
    if (r == VB_OK) {
        row->t_active = median(ta, b->repeats);
        row->t_bake = median(tb, b->repeats);
        row->t_pack = median(tp, b->repeats);
        row->box = 1;
        for (int c = 0; c < 3; ++c)
            row->box *= (uint64_t)(vs.index_max[c] - vs.index_min[c] + 1);
        row->present = vs.present;
        row->active = vs.active;
        row->baked = bs.baked;
        row->rss_mb = rss_ok ? rss_hwm_mb() : -1.0;
        row->rss_start_mb = rss_start;
        /* grid bytes in memory (u, v, zone of each present texel) + the packed rgba8 box */
        row->rss_bound_mb = ((double)vs.present * 12.0 + (double)row->box * 4.0) / (1024.0 * 1024.0);
    }
    vb_free(out);
    vb_mesh_free(mesh);
    vb_volume_free(vol);
    return r;
}

static vb_result table_scene(bench* b, vb_error* err)
{
    int res_full[5] = {32, 64, 128, 256, 512}, res_quick[2] = {32, 64};
    const int* res = b->opt->quick ? res_quick : res_full;
    int count = b->opt->quick ? 2 : 5;
    vb_sb_printf(
        &b->md,
        "## 2. Scene: synth assets with their mesh, %d threads (median of %d)\n\n"
        "| asset | box texels | present | active | baked | active set | bake | pack rgba8 | "
        "total | x per 2x res | peak RSS (growth: x grid + rgba8 bytes) |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
        b->threads, b->repeats);
    double worst_growth = 0;
    vb_synth_shape shapes[2] = {VB_SHAPE_TORUS, VB_SHAPE_SPHERE};
    for (int sh = 0; sh < 2; ++sh) {
        double last = 0;
        for (int i = 0; i < count; ++i) {
            progress(b, "scene", (double)(sh * count + i) / (2 * count));
            scene_row row;
            memset(&row, 0, sizeof(row));
            vb_result r = run_scene(b, shapes[sh], res[i], &row, err);
            if (r != VB_OK)
                return r;
            double total = row.t_active + row.t_bake + row.t_pack;
            double growth = last > 0 ? total / last : 0;
            /* growth is judged from 64 up: below, fixed costs dominate */
            if (last > 0 && res[i] >= 128 && growth > worst_growth)
                worst_growth = growth;
            char name[48];
            snprintf(name, sizeof(name), "%s%d", vb_synth_shape_name(shapes[sh]), res[i]);
            char g[16] = "";
            if (growth > 0)
                snprintf(g, sizeof(g), "%.2f", growth);
            char rss[48] = "n/a";
            if (row.rss_mb >= 0)
                snprintf(rss, sizeof(rss), "%.1f MB (+%.1f MB: %.2fx)", row.rss_mb, row.rss_mb - row.rss_start_mb,
                         (row.rss_mb - row.rss_start_mb) / row.rss_bound_mb);
            vb_sb_printf(&b->md, "| %s | %llu | %llu | %llu | %llu | %.4f s | %.4f s | %.4f s | %.4f s | %s | %s |\n",
                         name, (unsigned long long)row.box, (unsigned long long)row.present,
                         (unsigned long long)row.active, (unsigned long long)row.baked, row.t_active, row.t_bake,
                         row.t_pack, total, g, rss);
            csv_row(b, "scene", name, "box_texels", (double)row.box);
            csv_row(b, "scene", name, "active", (double)row.active);
            csv_row(b, "scene", name, "active_set_s", row.t_active);
            csv_row(b, "scene", name, "bake_s", row.t_bake);
            csv_row(b, "scene", name, "pack_s", row.t_pack);
            csv_row(b, "scene", name, "peak_rss_mb", row.rss_mb);
            csv_row(b, "scene", name, "rss_start_mb", row.rss_start_mb);
            csv_row(b, "scene", name, "rss_bound_mb", row.rss_bound_mb);
            last = total;
        }
    }
    vb_sb_printf(&b->md, "\n| target | measured | bound | |\n|---|---|---|---|\n");
    if (!b->opt->quick)
        target(b, "time growth per 2x resolution (worst, from 128 up)", worst_growth, "<=", 4.5);
    vb_sb_printf(&b->md, "\n");
    return VB_OK;
}

/* ------------------------------------------------------------ 3. run time vs error */

typedef struct error_stats {
    double interior_mean, interior_max, seam_mean, seam_max, p99;
    uint64_t n;
} error_stats;

static int is_interior(const vb_volume* vol, int32_t i, int32_t j, int32_t k, int32_t z)
{
    static const int off[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int n = 0; n < 6; ++n)
        if (vb_volume_get(vol, i + off[n][0], j + off[n][1], k + off[n][2], NULL, NULL) != z)
            return 0;
    return 1;
}

/* Texel error of a packed bake vs the analytic tangent (vb_synth_exact). */
static void texel_error(const vb_synth_options* so, const vb_volume* vol, const vb_texture* tex, error_stats* es)
{
    memset(es, 0, sizeof(*es));
    const vb_format_info* fi = vb_format_get(tex->format);
    uint64_t ni = 0, ns = 0;
    size_t cap = 1 << 16, count = 0;
    double* all = (double*)vb_malloc(cap * sizeof(double));
    for (size_t bi = 0; bi < vb_volume_brick_count(vol); ++bi) {
        const vb_brick* br = vb_volume_brick_const(vol, bi);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            if (!br->zone[s])
                continue;
            int32_t p[3] = {br->origin[0] + (s & 7), br->origin[1] + ((s >> 3) & 7), br->origin[2] + (s >> 6)};
            size_t x = (size_t)(p[0] - tex->index_min[0]), y = (size_t)(p[1] - tex->index_min[1]),
                   z = (size_t)(p[2] - tex->index_min[2]);
            float t[4];
            vb_unpack_texel(tex->format, tex->data + fi->bytes * (x + tex->dims[0] * (y + (size_t)tex->dims[1] * z)),
                            t);
            if (t[3] == 0.0f)
                continue;
            double idx[3] = {p[0], p[1], p[2]}, wp[3], ex[4], n[3], got[3] = {t[0], t[1], t[2]};
            vb_affine_apply(vb_volume_transform(vol), idx, wp);
            if (!vb_synth_exact(so, wp, ex, n))
                continue;
            double deg = vb__angle_deg(got, ex);
            if (is_interior(vol, p[0], p[1], p[2], br->zone[s])) {
                es->interior_mean += deg, ni++;
                es->interior_max = fmax(es->interior_max, deg);
            } else {
                es->seam_mean += deg, ns++;
                es->seam_max = fmax(es->seam_max, deg);
            }
            if (all && count == cap) {
                double* g = (double*)vb_realloc(all, cap * sizeof(double), 2 * cap * sizeof(double));
                if (!g) {
                    vb_free(all);
                    all = NULL;
                } else {
                    all = g;
                    cap *= 2;
                }
            }
            if (all)
                all[count++] = deg;
        }
    }
    es->interior_mean /= (double)(ni ? ni : 1);
    es->seam_mean /= (double)(ns ? ns : 1);
    es->n = ni + ns;
    if (all && count) {
        qsort(all, count, sizeof(double), vb__cmp_double);
        es->p99 = vb__percentile(all, count, 0.99); /* nearest rank, as every report (was rank 0.99 (n - 1)) */
    }
    vb_free(all);
}

typedef struct variant {
    const char* name;
    vb_format format;
    vb_bake_options bake;
} variant;

static vb_result table_error(bench* b, vb_error* err)
{
    int res_full[3] = {32, 64, 128}, res_quick[1] = {32};
    const int* res = b->opt->quick ? res_quick : res_full;
    int rcount = b->opt->quick ? 1 : 3;
    /* one factor at a time from the defaults, plus the zone-unaware baseline */
    variant v[12];
    int nv = 0;
    memset(v, 0, sizeof(v));
    const char* names[] = {"default (rgba8 dpdu lsq ortho fill)",
                           "rgb10a2",
                           "rgba16f",
                           "rgba32f",
                           "--tangent gradu",
                           "--seam-order 1",
                           "--no-orthogonalize",
                           "--fill none",
                           "seed: gradu seam1 fill-none",
                           "zone-unaware (baseline)",
                           "--seam-order 2 (rgba32f)"};
    for (nv = 0; nv < 11; ++nv)
        v[nv].name = names[nv];
    v[1].format = VB_FORMAT_RGB10A2;
    v[2].format = VB_FORMAT_RGBA16F;
    v[3].format = VB_FORMAT_RGBA32F;
    v[4].bake.tangent = VB_TANGENT_GRADU;
    v[5].bake.seam_order = 1;
    v[6].bake.orthogonalize = VB_ORTHO_OFF;
    v[7].bake.fill = VB_FILL_NONE;
    v[8].bake.tangent = VB_TANGENT_GRADU, v[8].bake.seam_order = 1, v[8].bake.fill = VB_FILL_NONE;
    v[9].bake.zone_unaware = 1;
    v[10].format = VB_FORMAT_RGBA32F, v[10].bake.seam_order = 2; /* the stencils alone: against rgba32f */
    struct {
        const char* name;
        double skew;
        int mirror, zones, rotate;
    } assets[4] = {{"torus", 0.0, 0, 0, 0},
                   {"torus --skew 0.5", 0.5, 0, 0, 0},
                   {"torus --mirror", 0.0, 1, 0, 0},
                   {"torus --zones 4 --rotate (cuts cross the band obliquely)", 0.0, 0, 4, 1}};
    int nassets = b->opt->quick ? 1 : 4;
    vb_sb_printf(&b->md,
                 "## 3. Run time against error (degrees)\n\n"
                 "Texel columns: each baked texel vs the analytic dP/du at its closest surface point. Eval columns: "
                 "`volbake eval` on the surface (one trilinear fetch as a shader does, orthogonalized to the "
                 "mesh normal) vs the mesh's exact TANGENT; coherent: the seam-aware fetch of "
                 "shaders/volbake_tangent.glsl.\n\n"
                 "| asset | res | variant | bytes/texel | bake s | texel interior mean | texel interior max | "
                 "texel near-seam mean | texel near-seam max | eval interior mean | eval interior p99 | "
                 "eval near-seam mean | eval near-seam max | eval w agree | coherent near-seam mean | "
                 "coherent near-seam max |\n"
                 "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    double target_mean64 = -1, target_max64 = -1, seam_max64 = -1;
    double conv_prev = -1, conv_worst = 1e9;
    for (int a = 0; a < nassets; ++a) {
        vb_sb_printf(&b->plot, "\"%s\"\n", assets[a].name); /* gnuplot columnheader */
        for (int ri = 0; ri < rcount; ++ri) {
            progress(b, "error", (double)(a * rcount + ri) / (nassets * rcount));
            vb_synth_options so;
            memset(&so, 0, sizeof(so));
            so.shape = VB_SHAPE_TORUS;
            so.resolution = res[ri];
            so.skew = assets[a].skew;
            so.mirror = assets[a].mirror;
            so.zones = assets[a].zones;
            so.rotate = assets[a].rotate;
            so.mesh_segments = 4 * res[ri];
            vb_mesh* mesh = NULL;
            vb_volume* vol = NULL;
            vb_synth_report srep;
            vb_result r = vb_synth_build(&so, &mesh, &vol, &srep, err);
            vb_active_options ao;
            memset(&ao, 0, sizeof(ao));
            ao.threads = b->threads;
            vb_active_stats as;
            if (r == VB_OK)
                r = vb_active_set_compute(vol, mesh, &ao, &as, err);
            float* out = r == VB_OK ? (float*)vb_malloc(vb_tangents_size(vol) * sizeof(float)) : NULL;
            if (r == VB_OK && !out)
                r = vb_error_set(err, VB_E_NOMEM, "bench: out of memory");
            vb_volume_stats vs;
            if (r == VB_OK)
                vb_volume_compute_stats(vol, &vs);
            for (int vi = 0; r == VB_OK && vi < nv; ++vi) {
                vb_bake_options bo = v[vi].bake;
                bo.threads = b->threads;
                vb_bake_stats bs;
                double times[32];
                for (int k = 0; r == VB_OK && k < b->repeats; ++k) {
                    double t = vb__now_seconds();
                    r = vb_tangents_bake(vol, &bo, out, &bs, err);
                    times[k] = vb__now_seconds() - t;
                }
                vb_texture* tex = NULL;
                if (r == VB_OK)
                    r = vb_texture_pack(vol, out, v[vi].format, vs.index_min, vs.index_max, 0, b->threads, &tex, err);
                if (r != VB_OK)
                    break;
                error_stats es;
                texel_error(&so, vol, tex, &es);
                vb_eval_options eo;
                memset(&eo, 0, sizeof(eo));
                eo.samples = b->opt->quick ? 20000 : 100000;
                eo.threads = b->threads;
                vb_eval_report er;
                r = vb_eval_memory(mesh, vol, tex, &eo, &er, err);
                vb_texture_free(tex);
                if (r != VB_OK)
                    break;
                double tb = median(times, b->repeats);
                const vb_eval_figures* ef = &er.gpu;
                vb_sb_printf(
                    &b->md,
                    "| %s | %d | %s | %u | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f "
                    "| %.4f | %.4f |\n",
                    assets[a].name, res[ri], v[vi].name, vb_format_get(v[vi].format)->bytes, tb, es.interior_mean,
                    es.interior_max, es.seam_mean, es.seam_max, ef->interior.mean_deg, ef->interior.p99_deg,
                    ef->near_seam.mean_deg, ef->near_seam.max_deg, ef->all.handedness_agreement,
                    er.coherent.near_seam.mean_deg, er.coherent.near_seam.max_deg);
                char name[160];
                snprintf(name, sizeof(name), "%s/%d/%s", assets[a].name, res[ri], v[vi].name);
                csv_row(b, "error", name, "bake_s", tb);
                csv_row(b, "error", name, "interior_mean_deg", es.interior_mean);
                csv_row(b, "error", name, "interior_max_deg", es.interior_max);
                csv_row(b, "error", name, "seam_mean_deg", es.seam_mean);
                csv_row(b, "error", name, "seam_max_deg", es.seam_max);
                csv_row(b, "error", name, "eval_interior_mean_deg", ef->interior.mean_deg);
                csv_row(b, "error", name, "eval_interior_p99_deg", ef->interior.p99_deg);
                csv_row(b, "error", name, "eval_seam_mean_deg", ef->near_seam.mean_deg);
                csv_row(b, "error", name, "eval_seam_max_deg", ef->near_seam.max_deg);
                csv_row(b, "error", name, "eval_handedness_agreement", ef->all.handedness_agreement);
                csv_row(b, "error", name, "coherent_seam_mean_deg", er.coherent.near_seam.mean_deg);
                csv_row(b, "error", name, "coherent_seam_max_deg", er.coherent.near_seam.max_deg);
                if (vi == 3)
                    vb_sb_printf(&b->plot, "%.6f %.6f %d\n", tb, es.interior_mean, res[ri]);
                if (a == 0 && vi == 3) { /* rgba32f, the SPEC §7 accuracy targets */
                    if (res[ri] == 64 || (b->opt->quick && ri == 0)) {
                        target_mean64 = es.interior_mean;
                        target_max64 = es.interior_max;
                        seam_max64 = es.seam_max;
                    }
                    if (conv_prev > 0 && es.interior_mean > 0)
                        conv_worst = fmin(conv_worst, conv_prev / es.interior_mean);
                    conv_prev = es.interior_mean;
                }
            }
            vb_free(out);
            vb_mesh_free(mesh);
            vb_volume_free(vol);
            if (r != VB_OK)
                return r;
        }
        vb_sb_printf(&b->plot, "\n\n");
    }
    vb_sb_printf(&b->md, "\n| target (torus, rgba32f) | measured | bound | |\n|---|---|---|---|\n");
    if (!b->opt->quick) {
        target(b, "interior mean at 64 (deg)", target_mean64, "<=", 0.05);
        target(b, "interior max at 64 (deg)", target_max64, "<=", 0.5);
        target(b, "near-seam max / interior max at 64", seam_max64 / fmax(target_max64, 1e-12), "<=", 3.0);
        target(b, "convergence: error ratio per 2x resolution (worst)", conv_worst, ">=", 3.5);
    }
    vb_sb_printf(&b->md, "\n");
    return VB_OK;
}

/* ------------------------------------------------------------ quantization */

static vb_result table_quantization(bench* b)
{
    int n = b->opt->quick ? 20000 : 200000;
    vb_sb_printf(&b->md,
                 "## 4. Quantization alone: %d random unit vectors\n\n| format | mean deg | max deg | ns/texel |\n"
                 "|---|---|---|---|\n",
                 n);
    uint64_t state = 0x9e3779b97f4a7c15ull;
    double maxes[VB_FORMAT_COUNT], means[VB_FORMAT_COUNT];
    for (int f = 0; f < VB_FORMAT_COUNT; ++f) {
        double sum = 0, mx = 0, t = 0;
        uint8_t buf[16];
        for (int i = 0; i < n; ++i) {
            double d[3], len;
            do { /* uniform on the sphere by rejection, a fixed xorshift stream */
                for (int c = 0; c < 3; ++c) {
                    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
                    d[c] = (double)(state >> 11) / 9007199254740992.0 * 2.0 - 1.0;
                }
                len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            } while (len > 1.0 || len < 1e-3);
            float tv[4] = {(float)(d[0] / len), (float)(d[1] / len), (float)(d[2] / len), 1.0f}, back[4];
            double t0 = vb__now_seconds();
            vb_pack_texel((vb_format)f, tv, buf);
            t += vb__now_seconds() - t0;
            vb_unpack_texel((vb_format)f, buf, back);
            double a[3] = {tv[0], tv[1], tv[2]}, g[3] = {back[0], back[1], back[2]};
            double deg = vb__angle_deg(a, g);
            sum += deg;
            mx = fmax(mx, deg);
        }
        means[f] = sum / n;
        maxes[f] = mx;
        vb_sb_printf(&b->md, "| %s | %.4f | %.4f | %.0f |\n", vb_format_get((vb_format)f)->name, means[f], mx,
                     1e9 * t / n);
        csv_row(b, "quantization", vb_format_get((vb_format)f)->name, "mean_deg", means[f]);
        csv_row(b, "quantization", vb_format_get((vb_format)f)->name, "max_deg", mx);
    }
    vb_sb_printf(&b->md, "\n| target | measured | bound | |\n|---|---|---|---|\n");
    target(b, "rgba8 mean (deg)", means[VB_FORMAT_RGBA8], "<=", 0.05);
    target(b, "rgba8 max (deg)", maxes[VB_FORMAT_RGBA8], "<=", 0.32);
    target(b, "rgb10a2 mean (deg)", means[VB_FORMAT_RGB10A2], "<=", 0.045);
    target(b, "rgb10a2 max (deg)", maxes[VB_FORMAT_RGB10A2], "<=", 0.1);
    target(b, "rgba16f max (deg)", maxes[VB_FORMAT_RGBA16F], "<=", 0.025);
    vb_sb_printf(&b->md, "\n");
    return VB_OK;
}

/* ------------------------------------------------------------ 5. encode */

static vb_result table_encode(bench* b, vb_error* err)
{
    /* blob segments a face edge (12 n^2 triangles) and grid resolutions */
    static const int full[3][2] = {{24, 128}, {92, 128}, {92, 256}}, quick[1][2] = {{8, 32}};
    const int(*rows)[2] = b->opt->quick ? quick : full;
    const int count = b->opt->quick ? 1 : 3, repeats = b->repeats < 3 ? b->repeats : 3;
    vb_sb_printf(&b->md,
                 "## 5. Encode: the blob's 6-chart UV atlas, %d threads (median of %d)\n\n"
                 "| triangles | resolution | texels | zones | charts | band (meshToVolume) | texels | "
                 "fidelity | total | ns/texel | total / band |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
                 b->threads, repeats);
    for (int i = 0; i < count; ++i) {
        progress(b, "encode", (double)i / count);
        vb_mesh* mesh = NULL;
        vb_result r = vb_synth_blob_build(rows[i][0], &mesh, err);
        if (r != VB_OK)
            return r;
        double tc[3], tband[3], tt[3], tf[3], tot[3];
        vb_encode_report rep;
        memset(&rep, 0, sizeof(rep));
        for (int k = 0; r == VB_OK && k < repeats; ++k) {
            vb_encode_job job;
            memset(&job, 0, sizeof(job));
            job.mesh_path = "blob";
            job.mesh = mesh;
            job.resolution = rows[i][1];
            job.threads = b->threads;
            job.dry_run = 1;
            vb_encode_report_free(&rep);
            r = vb_encode_run(&job, &rep, err);
            tc[k] = rep.seconds_charts, tband[k] = rep.seconds_band, tt[k] = rep.seconds_texels;
            tf[k] = rep.seconds_fidelity, tot[k] = rep.seconds_total;
        }
        vb_mesh_free(mesh);
        if (r != VB_OK) {
            vb_encode_report_free(&rep);
            return r;
        }
        double c = median(tc, repeats), band = median(tband, repeats), t = median(tt, repeats), f = median(tf, repeats),
               total = median(tot, repeats);
        vb_sb_printf(&b->md, "| %llu | %d | %llu | %u | %.4f s | %.4f s | %.4f s | %.4f s | %.4f s | %.0f | %.2f |\n",
                     (unsigned long long)rep.triangles, rows[i][1], (unsigned long long)rep.texels, rep.zones, c, band,
                     t, f, total, 1e9 * total / (double)(rep.texels ? rep.texels : 1), total / band);
        char name[48];
        snprintf(name, sizeof(name), "blob%llu_r%d", (unsigned long long)rep.triangles, rows[i][1]);
        csv_row(b, "encode", name, "triangles", (double)rep.triangles);
        csv_row(b, "encode", name, "texels", (double)rep.texels);
        csv_row(b, "encode", name, "band_s", band);
        csv_row(b, "encode", name, "total_s", total);
        csv_row(b, "encode", name, "fidelity_mean_texels", rep.fidelity.mean);
        vb_encode_report_free(&rep);
    }
    vb_sb_printf(&b->md, "\n");
    return VB_OK;
}

/* ------------------------------------------------------------ 6. batch */

/* Runs argv (argv[0] the binary) with stdout and stderr to /dev/null; returns its exit code. */
static int run_process(char* const* argv)
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid;
    int rc = posix_spawn(&pid, argv[0], &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0)
        return -1;
    int status = 0;
    if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status))
        return -1;
    return WEXITSTATUS(status);
}

static vb_result table_batch(bench* b, vb_error* err)
{
    if (!b->opt->self_exe || !b->opt->work_dir)
        return VB_OK;
    const int count = b->opt->quick ? 10 : 100;
    char dir[2048], manifest[2300], prefix[2300], mesh[2400], grid[2400], out[2400], threads[16], one[8] = "1";
    snprintf(dir, sizeof(dir), "%s/batch", b->opt->work_dir);
    mkdir(b->opt->work_dir, 0777);
    mkdir(dir, 0777);
    snprintf(manifest, sizeof(manifest), "%s/jobs.txt", dir);
    snprintf(threads, sizeof(threads), "%d", b->threads);
    FILE* f = fopen(manifest, "w");
    if (!f)
        return vb_error_set(err, VB_E_IO, "%s: cannot create", manifest);
    for (int i = 0; i < count; ++i) {
        progress(b, "batch", 0.25 * i / count);
        vb_synth_options so;
        memset(&so, 0, sizeof(so));
        so.shape = (vb_synth_shape)(i % VB_SHAPE_ANALYTIC_COUNT);
        so.resolution = 16;
        so.mesh_segments = 24;
        so.zones = 2 + i % 3;
        so.generator = b->opt->generator;
        snprintf(prefix, sizeof(prefix), "%s/a%03d", dir, i);
        vb_result r = vb_synth_run(&so, prefix, NULL, err);
        if (r != VB_OK) {
            fclose(f);
            return r;
        }
        fprintf(f, "a%03d.gltf a%03d.vdb -o a%03d.ktx2\n", i, i, i);
    }
    fclose(f);
    char bake[] = "bake", batch_flag[] = "--batch", force[] = "--force", jflag[] = "-j", oflag[] = "-o", q[] = "-q";
    char* exe = (char*)vb_malloc(strlen(b->opt->self_exe) + 1);
    if (!exe)
        return vb_error_set(err, VB_E_NOMEM, "bench: out of memory");
    strcpy(exe, b->opt->self_exe);
    double t_batch[2], t_separate[2], t_skip_batch, t_skip_one;
    int failures = 0;
    for (int k = 0; k < 2; ++k) { /* k = 0: -j1 everywhere; k = 1: all threads */
        char* j = k ? threads : one;
        char* av[] = {exe, bake, batch_flag, manifest, force, jflag, j, q, NULL};
        double t = vb__now_seconds();
        failures += run_process(av) != 0;
        t_batch[k] = vb__now_seconds() - t;
        t = vb__now_seconds();
        for (int i = 0; i < count; ++i) {
            progress(b, "batch", 0.25 + 0.35 * k + 0.35 * i / count);
            snprintf(mesh, sizeof(mesh), "%s/a%03d.gltf", dir, i);
            snprintf(grid, sizeof(grid), "%s/a%03d.vdb", dir, i);
            snprintf(out, sizeof(out), "%s/a%03d.ktx2", dir, i);
            char* sv[] = {exe, bake, mesh, grid, oflag, out, force, jflag, j, q, NULL};
            failures += run_process(sv) != 0;
        }
        t_separate[k] = vb__now_seconds() - t;
    }
    /* the skip path: every output is up to date now */
    {
        char* av[] = {exe, bake, batch_flag, manifest, jflag, threads, q, NULL};
        double t = vb__now_seconds();
        failures += run_process(av) != 0;
        t_skip_batch = vb__now_seconds() - t;
        char* sv[] = {exe, bake, mesh, grid, oflag, out, jflag, threads, q, NULL}; /* the last asset */
        t = vb__now_seconds();
        for (int i = 0; i < 10; ++i)
            failures += run_process(sv) != 0;
        t_skip_one = (vb__now_seconds() - t) / 10;
    }
    vb_free(exe);
    if (failures)
        return vb_error_set(err, VB_E_INTERNAL, "bench: %d volbake runs failed in %s", failures, dir);
    vb_sb_printf(&b->md,
                 "## 6. Batch: %d small synth assets (16 texels across), one process against one each\n\n"
                 "| threads | one batch | separate processes | assets/s batch | assets/s separate | "
                 "batch speed-up |\n|---|---|---|---|---|---|\n",
                 count);
    for (int k = 0; k < 2; ++k) {
        vb_sb_printf(&b->md, "| %s | %.3f s | %.3f s | %.1f | %.1f | %.2f |\n", k ? threads : "1", t_batch[k],
                     t_separate[k], count / t_batch[k], count / t_separate[k], t_separate[k] / t_batch[k]);
        csv_row(b, "batch", k ? "all_threads" : "one_thread", "batch_s", t_batch[k]);
        csv_row(b, "batch", k ? "all_threads" : "one_thread", "separate_s", t_separate[k]);
    }
    vb_sb_printf(&b->md,
                 "\nUp to date (nothing baked): %.2f ms an asset in a batch, %.1f ms for one `volbake bake` "
                 "process (start-up included).\n\n",
                 1e3 * t_skip_batch / count, 1e3 * t_skip_one);
    csv_row(b, "batch", "skip", "batch_ms_per_asset", 1e3 * t_skip_batch / count);
    csv_row(b, "batch", "skip", "process_ms", 1e3 * t_skip_one);
    return VB_OK;
}

/* ------------------------------------------------------------ 7. start-up */

/* Seconds of one run of argv (stdout, stderr to /dev/null), -1 when it fails. */
static double time_process(char* const* argv)
{
    double t = vb__now_seconds();
    int rc = run_process(argv);
    return rc == 0 ? vb__now_seconds() - t : -1.0;
}

static double mtime_of(const char* path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (double)st.st_mtim.tv_sec + 1e-9 * (double)st.st_mtim.tv_nsec : -1.0;
}

enum { STARTUP_CMDS = 8, STARTUP_TARGETS = 6, STARTUP_ARGS = 12 };

static vb_result table_startup(bench* b, vb_error* err)
{
    if (!b->opt->self_exe || !b->opt->work_dir)
        return VB_OK;
    char dir[2048], prefix[2300], gltf[2400], vdb[2400], ktx2[2400], dry[2400], big[2300], big_gltf[2400],
        big_vdb[2400], big_ktx2[2400];
    snprintf(dir, sizeof(dir), "%s/startup", b->opt->work_dir);
    mkdir(b->opt->work_dir, 0777);
    mkdir(dir, 0777);
    snprintf(prefix, sizeof(prefix), "%s/torus", dir);
    vb_synth_options so;
    memset(&so, 0, sizeof(so));
    so.shape = VB_SHAPE_TORUS;
    so.resolution = 32;
    so.mesh_segments = 48;
    so.generator = b->opt->generator;
    vb_result r = vb_synth_run(&so, prefix, NULL, err);
    /* an up-to-date bake of a 1.1 MB glTF (192 segments: a 1.1 MB .bin) hashes it and
     * parses nothing (the files it read are stored in the output, src/pipeline/bake.c) */
    snprintf(big, sizeof(big), "%s/torus_1mb", dir);
    so.mesh_segments = 192;
    if (r == VB_OK)
        r = vb_synth_run(&so, big, NULL, err);
    if (r != VB_OK)
        return r;
    snprintf(big_gltf, sizeof(big_gltf), "%s.gltf", big);
    snprintf(big_vdb, sizeof(big_vdb), "%s.vdb", big);
    snprintf(big_ktx2, sizeof(big_ktx2), "%s.ktx2", big);
    snprintf(gltf, sizeof(gltf), "%s.gltf", prefix);
    snprintf(vdb, sizeof(vdb), "%s.vdb", prefix);
    snprintf(ktx2, sizeof(ktx2), "%s.ktx2", prefix);
    snprintf(dry, sizeof(dry), "%s_dry.ktx2", prefix);
    char exe[4096];
    snprintf(exe, sizeof(exe), "%s", b->opt->self_exe);
    char version[] = "--version", help[] = "--help", info[] = "info", diff[] = "diff", bake[] = "bake", o[] = "-o",
         q[] = "-q", j1[] = "-j", one[] = "1", no_mesh[] = "--no-mesh", dry_run[] = "--dry-run";
    char* first[] = {exe, bake, gltf, vdb, o, ktx2, j1, one, q, NULL};
    char* first_big[] = {exe, bake, big_gltf, big_vdb, o, big_ktx2, j1, one, q, NULL};
    if (run_process(first) != 0 || run_process(first_big) != 0)
        return vb_error_set(err, VB_E_INTERNAL, "bench: volbake bake %s %s -o %s failed", gltf, vdb, ktx2);
    const double baked_at = mtime_of(ktx2), big_baked_at = mtime_of(big_ktx2);
    /* rows 0..STARTUP_TARGETS-1 have the <= 3x target; the last ones read a .vdb */
    static const char* const names[STARTUP_CMDS] = {"`--version`",
                                                    "`--help`",
                                                    "`info` .ktx2",
                                                    "`diff` .ktx2 .ktx2",
                                                    "`bake` up to date",
                                                    "`bake` up to date (1.1 MB glTF)",
                                                    "`info` .vdb (32^3 torus)",
                                                    "`bake --no-mesh --dry-run` .vdb"};
    char* argv[STARTUP_CMDS][STARTUP_ARGS] = {
        {exe, version, NULL},
        {exe, help, NULL},
        {exe, info, ktx2, NULL},
        {exe, diff, ktx2, ktx2, NULL},
        {exe, bake, gltf, vdb, o, ktx2, j1, one, q, NULL},
        {exe, bake, big_gltf, big_vdb, o, big_ktx2, j1, one, q, NULL},
        {exe, info, vdb, NULL},
        {exe, bake, no_mesh, vdb, o, dry, dry_run, j1, one, q, NULL},
    };
    char true_path[] = "/bin/true";
    char* true_argv[] = {true_path, NULL};
    const int n = b->opt->quick ? 5 : 21;
    double* t = (double*)vb_calloc((size_t)n * (STARTUP_CMDS + 1), sizeof(double));
    if (!t)
        return vb_error_set(err, VB_E_NOMEM, "bench: out of memory");
    int failed = -2;
    for (int i = 0; i < n && failed == -2; ++i) { /* interleaved: a busy moment hits every row alike */
        progress(b, "start-up", (double)i / n);
        if ((t[i] = time_process(true_argv)) < 0)
            failed = -1;
        for (int c = 0; c < STARTUP_CMDS && failed == -2; ++c)
            if ((t[(size_t)(c + 1) * n + i] = time_process(argv[c])) < 0)
                failed = c;
    }
    if (failed != -2) {
        vb_free(t);
        return vb_error_set(err, VB_E_INTERNAL, "bench: start-up run of %s failed in %s",
                            failed < 0 ? "/bin/true" : names[failed], dir);
    }
    if (mtime_of(ktx2) != baked_at || mtime_of(big_ktx2) != big_baked_at) {
        vb_free(t);
        return vb_error_set(err, VB_E_INTERNAL, "%s: the up-to-date bake wrote it again",
                            mtime_of(ktx2) != baked_at ? ktx2 : big_ktx2);
    }
    const double floor_s = median(t, n);
    vb_sb_printf(&b->md,
                 "## 7. Start-up: each command against /bin/true, medians of %d interleaved runs\n\n"
                 "| command | median | /bin/true | ratio | target |\n|---|---|---|---|---|\n",
                 n);
    for (int c = 0; c < STARTUP_CMDS; ++c) {
        const double m = median(t + (size_t)(c + 1) * n, n), ratio = m / floor_s;
        const int targeted = c < STARTUP_TARGETS, ok = ratio <= 3.0;
        if (targeted)
            ok ? b->pass++ : b->miss++;
        vb_sb_printf(&b->md, "| %s | %.2f ms | %.2f ms | %.1fx | %s |\n", names[c], 1e3 * m, 1e3 * floor_s, ratio,
                     targeted ? (ok ? "<= 3x PASS" : "<= 3x MISS") : "(reads a .vdb: OpenVDB in the helper)");
        csv_row(b, "startup", names[c], "median_ms", 1e3 * m);
        csv_row(b, "startup", names[c], "ratio_true", ratio);
    }
    csv_row(b, "startup", "/bin/true", "median_ms", 1e3 * floor_s);
    vb_sb_printf(&b->md, "\n");
    vb_free(t);
    return VB_OK;
}

/* ------------------------------------------------------------ 8. stages */

/* One `volbake bake` as its own process (so that its peak RSS is its own, per scene):
 * stdout (the --json=mini report) to json_path; wall seconds and ru_maxrss (KB) out. */
/* snprintf "%s%s%s" into out of cap bytes (paths of table 8) */
__attribute__((noinline)) /* a path that does not fit is cut: the run then fails naming it */
static void
join3(char* out, size_t cap, const char* a, const char* b, const char* c)
{
    snprintf(out, cap, "%s%s%s", a, b, c);
}

static int run_timed(char* const* argv, const char* json_path, double* wall, long* maxrss_kb)
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, json_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid;
    double t = vb__now_seconds();
    int rc = posix_spawn(&pid, argv[0], &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0)
        return -1;
    int status = 0;
    struct rusage ru;
    if (wait4(pid, &status, 0, &ru) < 0 || !WIFEXITED(status))
        return -1;
    *wall = vb__now_seconds() - t;
    *maxrss_kb = ru.ru_maxrss;
    return WEXITSTATUS(status);
}

/* The peak RSS of one run, its own (issue 13).  A process the bench starts (posix_spawn,
 * vfork or fork) begins with the bench's resident pages as its maxrss: exec keeps the larger
 * of the old image's and the new one's (Linux exec_mmap), so wait4 gave every run the bench's
 * own peak (1975 MB for every scene).  So the run is started by a fresh /bin/sh (small: its
 * image replaces the bench's copy, but that copy's maxrss stays with the shell), which forks
 * it in the background, writes its pid to fd 3 and exits; the bench, a child subreaper,
 * inherits the run and reads its own ru_maxrss from wait4 (with those of its helpers: wait4
 * folds in the children it waited for).  -1 when this cannot be done (not Linux). */
static int run_peak_rss(char* const* argv, const char* json_path, long* maxrss_kb)
{
    *maxrss_kb = -1;
#ifdef PR_SET_CHILD_SUBREAPER
    if (prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) != 0)
        return -1;
    char* sh_argv[64];
    char sh[] = "/bin/sh", c[] = "-c", script[] = "\"$@\" 3>&- & echo $! >&3", name[] = "sh";
    int n = 0;
    sh_argv[n++] = sh, sh_argv[n++] = c, sh_argv[n++] = script, sh_argv[n++] = name;
    for (int i = 0; argv[i] && n < 63; ++i)
        sh_argv[n++] = argv[i];
    sh_argv[n] = NULL;
    int fd[2];
    if (pipe(fd) != 0)
        return -1;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, json_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addclose(&fa, fd[0]); /* before the dup2: fd[0] may be 3 */
    posix_spawn_file_actions_adddup2(&fa, fd[1], 3);
    pid_t sh_pid;
    int rc = posix_spawn(&sh_pid, sh_argv[0], &fa, NULL, sh_argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    close(fd[1]);
    char buf[32] = {0};
    size_t got = 0;
    ssize_t k;
    while (rc == 0 && got < sizeof(buf) - 1 && (k = read(fd[0], buf + got, sizeof(buf) - 1 - got)) > 0)
        got += (size_t)k;
    close(fd[0]);
    int status = 0;
    if (rc != 0 || waitpid(sh_pid, &status, 0) < 0)
        return -1;
    pid_t run = (pid_t)strtol(buf, NULL, 10);
    struct rusage ru;
    if (run <= 0 || wait4(run, &status, 0, &ru) < 0 || !WIFEXITED(status))
        return -1;
    *maxrss_kb = ru.ru_maxrss;
    return WEXITSTATUS(status);
#else
    (void)argv, (void)json_path;
    return -1;
#endif
}

/* "key":number after "seconds" (or anywhere with section NULL) in a --json=mini report */
static double json_number(const char* text, const char* section, const char* key)
{
    const char* p = text;
    if (section && !(p = strstr(text, section)))
        return -1.0;
    char pat[64];
    snprintf(pat, sizeof(pat), "\"%s\":", key);
    p = strstr(p, pat);
    return p ? strtod(p + strlen(pat), NULL) : -1.0;
}

/* the grid's "dims":[x,y,z] in a --json=mini report, the box a dense output holds (0 if absent) */
static double json_box_texels(const char* text)
{
    const char* p = strstr(text, "\"dims\":[");
    if (!p)
        return 0;
    p += strlen("\"dims\":[");
    double box = 1;
    for (int a = 0; a < 3; ++a) {
        char* end;
        box *= strtod(p, &end);
        p = end + (*end == ',');
    }
    return box;
}

enum { ST_START, ST_READ, ST_ACTIVE, ST_KERNEL, ST_BORDER, ST_WRITE, ST_TOTAL, ST_COUNT };

typedef struct stage_run {
    double t[ST_COUNT];
    double rss_mb, present, out_bytes, box_texels; /* box_texels: the grid's dims, x*y*z */
} stage_run;

/* The command line of one measured bake: `volbake bake MESH GRID -o OUT --force --json=mini
 * -q -j N` (execv wants writable strings). */
typedef struct bake_cmd {
    char exe[4096], bake[5], o[3], force[8], js[12], q[3], jf[3], threads[16], mesh[4096], grid[4096], out[4096];
    char* argv[12];
} bake_cmd;

static void bake_cmd_init(bake_cmd* c, const bench* b, const char* mesh, const char* grid, const char* out)
{
    snprintf(c->exe, sizeof(c->exe), "%s", b->opt->self_exe);
    snprintf(c->bake, sizeof(c->bake), "bake");
    snprintf(c->o, sizeof(c->o), "-o");
    snprintf(c->force, sizeof(c->force), "--force");
    snprintf(c->js, sizeof(c->js), "--json=mini");
    snprintf(c->q, sizeof(c->q), "-q");
    snprintf(c->jf, sizeof(c->jf), "-j");
    snprintf(c->threads, sizeof(c->threads), "%d", b->threads);
    join3(c->mesh, sizeof(c->mesh), mesh, "", "");
    join3(c->grid, sizeof(c->grid), grid, "", "");
    join3(c->out, sizeof(c->out), out, "", "");
    char* argv[] = {c->exe, c->bake, c->mesh, c->grid, c->o, c->out, c->force, c->js, c->q, c->jf, c->threads, NULL};
    memcpy(c->argv, argv, sizeof(argv));
}

static vb_result stage_bake(bench* b, const char* mesh, const char* grid, const char* out, const char* json,
                            int repeats, stage_run* res, vb_error* err)
{
    bake_cmd cmd;
    bake_cmd_init(&cmd, b, mesh, grid, out);
    char** argv = cmd.argv;
    double t[ST_COUNT][32];
    memset(res, 0, sizeof(*res));
    for (int r = 0; r < repeats; ++r) {
        double wall = 0;
        long rss = 0; /* the bench's own peak at the spawn, not the run's: see run_peak_rss */
        if (run_timed(argv, json, &wall, &rss) != 0)
            return vb_error_set(err, VB_E_INTERNAL, "bench: volbake bake %s %s -o %s failed", mesh, grid, out);
        uint8_t* text = NULL;
        size_t size = 0;
        vb_result rr = vb_file_read_all(json, 0, &text, &size, err);
        if (rr != VB_OK)
            return rr;
        char* s = (char*)vb_realloc(text, size, size + 1);
        if (!s) {
            vb_free(text);
            return vb_error_set(err, VB_E_NOMEM, "bench: out of memory");
        }
        s[size] = 0;
        static const char* const keys[ST_COUNT] = {NULL,           "read",  "active_set", "bake",
                                                   "border_sides", "write", "total"};
        for (int k = ST_READ; k < ST_COUNT; ++k)
            t[k][r] = json_number(s, "\"seconds\"", keys[k]);
        t[ST_START][r] = wall - t[ST_TOTAL][r]; /* process start and exit, module loading */
        t[ST_TOTAL][r] = wall;
        res->present = json_number(s, "\"texels\"", "present");
        res->out_bytes = json_number(s, "\"output\"", "bytes");
        res->box_texels = json_box_texels(s);
        vb_free(s);
    }
    /* the peak RSS from one more run of its own (run_peak_rss), apart from the timed ones */
    long rss = -1;
    if (run_peak_rss(argv, json, &rss) != 0)
        rss = -1;
    res->rss_mb = rss >= 0 ? (double)rss / 1024.0 : -1.0;
    for (int k = 0; k < ST_COUNT; ++k)
        res->t[k] = median(t[k], repeats);
    return VB_OK;
}

/* The process baseline of a bake's peak RSS (issue 13: the floor is the grid's memory, not
 * the code pages of the libraries): the peak of the same bake (same mesh, same output kind,
 * so the same modules loaded and the same code touched: OpenVDB in the read helper, and in
 * the bake itself for a .vdb) of a 16^3 grid of the same scene, its own process
 * (run_peak_rss).  -1 when it cannot be measured. */
static double baseline_rss_mb(bench* b, const char* mesh, const char* grid, const char* out, const char* json)
{
    bake_cmd cmd;
    bake_cmd_init(&cmd, b, mesh, grid, out);
    char** argv = cmd.argv;
    long rss = -1;
    return run_peak_rss(argv, json, &rss) == 0 && rss >= 0 ? (double)rss / 1024.0 : -1.0;
}

__attribute__((noinline)) /* as join3 */
static void
stage_row(bench* b, const char* scene, const char* out, const char* stage, double t, double floor_s,
          const char* floor_is, double bound)
{
    const double ratio = floor_s > 0 ? t / floor_s : 0;
    char verdict[32] = "";
    if (bound > 0) {
        const int ok = ratio <= bound;
        ok ? b->pass++ : b->miss++;
        snprintf(verdict, sizeof(verdict), "<= %.3gx %s", bound, ok ? "PASS" : "MISS");
    }
    vb_sb_printf(&b->md, "| %s | %s | %s | %.4g s | %.4g s | %s | %.3gx | %s |\n", scene, out, stage, t, floor_s,
                 floor_is, ratio, verdict);
    char name[160];
    snprintf(name, sizeof(name), "%s_%s_%s", scene, out, stage);
    csv_row(b, "stages", name, "seconds", t);
    csv_row(b, "stages", name, "floor_s", floor_s);
}

static double memcpy_seconds(size_t bytes, int repeats)
{
    uint8_t* src = (uint8_t*)vb_malloc(bytes ? bytes : 1);
    uint8_t* dst = (uint8_t*)vb_malloc(bytes ? bytes : 1);
    double t[32], m = 0;
    if (src && dst) {
        memset(src, 1, bytes);
        memset(dst, 0, bytes);
        for (int r = 0; r < repeats; ++r) {
            double s = vb__now_seconds();
            memcpy(dst, src, bytes);
            t[r] = vb__now_seconds() - s;
            src[r % (bytes ? bytes : 1)] ^= dst[0]; /* keep the copy observable */
        }
        m = median(t, repeats);
    }
    vb_free(src), vb_free(dst);
    return m;
}

/* Write of `bytes` to a file the way outputs are written (atomic), the dense write floor:
 * by the .ktx2 writer's own sink (vb__file_sink_write: each piece's write-out started as it
 * is written), in pieces of a slab (4 MB), so that the bake's streamed write is measured
 * against the same write of its bytes, not against one write() and a whole-file fsync */
static double write_seconds(const char* path, size_t bytes, int repeats, vb_error* err)
{
    uint8_t* data = (uint8_t*)vb_calloc(bytes ? bytes : 1, 1);
    double t[32];
    if (!data)
        return -1.0;
    const size_t piece = (size_t)4 << 20;
    for (int r = 0; r < repeats; ++r) {
        double s = vb__now_seconds();
        vb_output* o;
        vb_result rr = vb_output_open(path, &o, err);
        if (rr == VB_OK) {
            vb_file_sink fs = {vb_output_file(o), path, 0};
            for (size_t at = 0; at < bytes && rr == VB_OK; at += piece)
                if (!vb__file_sink_write(&fs, data + at, bytes - at < piece ? bytes - at : piece, err))
                    rr = err->code;
            if (rr != VB_OK)
                vb_output_abort(o);
            else
                rr = vb_output_commit(o, err);
        }
        if (rr != VB_OK) {
            vb_free(data);
            return -1.0;
        }
        t[r] = vb__now_seconds() - s;
    }
    vb_free(data);
    return median(t, repeats);
}

/* Table 8: the whole bake as a user runs it, stage by stage, each against its floor
 * (issue 13): start against /bin/true, read against OpenVDB's own read of the grid, active
 * set and kernel against a memcpy of the bytes they move, the write against OpenVDB's
 * write of the grids (.vdb) or a write of the dense bytes (.ktx2), the whole bake against
 * the sum of the floors, and the bake process's peak RSS against 1.5x (grid bytes in
 * memory + output bytes; the RSS includes the loaded libraries, about 70 MB with OpenVDB,
 * so small scenes cannot meet it). */
static vb_result table_stages(bench* b, int big, vb_error* err)
{
    if (!b->opt->self_exe || !b->opt->work_dir)
        return VB_OK;
    char dir[2048];
    snprintf(dir, sizeof(dir), "%s/stages", b->opt->work_dir);
    mkdir(b->opt->work_dir, 0777);
    mkdir(dir, 0777);
    const int repeats = big ? 1 : b->repeats < 3 ? b->repeats : 3;
    struct {
        char name[64], mesh[2400], grid[2400], base_grid[2400]; /* base_grid: 16^3, baseline_rss_mb */
    } scenes[3];
    int count = 0;
    const int res[2] = {b->opt->quick ? 32 : 128, b->opt->quick ? 48 : 256};
    /* big (table 9, opt-in): issue 13's narrow band in a 2048^3 box, one torus (band 4:
     * ~6.8e7 present texels, a 0.4 GB .vdb, ~0.8 GB of grid bytes), to .vdb only (the
     * dense .ktx2 of its box would be ~10 GB), one run */
    for (int i = 0; i < (big ? 1 : 2); ++i) {
        const int n = big ? (b->opt->quick ? 64 : 2048) : res[i];
        char prefix[2300];
        snprintf(scenes[count].name, sizeof(scenes[count].name), "torus%d", n);
        join3(prefix, sizeof(prefix), dir, "/", scenes[count].name);
        vb_synth_options so;
        memset(&so, 0, sizeof(so));
        so.shape = VB_SHAPE_TORUS;
        so.resolution = n;
        so.generator = b->opt->generator;
        vb_result r = vb_synth_run(&so, prefix, NULL, err);
        if (r != VB_OK)
            return r;
        join3(scenes[count].mesh, sizeof(scenes[count].mesh), prefix, ".gltf", "");
        join3(scenes[count].grid, sizeof(scenes[count].grid), prefix, ".vdb", "");
        /* the same mesh (synth's does not depend on the resolution) on a 16^3 grid */
        so.resolution = 16;
        join3(prefix + strlen(prefix), sizeof(prefix) - strlen(prefix), "_base16", "", "");
        if ((r = vb_synth_run(&so, prefix, NULL, err)) != VB_OK)
            return r;
        join3(scenes[count].base_grid, sizeof(scenes[count].base_grid), prefix, ".vdb", "");
        ++count;
    }
    struct stat st;
    const char* asset_note = "";
    if (big) {
        asset_note = " (the synth torus alone)";
    } else if (b->opt->asset && stat(b->opt->asset, &st) == 0 && S_ISREG(st.st_mode)) {
        const char* base = strrchr(b->opt->asset, '/');
        base = base ? base + 1 : b->opt->asset;
        snprintf(scenes[count].name, sizeof(scenes[count].name), "%.40s@%d", base, b->opt->quick ? 48 : 256);
        join3(scenes[count].mesh, sizeof(scenes[count].mesh), b->opt->asset, "", "");
        join3(scenes[count].grid, sizeof(scenes[count].grid), dir, "/asset_grid.vdb", "");
        char exe[4096], enc[] = "encode", o[] = "-o", rf[] = "--resolution", rv[16], q[] = "-q", mesh_arg[2400],
                        grid_arg[2400];
        snprintf(exe, sizeof(exe), "%s", b->opt->self_exe);
        snprintf(rv, sizeof(rv), "%d", b->opt->quick ? 48 : 256);
        join3(mesh_arg, sizeof(mesh_arg), scenes[count].mesh, "", "");
        join3(grid_arg, sizeof(grid_arg), scenes[count].grid, "", "");
        char* av[] = {exe, enc, mesh_arg, o, grid_arg, rf, rv, q, NULL};
        if (run_process(av) != 0)
            return vb_error_set(err, VB_E_INTERNAL, "bench: volbake encode %s failed", b->opt->asset);
        join3(scenes[count].base_grid, sizeof(scenes[count].base_grid), dir, "/asset_grid_base16.vdb", "");
        join3(grid_arg, sizeof(grid_arg), scenes[count].base_grid, "", "");
        snprintf(rv, sizeof(rv), "16");
        if (run_process(av) != 0)
            return vb_error_set(err, VB_E_INTERNAL, "bench: volbake encode %s at 16 failed", b->opt->asset);
        ++count;
    } else if (b->opt->asset) {
        asset_note = " (the real asset is missing: skipped; --asset MESH)";
    } else {
        asset_note = " (no real asset: --asset MESH adds one)";
    }
    char true_path[] = "/bin/true";
    char* true_argv[] = {true_path, NULL};
    double tt[32];
    for (int r = 0; r < repeats; ++r)
        tt[r] = time_process(true_argv);
    const double t_true = median(tt, repeats);
    vb_sb_printf(&b->md,
                 "## %s: the whole bake, one process a run, each stage against its floor, %d threads "
                 "(median of %d)%s\n\n"
                 "| scene | output | stage | volbake | floor | floor is | ratio | target |\n"
                 "|---|---|---|---|---|---|---|---|\n",
                 big ? "9. Narrow band in a 2048^3 box (opt-in: --tables 9)" : "8. Stages", b->threads, repeats,
                 asset_note);
    for (int i = 0; i < count; ++i) {
        char floor_vdb[2400], out[2400], json[2400], dense[2400];
        join3(floor_vdb, sizeof(floor_vdb), dir, "/", scenes[i].name);
        join3(floor_vdb + strlen(floor_vdb), sizeof(floor_vdb) - strlen(floor_vdb), "_floor.vdb", "", "");
        join3(json, sizeof(json), floor_vdb, ".json", "");
        join3(dense, sizeof(dense), floor_vdb, ".dense", "");
        double fr[32], fw[32];
        for (int r = 0; r < repeats; ++r) {
            vb_result rr = vb_vdb_bench_read_write(scenes[i].grid, floor_vdb, &fr[r], &fw[r], err);
            if (rr != VB_OK)
                return rr;
        }
        const double f_read = median(fr, repeats); /* fw, the input grids' write: not a floor (below) */
        /* the second read floor: a process of its own that loads OpenVDB and reads the file
         * (the helper's "floor" kind, io_vdb_isolate.c), what the isolated read must pay at
         * least (process start, dynamic loading, openvdb::initialize, the read) */
        char fexe[4096], fcmd[] = VB_VDB_HELPER_COMMAND, fkind[] = "floor", fzero[] = "0", fsrc[] = "bench",
                         fgrid[2400];
        snprintf(fexe, sizeof(fexe), "%s", b->opt->self_exe);
        join3(fgrid, sizeof(fgrid), scenes[i].grid, "", "");
        char* fargv[] = {fexe, fcmd, fkind, fgrid, fzero, fzero, fzero, fsrc, NULL};
        double fp[32];
        for (int r = 0; r < repeats; ++r)
            if ((fp[r] = time_process(fargv)) < 0)
                return vb_error_set(err, VB_E_INTERNAL, "bench: the OpenVDB read floor process failed on %s",
                                    scenes[i].grid);
        const double f_read_process = median(fp, repeats);
        double box_texels = 0; /* the grid's box, from the .vdb bake's report: table 9's .ktx2 row */
        /* table 9: the synth and the in-process floor leave freed heap that glibc keeps (0.75
         * GB at 1024^3): it would sit beside the bake and its helper, which need the memory */
        if (big)
            vb__heap_give_back();
        for (int k = big ? 1 : 0; k < 2; ++k) {
            progress(b, "stages", (2.0 * i + k) / (2.0 * count));
            const char* ext = k ? "vdb" : "ktx2";
            join3(out, sizeof(out), floor_vdb, ".out.", ext);
            stage_run sr;
            vb_result rr = stage_bake(b, scenes[i].mesh, scenes[i].grid, out, json, repeats, &sr, err);
            if (rr != VB_OK)
                return rr;
            const size_t present = sr.present > 0 ? (size_t)sr.present : 0;
            box_texels = sr.box_texels;
            const size_t out_bytes = sr.out_bytes > 0 ? (size_t)sr.out_bytes : 0;
            const double f_active = memcpy_seconds(present * 4, repeats);
            const double f_kernel = memcpy_seconds(present * (12 + 16), repeats);
            /* a .vdb's write floor is OpenVDB's write of the grids the bake wrote (its output,
             * read back): the input's grids are 16 B an active voxel (uv, zone) against the
             * output's 4 (rgba8), so their write was ~5x the bake's own at 1024^3 */
            double f_write_out = -1.0;
            if (k) {
                char rewrite[2500];
                join3(rewrite, sizeof(rewrite), out, ".rewrite.vdb", "");
                double ignored_read, w[32];
                for (int r = 0; r < repeats; ++r)
                    if ((rr = vb_vdb_bench_read_write(out, rewrite, &ignored_read, &w[r], err)) != VB_OK)
                        return rr;
                f_write_out = median(w, repeats);
                remove(rewrite);
            }
            const double f_write = k ? f_write_out : write_seconds(dense, out_bytes, repeats, err);
            const char* write_floor_is = k ? "OpenVDB write of the output's grids" : "write of the bytes";
            if (f_write < 0)
                return err->code != VB_OK ? err->code : vb_error_set(err, VB_E_NOMEM, "bench: out of memory");
            const char* nm = scenes[i].name;
            stage_row(b, nm, ext, "start", sr.t[ST_START], t_true, "/bin/true", 0);
            /* the target (issue 13) is against OpenVDB's own read in a process that has it
             * loaded; the second row is against a process that loads it and reads (no target:
             * both ratios shown) */
            stage_row(b, nm, ext, "read", sr.t[ST_READ], f_read, "OpenVDB read (in-process)", 1.25);
            stage_row(b, nm, ext, "read (process floor)", sr.t[ST_READ], f_read_process, "process: load OpenVDB + read",
                      0);
            stage_row(b, nm, ext, "active set", sr.t[ST_ACTIVE], f_active, "memcpy 4 B/texel", 0);
            stage_row(b, nm, ext, "kernel", sr.t[ST_KERNEL], f_kernel, "memcpy 28 B/texel", 0);
            /* the seam sides of a .ktx2 (src/core/border.c; a .vdb has none): apart from the kernel */
            stage_row(b, nm, ext, "border sides", sr.t[ST_BORDER], f_active, "memcpy 4 B/texel", 0);
            stage_row(b, nm, ext, "pack + write", sr.t[ST_WRITE], f_write, write_floor_is, 1.25);
            stage_row(b, nm, ext, "whole bake", sr.t[ST_TOTAL], t_true + f_read + f_write,
                      k ? "start + OpenVDB read + write" : "start + read floor + write", 1.25);
            /* issue 13's floor as it words it: a process that loads OpenVDB and reads, then the
             * write (the row above uses the in-process read, which no command line can reach) */
            stage_row(b, nm, ext, "whole bake (process floor)", sr.t[ST_TOTAL], f_read_process + f_write,
                      "process: load OpenVDB + read, + write", 0);
            /* grid bytes in memory: u, v, zone of each present texel (what the .vdb's trees hold) */
            const double bound_mb = ((double)present * 12.0 + (double)out_bytes) / (1024.0 * 1024.0);
            const double rss_ratio = bound_mb > 0 ? sr.rss_mb / bound_mb : 0;
            const int ok = sr.rss_mb >= 0 && rss_ratio <= 1.5;
            ok ? b->pass++ : b->miss++;
            if (sr.rss_mb < 0)
                vb_sb_printf(&b->md, "| %s | %s | peak RSS | n/a | %.1f MB | grid + output bytes | | <= 1.5x MISS |\n",
                             nm, ext, bound_mb);
            else
                vb_sb_printf(&b->md,
                             "| %s | %s | peak RSS | %.1f MB | %.1f MB | grid + output bytes | %.2fx | <= 1.5x %s |\n",
                             nm, ext, sr.rss_mb, bound_mb, rss_ratio, ok ? "PASS" : "MISS");
            /* the growth over the process baseline (baseline_rss_mb) against the same bound */
            char base_out[2400];
            join3(base_out, sizeof(base_out), floor_vdb, ".base16.", ext);
            const double base_mb = baseline_rss_mb(b, scenes[i].mesh, scenes[i].base_grid, base_out, json);
            const int have = sr.rss_mb >= 0 && base_mb >= 0;
            const double growth_mb = have ? sr.rss_mb - base_mb : -1.0;
            const double growth_ratio = bound_mb > 0 && have ? growth_mb / bound_mb : 0;
            const int gok = have && growth_ratio <= 1.5;
            gok ? b->pass++ : b->miss++;
            if (!have)
                vb_sb_printf(
                    &b->md,
                    "| %s | %s | peak RSS over baseline | n/a | %.1f MB | grid + output bytes | | <= 1.5x MISS |\n", nm,
                    ext, bound_mb);
            else
                vb_sb_printf(&b->md,
                             "| %s | %s | peak RSS over baseline | %.1f MB (%.1f - %.1f MB of a 16^3 bake) | %.1f MB | "
                             "grid + output bytes | %.2fx | <= 1.5x %s |\n",
                             nm, ext, growth_mb, sr.rss_mb, base_mb, bound_mb, growth_ratio, gok ? "PASS" : "MISS");
            char name[160];
            join3(name, sizeof(name), nm, "_", ext);
            csv_row(b, "stages", name, "peak_rss_mb", sr.rss_mb);
            csv_row(b, "stages", name, "rss_bound_mb", bound_mb);
            csv_row(b, "stages", name, "rss_baseline_mb", base_mb);
            csv_row(b, "stages", name, "rss_growth_mb", growth_mb);
        }
        /* table 9 bakes no .ktx2: it is dense (SPEC: every texel of the box), 4 B a texel at
         * rgba8, ~10 GiB for this torus at 2048 (32 GiB for a full 2048^3 box), more than the
         * narrow band's bound and than the memory of the machines it runs on */
        if (big)
            vb_sb_printf(&b->md,
                         "| %s | ktx2 | not baked | | %.3g GiB | dense box of %.4g texels x 4 B (rgba8) | | "
                         "skipped: a dense container of the box, not a narrow band |\n",
                         scenes[i].name, box_texels * 4.0 / (1024.0 * 1024.0 * 1024.0), box_texels);
    }
    vb_sb_printf(&b->md,
                 "\nPeak RSS: the bake's whole process tree (wait4: the bake and its .vdb read helper, the "
                 "larger of the two; the helper loads OpenVDB for every bake), against grid bytes in memory "
                 "(12 per present texel) + output bytes; over baseline: less the peak of the same bake "
                 "(same mesh, same output kind, the same modules loaded) of a 16^3 grid, the code and "
                 "data pages of the libraries, which no grid needs.\n");
    vb_sb_printf(&b->md,
                 "\nRead: what the bake waits for from its start to the grid in memory (the bake's own "
                 "seconds_read): the grid's bytes, the mesh's parse, and the OpenVDB helper, which loads "
                 "OpenVDB and parses the grid while the mesh is parsed (started at once, given the bytes "
                 "before the mesh), then the copy of its result and the grid's checks.  Both floors read "
                 "the grid alone, no mesh.\n");
    /* what the .vdb write pays beyond its floor, and keeps */
    vb_sb_printf(&b->md,
                 "\n.vdb pack + write: beyond its floor (OpenVDB's io::File write of the same grids, which "
                 "neither hashes nor syncs), the bake builds the leaves from the tangents (on the -j threads), "
                 "hashes the file's bytes into its UUID (SPEC 4: about 25 ms for 5 MB) and writes it atomically "
                 "(a temporary file, fsync, rename: 10-50 ms here). The hash and the atomic write are kept: "
                 "byte-identical outputs and no half-written file.\n");
    if (!big) /* what the two sides of the .ktx2 pack + write row hold (issue 13) */
        vb_sb_printf(&b->md,
                     "\nPack + write (.ktx2): the bake's side is its write stage: the plan, the KTX2 head (header, "
                     "level index, DFD, about 1.4 KB of key/value data), the dense box packed slab by slab (a brick "
                     "layer each, -j threads) while a thread writes the slab before, the write-out of each slab "
                     "started as it is written (sync_file_range), then fsync, rename and a stat of the file; no "
                     "zstd (level 0) and no hash of the bytes.  The floor is the same writer's write of as many "
                     "bytes (zeros from a fresh calloc) to a temporary, in 4 MB pieces each started on its "
                     "write-out as written, then fsync and rename: no packing.\n");
    vb_sb_printf(&b->md, "\n");
    return VB_OK;
}

vb_result vb_bench_run(const vb_bench_options* opt, vb_bench_report* report, vb_error* err)
{
    memset(report, 0, sizeof(*report));
    bench b;
    memset(&b, 0, sizeof(b));
    b.opt = opt;
    b.repeats = opt->repeats > 0 ? opt->repeats : (opt->quick ? 3 : 5);
    if (b.repeats > 32)
        b.repeats = 32;
    b.threads = opt->threads > 0 ? opt->threads : vb_cpu_count();
    vb_sb_printf(&b.md,
                 "# volbake bench%s\n\n%s, %d threads, medians of %d runs; ratios are measured in the same "
                 "process and run.\n\n",
                 opt->quick ? " --quick" : "", opt->generator ? opt->generator : "volbake " VB_VERSION_STRING,
                 b.threads, b.repeats);
    vb_sb_printf(&b.csv, "table,case,metric,value\n");
    /* --tables: bit t-1 runs table t; table 9 (2048^3, several GB and minutes) only when listed */
    const unsigned run = opt->tables ? opt->tables : ~0u & ~256u;
    vb_result r = VB_OK;
    if (r == VB_OK && (run & 1u))
        r = table_kernel(&b, err);
    if (r == VB_OK && (run & 2u))
        r = table_scene(&b, err);
    if (r == VB_OK && (run & 4u))
        r = table_error(&b, err);
    if (r == VB_OK && (run & 8u))
        r = table_quantization(&b);
    if (r == VB_OK && (run & 16u))
        r = table_encode(&b, err);
    if (r == VB_OK && (run & 32u))
        r = table_batch(&b, err);
    if (r == VB_OK && (run & 64u))
        r = table_startup(&b, err);
    if (r == VB_OK && (run & 128u))
        r = table_stages(&b, 0, err);
    if (r == VB_OK && (run & 256u))
        r = table_stages(&b, 1, err);
    vb_sb_printf(&b.md, "Targets: %u PASS, %u MISS.\n", b.pass, b.miss);
    if (r != VB_OK || b.md.failed || b.csv.failed || b.plot.failed) {
        vb_sb_free(&b.md), vb_sb_free(&b.csv), vb_sb_free(&b.plot);
        return r != VB_OK ? r : vb_error_set(err, VB_E_NOMEM, "bench: out of memory for the report");
    }
    report->markdown = b.md.data;
    report->csv = b.csv.data;
    report->plot_data = b.plot.data;
    report->targets_pass = b.pass;
    report->targets_miss = b.miss;
    return VB_OK;
}

void vb_bench_report_free(vb_bench_report* report)
{
    vb_free(report->markdown);
    vb_free(report->csv);
    vb_free(report->plot_data);
    memset(report, 0, sizeof(*report));
}
