/* This file is part of volbake; see vb.h for version/license details */
/* Many bakes in one process (issue 6): process start-up and library initialisation are
 * paid once.  The thread budget is shared: min(threads, jobs) jobs run at once, each
 * kernel gets threads / that many.  Every job writes only its own item, and a bake's
 * bytes do not depend on its thread count, so outputs are the same for any -j. */
#define _POSIX_C_SOURCE 200809L
#include "../vb.h"
#include "job.h"

#include <pthread.h>
#include <stdatomic.h>
#include <string.h>

typedef struct batch_ctx {
    vb_batch_item* items;
    size_t count;
    const vb_batch_options* opt;
    int kernel_threads;
    atomic_int stop;        /* fail_fast: a job failed, start no more */
    pthread_mutex_t lock;   /* the hooks and the counters */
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

static void run_item(void* p, size_t i, int thread)
{
    (void)thread;
    batch_ctx* c = p;
    vb_batch_item* it = &c->items[i];
    if (atomic_load(&c->stop)) {
        it->status = VB_BATCH_NOT_RUN;
        return;
    }
    vb_bake_job job = it->job;
    job.bake.threads = c->kernel_threads;
    item_hooks h = {c, it};
    job.hooks.warn = item_warn;
    job.hooks.progress = NULL; /* one progress line for the whole batch */
    job.hooks.user = &h;
    memset(&it->error, 0, sizeof(it->error));
    vb_result r = vb_bake_run(&job, &it->report, &it->error);
    it->exit_code = vb_result_exit_code(r);
    if (r != VB_OK)
        it->status = VB_BATCH_FAILED;
    else if (it->report.up_to_date)
        it->status = VB_BATCH_UP_TO_DATE;
    else
        it->status = job.dry_run ? VB_BATCH_DRY_RUN : VB_BATCH_BAKED;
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
