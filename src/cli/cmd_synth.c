/* This file is part of volbake; see vb.h for version/license details */
/* volbake synth SHAPE -o PREFIX: analytic assets with exact tangents. */
#include "cli.h"

#include <string.h>

void cmd_synth_usage(FILE* f)
{
    fprintf(f,
            "usage: volbake synth [OPTIONS] SHAPE -o PREFIX\n\n"
            "Writes PREFIX.gltf (+ PREFIX.bin, PREFIX_normal.png) with positions, normals, TEXCOORD_0 and\n"
            "the exact TANGENT (normalized dP/du, w), and PREFIX.vdb, the VEUV grid of the same uv map\n"
            "sampled in a narrow band around the surface. SHAPE: torus, sphere, cylinder, or blob: a\n"
            "bumpy cube-sphere in a 6-chart UV atlas (one chart mirrored, one turned) with no analytic\n"
            "grid (make it with `volbake encode`).\n\n"
            "Options:\n"
            "  -o, --output PREFIX     output prefix\n");
    cli_settings_help(f, "synth", 0, (size_t)-1);
    fprintf(f, "\n" CLI_COMMON_HELP);
}

static const struct option g_own[] = {
    {"output", required_argument, NULL, 'o'},
    {NULL, 0, NULL, 0},
};

int cmd_synth(int argc, char** argv)
{
    cli_common common = {0, 0, -1, 0};
    vb_synth_options so;
    memset(&so, 0, sizeof(so));
    const char* prefix = NULL;
    cli_parser p;
    cli_parser_init(&p, "synth", g_own, "o:" CLI_COMMON_SHORT, &so, &common, cmd_synth_usage);
    int opt;
    while ((opt = cli_parser_next(&p, argc, argv)) != -1) {
        switch (opt) {
        case CLI_EXIT: return p.rc;
        case 'o': prefix = optarg; break;
        default: return cli_bad_option(cmd_synth_usage, argv);
        }
    }
    if (argc - optind != 1)
        return cli_usage_error(cmd_synth_usage, "expected one SHAPE (torus, sphere, cylinder, blob)");
    so.shape = vb_synth_shape_parse(argv[optind]);
    if (so.shape == VB_SHAPE_COUNT)
        return cli_usage_error(cmd_synth_usage, "unknown shape '%s' (torus, sphere, cylinder, blob)", argv[optind]);
    if (!prefix)
        return cli_usage_error(cmd_synth_usage, "no output: give -o PREFIX");
    so.generator = cli_generator(&common);

    vb_synth_report rep;
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_synth_run(&so, prefix, &rep, &err);
    if (r != VB_OK)
        return cli_fail(r, &err);
    cli_report_synth(&rep, &so, prefix, common.json);
    return 0;
}
