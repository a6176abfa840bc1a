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
