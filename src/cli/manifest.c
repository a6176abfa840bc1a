/* This file is part of volbake; see vb.h for version/license details */
/* Batch manifests: the line reader, the word splitter and the JSON lines (manifest.h).
 * Relative paths in a job are resolved by the caller against m->dir: the manifest's
 * folder for a regular file, so a manifest can be moved with its assets; the current
 * folder for a stream (stdin, a pipe), whose folder says nothing about the jobs. */
#define _POSIX_C_SOURCE 200809L
#include "manifest.h"

#include "../io/json_read.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ------------------------------------------------------------------ strings kept for the run */

char* cli_strings_keep(cli_strings* p, char* s)
{
    if (!s)
        return NULL;
    if (p->n == p->cap) {
        size_t cap = p->cap ? 2 * p->cap : 64;
        char** g = realloc(p->s, cap * sizeof(char*));
        if (!g) {
            free(s);
            return NULL;
        }
        p->s = g, p->cap = cap;
    }
    return p->s[p->n++] = s;
}

char* cli_strings_cat(cli_strings* p, const char* a, const char* b, const char* c)
{
    size_t n = strlen(a) + strlen(b) + strlen(c) + 1;
    char* s = malloc(n);
    if (s)
        snprintf(s, n, "%s%s%s", a, b, c);
    return cli_strings_keep(p, s);
}

void cli_strings_free(cli_strings* p)
{
    for (size_t i = 0; i < p->n; ++i)
        free(p->s[i]);
    free(p->s);
    memset(p, 0, sizeof(*p));
}

/* ------------------------------------------------------------------ one line */

int cli_manifest_split_words(char* s, char** word, int max)
{
    int n = 0;
    char* out = s;
    while (*s) {
        while (*s && isspace((unsigned char)*s))
            ++s;
        if (!*s)
            break;
        if (n == max)
            return -2;
        word[n++] = out;
        char quote = 0;
        while (*s && (quote || !isspace((unsigned char)*s))) {
            if (!quote && (*s == '"' || *s == '\'')) {
                quote = *s++;
            } else if (quote && *s == quote) {
                quote = 0, ++s;
            } else if (*s == '\\' && s[1] && quote != '\'') {
                *out++ = s[1], s += 2;
            } else {
                *out++ = *s++;
            }
        }
        if (quote)
            return -1;
        if (*s)
            ++s;
        *out++ = 0;
    }
    return n;
}

/* A JSON string value, kept in p; NULL on a syntax error (or out of memory). */
static char* kept_string(vb_json_reader* r, cli_strings* p)
{
    return vb__json_peek(r) == '"' ? cli_strings_keep(p, vb__json_string_new(r)) : NULL;
}

#define WHY(...) (snprintf(why, why_size, __VA_ARGS__), -1)

int cli_manifest_json_words(const char* s, cli_strings* p, char** word, int max, char* why, size_t why_size)
{
    static const char* const keys[] = {"mesh", "grid", "output", "depfile", "force", "options"};
    static const char* const expect[] = {"a string or null", "a string",      "a string",
                                         "a string",         "true or false", "a string or an array of strings"};
    static char none[] = "", out_flag[] = "-o", dep_flag[] = "--depfile", force_flag[] = "--force",
                no_mesh[] = "--no-mesh";
    const size_t len = strlen(s);
    vb_error derr;
    memset(&derr, 0, sizeof(derr));
    if (vb_json_check_depth(s, len, "line", &derr) != VB_OK) /* the same limit as every JSON read */
        return WHY("JSON nested deeper than %d levels", VB_JSON_MAX_DEPTH);
    vb_json_reader r;
    vb__json_init(&r, s, len);
    int n = 0;
    char* mesh = NULL;
    unsigned seen = 0;
    if (!vb__json_eat(&r, '{'))
        return WHY("not a JSON object");
    if (!vb__json_eat(&r, '}'))
        for (;;) {
            char* key = kept_string(&r, p);
            if (!key || !vb__json_eat(&r, ':'))
                return WHY("not a JSON object (a key must be a \"string\")");
            int k = 0;
            while (k < 6 && strcmp(key, keys[k]))
                ++k;
            if (k == 6)
                return WHY("unknown key (mesh, grid, output, depfile, force, options)");
            if (seen & (1u << k))
                return WHY("key \"%s\" is given twice", key);
            seen |= 1u << k;
            snprintf(why, why_size, "key \"%s\" must be %s", key, expect[k]); /* any failure below */
            char* opt = k == 1 ? none : k == 2 ? out_flag : k == 3 ? dep_flag : NULL;
            if (k == 0) {
                if (!vb__json_literal(&r, "null") && !(mesh = kept_string(&r, p)))
                    return -1;
            } else if (k == 4) {
                if (vb__json_literal(&r, "true")) {
                    if (n >= max)
                        return -1;
                    word[n++] = force_flag;
                } else if (!vb__json_literal(&r, "false")) {
                    return -1;
                }
            } else if (opt) {
                char* v = kept_string(&r, p);
                if (!v || n + 2 > max)
                    return -1;
                if (*opt)
                    word[n++] = opt;
                word[n++] = v;
            } else if (vb__json_peek(&r) == '"') { /* options: one text split like a text line */
                char* v = kept_string(&r, p);
                int w = v ? cli_manifest_split_words(v, word + n, max - n) : -1;
                if (w < 0)
                    return -1;
                n += w;
            } else if (vb__json_eat(&r, '[')) { /* options: one word a string */
                if (!vb__json_eat(&r, ']')) {
                    do {
                        char* v = kept_string(&r, p);
                        if (!v || n >= max)
                            return -1;
                        word[n++] = v;
                    } while (vb__json_eat(&r, ','));
                    if (!vb__json_eat(&r, ']'))
                        return -1;
                }
            } else {
                return -1;
            }
            if (vb__json_eat(&r, ','))
                continue;
            if (!vb__json_eat(&r, '}'))
                return WHY("not a JSON object (expected , or } after a value)");
            break;
        }
    if (vb__json_peek(&r) >= 0)
        return WHY("text after the JSON object");
    if (n + 1 > max)
        return WHY("too many words");
    if (mesh) { /* MESH goes first, before GRID */
        memmove(word + 1, word, (size_t)n * sizeof(char*));
        word[0] = mesh;
        ++n;
    } else {
        word[n++] = no_mesh;
    }
    return n;
}

/* ------------------------------------------------------------------ the file */

static int fail(cli_manifest* m, int exit_code, const char* fmt, ...) __attribute__((format(printf, 3, 4)));
static int fail(cli_manifest* m, int exit_code, const char* fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m->error, sizeof(m->error), fmt, ap);
    va_end(ap);
    m->exit_code = exit_code;
    return CLI_MANIFEST_FAIL;
}

/* /dev/stdin, /dev/fd/N (<(...)), /proc/self/fd/N name a stream someone already writes,
 * even when it is a redirected file; any other path must be a regular file (*regular = -1
 * otherwise), opened without blocking. */
static FILE* open_path(const char* path, int* regular)
{
    *regular = 0;
    if (!strcmp(path, "-"))
        return stdin;
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    struct stat st;
    if (fd < 0)
        return NULL;
    int flags = fcntl(fd, F_GETFL);
    const int stream = !strncmp(path, "/dev/", 5) || !strncmp(path, "/proc/", 6);
    if (fstat(fd, &st) != 0 || S_ISDIR(st.st_mode) || (!stream && !S_ISREG(st.st_mode)) || flags < 0 ||
        fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) {
        close(fd);
        *regular = -1;
        return NULL;
    }
    *regular = S_ISREG(st.st_mode) && !stream;
    FILE* f = fdopen(fd, "r");
    if (!f)
        close(fd);
    return f;
}

int cli_manifest_open(cli_manifest* m, const char* path, cli_strings* p)
{
    memset(m, 0, sizeof(*m));
    m->path = path;
    m->f = open_path(path, &m->regular);
    if (!m->f) {
        if (m->regular < 0)
            return fail(m, 4, "%s: not a regular file (a stream is read as - or /dev/stdin)", path);
        return fail(m, 4, "%s: cannot open: %s", path, strerror(errno));
    }
    const char* slash = m->regular ? strrchr(path, '/') : NULL;
    m->dir = cli_strings_keep(p, slash ? strndup(path, (size_t)(slash - path + (slash == path))) : strdup(""));
    m->line = malloc(CLI_MANIFEST_MAX_LINE + 1);
    if (!m->dir || !m->line) {
        cli_manifest_close(m);
        return fail(m, vb_result_exit_code(VB_E_NOMEM), "%s", vb_result_str(VB_E_NOMEM));
    }
    return CLI_MANIFEST_JOB;
}

void cli_manifest_close(cli_manifest* m)
{
    if (m->f && m->f != stdin)
        fclose(m->f);
    m->f = NULL;
    free(m->line);
    m->line = NULL;
}

/* One line into buf (at most CLI_MANIFEST_MAX_LINE bytes; the newline dropped): its length,
 * -1 at the end, -2 for a longer line (a line is never read into memory whole). */
static long read_line(FILE* f, char* buf)
{
    long n = 0;
    int c;
    while ((c = getc_unlocked(f)) != EOF && c != '\n') {
        if (n == CLI_MANIFEST_MAX_LINE)
            return -2;
        buf[n++] = (char)c;
    }
    buf[n] = 0;
    return c == EOF && n == 0 ? -1 : n;
}

int cli_manifest_next(cli_manifest* m, cli_strings* p)
{
    long len;
    while ((len = read_line(m->f, m->line)) != -1) {
        const unsigned lineno = ++m->lineno;
        if (len == -2)
            return fail(m, 2, "%s:%u: line longer than %d bytes", m->path, lineno, CLI_MANIFEST_MAX_LINE);
        if ((size_t)len != strlen(m->line))
            return fail(m, 2, "%s:%u: line holds a NUL byte", m->path, lineno);
        const char* s = m->line;
        while (*s && isspace((unsigned char)*s))
            ++s;
        if (!*s || *s == '#')
            continue;
        snprintf(m->where, sizeof(m->where), "%s:%u", m->path, lineno);
        char* copy = cli_strings_keep(p, strdup(s));
        if (!copy)
            return fail(m, vb_result_exit_code(VB_E_NOMEM), "%s: out of memory", m->where);
        static char argv0[] = "bake"; /* getopt's argv[0] */
        char why[128] = "unterminated quote";
        m->argv[0] = argv0;
        int n = *copy == '{' ? cli_manifest_json_words(copy, p, m->argv + 1, CLI_MANIFEST_MAX_WORDS, why, sizeof(why))
                             : cli_manifest_split_words(copy, m->argv + 1, CLI_MANIFEST_MAX_WORDS);
        if (n == -2)
            snprintf(why, sizeof(why), "more than %d words", CLI_MANIFEST_MAX_WORDS);
        if (n < 0)
            return fail(m, 2, "%s: %s", m->where, why);
        m->argv[n + 1] = NULL;
        m->argc = n + 1;
        return CLI_MANIFEST_JOB;
    }
    if (ferror(m->f))
        return fail(m, 4, "%s: read error", m->path);
    return CLI_MANIFEST_END;
}
