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
    fprintf(f,
            "\n" CLI_COMMON_HELP);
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
        default:
            return cli_bad_option(cmd_synth_usage, argv);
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
    if (common.json) {
        vb_sb sb;
        memset(&sb, 0, sizeof(sb));
        vb_json_begin(&sb, NULL, '{');
        vb_json_str(&sb, "schema", "volbake.synth/1");
        vb_json_str(&sb, "generator", so.generator);
        vb_json_str(&sb, "shape", vb_synth_shape_name(so.shape));
        vb_json_str(&sb, "prefix", prefix);
        vb_json_u64(&sb, "texels", rep.texels);
        vb_json_u64(&sb, "zones", rep.zones);
        vb_json_u64(&sb, "vertices", rep.vertices);
        vb_json_u64(&sb, "triangles", rep.triangles);
        vb_json_num(&sb, "voxel_size", rep.voxel_size);
        vb_json_end(&sb, '}');
        cli_print_json(sb.data, common.json);
        vb_sb_free(&sb);
    }
    cli_info(2, "%s.{gltf,bin%s%s}, %s_normal.png: %s, %llu texels, %u zones, %llu triangles\n", prefix,
             so.shape == VB_SHAPE_BLOB ? "" : ",vdb", so.obj ? ",obj" : "", prefix, vb_synth_shape_name(so.shape),
             (unsigned long long)rep.texels, rep.zones, (unsigned long long)rep.triangles);
    return 0;
}
