/* This file is part of volbake; see vb.h for version/license details */
/* volbake eval MESH GRID TANGENTS: the baked texture's angle error on the surface (SPEC §6). */
#include "cli.h"

#include <math.h>
#include <string.h>

void cmd_eval_usage(FILE* f)
{
    fprintf(f,
            "usage: volbake eval [OPTIONS] MESH GRID TANGENTS\n\n"
            "Samples the surface of MESH (.gltf/.glb/.obj) and evaluates the baked texture TANGENTS\n"
            "(.ktx2, .raw or .vdb) there as a shader does: the README shader's coherent (seam-aware)\n"
            "fetch at M*p (shaders/volbake_tangent.glsl), renormalized, made orthogonal to the shading\n"
            "normal. Reports the angle to a reference tangent, overall, in the interior and near seams;\n"
            "the same for one plain trilinear fetch (trilinear), the zone-aware variant and, with\n"
            "--ref uv and a mesh TANGENT, that per-vertex TANGENT (the baseline). The thresholds apply\n"
            "to the coherent figures. GRID is the VEUV grid the texture was baked from. The coherent\n"
            "fetch reads texel heights only when TANGENTS' volbake.wCode is side+height (as README\n"
            "tells loaders); sign, side or no key: without (a note says when the key is absent).\n\n"
            "Options:\n");
    cli_settings_help(f, "eval", 0, 8);
    fprintf(f, "      --heatmap OUT.png   write the error over the mesh's uv layout (magenta: undefined)\n");
    cli_settings_help(f, "eval", 8, (size_t)-1);
    fprintf(f, "\n" CLI_COMMON_HELP);
}

enum { OPT_HEATMAP = OPT_COMMAND_BASE };

static const struct option g_own[] = {
    {"heatmap", required_argument, NULL, OPT_HEATMAP},
    {NULL, 0, NULL, 0},
};

int cmd_eval(int argc, char** argv)
{
    cli_common common = {0, 0, -1, 0};
    vb_eval_job job;
    memset(&job, 0, sizeof(job));
    double max_mean = NAN, max_p99 = NAN;
    cli_parser p;
    cli_parser_init(&p, "eval", g_own, CLI_COMMON_SHORT, &job, &common, cmd_eval_usage);
    int opt;
    while ((opt = cli_parser_next(&p, argc, argv)) != -1) {
        switch (opt) {
        case CLI_EXIT: return p.rc;
        case CLI_SETTING: *(p.id == VB_SET_MAX_MEAN ? &max_mean : &max_p99) = p.value.d; break;
        case OPT_HEATMAP: job.heatmap_path = optarg; break;
        default: return cli_bad_option(cmd_eval_usage, argv);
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
    if (!rep.w_code[0]) /* README "Near chart borders": the loader's safe reading */
        cli_note("%s: no volbake.wCode (baked before the key): evaluated without heights; bake it again",
                 job.tangents_path);

    /* SPEC §6: exit 1 past a threshold; an undefined figure (no sample measured) fails it.
     * The thresholds measure the fetch the README ships (the coherent one). */
    const vb_eval_stats* all = &rep.coherent.all;
    vb_eval_verdict verdict = {max_mean, max_p99, !isnan(max_mean) && !(all->mean_deg <= max_mean),
                               !isnan(max_p99) && !(all->p99_deg <= max_p99)};
    return cli_report_eval(&rep, &job, cli_generator(&common), &verdict, common.json);
}
