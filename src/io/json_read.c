/* This file is part of volbake; see vb.h for version/license details */
/* The JSON reader (json_read.h) and the nesting-depth pre-scan every JSON text volbake
 * parses gets (glTF and the GLB JSON chunk, manifest lines, .raw sidecars), run before any
 * recursive parser sees the text: tinygltf's JSON -> Value conversion recurses once per
 * level, so 20,000 nested arrays in a 41 KB file overflow the stack (issue 10).  The scan
 * is linear, iterative and needs no memory; it checks depth only (the real parser reports
 * every other syntax error). */
#include "json_read.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

vb_result vb_json_check_depth(const char* text, size_t len, const char* name, vb_error* err)
{
    unsigned depth = 0;
    int in_string = 0;
    for (size_t i = 0; i < len; ++i) {
        const char c = text[i];
        if (in_string) {
            if (c == '\\')
                ++i; /* the escaped character cannot end the string */
            else if (c == '"')
                in_string = 0;
        } else if (c == '"') {
            in_string = 1;
        } else if (c == '[' || c == '{') {
            if (++depth > VB_JSON_MAX_DEPTH)
                return vb_error_set(err, VB_E_INPUT,
                                    "%s: JSON nested deeper than %d levels (at byte %zu): refused before parsing", name,
                                    VB_JSON_MAX_DEPTH, i);
        } else if ((c == ']' || c == '}') && depth > 0) {
            --depth;
        }
    }
    return VB_OK;
}

void vb__json_init(vb_json_reader* r, const void* text, size_t len)
{
    r->p = (const char*)text;
    r->end = r->p + len;
}

static void skip_ws(vb_json_reader* r)
{
    while (r->p < r->end && (*r->p == ' ' || *r->p == '\t' || *r->p == '\n' || *r->p == '\r'))
        ++r->p;
}

int vb__json_peek(vb_json_reader* r)
{
    skip_ws(r);
    return r->p < r->end ? (unsigned char)*r->p : -1;
}

int vb__json_eat(vb_json_reader* r, char c)
{
    skip_ws(r);
    if (r->p < r->end && *r->p == c) {
        ++r->p;
        return 1;
    }
    return 0;
}

static int hex4(vb_json_reader* r, unsigned* u)
{
    *u = 0;
    for (int i = 0; i < 4; ++i, ++r->p) {
        if (r->p >= r->end)
            return 0;
        const char c = *r->p;
        const int d = c >= '0' && c <= '9'   ? c - '0'
                      : c >= 'a' && c <= 'f' ? c - 'a' + 10
                      : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                             : -1;
        if (d < 0)
            return 0;
        *u = *u << 4 | (unsigned)d;
    }
    return 1;
}

/* The code point of a \u escape (after the u), a surrogate pair joined. */
static int unicode_escape(vb_json_reader* r, unsigned* cp)
{
    if (!hex4(r, cp) || *cp == 0 || (*cp >= 0xdc00 && *cp <= 0xdfff))
        return 0;
    if (*cp >= 0xd800 && *cp <= 0xdbff) {
        unsigned lo;
        if (r->end - r->p < 2 || r->p[0] != '\\' || r->p[1] != 'u')
            return 0;
        r->p += 2;
        if (!hex4(r, &lo) || lo < 0xdc00 || lo > 0xdfff)
            return 0;
        *cp = 0x10000 + ((*cp - 0xd800) << 10) + (lo - 0xdc00);
    }
    return 1;
}

int vb__json_string(vb_json_reader* r, char* buf, size_t cap, size_t* len)
{
    if (!vb__json_eat(r, '"'))
        return 0;
    size_t n = 0;
    while (r->p < r->end && *r->p != '"') {
        char c = *r->p++;
        char u[4];
        size_t un = 0;
        if (c == '\\') {
            if (r->p >= r->end)
                return 0;
            switch (*r->p++) {
            case '"': c = '"'; break;
            case '\\': c = '\\'; break;
            case '/': c = '/'; break;
            case 'b': c = '\b'; break;
            case 'f': c = '\f'; break;
            case 'n': c = '\n'; break;
            case 'r': c = '\r'; break;
            case 't': c = '\t'; break;
            case 'u': {
                unsigned cp;
                if (!unicode_escape(r, &cp))
                    return 0;
                if (cp < 0x80) {
                    u[un++] = (char)cp;
                } else if (cp < 0x800) {
                    u[un++] = (char)(0xc0 | cp >> 6);
                    u[un++] = (char)(0x80 | (cp & 0x3f));
                } else if (cp < 0x10000) {
                    u[un++] = (char)(0xe0 | cp >> 12);
                    u[un++] = (char)(0x80 | (cp >> 6 & 0x3f));
                    u[un++] = (char)(0x80 | (cp & 0x3f));
                } else {
                    u[un++] = (char)(0xf0 | cp >> 18);
                    u[un++] = (char)(0x80 | (cp >> 12 & 0x3f));
                    u[un++] = (char)(0x80 | (cp >> 6 & 0x3f));
                    u[un++] = (char)(0x80 | (cp & 0x3f));
                }
                break;
            }
            default: return 0;
            }
        }
        if (!un)
            u[un++] = c;
        for (size_t i = 0; i < un; ++i, ++n)
            if (n + 1 < cap)
                buf[n] = u[i];
    }
    if (r->p >= r->end)
        return 0;
    ++r->p; /* the closing quote */
    if (cap)
        buf[n < cap ? n : cap - 1] = 0;
    if (len)
        *len = n;
    return 1;
}

char* vb__json_string_new(vb_json_reader* r)
{
    vb_json_reader probe = *r;
    size_t n;
    if (!vb__json_string(&probe, NULL, 0, &n))
        return NULL;
    char* s = (char*)malloc(n + 1);
    if (s && !vb__json_string(r, s, n + 1, NULL)) {
        free(s);
        s = NULL;
    }
    return s;
}

int vb__json_number(vb_json_reader* r, double* v)
{
    skip_ws(r);
    char b[64];
    size_t n = 0;
    while (r->p < r->end && n + 1 < sizeof(b) && *r->p && strchr("+-0123456789.eE", *r->p))
        b[n++] = *r->p++;
    b[n] = 0;
    char* end;
    errno = 0;
    *v = strtod(b, &end);
    return n > 0 && *end == 0 && errno != ERANGE && isfinite(*v);
}

int vb__json_numbers(vb_json_reader* r, double* v, int count)
{
    if (!vb__json_eat(r, '['))
        return 0;
    for (int i = 0; i < count; ++i)
        if ((i && !vb__json_eat(r, ',')) || !vb__json_number(r, &v[i]))
            return 0;
    return vb__json_eat(r, ']');
}

int vb__json_literal(vb_json_reader* r, const char* word)
{
    skip_ws(r);
    const size_t n = strlen(word);
    if ((size_t)(r->end - r->p) < n || memcmp(r->p, word, n))
        return 0;
    if ((size_t)(r->end - r->p) > n) {
        const char c = r->p[n];
        if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')
            return 0;
    }
    r->p += n;
    return 1;
}

static int skip_value(vb_json_reader* r, int depth)
{
    const int c = vb__json_peek(r);
    if (c < 0)
        return 0;
    if (c == '"')
        return vb__json_string(r, NULL, 0, NULL);
    if (c == '{' || c == '[') {
        if (depth >= VB_JSON_MAX_DEPTH) /* this one would be level depth + 1: vb_json_check_depth's limit */
            return 0;
        const char close = c == '{' ? '}' : ']';
        ++r->p;
        if (vb__json_eat(r, close))
            return 1;
        do {
            if (c == '{' && (!vb__json_string(r, NULL, 0, NULL) || !vb__json_eat(r, ':')))
                return 0;
            if (!skip_value(r, depth + 1))
                return 0;
        } while (vb__json_eat(r, ','));
        return vb__json_eat(r, close);
    }
    if (vb__json_literal(r, "true") || vb__json_literal(r, "false") || vb__json_literal(r, "null"))
        return 1;
    /* a number is skipped by its characters: one out of double's range is still a value */
    const char* start = r->p;
    while (r->p < r->end && *r->p && strchr("+-0123456789.eE", *r->p))
        ++r->p;
    return r->p > start;
}

int vb__json_skip(vb_json_reader* r) { return skip_value(r, 0); }
