/* This file is part of volbake; see vb.h for version/license details */
/* volbake encode MESH -o GRID.vdb: a VEUV grid from the mesh's own uvs (issue 4). */
#include "cli.h"

#include <string.h>

void cmd_encode_usage(FILE* f)
{
    fprintf(f,
            "usage: volbake encode [OPTIONS] MESH -o GRID.vdb\n\n"
            "Builds the VEUV grid of a UV-mapped mesh (.gltf, .glb, .obj): texels within a band around\n"
            "the surface, each with the uv of its closest triangle and a zone per uv chart. Then\n"
            "`volbake bake MESH GRID.vdb -o OUT` bakes it and `volbake eval --ref uv` measures it.\n\n"
            "Options:\n"
            "  -o, --output GRID.vdb   the grid to write\n"
            "      --resolution N      texels across the longest side of the mesh's box (default: 128;\n"
            "                          4..8192); auto: the smallest of 64..512 whose share of the surface\n"
            "                          within a texel of a zone border is at most 10%% (memory cap 2 GiB)\n"
            "      --voxel-size S      world size of a texel (overrides --resolution)\n"
            "      --band W            keep texels within W texels of the surface (default: 3, enough for\n"
            "                          every voxel the surface touches plus one ring; 1..32)\n"
            "      --uv-set N          TEXCOORD_N for every primitive (default: the set each primitive's\n"
            "                          normal texture uses, else 0)\n"
            "      --uv-weld T         uvs at one position within T texels of a 2048^2 texture are one\n"
            "                          (default: 0.5; 0: exact; 0..64)\n"
            "      --uv-rule RULE      closest (default): the uv of the closest point of the closest\n"
            "                          triangle; plane: that triangle's uv map at the texel's projection\n"
            "                          onto its plane\n"
            "      --strict            warnings are errors (exit 3)\n"
            "      --dry-run           read, encode and report; write nothing\n"
            "\n" CLI_COMMON_HELP);
}

enum { OPT_RES = OPT_COMMAND_BASE, OPT_VOXEL, OPT_BAND, OPT_UV_SET, OPT_UV_RULE, OPT_STRICT, OPT_DRY_RUN, OPT_UV_WELD };

static const struct option g_long[] = {
    {"output", required_argument, NULL, 'o'},
    {"resolution", required_argument, NULL, OPT_RES},
    {"voxel-size", required_argument, NULL, OPT_VOXEL},
    {"band", required_argument, NULL, OPT_BAND},
    {"uv-set", required_argument, NULL, OPT_UV_SET},
    {"uv-rule", required_argument, NULL, OPT_UV_RULE},
    {"uv-weld", required_argument, NULL, OPT_UV_WELD},
    {"strict", no_argument, NULL, OPT_STRICT},
    {"dry-run", no_argument, NULL, OPT_DRY_RUN},
    CLI_COMMON_LONG_OPTIONS,
    {NULL, 0, NULL, 0},
};

int cmd_encode(int argc, char** argv)
{
    cli_common common = {0, 0, -1, 0};
    vb_encode_job job;
    memset(&job, 0, sizeof(job));
    long v;
    double d;
    int opt;
    optind = 1;
    opterr = 0;
    while ((opt = getopt_long(argc, argv, "o:" CLI_COMMON_SHORT, g_long, NULL)) != -1) {
        int c = cli_common_option(&common, opt, optarg);
        if (c < 0)
            return 2;
        if (c > 0)
            continue;
        switch (opt) {
        case 'h': cmd_encode_usage(stdout); return 0;
        case 'o': job.output_path = optarg; break;
        case OPT_RES:
            if (!strcmp(optarg, "auto")) {
                job.resolution_auto = 1;
                break;
            }
            job.resolution_auto = 0;
            if (!cli_parse_int(optarg, 4, 8192, &v))
                return cli_usage_error(cmd_encode_usage, "--resolution takes 4..8192 (got '%s')", optarg);
            job.resolution = (int)v;
            break;
        case OPT_VOXEL:
            if (!cli_parse_double(optarg, 1e-30, 1e30, &d))
                return cli_usage_error(cmd_encode_usage, "--voxel-size takes a positive number (got '%s')", optarg);
            job.voxel_size = d;
            break;
        case OPT_BAND:
            if (!cli_parse_double(optarg, 1.0, 32.0, &d))
                return cli_usage_error(cmd_encode_usage, "--band takes 1..32 (got '%s')", optarg);
            job.band = d;
            break;
        case OPT_UV_SET:
            if (!cli_parse_int(optarg, 0, 255, &v))
                return cli_usage_error(cmd_encode_usage, "--uv-set takes 0..255 (got '%s')", optarg);
            job.uv_set = (int)v;
            job.uv_set_given = 1;
            break;
        case OPT_UV_RULE:
            job.rule = vb_uv_rule_parse(optarg);
            if (job.rule == VB_UV_RULE_COUNT)
                return cli_usage_error(cmd_encode_usage, "--uv-rule takes closest or plane (got '%s')", optarg);
            break;
        case OPT_UV_WELD:
            if (!cli_parse_double(optarg, 0.0, 64.0, &d))
                return cli_usage_error(cmd_encode_usage, "--uv-weld takes 0..64 texels (got '%s')", optarg);
            job.uv_weld = d;
            job.uv_weld_given = 1;
            break;
        case OPT_STRICT: job.strict = 1; break;
        case OPT_DRY_RUN: job.dry_run = 1; break;
        default:
            return cli_bad_option(cmd_encode_usage, argv);
        }
    }
    if (argc - optind != 1)
        return cli_usage_error(cmd_encode_usage, "expected one input, MESH (.gltf, .glb or .obj)");
    job.mesh_path = argv[optind];
    if (!job.output_path && !job.dry_run)
        return cli_usage_error(cmd_encode_usage, "no output: give -o GRID.vdb");
    job.threads = cli_threads(&common);
    job.generator = cli_generator(&common);
    job.hooks.warn = cli_warn_hook;
    job.hooks.progress = cli_progress;
    cli_progress_init(common.progress);

    vb_encode_report rep;
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_encode_run(&job, &rep, &err);
    cli_progress_clear();
    if (r != VB_OK) {
        vb_encode_report_free(&rep);
        return cli_fail(r, &err);
    }
    cli_report_encode(&rep, &job, common.json);
    vb_encode_report_free(&rep);
    return 0;
}
