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
            "Options:\n"
            "      --max-angle DEG     pass if no texel's angle exceeds DEG degrees (0..180)\n"
            "      --mean-angle DEG    pass if the mean angle does not exceed DEG degrees (0..180)\n"
            "                          (without either: pass only if every decoded value is equal)\n"
            "      --allow-missing     texels present in only one texture are not differences\n"
            "                          (handedness mismatches always are)\n"
            "\n" CLI_COMMON_HELP);
}

enum {
    OPT_MAX_ANGLE = OPT_COMMAND_BASE,
    OPT_MEAN_ANGLE,
    OPT_ALLOW_MISSING,
};

static const struct option g_long[] = {
    {"max-angle", required_argument, NULL, OPT_MAX_ANGLE},
    {"mean-angle", required_argument, NULL, OPT_MEAN_ANGLE},
    {"allow-missing", no_argument, NULL, OPT_ALLOW_MISSING},
    CLI_COMMON_LONG_OPTIONS,
    {NULL, 0, NULL, 0},
};

int cmd_diff(int argc, char** argv)
{
    cli_common common = {0, 0, -1, 0};
    vb_diff_job job;
    memset(&job, 0, sizeof(job));
    int opt;
    optind = 1;
    opterr = 0;
    while ((opt = getopt_long(argc, argv, CLI_COMMON_SHORT, g_long, NULL)) != -1) {
        int c = cli_common_option(&common, opt, optarg);
        if (c < 0)
            return 2;
        if (c > 0)
            continue;
        switch (opt) {
        case 'h': cmd_diff_usage(stdout); return 0;
        case OPT_MAX_ANGLE:
            if (!cli_parse_double(optarg, 0.0, 180.0, &job.max_angle_deg))
                return cli_usage_error(cmd_diff_usage, "--max-angle takes degrees from 0 to 180 (got '%s')", optarg);
            job.has_max_angle = 1;
            break;
        case OPT_MEAN_ANGLE:
            if (!cli_parse_double(optarg, 0.0, 180.0, &job.mean_angle_deg))
                return cli_usage_error(cmd_diff_usage, "--mean-angle takes degrees from 0 to 180 (got '%s')", optarg);
            job.has_mean_angle = 1;
            break;
        case OPT_ALLOW_MISSING: job.allow_missing = 1; break;
        case '?':
        default:
            return cli_bad_option(cmd_diff_usage, argv);
        }
    }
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
    return cli_report_diff(&rep, &job, common.json);
}
