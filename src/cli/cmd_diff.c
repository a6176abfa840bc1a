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
    return cli_report_diff(&rep, &job, common.json);
}
