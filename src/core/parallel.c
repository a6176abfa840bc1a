/* This file is part of volbake; see vb.h for version/license details */
/* A minimal parallel-for over pthreads.  Results never depend on the thread count
 * because every item writes only its own output; threads just pick items. */
#define _GNU_SOURCE
#include "vb_internal.h"

#include <pthread.h>
#include <stdatomic.h>
#include <unistd.h>

int vb_cpu_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : (n > 256 ? 256 : (int)n);
}

typedef struct job {
    size_t count, chunk;
    atomic_size_t next;
    void (*fn)(void*, size_t, int);
    void* ctx;
} job;

typedef struct worker {
    job* j;
    int thread;
} worker;

static void run_items(job* j, int thread)
{
    for (;;) {
        size_t begin = atomic_fetch_add(&j->next, j->chunk);
        if (begin >= j->count)
            return;
        size_t end = begin + j->chunk < j->count ? begin + j->chunk : j->count;
        for (size_t i = begin; i < end; ++i)
            j->fn(j->ctx, i, thread);
    }
}

static void* worker_main(void* p)
{
    worker* w = (worker*)p;
    run_items(w->j, w->thread);
    return NULL;
}

void vb_parallel_for(size_t count, int threads, void (*fn)(void* ctx, size_t i, int thread), void* ctx)
{
    if (threads <= 0)
        threads = vb_cpu_count();
    if ((size_t)threads > count)
        threads = count ? (int)count : 1;
    job j;
    j.count = count;
    j.chunk = count / ((size_t)threads * 16) + 1;
    atomic_init(&j.next, 0);
    j.fn = fn;
    j.ctx = ctx;
    if (threads == 1) {
        run_items(&j, 0);
        return;
    }
    pthread_t tid[256];
    worker w[256];
    int started = 0;
    for (int t = 1; t < threads; ++t) {
        w[t].j = &j;
        w[t].thread = t;
        if (pthread_create(&tid[t], NULL, worker_main, &w[t]) != 0)
            break; /* fewer threads: the items still all run, on the threads we have */
        started = t;
    }
    run_items(&j, 0);
    for (int t = 1; t <= started; ++t)
        pthread_join(tid[t], NULL);
}
