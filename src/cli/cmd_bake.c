/* This file is part of volbake; see vb.h for version/license details */
/* volbake bake MESH GRID -o OUT | volbake bake --no-mesh GRID -o OUT */
#include "cli.h"

#include <stdlib.h>
#include <string.h>

void cmd_bake_usage(FILE* f)
{
    fprintf(f,
            "usage: volbake bake [OPTIONS] MESH GRID -o OUT\n"
            "       volbake bake [OPTIONS] --no-mesh GRID -o OUT\n"
            "       volbake bake [OPTIONS] --batch MANIFEST\n"
            "       volbake bake [OPTIONS] DIR -o OUTDIR\n\n"
            "Bakes per-texel tangents of a VEUV grid (GRID.vdb) into a packed 3D tangent texture\n"
            "laid out like the grid. MESH is .gltf/.glb/.obj; OUT is .ktx2, .vdb or .raw (+ .json).\n\n"
            "Options:\n"
            "  -o, --output OUT        output file (replaced if it exists; never an input)\n"
            "  -f, --format NAME       packing: rgba8 (default), rgb10a2, rgba16f, rgba32f, rgba8u\n"
            "      --no-mesh           no mesh: every present texel is baked, w = +1\n"
            "      --all-primitives    bake for every triangle primitive, not only normal-mapped ones\n"
            "      --pad N             dilate the active set by N texels (default: 0; 0..64)\n"
            "      --seam-order N      differences at zone cuts: 1, 2 (one-sided stencils of that order)\n"
            "                          or lsq (second order, and where a zone is too thin for that,\n"
            "                          extrapolated from its neighbours; default)\n"
            "      --fill MODE         missing components: neighbors (default) or none\n"
            "      --tangent DEF       dpdu (default, MikkTSpace-compatible) or gradu\n"
            "      --orthogonalize, --no-orthogonalize\n"
            "                          make t orthogonal to the shading normal (default: on with a mesh)\n"
            "      --uv-origin O       top-left (default, glTF) or bottom-left\n"
            "      --zstd[=LEVEL]      KTX2 zstd supercompression (default level: 19; 1..22)\n"
            "      --bitangent         .vdb: also write a `bitangent` grid\n"
            "      --max-texels N      limit for dense outputs (default: 268435456); exit 5 past it\n"
            "      --strict            treat warnings as errors (exit 3)\n"
            "      --dry-run           read and validate, report what would be written, write nothing\n"
            "      --force             bake even when OUT is up to date (it records its inputs' hash)\n"
            "      --depfile FILE      write a Makefile-syntax dependency file (OUT: MESH, its files, GRID)\n"
            "\n"
            "Batches (one process for many assets; -j is shared between jobs and kernels):\n"
            "      --batch MANIFEST    one job a line: bake's arguments (MESH GRID -o OUT [OPTIONS]) or a\n"
            "                          JSON object {\"mesh\", \"grid\", \"output\", \"depfile\", \"force\",\n"
            "                          \"options\"};\n"
            "                          paths relative to the manifest's folder; '#' starts a comment;\n"
            "                          the command line's options are every job's defaults; - is stdin\n"
            "      DIR -o OUTDIR       pair X.gltf, X.glb or X.obj with X.vdb in DIR, write OUTDIR/X.EXT\n"
            "      --ext EXT           folder mode's output: ktx2 (default), vdb or raw\n"
            "      --keep-going        a broken asset does not stop the others (the default)\n"
            "      --fail-fast         start no job after the first failure\n"
            "  The exit code is the worst one met; the summary names every failure.\n"
            "\n" CLI_COMMON_HELP);
}

enum {
    OPT_NO_MESH = OPT_COMMAND_BASE,
    OPT_ALL_PRIMS,
    OPT_PAD,
    OPT_SEAM,
    OPT_FILL,
    OPT_TANGENT,
    OPT_ORTHO,
    OPT_NO_ORTHO,
    OPT_UV_ORIGIN,
    OPT_ZSTD,
    OPT_BITANGENT,
    OPT_MAX_TEXELS,
    OPT_STRICT,
    OPT_DRY_RUN,
    OPT_FORCE,
    OPT_DEPFILE,
    OPT_BATCH,
    OPT_EXT,
    OPT_KEEP_GOING,
    OPT_FAIL_FAST,
};

static const struct option g_long[] = {
    {"output", required_argument, NULL, 'o'},
    {"format", required_argument, NULL, 'f'},
    {"no-mesh", no_argument, NULL, OPT_NO_MESH},
    {"all-primitives", no_argument, NULL, OPT_ALL_PRIMS},
    {"pad", required_argument, NULL, OPT_PAD},
    {"seam-order", required_argument, NULL, OPT_SEAM},
    {"fill", required_argument, NULL, OPT_FILL},
    {"tangent", required_argument, NULL, OPT_TANGENT},
    {"orthogonalize", no_argument, NULL, OPT_ORTHO},
    {"no-orthogonalize", no_argument, NULL, OPT_NO_ORTHO},
    {"uv-origin", required_argument, NULL, OPT_UV_ORIGIN},
    {"zstd", optional_argument, NULL, OPT_ZSTD},
    {"bitangent", no_argument, NULL, OPT_BITANGENT},
    {"max-texels", required_argument, NULL, OPT_MAX_TEXELS},
    {"strict", no_argument, NULL, OPT_STRICT},
    {"dry-run", no_argument, NULL, OPT_DRY_RUN},
    {"force", no_argument, NULL, OPT_FORCE},
    {"depfile", required_argument, NULL, OPT_DEPFILE},
    {"batch", required_argument, NULL, OPT_BATCH},
    {"ext", required_argument, NULL, OPT_EXT},
    {"keep-going", no_argument, NULL, OPT_KEEP_GOING},
    {"fail-fast", no_argument, NULL, OPT_FAIL_FAST},
    CLI_COMMON_LONG_OPTIONS,
    {NULL, 0, NULL, 0},
};

/* The options that change the output's bytes, resolved to canonical text: stored in
 * the outputs (volbake.options) so that a texture says how it was made. */
void cli_bake_options_text(const vb_bake_job* job, int no_mesh, char* buf, size_t size)
{
    char ext[16];
    /* a .vdb stores floats: the packing does not apply to it */
    int packed = !job->output_path || strcmp(vb_path_ext(job->output_path, ext, sizeof(ext)), "vdb");
    const char* ortho = job->bake.orthogonalize == VB_ORTHO_OFF  ? "off"
                        : job->bake.orthogonalize == VB_ORTHO_ON ? "on"
                                                                 : "auto";
    snprintf(buf, size,
             "%s%s%s--tangent %s --seam-order %s --fill %s --orthogonalize %s --uv-origin %s --pad %d%s%s",
             packed ? "--format " : "", packed ? vb_format_get(job->format)->name : "", packed ? " " : "",
             job->bake.tangent == VB_TANGENT_GRADU ? "gradu" : "dpdu",
             job->bake.seam_order == 1 ? "1" : job->bake.seam_order == 2 ? "2" : "lsq",
             job->bake.fill == VB_FILL_NONE ? "none" : "neighbors",
             ortho, job->bake.uv_origin == VB_UV_BOTTOM_LEFT ? "bottom-left" : "top-left", job->active.pad,
             job->active.all_primitives ? " --all-primitives" : "", no_mesh ? " --no-mesh" : "");
}

/* An option that only the command line may carry. */
static int line_only_error(const char* what)
{
    return cli_usage_error(cmd_bake_usage, "%s belongs on the command line, not in a manifest line", what);
}

int cli_bake_parse(int argc, char** argv, cli_bake_args* a, int line)
{
    vb_bake_job* j = &a->job;
    long v;
    int opt;
    optind = 0; /* GNU getopt: a full reset (parsed again for every manifest line) */
    opterr = 0;
    a->npos = 0;
    while ((opt = getopt_long(argc, argv, "o:f:" CLI_COMMON_SHORT, g_long, NULL)) != -1) {
        if (!line) {
            int c = cli_common_option(&a->common, opt, optarg);
            if (c < 0)
                return 2;
            if (c > 0)
                continue;
        }
        switch (opt) {
        case 'h':
            if (line)
                return line_only_error("--help");
            cmd_bake_usage(stdout);
            return 0;
        case 'o': j->output_path = optarg; break;
        case 'f':
            j->format = vb_format_parse(optarg);
            if (j->format == VB_FORMAT_COUNT)
                return cli_usage_error(cmd_bake_usage, "unknown --format '%s' (rgba8, rgb10a2, rgba16f, rgba32f, rgba8u)",
                                       optarg);
            break;
        case OPT_NO_MESH: a->no_mesh = 1; break;
        case OPT_ALL_PRIMS: j->active.all_primitives = 1; break;
        case OPT_PAD:
            if (!cli_parse_int(optarg, 0, 64, &v))
                return cli_usage_error(cmd_bake_usage, "--pad takes a whole number from 0 to 64 (got '%s')", optarg);
            j->active.pad = (int)v;
            break;
        case OPT_SEAM:
            if (!strcmp(optarg, "lsq"))
                v = VB_SEAM_LSQ;
            else if (!cli_parse_int(optarg, 1, 2, &v))
                return cli_usage_error(cmd_bake_usage, "--seam-order takes 1, 2 or lsq (got '%s')", optarg);
            j->bake.seam_order = (int)v;
            break;
        case OPT_FILL:
            if (!strcmp(optarg, "neighbors") || !strcmp(optarg, "neighbours"))
                j->bake.fill = VB_FILL_NEIGHBORS;
            else if (!strcmp(optarg, "none"))
                j->bake.fill = VB_FILL_NONE;
            else
                return cli_usage_error(cmd_bake_usage, "--fill takes neighbors or none (got '%s')", optarg);
            break;
        case OPT_TANGENT:
            if (!strcmp(optarg, "dpdu"))
                j->bake.tangent = VB_TANGENT_DPDU;
            else if (!strcmp(optarg, "gradu"))
                j->bake.tangent = VB_TANGENT_GRADU;
            else
                return cli_usage_error(cmd_bake_usage, "--tangent takes dpdu or gradu (got '%s')", optarg);
            break;
        case OPT_ORTHO: j->bake.orthogonalize = VB_ORTHO_ON; break;
        case OPT_NO_ORTHO: j->bake.orthogonalize = VB_ORTHO_OFF; break;
        case OPT_UV_ORIGIN:
            if (!strcmp(optarg, "top-left"))
                j->bake.uv_origin = VB_UV_TOP_LEFT;
            else if (!strcmp(optarg, "bottom-left"))
                j->bake.uv_origin = VB_UV_BOTTOM_LEFT;
            else
                return cli_usage_error(cmd_bake_usage, "--uv-origin takes top-left or bottom-left (got '%s')",
                                       optarg);
            break;
        case OPT_ZSTD:
            j->zstd_level = 19;
            if (optarg) {
                if (!cli_parse_int(optarg, 1, 22, &v))
                    return cli_usage_error(cmd_bake_usage, "--zstd takes a level from 1 to 22 (got '%s')", optarg);
                j->zstd_level = (int)v;
            }
            break;
        case OPT_BITANGENT: j->bitangent = 1; break;
        case OPT_MAX_TEXELS:
            if (!cli_parse_int(optarg, 1, 0x7fffffffffffffffL, &v))
                return cli_usage_error(cmd_bake_usage, "--max-texels takes a positive whole number (got '%s')",
                                       optarg);
            j->max_texels = (uint64_t)v;
            break;
        case OPT_STRICT: j->strict = 1; break;
        case OPT_DRY_RUN: j->dry_run = 1; break;
        case OPT_FORCE: j->force = 1; break;
        case OPT_DEPFILE: j->depfile_path = optarg; break;
        case OPT_BATCH:
            if (line)
                return line_only_error("--batch");
            a->batch = optarg;
            break;
        case OPT_EXT:
            if (line)
                return line_only_error("--ext");
            a->ext = optarg;
            break;
        case OPT_KEEP_GOING:
        case OPT_FAIL_FAST:
            if (line)
                return line_only_error(opt == OPT_FAIL_FAST ? "--fail-fast" : "--keep-going");
            a->fail_fast = opt == OPT_FAIL_FAST;
            break;
        case '?':
            return cli_bad_option(cmd_bake_usage, argv);
        default: /* a common option inside a manifest line */
            return line_only_error(argv[optind - 1]);
        }
    }
    for (int i = optind; i < argc; ++i) {
        if (a->npos == 2)
            return cli_usage_error(cmd_bake_usage, "too many inputs ('%s'): expected MESH GRID", argv[i]);
        a->pos[a->npos++] = argv[i];
    }
    return -1;
}

int cmd_bake(int argc, char** argv)
{
    cli_bake_args a;
    memset(&a, 0, sizeof(a));
    a.common = (cli_common){0, 0, -1, 0};
    int rc = cli_bake_parse(argc, argv, &a, 0);
    if (rc >= 0)
        return rc;
    if (a.batch || (a.npos == 1 && !a.no_mesh && cli_is_dir(a.pos[0])))
        return cmd_bake_batch(&a);
    if (a.ext || a.fail_fast)
        return cli_usage_error(cmd_bake_usage, "--ext and --fail-fast apply to batches (--batch, or a folder)");
    return cmd_bake_one(&a);
}
