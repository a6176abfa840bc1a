/* This file is part of volbake; see vb.h for version/license details */
/* volbake bake --batch MANIFEST | volbake bake DIR -o OUTDIR (issue 6): many assets in one
 * process, a progress line for the batch, a summary naming every failure, the worst exit
 * code.
 *
 * Manifest: one job a line, either bake's own arguments (MESH GRID -o OUT [OPTIONS], with
 * "double" or 'single' quotes and \ escapes) or a JSON object {"mesh", "grid", "output",
 * "depfile", "force", "options": "..." or [...]} (mesh null or absent: --no-mesh).  Blank
 * lines and lines starting with # are skipped.  Relative paths are relative to the
 * manifest's folder, so a manifest can be moved with its assets (stdin: the current one).
 * Folder mode: every X.vdb of DIR with an X.gltf, X.glb or X.obj (that order) next to it
 * becomes DIR/X.* -> OUTDIR/X.EXT; a mesh without a grid is listed as skipped. */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Manifest limits (man page LIMITS; exit 2 naming the line): words a line may have,
 * bytes a line may have (a line is read into memory whole). */
#define MAX_LINE_TOKENS 128
#define MAX_LINE_BYTES 65536

int cli_is_dir(const char* path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

/* ------------------------------------------------------------------ strings kept for the run */

typedef struct pool {
    char** s;
    size_t n, cap;
} pool;

static char* pool_keep(pool* p, char* s)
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

static char* pool_printf(pool* p, const char* a, const char* b, const char* c)
{
    size_t n = strlen(a) + strlen(b) + strlen(c) + 1;
    char* s = malloc(n);
    if (s)
        snprintf(s, n, "%s%s%s", a, b, c);
    return pool_keep(p, s);
}

static void pool_free(pool* p)
{
    for (size_t i = 0; i < p->n; ++i)
        free(p->s[i]);
    free(p->s);
}

/* dir + path for a relative path (dir "" or path absolute: path itself) */
static const char* resolve(pool* p, const char* dir, const char* path)
{
    if (!path || !*dir || path[0] == '/')
        return path;
    return pool_printf(p, dir, "/", path);
}

/* ------------------------------------------------------------------ manifest lines */

/* Splits a text line into words in place: whitespace separates, quotes group, \ escapes.
 * Returns the count, -1 for an unterminated quote, -2 for more than max words. */
static int split_words(char* s, char** word, int max)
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

/* A JSON string at *p (after its opening quote) into a new text; NULL on a syntax error. */
static char* json_string(const char** p)
{
    const char* s = *p;
    size_t cap = strlen(s) + 1, n = 0;
    char* out = malloc(cap);
    if (!out)
        return NULL;
    while (*s && *s != '"') {
        char c = *s++;
        if (c == '\\') {
            switch (*s++) {
            case '"': c = '"'; break;
            case '\\': c = '\\'; break;
            case '/': c = '/'; break;
            case 'n': c = '\n'; break;
            case 't': c = '\t'; break;
            default: free(out); return NULL; /* \u and others: not in paths or options */
            }
        }
        out[n++] = c;
    }
    if (*s != '"') {
        free(out);
        return NULL;
    }
    out[n] = 0;
    *p = s + 1;
    return out;
}

static void skip_ws(const char** p)
{
    while (isspace((unsigned char)**p))
        ++*p;
}

/* {"mesh": ..., "grid": ..., "output": ..., "depfile": ..., "force": true, "options": ...} as
 * bake arguments; returns the word count or -1 with *why set (a key given twice, or a value
 * of the wrong type, is named: never "last wins"). */
static int json_words(const char* s, pool* p, char** word, int max, const char** why, char* why_buf,
                      size_t why_size)
{
    int n = 0, have_mesh = 0;
    char* mesh = NULL;
    unsigned seen = 0;
    static const char* const keys[] = {"mesh", "grid", "output", "depfile", "force", "options"};
    *why = "not a JSON object";
    vb_error derr;
    memset(&derr, 0, sizeof(derr));
    if (vb_json_check_depth(s, strlen(s), "line", &derr) != VB_OK) { /* the same limit as every JSON read */
        snprintf(why_buf, why_size, "JSON nested deeper than %d levels", VB_JSON_MAX_DEPTH);
        *why = why_buf;
        return -1;
    }
    skip_ws(&s);
    if (*s++ != '{')
        return -1;
    skip_ws(&s);
    if (*s == '}')
        s++;
    else
        for (;;) {
            skip_ws(&s);
            *why = "not a JSON object (a key must be a \"string\")";
            if (*s++ != '"')
                return -1;
            char* key = pool_keep(p, json_string(&s));
            skip_ws(&s);
            if (!key || *s++ != ':')
                return -1;
            skip_ws(&s);
            int k = 0;
            while (k < 6 && strcmp(key, keys[k]))
                ++k;
            if (k == 6) {
                *why = "unknown key (mesh, grid, output, depfile, force, options)";
                return -1;
            }
            if (seen & (1u << k)) {
                snprintf(why_buf, why_size, "key \"%s\" is given twice", key);
                *why = why_buf;
                return -1;
            }
            seen |= 1u << k;
            static const char* const expect[] = {"a string or null", "a string", "a string", "a string",
                                                 "true or false", "a string or an array of strings"};
            snprintf(why_buf, why_size, "key \"%s\" must be %s", key, expect[k]);
            *why = why_buf;
            static char none[] = "", out_flag[] = "-o", dep_flag[] = "--depfile";
            char* opt = k == 1 ? none : k == 2 ? out_flag : k == 3 ? dep_flag : NULL;
            if (k == 0) {
                if (!strncmp(s, "null", 4))
                    s += 4;
                else if (*s++ == '"' && (mesh = pool_keep(p, json_string(&s))))
                    have_mesh = 1;
                else
                    return -1;
            } else if (k == 4) {
                if (!strncmp(s, "true", 4)) {
                    if (n >= max)
                        return -1;
                    word[n++] = "--force", s += 4;
                } else if (!strncmp(s, "false", 5)) {
                    s += 5;
                } else {
                    return -1;
                }
            } else if (opt) {
                char* v;
                if (*s++ != '"' || !(v = pool_keep(p, json_string(&s))) || n + 2 > max)
                    return -1;
                if (*opt)
                    word[n++] = opt;
                word[n++] = v;
            } else {
                if (*s == '"') {
                    ++s;
                    char* v = pool_keep(p, json_string(&s));
                    int w = v ? split_words(v, word + n, max - n) : -1;
                    if (w < 0)
                        return -1;
                    n += w;
                } else if (*s++ == '[') {
                    for (skip_ws(&s); *s != ']';) {
                        char* v;
                        if (*s++ != '"' || !(v = pool_keep(p, json_string(&s))) || n >= max)
                            return -1;
                        word[n++] = v;
                        skip_ws(&s);
                        if (*s == ',')
                            ++s, skip_ws(&s);
                    }
                    ++s;
                } else {
                    return -1;
                }
            }
            *why = "not a JSON object (expected , or } after a value)";
            skip_ws(&s);
            if (*s == ',') {
                ++s;
                continue;
            }
            if (*s++ != '}')
                return -1;
            break;
        }
    *why = "text after the JSON object";
    skip_ws(&s);
    if (*s)
        return -1;
    *why = "too many words";
    if (n + 1 > max)
        return -1;
    if (have_mesh) { /* MESH goes first, before GRID */
        memmove(word + 1, word, (size_t)n * sizeof(char*));
        word[0] = mesh;
        ++n;
    } else {
        word[n++] = "--no-mesh";
    }
    return n;
}

/* ------------------------------------------------------------------ the jobs */

typedef struct batch {
    pool strings;
    vb_batch_item* items;
    size_t count, cap;
    size_t skipped_meshes; /* folder mode: meshes without a grid */
} batch;

static vb_batch_item* batch_add(batch* b)
{
    if (b->count == b->cap) {
        size_t cap = b->cap ? 2 * b->cap : 32;
        vb_batch_item* g = realloc(b->items, cap * sizeof(vb_batch_item));
        if (!g)
            return NULL;
        b->items = g, b->cap = cap;
    }
    vb_batch_item* it = &b->items[b->count++];
    memset(it, 0, sizeof(*it));
    return it;
}

/* Finishes a job from its parsed arguments: inputs, output, options text.  where is the
 * manifest line or folder entry, NULL for the command line's single bake (its messages
 * name no line). */
static int finish_job(batch* b, vb_batch_item* it, cli_bake_args* la, const char* dir, const char* where)
{
    vb_bake_job* j = &la->job;
    if (la->no_mesh ? la->npos != 1 : la->npos != 2) {
        if (!where)
            return cli_usage_error(cmd_bake_usage, la->no_mesh ? "expected one input, GRID.vdb, with --no-mesh"
                                                               : "expected two inputs, MESH and GRID.vdb");
        return cli_usage_error(cmd_bake_usage, "%s: expected %s", where,
                               la->no_mesh ? "one input, GRID.vdb, with --no-mesh" : "MESH GRID -o OUT");
    }
    if (!j->output_path && !j->dry_run) {
        if (!where)
            return cli_usage_error(cmd_bake_usage, "no output: give -o OUT (.ktx2, .vdb or .raw)");
        return cli_usage_error(cmd_bake_usage, "%s: no output (-o OUT)", where);
    }
    j->mesh_path = la->no_mesh ? NULL : resolve(&b->strings, dir, la->pos[0]);
    j->grid_path = resolve(&b->strings, dir, la->pos[la->no_mesh ? 0 : 1]);
    j->output_path = resolve(&b->strings, dir, j->output_path);
    j->depfile_path = resolve(&b->strings, dir, j->depfile_path);
    char* opts = malloc(512);
    if (!opts || !pool_keep(&b->strings, opts) || !j->grid_path || (la->pos[0] && !la->no_mesh && !j->mesh_path))
        return cli_fail(VB_E_NOMEM, NULL);
    cli_bake_options_text(j, la->no_mesh, opts, 512);
    j->options_text = opts;
    if (j->zstd_level) {
        char ext[16];
        if (!j->output_path || strcmp(vb_path_ext(j->output_path, ext, sizeof(ext)), "ktx2"))
            return where ? cli_usage_error(cmd_bake_usage, "%s: --zstd applies to .ktx2 outputs only", where)
                         : cli_usage_error(cmd_bake_usage, "--zstd applies to .ktx2 outputs only");
    }
    it->job = *j;
    it->name = j->output_path ? j->output_path : j->grid_path;
    /* NULL (out of memory, or the command line): the name is used */
    it->origin = where ? pool_printf(&b->strings, where, "", "") : NULL;
    return -1;
}

/* One manifest line into buf (at most MAX_LINE_BYTES; the newline dropped): its length,
 * -1 at the end, -2 for a longer line (a line is never read into memory whole). */
static long read_line(FILE* f, char* buf)
{
    long n = 0;
    int c;
    while ((c = getc_unlocked(f)) != EOF && c != '\n') {
        if (n == MAX_LINE_BYTES)
            return -2;
        buf[n++] = (char)c;
    }
    buf[n] = 0;
    return c == EOF && n == 0 ? -1 : n;
}

/* The manifest: "-" is stdin; a path under /dev/ or /proc/ (/dev/stdin, <(...)) is a
 * stream; any other path must be a regular file, checked without blocking (a FIFO nobody
 * writes must not hang the batch; *regular = -1 then).  Relative paths resolve against the
 * manifest's folder for a regular file, against the current folder for a stream: its
 * folder says nothing about the jobs. */
static FILE* open_manifest(const char* path, int* regular)
{
    *regular = 0;
    if (!strcmp(path, "-"))
        return stdin;
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    struct stat st;
    if (fd < 0)
        return NULL;
    int flags = fcntl(fd, F_GETFL);
    /* /dev/stdin, /dev/fd/N (<(...)), /proc/self/fd/N name a stream someone already writes,
     * even when it is a redirected file; any other path must be a regular file */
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

static int read_manifest(batch* b, const cli_bake_args* defaults)
{
    const char* path = defaults->batch;
    int regular;
    FILE* f = open_manifest(path, &regular);
    if (!f) {
        if (regular < 0)
            cli_error("%s: not a regular file (a stream is read as - or /dev/stdin)", path);
        else
            cli_error("%s: cannot open: %s", path, strerror(errno));
        return 4;
    }
    const char* slash = regular ? strrchr(path, '/') : NULL;
    char* dir = slash ? strndup(path, (size_t)(slash - path + (slash == path))) : strdup("");
    if (!dir || !pool_keep(&b->strings, dir)) {
        if (f != stdin)
            fclose(f);
        return cli_fail(VB_E_NOMEM, NULL);
    }
    char* line = malloc(MAX_LINE_BYTES + 1);
    if (!line) {
        if (f != stdin)
            fclose(f);
        return cli_fail(VB_E_NOMEM, NULL);
    }
    long len;
    int rc = -1;
    for (unsigned lineno = 1; rc < 0 && (len = read_line(f, line)) != -1; ++lineno) {
        if (len == -2) {
            cli_error("%s:%u: line longer than %d bytes", path, lineno, MAX_LINE_BYTES);
            rc = 2;
            break;
        }
        if ((size_t)len != strlen(line)) {
            cli_error("%s:%u: line holds a NUL byte", path, lineno);
            rc = 2;
            break;
        }
        char* s = line;
        while (*s && isspace((unsigned char)*s))
            ++s;
        if (!*s || *s == '#')
            continue;
        char where[1100];
        snprintf(where, sizeof(where), "%s:%u", path, lineno);
        char* copy = pool_keep(&b->strings, strdup(s));
        char* word[MAX_LINE_TOKENS + 2]; /* "bake", the words, NULL */
        char why_buf[128];
        const char* why = "unterminated quote";
        word[0] = "bake"; /* getopt's argv[0] */
        int n = !copy           ? -1
                : *copy == '{' ? json_words(copy, &b->strings, word + 1, MAX_LINE_TOKENS, &why, why_buf, sizeof(why_buf))
                               : split_words(copy, word + 1, MAX_LINE_TOKENS);
        if (n == -2) {
            snprintf(why_buf, sizeof(why_buf), "more than %d words", MAX_LINE_TOKENS);
            why = why_buf;
        }
        if (n < 0) {
            cli_error("%s: %s", where, copy ? why : "out of memory");
            rc = copy ? 2 : 5;
            break;
        }
        word[n + 1] = NULL;
        cli_bake_args la = *defaults;
        vb_batch_item* it = batch_add(b);
        if (!it) {
            rc = cli_fail(VB_E_NOMEM, NULL);
            break;
        }
        if ((rc = cli_bake_parse(n + 1, word, &la, 1)) >= 0)
            break;
        rc = finish_job(b, it, &la, dir, where);
    }
    free(line);
    if (ferror(f) && rc < 0) {
        cli_error("%s: read error", path);
        rc = 4;
    }
    if (f != stdin)
        fclose(f);
    return rc;
}

static int cmp_str(const void* a, const void* b) { return strcmp(*(char* const*)a, *(char* const*)b); }

static int has_file(const char* dir, const char* stem, const char* ext, char* buf, size_t size)
{
    snprintf(buf, size, "%s/%s.%s", dir, stem, ext);
    struct stat st;
    return stat(buf, &st) == 0 && S_ISREG(st.st_mode);
}

static int read_folder(batch* b, const cli_bake_args* defaults)
{
    const char* in = defaults->pos[0];
    const char* out = defaults->job.output_path;
    const char* ext = defaults->ext ? defaults->ext : "ktx2";
    if (!out)
        return cli_usage_error(cmd_bake_usage, "a folder needs an output folder: -o OUTDIR");
    if (strcmp(ext, "ktx2") && strcmp(ext, "vdb") && strcmp(ext, "raw"))
        return cli_usage_error(cmd_bake_usage, "--ext takes ktx2, vdb or raw (got '%s')", ext);
    if (defaults->job.depfile_path)
        return cli_usage_error(cmd_bake_usage, "--depfile names one file: use it in a manifest's lines");
    if (mkdir(out, 0777) != 0 && errno != EEXIST) {
        cli_error("%s: cannot create: %s", out, strerror(errno));
        return 4;
    }
    if (!cli_is_dir(out)) {
        cli_error("%s: not a folder", out);
        return 4;
    }
    if (vb_path_same_file(in, out)) /* outputs would be read as inputs next time */
        return cli_usage_error(cmd_bake_usage, "%s: the output folder must not be the input folder", out);
    DIR* d = opendir(in);
    if (!d) {
        cli_error("%s: cannot open: %s", in, strerror(errno));
        return 4;
    }
    char** names = NULL;
    size_t n = 0, cap = 0;
    struct dirent* e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.')
            continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 64;
            char** g = realloc(names, cap * sizeof(char*));
            if (!g)
                break;
            names = g;
        }
        if (n < cap && (names[n] = pool_keep(&b->strings, strdup(e->d_name))))
            ++n;
    }
    closedir(d);
    qsort(names, n, sizeof(char*), cmp_str); /* a fixed order whatever the file system's */
    int rc = -1;
    char path[4096];
    static const char* const mesh_ext[3] = {"gltf", "glb", "obj"};
    for (size_t i = 0; i < n && rc < 0; ++i) {
        char* dot = strrchr(names[i], '.');
        if (!dot)
            continue;
        char* stem = pool_keep(&b->strings, strndup(names[i], (size_t)(dot - names[i])));
        if (!stem)
            return cli_fail(VB_E_NOMEM, NULL);
        if (!strcmp(dot + 1, "vdb")) {
            cli_bake_args la = *defaults;
            la.npos = 0;
            const char* mesh = NULL;
            for (int k = 0; k < 3 && !mesh; ++k)
                if (has_file(in, stem, mesh_ext[k], path, sizeof(path)))
                    mesh = pool_keep(&b->strings, strdup(path));
            la.pos[la.npos++] = mesh ? mesh : pool_printf(&b->strings, in, "/", stem); /* fails in the bake, named */
            la.pos[la.npos++] = pool_printf(&b->strings, in, "/", names[i]);
            char* o = pool_printf(&b->strings, out, "/", stem);
            la.job.output_path = o ? pool_printf(&b->strings, o, ".", ext) : NULL;
            vb_batch_item* it = batch_add(b);
            if (!it || !la.pos[0] || !la.pos[1] || !la.job.output_path)
                return cli_fail(VB_E_NOMEM, NULL);
            rc = finish_job(b, it, &la, "", names[i]);
            it->name = stem;
        } else {
            int is_mesh = 0;
            for (int k = 0; k < 3; ++k)
                is_mesh |= !strcmp(dot + 1, mesh_ext[k]);
            if (is_mesh && !has_file(in, stem, "vdb", path, sizeof(path))) {
                b->skipped_meshes++;
                cli_info(3, "%s/%s: no %s.vdb next to it: skipped\n", in, names[i], stem);
            }
        }
    }
    free(names);
    return rc;
}

/* ------------------------------------------------------------------ run and report */

static void batch_progress(void* user, size_t done, size_t total, size_t failed, const char* last)
{
    (void)user;
    (void)last;
    char stage[64];
    snprintf(stage, sizeof(stage), "%zu/%zu%s", done, total, failed ? " (failures)" : "");
    cli_progress(NULL, stage, total ? (double)done / (double)total : 1.0);
}

static void batch_warn(void* user, const char* name, const char* msg)
{
    (void)user;
    (void)name; /* messages name their file already */
    cli_warn("%s", msg);
}

/* No job may write a file another job writes or reads (MESH, GRID): refused before any job
 * starts, exit 2 naming both lines (vb_batch_check_collisions; man: BATCHES). */
static int check_collisions(const batch* b)
{
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_batch_check_collisions(b->items, b->count, &err);
    if (r == VB_OK)
        return -1;
    cli_error("%s", err.msg);
    return vb_result_exit_code(r);
}

/* The command line's one bake (MESH GRID -o OUT): finished and run as a batch's job is,
 * with bake's own progress stages and its full report. */
int cmd_bake_one(cli_bake_args* a)
{
    a->job.generator = cli_generator(&a->common);
    batch b;
    memset(&b, 0, sizeof(b));
    vb_batch_item* it = batch_add(&b);
    int rc = it ? finish_job(&b, it, a, "", NULL) : cli_fail(VB_E_NOMEM, NULL);
    if (rc < 0) {
        const vb_job_hooks hooks = {cli_warn_hook, cli_progress, NULL};
        cli_progress_init(a->common.progress);
        vb_result r = vb_batch_run_one(it, cli_threads(&a->common), &hooks);
        cli_progress_clear();
        if (r != VB_OK) {
            rc = cli_fail(r, &it->error);
        } else {
            cli_report_bake(&it->report, &it->job, a->common.json);
            rc = it->exit_code;
        }
    }
    free(b.items);
    pool_free(&b.strings);
    return rc;
}

int cmd_bake_batch(cli_bake_args* a)
{
    if (a->batch && a->npos)
        return cli_usage_error(cmd_bake_usage, "--batch takes its jobs from the manifest: no inputs besides it");
    if (a->batch && a->job.output_path)
        return cli_usage_error(cmd_bake_usage, "--batch: each manifest line names its own output (-o)");
    if (a->batch && a->job.depfile_path)
        return cli_usage_error(cmd_bake_usage, "--batch: give --depfile in the manifest's lines");
    a->job.generator = cli_generator(&a->common);
    batch b;
    memset(&b, 0, sizeof(b));
    int rc = a->batch ? read_manifest(&b, a) : read_folder(&b, a);
    if (rc < 0 && b.count == 0) {
        cli_error("%s: no job to run", a->batch ? a->batch : a->pos[0]);
        rc = 3;
    }
    if (rc >= 0) {
        free(b.items);
        pool_free(&b.strings);
        return rc;
    }
    if ((rc = check_collisions(&b)) >= 0) {
        free(b.items);
        pool_free(&b.strings);
        return rc;
    }
    vb_batch_options bo;
    memset(&bo, 0, sizeof(bo));
    bo.threads = cli_threads(&a->common);
    bo.fail_fast = a->fail_fast;
    bo.progress = batch_progress;
    bo.warn = batch_warn;
    cli_progress_init(a->common.progress);
    vb_batch_summary sum;
    vb_batch_run(b.items, b.count, &bo, &sum);
    cli_progress_clear();

    cli_report_batch(b.items, b.count, &sum, b.skipped_meshes, a->job.generator, a->common.json);
    free(b.items);
    pool_free(&b.strings);
    return sum.exit_code;
}
