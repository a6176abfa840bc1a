/* This file is part of volbake; see vb.h for version/license details */
/* The clock and the hooks shared by the pipeline jobs (job.h). */
#define _POSIX_C_SOURCE 200809L
#include "job.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>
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

static void output_guard_check(void* user, const char* path)
{
    vb_output_guard* g = user;
    if (!g->hit[0] && (!strcmp(path, g->output) || vb_path_same_file(path, g->output)))
        snprintf(g->hit, sizeof(g->hit), "%s", path);
}

static void output_guard_file(void* user, const char* path, const uint8_t* data, size_t size)
{
    (void)data;
    (void)size;
    output_guard_check(user, path);
}

void vb__output_guard_attach(vb_output_guard* g, const char* output, vb_mesh_read_options* mopt)
{
    g->output = output;
    g->hit[0] = 0;
    if (!output)
        return;
    mopt->on_file = output_guard_file;
    mopt->on_reference = output_guard_check;
    mopt->on_file_user = g;
}

vb_result vb__output_guard_result(const vb_output_guard* g, const char* what, vb_error* err)
{
    if (!g->output || !g->hit[0])
        return VB_OK;
    return vb_error_set(err, VB_E_USAGE, "%s: the %s would overwrite an input (%s)", g->output, what, g->hit);
}
