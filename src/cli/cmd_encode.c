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
            "  -o, --output GRID.vdb   the grid to write\n");
    cli_settings_help(f, "encode", 0, (size_t)-1);
    fprintf(f,
            "      --strict            warnings are errors (exit 3)\n"
            "      --dry-run           read, encode and report; write nothing\n"
            "\n" CLI_COMMON_HELP);
}

enum { OPT_STRICT = OPT_COMMAND_BASE, OPT_DRY_RUN };

static const struct option g_own[] = {
    {"output", required_argument, NULL, 'o'},
    {"strict", no_argument, NULL, OPT_STRICT},
    {"dry-run", no_argument, NULL, OPT_DRY_RUN},
    {NULL, 0, NULL, 0},
};

int cmd_encode(int argc, char** argv)
{
    cli_common common = {0, 0, -1, 0};
    vb_encode_job job;
    memset(&job, 0, sizeof(job));
    job.rule = (vb_uv_rule)vb_setting_get(VB_SET_UV_RULE)->def.i; /* the table's default (plane) */
    cli_parser p;
    cli_parser_init(&p, "encode", g_own, "o:" CLI_COMMON_SHORT, &job, &common, cmd_encode_usage);
    int opt;
    while ((opt = cli_parser_next(&p, argc, argv)) != -1) {
        switch (opt) {
        case CLI_EXIT: return p.rc;
        case 'o': job.output_path = optarg; break;
        case OPT_STRICT: job.strict = 1; break;
        case OPT_DRY_RUN: job.dry_run = 1; break;
        default: return cli_bad_option(cmd_encode_usage, argv);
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
