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
            "  -o, --output PREFIX     output prefix\n"
            "      --resolution N      texels across the longest side (default: 64; 4..4096)\n"
            "      --zones K           charts along u (default: 2; 2..64); the torus also splits v in two\n"
            "      --mirror            mirror the uv map on half the shape (w = -1 there)\n"
            "      --skew S            u = s + S*t: a non-orthogonal uv map (default: 0; -4..4)\n"
            "      --voxel-size S      world size of a texel (overrides --resolution)\n"
            "      --rotate            rotated, anisotropic grid transform\n"
            "      --band W            texels kept within W texels of the surface (default: 4; 1..32)\n"
            "      --mesh-segments N   mesh segments along u (default: 192; 8..4096; blob: N/8 a face edge)\n"
            "      --obj               also write PREFIX.obj (the same mesh, without TANGENT)\n"
            "\n" CLI_COMMON_HELP);
}

enum { OPT_RES = OPT_COMMAND_BASE, OPT_ZONES, OPT_MIRROR, OPT_SKEW, OPT_VOXEL, OPT_ROTATE, OPT_BAND, OPT_SEGMENTS, OPT_OBJ };

static const struct option g_long[] = {
    {"output", required_argument, NULL, 'o'},
    {"resolution", required_argument, NULL, OPT_RES},
    {"zones", required_argument, NULL, OPT_ZONES},
    {"mirror", no_argument, NULL, OPT_MIRROR},
    {"skew", required_argument, NULL, OPT_SKEW},
    {"voxel-size", required_argument, NULL, OPT_VOXEL},
    {"rotate", no_argument, NULL, OPT_ROTATE},
    {"band", required_argument, NULL, OPT_BAND},
    {"mesh-segments", required_argument, NULL, OPT_SEGMENTS},
    {"obj", no_argument, NULL, OPT_OBJ},
    CLI_COMMON_LONG_OPTIONS,
    {NULL, 0, NULL, 0},
};

int cmd_synth(int argc, char** argv)
{
    cli_common common = {0, 0, -1, 0};
    vb_synth_options so;
    memset(&so, 0, sizeof(so));
    const char* prefix = NULL;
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
        case 'h': cmd_synth_usage(stdout); return 0;
        case 'o': prefix = optarg; break;
        case OPT_RES:
            if (!cli_parse_int(optarg, 4, 4096, &v))
                return cli_usage_error(cmd_synth_usage, "--resolution takes 4..4096 (got '%s')", optarg);
            so.resolution = (int)v;
            break;
        case OPT_ZONES:
            if (!cli_parse_int(optarg, 2, 64, &v))
                return cli_usage_error(cmd_synth_usage, "--zones takes 2..64 (got '%s')", optarg);
            so.zones = (int)v;
            break;
        case OPT_MIRROR: so.mirror = 1; break;
        case OPT_SKEW:
            if (!cli_parse_double(optarg, -4.0, 4.0, &d))
                return cli_usage_error(cmd_synth_usage, "--skew takes a number from -4 to 4 (got '%s')", optarg);
            so.skew = d;
            break;
        case OPT_VOXEL:
            if (!cli_parse_double(optarg, 1e-30, 1e30, &d))
                return cli_usage_error(cmd_synth_usage, "--voxel-size takes a positive number (got '%s')", optarg);
            so.voxel_size = d;
            break;
        case OPT_ROTATE: so.rotate = 1; break;
        case OPT_OBJ: so.obj = 1; break;
        case OPT_BAND:
            if (!cli_parse_double(optarg, 1.0, 32.0, &d))
                return cli_usage_error(cmd_synth_usage, "--band takes 1..32 (got '%s')", optarg);
            so.band = d;
            break;
        case OPT_SEGMENTS:
            if (!cli_parse_int(optarg, 8, 4096, &v))
                return cli_usage_error(cmd_synth_usage, "--mesh-segments takes 8..4096 (got '%s')", optarg);
            so.mesh_segments = (int)v;
            break;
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
    cli_report_synth(&rep, &so, prefix, common.json);
    return 0;
}
