/* This file is part of volbake; see vb.h for version/license details */
/* A growable text buffer and the few JSON writers the reports need.  Output is
 * deterministic: numbers print with %.17g (or %.9g for floats given as double). */
#include "../vb.h"
#include "io_internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <string.h>

/* Room for n more bytes and a NUL (doubling); 0, with the text dropped and the builder
 * failed, when memory runs out. */
static int sb_reserve(vb_sb* sb, size_t n)
{
    size_t cap = sb->cap ? sb->cap : 256;
    while (cap < sb->len + n + 1 && cap <= SIZE_MAX / 2)
        cap *= 2;
    char* d = cap < sb->len + n + 1 ? NULL : (char*)vb_realloc(sb->data, sb->cap, cap);
    if (!d) {
        sb->failed = 1;
        vb_free(sb->data);
        sb->data = NULL;
        return 0;
    }
    sb->data = d;
    sb->cap = cap;
    return 1;
}

void vb_sb_printf(vb_sb* sb, const char* fmt, ...)
{
    if (sb->failed)
        return;
    for (;;) {
        size_t room = sb->cap - sb->len;
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(sb->data ? sb->data + sb->len : NULL, sb->data ? room : 0, fmt, ap);
        va_end(ap);
        if (n < 0) {
            sb->failed = 1;
            return;
        }
        if (sb->data && (size_t)n < room) {
            sb->len += (size_t)n;
            return;
        }
        if (!sb_reserve(sb, (size_t)n))
            return;
    }
}

void vb_sb_bytes(vb_sb* sb, const void* bytes, size_t n)
{
    if (sb->failed || n == 0)
        return;
    if (sb->len + n + 1 > sb->cap && !sb_reserve(sb, n))
        return;
    memcpy(sb->data + sb->len, bytes, n);
    sb->len += n;
    sb->data[sb->len] = 0;
}

void vb_sb_json_string(vb_sb* sb, const char* s)
{
    vb_sb_bytes(sb, "\"", 1);
    for (const unsigned char* p = (const unsigned char*)s; *p; ++p) {
        if (*p == '"' || *p == '\\')
            vb_sb_printf(sb, "\\%c", *p);
        else if (*p < 0x20)
            vb_sb_printf(sb, "\\u%04x", *p);
        else
            vb_sb_bytes(sb, p, 1);
    }
    vb_sb_bytes(sb, "\"", 1);
}

void vb_sb_free(vb_sb* sb)
{
    vb_free(sb->data);
    memset(sb, 0, sizeof(*sb));
}

static void item(vb_sb* sb, const char* key)
{
    if (sb->need_comma & (1u << sb->depth))
        vb_sb_printf(sb, ",");
    sb->need_comma |= 1u << sb->depth;
    if (key)
        vb_sb_printf(sb, "\"%s\":", key);
}

void vb_json_begin(vb_sb* sb, const char* key, char open)
{
    if (sb->depth > 0 || key)
        item(sb, key);
    vb_sb_printf(sb, "%c", open);
    sb->depth++;
    sb->need_comma &= ~(1u << sb->depth);
}

void vb_json_end(vb_sb* sb, char close)
{
    sb->depth--;
    vb_sb_printf(sb, "%c", close);
}

void vb_json_str(vb_sb* sb, const char* key, const char* value)
{
    item(sb, key);
    if (!value) {
        vb_sb_printf(sb, "null");
        return;
    }
    vb_sb_json_string(sb, value);
}

void vb_json_u64(vb_sb* sb, const char* key, uint64_t value)
{
    item(sb, key);
    vb_sb_printf(sb, "%llu", (unsigned long long)value);
}

void vb_json_i64(vb_sb* sb, const char* key, int64_t value)
{
    item(sb, key);
    vb_sb_printf(sb, "%lld", (long long)value);
}

void vb_json_num(vb_sb* sb, const char* key, double value)
{
    item(sb, key);
    if (isfinite(value))
        vb_sb_printf(sb, "%.17g", value);
    else
        vb_sb_printf(sb, "null");
}

void vb_json_bool(vb_sb* sb, const char* key, int value)
{
    item(sb, key);
    vb_sb_printf(sb, value ? "true" : "false");
}

void vb_json_raw(vb_sb* sb, const char* key, const char* json)
{
    item(sb, key);
    vb_sb_printf(sb, "%s", json ? json : "null");
}
