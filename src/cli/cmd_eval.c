/* This file is part of volbake; see vb.h for version/license details */
/* volbake eval MESH GRID TANGENTS: the baked texture's angle error on the surface (SPEC §6). */
#include "cli.h"

#include <math.h>
#include <string.h>

#define MAX_SAMPLES 10000000L

void cmd_eval_usage(FILE* f)
{
    fprintf(f,
            "usage: volbake eval [OPTIONS] MESH GRID TANGENTS\n\n"
            "Samples the surface of MESH (.gltf/.glb/.obj) and evaluates the baked texture TANGENTS\n"
            "(.ktx2, .raw or .vdb) there as a shader does: one trilinear fetch at M*p, renormalized,\n"
            "made orthogonal to the shading normal. Reports the angle to a reference tangent, overall,\n"
            "in the interior and near seams, for the zone-aware variant and for the README shader's\n"
            "coherent (seam-aware) fetch; with --ref uv and a mesh TANGENT, the same figures for that\n"
            "per-vertex TANGENT (the baseline). GRID is the VEUV grid the texture was baked from.\n\n"
            "Options:\n"
            "      --ref REF           tangents (default: the mesh's TANGENT) or uv (each triangle's exact\n"
            "                          tangent from its TEXCOORD, in the texture's definition)\n"
            "      --samples N         area-uniform surface samples (default: 100000; 1..%ld), or\n"
            "                          'vertices': one sample at every vertex instead\n"
            "      --seed N            seed of the sample positions (default: fixed; 1..2^63-1)\n"
            "      --all-primitives    sample every triangle primitive, not only normal-mapped ones\n"
            "      --tangent DEF       the texture's definition for --ref uv: dpdu or gradu (default: its\n"
            "                          volbake.tangent metadata, else dpdu)\n"
            "      --uv-origin O       the bake's uv origin for --ref uv: top-left or bottom-left\n"
            "                          (default: from its volbake.options, else top-left)\n"
            "      --max-mean DEG      exit 1 if the mean angle exceeds DEG (0..180)\n"
            "      --max-p99 DEG       exit 1 if the 99th percentile exceeds DEG (0..180)\n"
            "      --heatmap OUT.png   write the error over the mesh's uv layout (magenta: undefined)\n"
            "      --heatmap-max DEG   error at the top of the colour ramp (default: 2; 0.001..180)\n"
            "      --heatmap-size N    heatmap width and height (default: 512; 16..8192)\n"
            "\n" CLI_COMMON_HELP,
            MAX_SAMPLES);
}

enum {
    OPT_REF = OPT_COMMAND_BASE,
    OPT_SAMPLES,
    OPT_SEED,
    OPT_ALL_PRIMS,
    OPT_TANGENT,
    OPT_UV_ORIGIN,
    OPT_MAX_MEAN,
    OPT_MAX_P99,
    OPT_HEATMAP,
    OPT_HEATMAP_MAX,
    OPT_HEATMAP_SIZE,
};

static const struct option g_long[] = {
    {"ref", required_argument, NULL, OPT_REF},
    {"samples", required_argument, NULL, OPT_SAMPLES},
    {"seed", required_argument, NULL, OPT_SEED},
    {"all-primitives", no_argument, NULL, OPT_ALL_PRIMS},
    {"tangent", required_argument, NULL, OPT_TANGENT},
    {"uv-origin", required_argument, NULL, OPT_UV_ORIGIN},
    {"max-mean", required_argument, NULL, OPT_MAX_MEAN},
    {"max-p99", required_argument, NULL, OPT_MAX_P99},
    {"heatmap", required_argument, NULL, OPT_HEATMAP},
    {"heatmap-max", required_argument, NULL, OPT_HEATMAP_MAX},
    {"heatmap-size", required_argument, NULL, OPT_HEATMAP_SIZE},
    CLI_COMMON_LONG_OPTIONS,
    {NULL, 0, NULL, 0},
};

int cmd_eval(int argc, char** argv)
{
    cli_common common = {0, 0, -1, 0};
    vb_eval_job job;
    memset(&job, 0, sizeof(job));
    double max_mean = NAN, max_p99 = NAN, d;
    long v;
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
        case 'h': cmd_eval_usage(stdout); return 0;
        case OPT_REF:
            if (!strcmp(optarg, "tangents"))
                job.eval.ref = VB_EVAL_REF_TANGENTS;
            else if (!strcmp(optarg, "uv"))
                job.eval.ref = VB_EVAL_REF_UV;
            else
                return cli_usage_error(cmd_eval_usage, "--ref takes tangents or uv (got '%s')", optarg);
            break;
        case OPT_SAMPLES:
            if (!strcmp(optarg, "vertices")) {
                job.eval.sample_vertices = 1;
                break;
            }
            if (!cli_parse_int(optarg, 1, MAX_SAMPLES, &v))
                return cli_usage_error(cmd_eval_usage, "--samples takes a whole number from 1 to %ld or 'vertices' (got '%s')",
                                       MAX_SAMPLES, optarg);
            job.eval.samples = (uint64_t)v;
            job.eval.sample_vertices = 0;
            break;
        case OPT_SEED:
            if (!cli_parse_int(optarg, 1, 0x7fffffffffffffffL, &v))
                return cli_usage_error(cmd_eval_usage, "--seed takes a positive whole number (got '%s')", optarg);
            job.eval.seed = (uint64_t)v;
            break;
        case OPT_ALL_PRIMS: job.eval.all_primitives = 1; break;
        case OPT_TANGENT:
            if (!strcmp(optarg, "dpdu"))
                job.eval.tangent = VB_TANGENT_DPDU;
            else if (!strcmp(optarg, "gradu"))
                job.eval.tangent = VB_TANGENT_GRADU;
            else
                return cli_usage_error(cmd_eval_usage, "--tangent takes dpdu or gradu (got '%s')", optarg);
            job.tangent_given = 1;
            break;
        case OPT_UV_ORIGIN:
            if (!strcmp(optarg, "top-left"))
                job.eval.uv_origin = VB_UV_TOP_LEFT;
            else if (!strcmp(optarg, "bottom-left"))
                job.eval.uv_origin = VB_UV_BOTTOM_LEFT;
            else
                return cli_usage_error(cmd_eval_usage, "--uv-origin takes top-left or bottom-left (got '%s')",
                                       optarg);
            job.uv_origin_given = 1;
            break;
        case OPT_MAX_MEAN:
        case OPT_MAX_P99:
            if (!cli_parse_double(optarg, 0.0, 180.0, &d))
                return cli_usage_error(cmd_eval_usage, "--%s takes degrees from 0 to 180 (got '%s')",
                                       opt == OPT_MAX_MEAN ? "max-mean" : "max-p99", optarg);
            *(opt == OPT_MAX_MEAN ? &max_mean : &max_p99) = d;
            break;
        case OPT_HEATMAP: job.heatmap_path = optarg; break;
        case OPT_HEATMAP_MAX:
            if (!cli_parse_double(optarg, 0.001, 180.0, &d))
                return cli_usage_error(cmd_eval_usage, "--heatmap-max takes degrees from 0.001 to 180 (got '%s')",
                                       optarg);
            job.eval.heatmap_max_deg = d;
            break;
        case OPT_HEATMAP_SIZE:
            if (!cli_parse_int(optarg, 16, 8192, &v))
                return cli_usage_error(cmd_eval_usage, "--heatmap-size takes a whole number from 16 to 8192 (got '%s')",
                                       optarg);
            job.eval.heatmap_size = (uint32_t)v;
            break;
        case '?':
        default:
            return cli_bad_option(cmd_eval_usage, argv);
        }
    }
    if (argc - optind != 3)
        return cli_usage_error(cmd_eval_usage, "expected three inputs, MESH, GRID.vdb and TANGENTS");
    job.mesh_path = argv[optind];
    job.grid_path = argv[optind + 1];
    job.tangents_path = argv[optind + 2];
    if (job.heatmap_path) {
        char ext[16];
        if (strcmp(vb_path_ext(job.heatmap_path, ext, sizeof(ext)), "png"))
            return cli_usage_error(cmd_eval_usage, "--heatmap writes a .png (got '%s')", job.heatmap_path);
    }
    job.eval.threads = cli_threads(&common);
    job.hooks.warn = cli_warn_hook;
    job.hooks.progress = cli_progress;
    cli_progress_init(common.progress);

    vb_eval_report rep;
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_eval_run(&job, &rep, &err);
    cli_progress_clear();
    if (r != VB_OK)
        return cli_fail(r, &err);

    /* SPEC §6: exit 1 past a threshold; an undefined figure (no sample measured) fails it */
    const vb_eval_stats* all = &rep.gpu.all;
    vb_eval_verdict verdict = {max_mean, max_p99, !isnan(max_mean) && !(all->mean_deg <= max_mean),
                               !isnan(max_p99) && !(all->p99_deg <= max_p99)};
    return cli_report_eval(&rep, &job, cli_generator(&common), &verdict, common.json);
}
