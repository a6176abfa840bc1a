/* This file is part of volbake; see vb.h for version/license details */
/* The clock and the hooks shared by the pipeline jobs (job.h). */
#define _POSIX_C_SOURCE 200809L
#include "job.h"

#include <stdarg.h>
#include <stdio.h>
#include <sys/stat.h>
#include <time.h>

double vb__now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void vb__job_warn(const vb_job_hooks* hooks, uint32_t* warnings, const char* fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof(msg), fmt, ap);
    va_end(ap);
    ++*warnings;
    if (hooks->warn)
        hooks->warn(hooks->user, msg);
}

void vb__job_progress(const vb_job_hooks* hooks, const char* stage, double fraction)
{
    if (hooks->progress)
        hooks->progress(hooks->user, stage, fraction);
}

uint64_t vb__file_size(const char* path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (uint64_t)st.st_size : 0;
}
