/* This file is part of volbake; see vb.h for version/license details */
/* Many bakes in one process (issue 6): process start-up and library initialisation are
 * paid once.  The thread budget is shared: min(threads, jobs) jobs run at once, each
 * kernel gets threads / that many.  Every job writes only its own item, and a bake's
 * bytes do not depend on its thread count, so outputs are the same for any -j. */
#define _POSIX_C_SOURCE 200809L
#include "../vb.h"
#include "job.h"
#include "../io/io_flipbook.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct batch_ctx {
    vb_batch_item* items;
    size_t count;
    const vb_batch_options* opt;
    int kernel_threads;
    atomic_int stop;      /* fail_fast: a job failed, start no more */
    pthread_mutex_t lock; /* the hooks and the counters */
    size_t done, failed;
} batch_ctx;

typedef struct item_hooks {
    batch_ctx* batch;
    vb_batch_item* item;
} item_hooks;

static void item_warn(void* user, const char* msg)
{
    item_hooks* h = user;
    const vb_batch_options* o = h->batch->opt;
    pthread_mutex_lock(&h->batch->lock);
    if (o->warn)
        o->warn(o->user, h->item->name, msg);
    pthread_mutex_unlock(&h->batch->lock);
}

/* The .json a job writes beside its output (a .raw's report, a flipbook's sidecar), or NULL
 * (*nomem set when it could not be made); vb_free it. */
static char* sidecar_of(const vb_bake_job* j, int* nomem)
{
    char ext[16];
    *nomem = 0;
    if (!j->output_path)
        return NULL;
    int raw = !strcmp(vb_path_ext(j->output_path, ext, sizeof(ext)), "raw");
    if (!raw && vb_flipbook_kind_of(j->output_path) == VB_FLIPBOOK_NONE)
        return NULL;
    size_t len = strlen(j->output_path) + 6;
    char* json = vb_malloc(len);
    if (!json)
        *nomem = 1;
    else if (raw)
        vb_raw_json_path(j->output_path, json, len);
    else
        vb_flipbook_sidecar_path(j->output_path, json, len);
    return json;
}

/* Every file the job writes can be written, checked before any work: the depfile is
 * written after the output, and a depfile in a missing folder (or naming a folder or a
 * device) must not fail the job with the output already in place (SPEC §5). */
static vb_result check_writes(const vb_bake_job* j, vb_error* err)
{
    if (j->dry_run || !j->output_path)
        return VB_OK;
    vb_result r = vb_output_check(j->output_path, err);
    int nomem;
    char* json = r == VB_OK ? sidecar_of(j, &nomem) : NULL;
    if (r == VB_OK && nomem)
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", j->output_path);
    if (json)
        r = vb_output_check(json, err);
    vb_free(json);
    if (r == VB_OK && j->depfile_path)
        r = vb_output_check(j->depfile_path, err);
    return r;
}

/* One bake, its status and its exit code: the same for a batch's jobs and a single bake. */
vb_result vb_batch_run_one(vb_batch_item* it, int threads, const vb_job_hooks* hooks)
{
    vb_bake_job job = it->job;
    job.bake.threads = threads;
    job.hooks = *hooks;
    memset(&it->error, 0, sizeof(it->error));
    vb_result r = check_writes(&job, &it->error);
    if (r == VB_OK)
        r = vb_bake_run(&job, &it->report, &it->error);
    it->exit_code = vb_result_exit_code(r);
    if (r != VB_OK)
        it->status = VB_BATCH_FAILED;
    else if (it->report.up_to_date)
        it->status = VB_BATCH_UP_TO_DATE;
    else
        it->status = job.dry_run ? VB_BATCH_DRY_RUN : VB_BATCH_BAKED;
    return r;
}

static void run_item(void* p, size_t i, int thread)
{
    (void)thread;
    batch_ctx* c = p;
    vb_batch_item* it = &c->items[i];
    if (atomic_load(&c->stop)) {
        it->status = VB_BATCH_NOT_RUN;
        return;
    }
    item_hooks h = {c, it};
    /* one progress line for the whole batch: no job's own */
    const vb_job_hooks hooks = {item_warn, NULL, &h};
    vb_result r = vb_batch_run_one(it, c->kernel_threads, &hooks);
    if (r != VB_OK && c->opt->fail_fast)
        atomic_store(&c->stop, 1);
    pthread_mutex_lock(&c->lock);
    c->done++;
    c->failed += r != VB_OK;
    if (c->opt->progress)
        c->opt->progress(c->opt->user, c->done, c->count, c->failed, it->name);
    pthread_mutex_unlock(&c->lock);
}

void vb_batch_run(vb_batch_item* items, size_t count, const vb_batch_options* opt, vb_batch_summary* sum)
{
    const double t0 = vb__now_seconds();
    memset(sum, 0, sizeof(*sum));
    batch_ctx c;
    memset(&c, 0, sizeof(c));
    c.items = items;
    c.count = count;
    c.opt = opt;
    int threads = opt->threads > 0 ? opt->threads : vb_cpu_count();
    int concurrent = count < (size_t)threads ? (int)(count ? count : 1) : threads;
    c.kernel_threads = threads / concurrent > 0 ? threads / concurrent : 1;
    atomic_init(&c.stop, 0);
    pthread_mutex_init(&c.lock, NULL);
    for (size_t i = 0; i < count; ++i)
        items[i].status = VB_BATCH_NOT_RUN;
    vb_parallel_for(count, concurrent, run_item, &c);
    pthread_mutex_destroy(&c.lock);
    for (size_t i = 0; i < count; ++i) {
        switch (items[i].status) {
        case VB_BATCH_BAKED: sum->baked++; break;
        case VB_BATCH_UP_TO_DATE: sum->up_to_date++; break;
        case VB_BATCH_DRY_RUN: sum->dry_run++; break;
        case VB_BATCH_FAILED: sum->failed++; break;
        default: sum->not_run++; break;
        }
        if (items[i].status == VB_BATCH_FAILED && items[i].exit_code > sum->exit_code)
            sum->exit_code = items[i].exit_code; /* the worst met: the largest code */
    }
    sum->concurrent = concurrent;
    sum->kernel_threads = c.kernel_threads;
    sum->seconds = vb__now_seconds() - t0;
}

const char* vb_batch_status_name(vb_batch_status s)
{
    switch (s) {
    case VB_BATCH_BAKED: return "baked";
    case VB_BATCH_UP_TO_DATE: return "up_to_date";
    case VB_BATCH_DRY_RUN: return "dry_run";
    case VB_BATCH_FAILED: return "failed";
    default: return "not_run";
    }
}

/* ------------------------------------------------------------------ jobs against each other
 * One job's output as another's input destroys the input and makes the result depend on
 * -j; two jobs writing one file leave whichever finished last.  Both are refused before
 * any job starts (issue 10).  Every path gets a key: "i<dev>:<ino>" for an existing file,
 * so symlinks and hard links meet, else "p<canonical text>" (a file that does not exist
 * cannot be read, and any other spelling of it does not exist either).  Sorting the keys
 * puts the paths naming one file next to each other. */

typedef struct path_use {
    char* key;
    const char* path;
    const char* what; /* "output", "output's .json", "depfile", "mesh", "grid", "manifest" */
    size_t job;       /* SIZE_MAX: the manifest, read by every job */
    int writes;
} path_use;

static int cmp_use(const void* a, const void* b)
{
    const path_use* x = a;
    const path_use* y = b;
    int c = strcmp(x->key, y->key);
    if (c)
        return c;
    if (x->job != y->job)
        return x->job < y->job ? -1 : 1;
    return y->writes - x->writes;
}

static char* use_key(const char* path)
{
    uint64_t dev, ino;
    if (vb_path_identity(path, &dev, &ino)) {
        char* k = vb_malloc(48);
        if (k)
            snprintf(k, 48, "i%llu:%llu", (unsigned long long)dev, (unsigned long long)ino);
        return k;
    }
    char* c = vb_path_canonical(path);
    if (!c)
        return NULL;
    size_t n = strlen(c) + 2;
    char* k = vb_malloc(n);
    if (k)
        snprintf(k, n, "p%s", c);
    vb_free(c);
    return k;
}

static const char* job_where(const vb_batch_item* it) { return it->origin ? it->origin : it->name ? it->name : "?"; }

vb_result vb_batch_check_collisions(const vb_batch_item* items, size_t count, const char* manifest, vb_error* err)
{
    size_t cap = count * 5 + 1, n = 0;
    path_use* use = cap ? vb_calloc(cap, sizeof(path_use)) : NULL;
    char** jsons = cap ? vb_calloc(count, sizeof(char*)) : NULL; /* the .raw outputs' .json paths */
    vb_result r = VB_OK;
    if (count && (!use || !jsons))
        r = vb_error_set(err, VB_E_NOMEM, "out of memory checking %zu jobs", count);
    for (size_t i = 0; i < count && r == VB_OK; ++i) {
        const vb_bake_job* j = &items[i].job;
        const char* path[5] = {j->mesh_path, j->grid_path, NULL, NULL, NULL};
        static const char* const what[5] = {"mesh", "grid", "output", "output's .json", "depfile"};
        if (!j->dry_run) {
            path[2] = j->output_path;
            int nomem;
            path[3] = jsons[i] = sidecar_of(j, &nomem);
            if (nomem) {
                r = vb_error_set(err, VB_E_NOMEM, "out of memory checking %zu jobs", count);
                break;
            }
            path[4] = j->depfile_path;
        }
        for (int k = 0; k < 5 && r == VB_OK; ++k) {
            if (!path[k])
                continue;
            path_use* u = &use[n];
            u->key = use_key(path[k]);
            if (!u->key) {
                r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path[k]);
                break;
            }
            u->path = path[k], u->what = what[k], u->job = i, u->writes = k >= 2;
            ++n;
        }
    }
    /* the manifest is read by every job (a depfile or a .raw's .json could name it) */
    if (r == VB_OK && manifest && count) {
        use[n].key = use_key(manifest);
        if (!use[n].key)
            r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory", manifest);
        else
            use[n].path = manifest, use[n].what = "manifest", use[n++].job = SIZE_MAX;
    }
    if (r == VB_OK && n)
        qsort(use, n, sizeof(path_use), cmp_use);
    /* in each run of one key: a write of one job against any use by another job */
    for (size_t a = 0; a < n && r == VB_OK;) {
        size_t b = a;
        while (b < n && !strcmp(use[b].key, use[a].key))
            ++b;
        for (size_t x = a; x < b && r == VB_OK; ++x)
            for (size_t y = a; y < b; ++y) {
                if (use[x].job == use[y].job || !use[y].writes || (use[x].writes && x > y))
                    continue;
                if (use[x].job == SIZE_MAX) { /* no job of its own: no line to name */
                    r = vb_error_set(err, VB_E_USAGE, "%s: its %s %s is the manifest (%s): not overwritten",
                                     job_where(&items[use[y].job]), use[y].what, use[y].path, use[x].path);
                    break;
                }
                /* use[y] writes the file use[x] reads or writes: name the earlier line first */
                const path_use* first = use[x].job < use[y].job ? &use[x] : &use[y];
                const path_use* second = first == &use[x] ? &use[y] : &use[x];
                r = vb_error_set(err, VB_E_USAGE,
                                 "%s: its %s %s is the %s of %s (%s): jobs must not share a file "
                                 "one of them writes",
                                 job_where(&items[second->job]), second->what, second->path, first->what,
                                 job_where(&items[first->job]), first->path);
                break;
            }
        a = b;
    }
    for (size_t i = 0; i < n; ++i)
        vb_free(use[i].key);
    vb_free(use);
    for (size_t i = 0; jsons && i < count; ++i)
        vb_free(jsons[i]);
    vb_free(jsons);
    return r;
}
