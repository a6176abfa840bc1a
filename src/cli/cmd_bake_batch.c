/* This file is part of volbake; see vb.h for version/license details */
/* volbake bake --batch MANIFEST | volbake bake DIR -o OUTDIR (issue 6): many assets in one
 * process, a progress line for the batch, a summary naming every failure, the worst exit
 * code.
 *
 * Manifest lines: manifest.h.  Relative paths are relative to the manifest's folder, so a
 * manifest can be moved with its assets (stdin: the current one).
 * Folder mode: every X.vdb of DIR with an X.gltf, X.glb or X.obj (that order) next to it
 * becomes DIR/X.* -> OUTDIR/X.EXT; a mesh without a grid is listed as skipped. */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"
#include "manifest.h"

#include <dirent.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int cli_is_dir(const char* path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

/* dir + path for a relative path (dir "" or path absolute: path itself) */
static const char* resolve(cli_strings* p, const char* dir, const char* path)
{
    if (!path || !*dir || path[0] == '/')
        return path;
    return cli_strings_cat(p, dir, "/", path);
}

/* ------------------------------------------------------------------ the jobs */

typedef struct batch {
    cli_strings strings;
    vb_batch_item* items;
    size_t count, cap;
    size_t skipped_meshes; /* folder mode: meshes without a grid */
} batch;

static vb_batch_item* batch_add(batch* b)
{
    if (b->count == b->cap) {
        size_t cap = b->cap ? 2 * b->cap : 32;
        vb_batch_item* g = realloc(b->items, cap * sizeof(vb_batch_item));
        if (!g)
            return NULL;
        b->items = g, b->cap = cap;
    }
    vb_batch_item* it = &b->items[b->count++];
    memset(it, 0, sizeof(*it));
    return it;
}

/* Finishes a job from its parsed arguments: inputs, output, options text. */
static int finish_job(batch* b, vb_batch_item* it, cli_bake_args* la, const char* dir, const char* where)
{
    vb_bake_job* j = &la->job;
    if (la->no_mesh ? la->npos != 1 : la->npos != 2)
        return cli_usage_error(cmd_bake_usage, "%s: expected %s", where,
                               la->no_mesh ? "one input, GRID.vdb, with --no-mesh" : "MESH GRID -o OUT");
    if (!j->output_path && !j->dry_run)
        return cli_usage_error(cmd_bake_usage, "%s: no output (-o OUT)", where);
    j->mesh_path = la->no_mesh ? NULL : resolve(&b->strings, dir, la->pos[0]);
    j->grid_path = resolve(&b->strings, dir, la->pos[la->no_mesh ? 0 : 1]);
    j->output_path = resolve(&b->strings, dir, j->output_path);
    j->depfile_path = resolve(&b->strings, dir, j->depfile_path);
    char* opts = malloc(512);
    if (!opts || !cli_strings_keep(&b->strings, opts) || !j->grid_path || (la->pos[0] && !la->no_mesh && !j->mesh_path))
        return cli_fail(VB_E_NOMEM, NULL);
    cli_bake_options_text(j, la->no_mesh, opts, 512);
    j->options_text = opts;
    if (j->zstd_level) {
        char ext[16];
        if (!j->output_path || strcmp(vb_path_ext(j->output_path, ext, sizeof(ext)), "ktx2"))
            return cli_usage_error(cmd_bake_usage, "%s: --zstd applies to .ktx2 outputs only", where);
    }
    it->job = *j;
    it->name = j->output_path ? j->output_path : j->grid_path;
    it->origin = cli_strings_cat(&b->strings, where, "", ""); /* NULL (out of memory): the name is used */
    return -1;
}

static int read_manifest(batch* b, const cli_bake_args* defaults)
{
    cli_manifest m;
    int rc = cli_manifest_open(&m, defaults->batch, &b->strings) == CLI_MANIFEST_JOB ? -1 : m.exit_code;
    for (int got; rc < 0 && (got = cli_manifest_next(&m, &b->strings)) != CLI_MANIFEST_END;) {
        if (got == CLI_MANIFEST_FAIL) {
            rc = m.exit_code;
            break;
        }
        cli_bake_args la = *defaults;
        vb_batch_item* it = batch_add(b);
        if (!it) {
            rc = cli_fail(VB_E_NOMEM, NULL);
            break;
        }
        if ((rc = cli_bake_parse(m.argc, m.argv, &la, 1)) >= 0)
            break;
        rc = finish_job(b, it, &la, m.dir, m.where);
    }
    if (rc >= 0 && m.error[0])
        cli_error("%s", m.error);
    cli_manifest_close(&m);
    return rc;
}

static int cmp_str(const void* a, const void* b) { return strcmp(*(char* const*)a, *(char* const*)b); }

static int has_file(const char* dir, const char* stem, const char* ext, char* buf, size_t size)
{
    snprintf(buf, size, "%s/%s.%s", dir, stem, ext);
    struct stat st;
    return stat(buf, &st) == 0 && S_ISREG(st.st_mode);
}

static int read_folder(batch* b, const cli_bake_args* defaults)
{
    const char* in = defaults->pos[0];
    const char* out = defaults->job.output_path;
    const char* ext = defaults->ext ? defaults->ext : "ktx2";
    if (!out)
        return cli_usage_error(cmd_bake_usage, "a folder needs an output folder: -o OUTDIR");
    if (strcmp(ext, "ktx2") && strcmp(ext, "vdb") && strcmp(ext, "raw"))
        return cli_usage_error(cmd_bake_usage, "--ext takes ktx2, vdb or raw (got '%s')", ext);
    if (defaults->job.depfile_path)
        return cli_usage_error(cmd_bake_usage, "--depfile names one file: use it in a manifest's lines");
    if (mkdir(out, 0777) != 0 && errno != EEXIST) {
        cli_error("%s: cannot create: %s", out, strerror(errno));
        return 4;
    }
    if (!cli_is_dir(out)) {
        cli_error("%s: not a folder", out);
        return 4;
    }
    if (vb_path_same_file(in, out)) /* outputs would be read as inputs next time */
        return cli_usage_error(cmd_bake_usage, "%s: the output folder must not be the input folder", out);
    DIR* d = opendir(in);
    if (!d) {
        cli_error("%s: cannot open: %s", in, strerror(errno));
        return 4;
    }
    char** names = NULL;
    size_t n = 0, cap = 0;
    struct dirent* e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.')
            continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 64;
            char** g = realloc(names, cap * sizeof(char*));
            if (!g)
                break;
            names = g;
        }
        if (n < cap && (names[n] = cli_strings_keep(&b->strings, strdup(e->d_name))))
            ++n;
    }
    closedir(d);
    qsort(names, n, sizeof(char*), cmp_str); /* a fixed order whatever the file system's */
    int rc = -1;
    char path[4096];
    static const char* const mesh_ext[3] = {"gltf", "glb", "obj"};
    for (size_t i = 0; i < n && rc < 0; ++i) {
        char* dot = strrchr(names[i], '.');
        if (!dot)
            continue;
        char* stem = cli_strings_keep(&b->strings, strndup(names[i], (size_t)(dot - names[i])));
        if (!stem)
            return cli_fail(VB_E_NOMEM, NULL);
        if (!strcmp(dot + 1, "vdb")) {
            cli_bake_args la = *defaults;
            la.npos = 0;
            const char* mesh = NULL;
            for (int k = 0; k < 3 && !mesh; ++k)
                if (has_file(in, stem, mesh_ext[k], path, sizeof(path)))
                    mesh = cli_strings_keep(&b->strings, strdup(path));
            la.pos[la.npos++] = mesh ? mesh : cli_strings_cat(&b->strings, in, "/", stem); /* fails in the bake, named */
            la.pos[la.npos++] = cli_strings_cat(&b->strings, in, "/", names[i]);
            char* o = cli_strings_cat(&b->strings, out, "/", stem);
            la.job.output_path = o ? cli_strings_cat(&b->strings, o, ".", ext) : NULL;
            vb_batch_item* it = batch_add(b);
            if (!it || !la.pos[0] || !la.pos[1] || !la.job.output_path)
                return cli_fail(VB_E_NOMEM, NULL);
            rc = finish_job(b, it, &la, "", names[i]);
            it->name = stem;
        } else {
            int is_mesh = 0;
            for (int k = 0; k < 3; ++k)
                is_mesh |= !strcmp(dot + 1, mesh_ext[k]);
            if (is_mesh && !has_file(in, stem, "vdb", path, sizeof(path))) {
                b->skipped_meshes++;
                cli_info(3, "%s/%s: no %s.vdb next to it: skipped\n", in, names[i], stem);
            }
        }
    }
    free(names);
    return rc;
}

/* ------------------------------------------------------------------ run and report */

static void batch_progress(void* user, size_t done, size_t total, size_t failed, const char* last)
{
    (void)user;
    (void)last;
    char stage[64];
    snprintf(stage, sizeof(stage), "%zu/%zu%s", done, total, failed ? " (failures)" : "");
    cli_progress(NULL, stage, total ? (double)done / (double)total : 1.0);
}

static void batch_warn(void* user, const char* name, const char* msg)
{
    (void)user;
    (void)name; /* messages name their file already */
    cli_warn("%s", msg);
}

static char* batch_json(const batch* b, const vb_batch_summary* sum, const char* generator, size_t skipped)
{
    vb_sb sb;
    memset(&sb, 0, sizeof(sb));
    vb_json_begin(&sb, NULL, '{');
    vb_json_str(&sb, "schema", "volbake.batch/1");
    vb_json_str(&sb, "generator", generator);
    vb_json_begin(&sb, "jobs", '[');
    for (size_t i = 0; i < b->count; ++i) {
        const vb_batch_item* it = &b->items[i];
        vb_json_begin(&sb, NULL, '{');
        vb_json_str(&sb, "name", it->name);
        vb_json_str(&sb, "mesh", it->job.mesh_path);
        vb_json_str(&sb, "grid", it->job.grid_path);
        vb_json_str(&sb, "output", it->job.output_path);
        vb_json_str(&sb, "status", vb_batch_status_name(it->status));
        vb_json_i64(&sb, "exit", it->status == VB_BATCH_FAILED ? it->exit_code : 0);
        vb_json_str(&sb, "error", it->status == VB_BATCH_FAILED ? it->error.msg : NULL);
        if (it->status == VB_BATCH_BAKED || it->status == VB_BATCH_UP_TO_DATE || it->status == VB_BATCH_DRY_RUN) {
            char* r = vb_bake_report_json(&it->report, &it->job, 0);
            vb_json_raw(&sb, "report", r ? r : "null");
            vb_free(r);
        } else {
            vb_json_raw(&sb, "report", "null");
        }
        vb_json_end(&sb, '}');
    }
    vb_json_end(&sb, ']');
    vb_json_begin(&sb, "summary", '{');
    vb_json_u64(&sb, "jobs", b->count);
    vb_json_u64(&sb, "baked", sum->baked);
    vb_json_u64(&sb, "up_to_date", sum->up_to_date);
    vb_json_u64(&sb, "dry_run", sum->dry_run);
    vb_json_u64(&sb, "failed", sum->failed);
    vb_json_u64(&sb, "not_run", sum->not_run);
    vb_json_u64(&sb, "meshes_without_grid", skipped);
    vb_json_i64(&sb, "exit", sum->exit_code);
    vb_json_u64(&sb, "concurrent_jobs", (uint64_t)sum->concurrent);
    vb_json_u64(&sb, "kernel_threads", (uint64_t)sum->kernel_threads);
    vb_json_num(&sb, "seconds", sum->seconds);
    vb_json_num(&sb, "assets_per_second", sum->seconds > 0 ? (double)b->count / sum->seconds : 0.0);
    vb_json_end(&sb, '}');
    vb_json_end(&sb, '}');
    return sb.data;
}

/* No job may write a file another job writes or reads (MESH, GRID): refused before any job
 * starts, exit 2 naming both lines (vb_batch_check_collisions; man: BATCHES). */
static int check_collisions(const batch* b)
{
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_batch_check_collisions(b->items, b->count, &err);
    if (r == VB_OK)
        return -1;
    cli_error("%s", err.msg);
    return vb_result_exit_code(r);
}

int cmd_bake_batch(cli_bake_args* a)
{
    if (a->batch && a->npos)
        return cli_usage_error(cmd_bake_usage, "--batch takes its jobs from the manifest: no inputs besides it");
    if (a->batch && a->job.output_path)
        return cli_usage_error(cmd_bake_usage, "--batch: each manifest line names its own output (-o)");
    if (a->batch && a->job.depfile_path)
        return cli_usage_error(cmd_bake_usage, "--batch: give --depfile in the manifest's lines");
    a->job.generator = cli_generator(&a->common);
    batch b;
    memset(&b, 0, sizeof(b));
    int rc = a->batch ? read_manifest(&b, a) : read_folder(&b, a);
    if (rc < 0 && b.count == 0) {
        cli_error("%s: no job to run", a->batch ? a->batch : a->pos[0]);
        rc = 3;
    }
    if (rc >= 0) {
        free(b.items);
        cli_strings_free(&b.strings);
        return rc;
    }
    if ((rc = check_collisions(&b)) >= 0) {
        free(b.items);
        cli_strings_free(&b.strings);
        return rc;
    }
    vb_batch_options bo;
    memset(&bo, 0, sizeof(bo));
    bo.threads = cli_threads(&a->common);
    bo.fail_fast = a->fail_fast;
    bo.progress = batch_progress;
    bo.warn = batch_warn;
    cli_progress_init(a->common.progress);
    vb_batch_summary sum;
    vb_batch_run(b.items, b.count, &bo, &sum);
    cli_progress_clear();

    if (a->common.json) {
        char* json = batch_json(&b, &sum, a->job.generator, b.skipped_meshes);
        if (json)
            cli_print_json(json, a->common.json);
        vb_free(json);
    }
    for (size_t i = 0; i < b.count; ++i) {
        const vb_batch_item* it = &b.items[i];
        const vb_bake_report* r = &it->report;
        switch (it->status) {
        case VB_BATCH_FAILED: cli_error("%s: %s", it->name, it->error.msg); break;
        case VB_BATCH_NOT_RUN: cli_info(2, "  not run     %s (--fail-fast)\n", it->name); break;
        case VB_BATCH_UP_TO_DATE: cli_info(3, "  up to date  %s\n", it->name); break;
        default:
            cli_info(3, "  %-11s %s: %llu texels, %.3f s, %llu bytes\n",
                     it->status == VB_BATCH_DRY_RUN ? "dry run" : "baked", it->name,
                     (unsigned long long)r->bake.baked, r->seconds_total, (unsigned long long)r->output_bytes);
        }
    }
    cli_info(2, "batch: %zu jobs: %zu baked, %zu up to date, %zu dry run, %zu failed, %zu not run in %.3f s (%.1f "
                "assets/s, %d at once x %d threads)%s\n",
             b.count, sum.baked, sum.up_to_date, sum.dry_run, sum.failed, sum.not_run, sum.seconds,
             sum.seconds > 0 ? (double)b.count / sum.seconds : 0.0, sum.concurrent, sum.kernel_threads,
             sum.failed ? "; failures above" : "");
    free(b.items);
    cli_strings_free(&b.strings);
    return sum.exit_code;
}
