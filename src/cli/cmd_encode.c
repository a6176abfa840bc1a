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

/* The charts with the largest uv error, worst first (at most n). */
static void print_worst_charts(const vb_encode_report* rep, uint32_t n)
{
    uint8_t* shown = vb_calloc(rep->charts ? rep->charts : 1, 1);
    if (!shown)
        return;
    for (uint32_t k = 0; k < n && k < rep->charts; ++k) {
        uint32_t worst = UINT32_MAX;
        for (uint32_t c = 0; c < rep->charts; ++c)
            if (!shown[c] && rep->chart_info[c].fidelity.vertices &&
                (worst == UINT32_MAX || rep->chart_info[c].fidelity.max > rep->chart_info[worst].fidelity.max))
                worst = c;
        if (worst == UINT32_MAX)
            break;
        shown[worst] = 1;
        const vb_encode_chart* ci = &rep->chart_info[worst];
        cli_info(3, "  chart %u: %u triangles%s%s, uv error mean %.3f, p99 %.3f, max %.3f texels\n", worst,
                 ci->triangles, ci->mirrored ? ", mirrored" : "", ci->self_seam ? ", split at its own seam" : "",
                 ci->fidelity.mean, ci->fidelity.p99, ci->fidelity.max);
    }
    vb_free(shown);
}

int cmd_encode(int argc, char** argv)
{
    cli_common common = {0, 0, -1, 0};
    vb_encode_job job;
    memset(&job, 0, sizeof(job));
    cli_parser p;
    cli_parser_init(&p, "encode", g_own, "o:" CLI_COMMON_SHORT, &job, &common, cmd_encode_usage);
    int opt;
    while ((opt = cli_parser_next(&p, argc, argv)) != -1) {
        switch (opt) {
        case CLI_EXIT: return p.rc;
        case 'o': job.output_path = optarg; break;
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
    if (common.json) {
        char* json = vb_encode_report_json(&rep, &job);
        cli_print_json(json, common.json);
        vb_free(json);
    }
    cli_info(2, "%s%s: %llu texels, %u zones from %u charts (%u mirrored), %ux%ux%u, %llu bytes in %.3f s\n",
             job.dry_run ? "dry run, would write " : "", job.output_path ? job.output_path : "(nothing)",
             (unsigned long long)rep.texels, rep.zones, rep.charts, rep.charts_mirrored, rep.dims[0], rep.dims[1],
             rep.dims[2], (unsigned long long)rep.output_bytes, rep.seconds_total);
    cli_info(2, "  uv fidelity (texels of 2048^2, %s): mean %.3f, p99 %.3f, max %.3f; %s: mean %.3f, max %.3f\n",
             vb_uv_rule_name(rep.rule), rep.fidelity.mean, rep.fidelity.p99, rep.fidelity.max,
             vb_uv_rule_name(rep.alt_rule), rep.fidelity_alt.mean, rep.fidelity_alt.max);
    cli_info(2, "  zones %u from %u charts: %u split, %u too small for this grid (under 2 texels across); "
                "near-border share %.1f %%%s\n",
             rep.zones, rep.charts, rep.charts_split, rep.charts_too_small, 100.0 * rep.near_border_share,
             job.resolution_auto ? "" : "");
    if (job.resolution_auto)
        cli_info(2, "  resolution auto: %d (target near-border share %.0f %%%s)\n", rep.resolution, 10.0,
                 rep.auto_memory_stop ? ", stopped at the memory cap" : "");
    for (uint32_t c = 0, shown = 0; c < rep.charts; ++c) {
        const vb_encode_chart* ci = &rep.chart_info[c];
        if (ci->zones.zones <= 1 && !(g_display_level >= 3 && ci->zones.too_small))
            continue;
        if (shown++ == 20 && g_display_level < 3) {
            cli_info(2, "  ... (-v lists every split chart)\n");
            break;
        }
        char why[256];
        vb_encode_split_reason(&ci->zones, why, sizeof(why));
        cli_info(2, "  chart %u: %u zone%s, %s%s\n", c, ci->zones.zones, ci->zones.zones == 1 ? "" : "s", why,
                 ci->zones.too_small ? "; too small for this grid" : "");
    }
    cli_info(3, "  voxels the surface touches %llu: gap %llu, seam %llu; seconds: read %.3f, charts %.3f, "
                "band %.3f, texels %.3f, fidelity %.3f, write %.3f\n",
             (unsigned long long)rep.surface_voxels, (unsigned long long)rep.gap_voxels,
             (unsigned long long)rep.seam_voxels, rep.seconds_read, rep.seconds_charts, rep.seconds_band,
             rep.seconds_texels, rep.seconds_fidelity, rep.seconds_write);
    print_worst_charts(&rep, 5);
    vb_encode_report_free(&rep);
    return 0;
}
