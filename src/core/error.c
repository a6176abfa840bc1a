/* This file is part of volbake; see vb.h for version/license details */
/* Errors, allocation and hashing: the small plumbing every layer uses. */
#include "vb_internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

vb_result vb_error_set(vb_error* err, vb_result code, const char* fmt, ...)
{
    if (err && err->code == VB_OK) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof(err->msg), fmt, ap);
        va_end(ap);
        err->code = code;
    }
    return code;
}

const char* vb_result_str(vb_result r)
{
    static const char* const names[VB_RESULT_COUNT] = {
        "success",        "usage error",       "I/O error",     "invalid input",
        "internal error", "unsupported input", "out of memory", "resource limit exceeded",
    };
    return (unsigned)r < VB_RESULT_COUNT ? names[r] : "unknown error";
}

int vb_result_exit_code(vb_result r)
{
    switch (r) {
    case VB_OK: return 0;
    case VB_E_USAGE: return 2;
    case VB_E_INPUT:
    case VB_E_UNSUPPORTED:
    case VB_E_INTERNAL: return 3;
    case VB_E_IO: return 4;
    case VB_E_NOMEM:
    case VB_E_LIMIT: return 5;
    default: return 3;
    }
}

static vb_allocator g_allocator;

void vb_set_allocator(const vb_allocator* a)
{
    if (a)
        g_allocator = *a;
    else
        memset(&g_allocator, 0, sizeof(g_allocator));
}

void* vb_malloc(size_t size)
{
    if (size == 0)
        size = 1;
    return g_allocator.alloc ? g_allocator.alloc(size, g_allocator.user) : malloc(size);
}

void* vb_calloc(size_t count, size_t size)
{
    if (size && count > SIZE_MAX / size)
        return NULL;
    if (!g_allocator.alloc) /* libc's calloc: fresh pages are zero already (no second pass) */
        return calloc(count && size ? count : 1, count && size ? size : 1);
    void* p = vb_malloc(count * size);
    if (p)
        memset(p, 0, count * size);
    return p;
}

void* vb_realloc(void* ptr, size_t old_size, size_t new_size)
{
    if (!g_allocator.alloc)
        return realloc(ptr, new_size ? new_size : 1);
    void* p = vb_malloc(new_size);
    if (p && ptr)
        memcpy(p, ptr, old_size < new_size ? old_size : new_size);
    if (p)
        vb_free(ptr);
    return p;
}

void vb_free(void* ptr)
{
    if (!ptr)
        return;
    if (g_allocator.free)
        g_allocator.free(ptr, g_allocator.user);
    else
        free(ptr);
}

#define FNV64_PRIME 1099511628211ull

uint64_t vb__hash64_start(uint64_t seed) { return 1469598103934665603ull ^ seed; }

uint64_t vb__hash64_update(uint64_t h, const void* data, size_t size)
{
    const uint8_t* p = (const uint8_t*)data;
    for (size_t i = 0; i < size; ++i) {
        h ^= p[i];
        h *= FNV64_PRIME;
    }
    return h;
}

uint64_t vb__hash64_finish(uint64_t h)
{
    h ^= h >> 30;
    h *= 0xbf58476d1ce4e5b9ull;
    h ^= h >> 27;
    h *= 0x94d049bb133111ebull;
    h ^= h >> 31;
    return h;
}

uint64_t vb_hash64(const void* data, size_t size, uint64_t seed)
{
    /* FNV-1a 64 with a final avalanche (splitmix64) so that short inputs spread. */
    return vb__hash64_finish(vb__hash64_update(vb__hash64_start(seed), data, size));
}

void vb__hash64_pair_start(uint64_t seed0, uint64_t seed1, uint64_t h[2])
{
    h[0] = vb__hash64_start(seed0);
    h[1] = vb__hash64_start(seed1);
}

void vb__hash64_pair_update(uint64_t h[2], const void* data, size_t size)
{
    /* one FNV-1a step is a multiply that waits for the last: two independent chains in one
     * loop run side by side, in about the time of one (the .vdb UUID, issue 13) */
    const uint8_t* p = (const uint8_t*)data;
    uint64_t h0 = h[0], h1 = h[1];
    for (size_t i = 0; i < size; ++i) {
        h0 = (h0 ^ p[i]) * FNV64_PRIME;
        h1 = (h1 ^ p[i]) * FNV64_PRIME;
    }
    h[0] = h0;
    h[1] = h1;
}

void vb__hash64_pair_finish(uint64_t h[2])
{
    h[0] = vb__hash64_finish(h[0]);
    h[1] = vb__hash64_finish(h[1]);
}
