/* This file is part of volbake; see vb.h for version/license details */
/* volbake diff A B: compares two tangent textures (the work is in pipeline/diff.c). */
#include "cli.h"

#include <math.h>
#include <string.h>

void cmd_diff_usage(FILE* f)
{
    fprintf(f,
            "usage: volbake diff [OPTIONS] A B\n\n"
            "Compares two tangent textures (.ktx2, .vdb or .raw, any packing) texel by texel over\n"
            "grid index space: angle between the tangents, texels present in only one, handedness.\n"
            "Exit status: 0 same (or within tolerance), 1 different, 2 usage, 3 invalid input, 4 I/O.\n\n"
            "Options:\n");
    cli_settings_help(f, "diff", 0, (size_t)-1);
    fprintf(f, "\n" CLI_COMMON_HELP);
}

static void print_side(const char* label, const char* path, const vb_diff_side* s)
{
    printf("%s: %s: %s, %u x %u x %u at (%d,%d,%d), %llu present, tangent %s\n", label, path,
           vb_format_get(s->format)->name, s->dims[0], s->dims[1], s->dims[2], s->index_min[0], s->index_min[1],
           s->index_min[2], (unsigned long long)s->present, s->tangent[0] ? s->tangent : "unknown");
}

static void print_texel(const char* label, const float t[4])
{
    printf("%s (%.6g, %.6g, %.6g, %g)", label, (double)t[0], (double)t[1], (double)t[2], (double)t[3]);
}

static void print_report(const vb_diff_job* job, const vb_diff_report* r)
{
    print_side("A", job->path_a, &r->a);
    print_side("B", job->path_b, &r->b);
    if (r->boxes_differ)
        printf("boxes differ: common box %u x %u x %u at (%d,%d,%d)\n", r->common_dims[0], r->common_dims[1],
               r->common_dims[2], r->common_min[0], r->common_min[1], r->common_min[2]);
    printf("texels: %llu compared, %llu identical, %llu only in A, %llu only in B, %llu handedness mismatches",
           (unsigned long long)r->compared, (unsigned long long)r->identical, (unsigned long long)r->only_a,
           (unsigned long long)r->only_b, (unsigned long long)r->handedness_mismatch);
    if (r->nonfinite)
        printf(", %llu with NaN/Inf", (unsigned long long)r->nonfinite);
    printf("\n");
    if (r->compared)
        printf("angle (degrees): mean %.4g, p50 %.4g, p95 %.4g, p99 %.4g, max %.4g\n", r->angle_mean, r->angle_p50,
               r->angle_p95, r->angle_p99, r->angle_max);
    for (size_t i = 0; i < r->worst_count && i < 3; ++i) {
        const vb_diff_texel* w = &r->worst[i];
        printf("  %.4g deg at (%d,%d,%d): ", w->angle_deg, w->index[0], w->index[1], w->index[2]);
        print_texel("A", w->a);
        print_texel(" B", w->b);
        printf("\n");
    }
    if (r->pass)
        printf("result: %s\n", r->identical_all ? "identical" : "within tolerance");
    else
        printf("result: different: %s\n", r->failures);
}

int cmd_diff(int argc, char** argv)
{
    cli_common common = {0, 0, -1, 0};
    vb_diff_job job;
    memset(&job, 0, sizeof(job));
    int rc = cli_parse_options(argc, argv, "diff", &job, &common, cmd_diff_usage);
    if (rc >= 0)
        return rc;
    if (argc - optind != 2)
        return cli_usage_error(cmd_diff_usage, "expected two textures, A and B (got %d)", argc - optind);
    job.path_a = argv[optind];
    job.path_b = argv[optind + 1];
    job.generator = cli_generator(&common);

    vb_diff_report rep;
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_diff_run(&job, &rep, &err);
    if (r != VB_OK)
        return cli_fail(r, &err);
    if (rep.transforms_differ)
        cli_warn("%s and %s have different grid transforms: texels are compared by index", job.path_a, job.path_b);
    if (rep.tangents_differ)
        cli_warn("%s is baked with --tangent %s, %s with --tangent %s", job.path_a, rep.a.tangent, job.path_b,
                 rep.b.tangent);
    if (common.json) {
        char* json = vb_diff_report_json(&rep, &job);
        cli_print_json(json, common.json);
        vb_free(json);
        if (!json)
            return vb_result_exit_code(VB_E_NOMEM);
    } else {
        print_report(&job, &rep);
    }
    return rep.pass ? 0 : 1;
}
