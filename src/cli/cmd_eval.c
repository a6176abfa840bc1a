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
            "(.ktx2, .raw or .vdb) there as a shader does: one trilinear fetch at M*p, renormalized,\n"
            "made orthogonal to the shading normal. Reports the angle to a reference tangent, overall,\n"
            "in the interior and near seams, for the zone-aware variant and for the README shader's\n"
            "coherent (seam-aware) fetch; with --ref uv and a mesh TANGENT, the same figures for that\n"
            "per-vertex TANGENT (the baseline). GRID is the VEUV grid the texture was baked from.\n\n"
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

/* samples: the class's count (the top level: every sample drawn, outside ones included) */
static void json_stats(vb_sb* sb, const char* key, const vb_eval_stats* s, uint64_t samples)
{
    if (key)
        vb_json_begin(sb, key, '{');
    vb_json_u64(sb, "samples", samples);
    vb_json_u64(sb, "measured", s->measured);
    vb_json_begin(sb, "angle_deg", '{');
    vb_json_num(sb, "mean", s->mean_deg);
    vb_json_num(sb, "p50", s->p50_deg);
    vb_json_num(sb, "p95", s->p95_deg);
    vb_json_num(sb, "p99", s->p99_deg);
    vb_json_num(sb, "max", s->max_deg);
    vb_json_end(sb, '}');
    vb_json_num(sb, "handedness_agreement", s->handedness_agreement);
    vb_json_u64(sb, "nan", s->nan);
    vb_json_u64(sb, "ref_undefined", s->ref_undefined);
    if (key)
        vb_json_end(sb, '}');
}

/* SPEC §6 `eval --json`: the figures at the top level, then interior and near_seam, and
 * the same again under zone_aware. */
static void json_figures(vb_sb* sb, const vb_eval_figures* f, uint64_t samples)
{
    json_stats(sb, NULL, &f->all, samples);
    json_stats(sb, "interior", &f->interior, f->interior.samples);
    json_stats(sb, "near_seam", &f->near_seam, f->near_seam.samples);
}

static const char* const g_tangent_source[3] = {"default", "metadata", "option"};

static char* report_json(const vb_eval_job* job, const vb_eval_report* rep, const char* generator, double max_mean,
                         double max_p99, int passed)
{
    vb_sb sb;
    memset(&sb, 0, sizeof(sb));
    vb_json_begin(&sb, NULL, '{');
    vb_json_str(&sb, "schema", "volbake.eval/1");
    vb_json_str(&sb, "generator", generator);
    vb_json_begin(&sb, "inputs", '{');
    vb_json_str(&sb, "mesh", job->mesh_path);
    vb_json_str(&sb, "grid", job->grid_path);
    vb_json_str(&sb, "tangents", job->tangents_path);
    vb_json_end(&sb, '}');
    vb_json_str(&sb, "format", vb_format_get(rep->format)->name);
    vb_json_begin(&sb, "dims", '[');
    for (int a = 0; a < 3; ++a)
        vb_json_u64(&sb, NULL, rep->dims[a]);
    vb_json_end(&sb, ']');
    vb_json_str(&sb, "ref", job->eval.ref == VB_EVAL_REF_UV ? "uv" : "tangents");
    vb_json_str(&sb, "tangent", rep->tangent == VB_TANGENT_GRADU ? "gradu" : "dpdu");
    vb_json_str(&sb, "tangent_source", g_tangent_source[rep->tangent_source % 3]);
    vb_json_u64(&sb, "area_samples", rep->area_samples);
    vb_json_u64(&sb, "vertex_samples", rep->vertex_samples);
    vb_json_u64(&sb, "outside", rep->outside);
    vb_json_u64(&sb, "triangles", rep->triangles);
    vb_json_u64(&sb, "triangles_off_texture", rep->triangles_off_texture);
    /* the share of the sampled primitives' area outside the texture's box (not sampled) */
    vb_json_num(&sb, "area_outside_share",
                rep->area + rep->area_outside > 0.0 ? rep->area_outside / (rep->area + rep->area_outside) : 0.0);
    /* samples = interior.samples + near_seam.samples + outside */
    json_figures(&sb, &rep->gpu, rep->samples);
    vb_json_begin(&sb, "zone_aware", '{');
    json_figures(&sb, &rep->zone_aware, rep->samples);
    vb_json_end(&sb, '}');
    vb_json_str(&sb, "sample_mode", job->eval.sample_vertices ? "vertices" : "area");
    vb_json_begin(&sb, "coherent", '{');
    json_figures(&sb, &rep->coherent, rep->samples);
    vb_json_end(&sb, '}');
    if (rep->has_baseline) { /* the mesh's per-vertex TANGENT against the same reference */
        vb_json_begin(&sb, "baseline", '{');
        json_figures(&sb, &rep->baseline, rep->samples);
        vb_json_end(&sb, '}');
    } else {
        vb_json_raw(&sb, "baseline", "null");
    }
    vb_json_begin(&sb, "thresholds", '{');
    vb_json_num(&sb, "max_mean", max_mean);
    vb_json_num(&sb, "max_p99", max_p99);
    vb_json_bool(&sb, "passed", passed);
    vb_json_end(&sb, '}');
    if (job->heatmap_path)
        vb_json_str(&sb, "heatmap", job->heatmap_path);
    vb_json_u64(&sb, "warnings", rep->warnings);
    vb_json_begin(&sb, "seconds", '{');
    char buf[32];
    snprintf(buf, sizeof(buf), "%.6f", rep->seconds_read);
    vb_json_raw(&sb, "read", buf);
    snprintf(buf, sizeof(buf), "%.6f", rep->seconds_eval);
    vb_json_raw(&sb, "eval", buf);
    snprintf(buf, sizeof(buf), "%.6f", rep->seconds_total);
    vb_json_raw(&sb, "total", buf);
    vb_json_end(&sb, '}');
    vb_json_end(&sb, '}');
    return sb.data;
}

static void print_row(const char* variant, const char* cls, const vb_eval_stats* s)
{
    printf("%-10s %-9s %9llu %9.4f %9.4f %9.4f %9.4f %9.4f %9.6f %7llu\n", variant, cls,
           (unsigned long long)s->samples, s->mean_deg, s->p50_deg, s->p95_deg, s->p99_deg, s->max_deg,
           s->handedness_agreement, (unsigned long long)s->nan);
}

static void print_text(const vb_eval_job* job, const vb_eval_report* rep)
{
    printf("%s: %llu samples (%llu area-uniform + %llu vertices) on %llu triangles, %llu outside\n",
           job->mesh_path, (unsigned long long)rep->samples, (unsigned long long)rep->area_samples,
           (unsigned long long)rep->vertex_samples, (unsigned long long)rep->triangles,
           (unsigned long long)rep->outside);
    printf("%s: %s %ux%ux%u, reference: %s", job->tangents_path, vb_format_get(rep->format)->name, rep->dims[0],
           rep->dims[1], rep->dims[2], job->eval.ref == VB_EVAL_REF_UV ? "uv" : "mesh TANGENT");
    if (job->eval.ref == VB_EVAL_REF_UV)
        printf(" (%s, %s)", rep->tangent == VB_TANGENT_GRADU ? "gradu" : "dpdu",
               rep->tangent_source == 1 ? "from its metadata" : rep->tangent_source == 2 ? "--tangent" : "default");
    printf("\n\n%-10s %-9s %9s %9s %9s %9s %9s %9s %9s %7s\n", "variant", "class", "samples", "mean", "p50", "p95",
           "p99", "max", "handed", "nan");
    const vb_eval_figures* f[4] = {&rep->gpu, &rep->zone_aware, &rep->coherent, &rep->baseline};
    const char* names[4] = {"gpu", "zone-aware", "coherent", "TANGENT"};
    for (int v = 0; v < (rep->has_baseline ? 4 : 3); ++v) {
        print_row(names[v], "all", &f[v]->all);
        print_row("", "interior", &f[v]->interior);
        print_row("", "near_seam", &f[v]->near_seam);
    }
    printf("(angles in degrees; handed: fraction of samples whose sign(w) matches the reference");
    if (rep->has_baseline)
        printf(";\n TANGENT: the mesh's own per-vertex TANGENT, interpolated, against the same reference");
    printf(")\n");
}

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
    int fail_mean = !isnan(max_mean) && !(all->mean_deg <= max_mean);
    int fail_p99 = !isnan(max_p99) && !(all->p99_deg <= max_p99);
    if (common.json) {
        char* json = report_json(&job, &rep, cli_generator(&common), max_mean, max_p99, !fail_mean && !fail_p99);
        cli_print_json(json, common.json);
        vb_free(json);
        cli_info(2, "%s: %llu samples, mean %.4f deg, p99 %.4f deg, max %.4f deg (interior mean %.4f, near seam "
                    "mean %.4f)\n",
                 job.tangents_path, (unsigned long long)rep.samples, all->mean_deg, all->p99_deg, all->max_deg,
                 rep.gpu.interior.mean_deg, rep.gpu.near_seam.mean_deg);
    } else {
        print_text(&job, &rep);
    }
    if (fail_mean)
        cli_info(1, "volbake eval: mean angle %.4f deg exceeds --max-mean %g\n", all->mean_deg, max_mean);
    if (fail_p99)
        cli_info(1, "volbake eval: p99 angle %.4f deg exceeds --max-p99 %g\n", all->p99_deg, max_p99);
    return fail_mean || fail_p99 ? 1 : 0;
}
