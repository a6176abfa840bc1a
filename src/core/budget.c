/* This file is part of volbake; see vb.h for version/license details */
/* The memory budget (SPEC §6 exit 5): volbake counts its own big allocations (texel
 * bricks and their normals, dense textures, mesh arrays) and checks each big request,
 * before it allocates, against one process-wide ceiling: --max-memory, or by default half
 * of physical memory (set by the CLI, since the core does no system calls of that kind).
 * A budget, not an address-space limit: libraries' thread stacks and mappings do not
 * count, and a failure names what needed how much. */
#include "vb_internal.h"

#include <stdatomic.h>
#include <stdio.h>

static _Atomic uint64_t g_used;
static uint64_t g_limit; /* 0 = none */
static const char* g_source = "";

void vb_budget_set_limit(uint64_t bytes, const char* source)
{
    g_limit = bytes;
    g_source = source ? source : "";
}

uint64_t vb_budget_limit(void) { return g_limit; }
const char* vb_budget_source(void) { return g_source; }
uint64_t vb_budget_used(void) { return atomic_load(&g_used); }

void vb_budget_add(uint64_t bytes) { atomic_fetch_add(&g_used, bytes); }

void vb_budget_sub(uint64_t bytes)
{
    uint64_t cur = atomic_load(&g_used);
    while (!atomic_compare_exchange_weak(&g_used, &cur, cur > bytes ? cur - bytes : 0)) {
    }
}

void vb_format_bytes(uint64_t bytes, char* buf, size_t size)
{
    const double b = (double)bytes;
    if (b >= 1024.0 * 1024.0 * 1024.0 * 1024.0)
        snprintf(buf, size, "%.1f TiB", b / (1024.0 * 1024.0 * 1024.0 * 1024.0));
    else if (b >= 1024.0 * 1024.0 * 1024.0)
        snprintf(buf, size, "%.1f GiB", b / (1024.0 * 1024.0 * 1024.0));
    else if (b >= 1024.0 * 1024.0)
        snprintf(buf, size, "%.1f MiB", b / (1024.0 * 1024.0));
    else
        snprintf(buf, size, "%.1f KiB", b / 1024.0);
}

vb_result vb_budget_check(uint64_t bytes, const char* subject, const char* what, vb_error* err)
{
    uint64_t used = vb_budget_used();
    if (!g_limit || (bytes <= g_limit && used <= g_limit - bytes))
        return VB_OK;
    char need[32], lim[32], held[32];
    vb_format_bytes(bytes, need, sizeof(need));
    vb_format_bytes(g_limit, lim, sizeof(lim));
    vb_format_bytes(used, held, sizeof(held));
    if (used >= 1024 * 1024)
        return vb_error_set(err, VB_E_LIMIT, "%s: needs %s of %s (with %s already held), over the %s limit (%s)",
                            subject, need, what, held, lim, g_source);
    return vb_error_set(err, VB_E_LIMIT, "%s: needs %s of %s, over the %s limit (%s)", subject, need, what, lim,
                        g_source);
}
