/* This file is part of volbake; see vb.h for version/license details */
/* The bake job: read -> active set -> tangents -> pack -> write (SPEC §4, §5).
 * `volbake bake`, batches and `bench` all run this one function. */
#define _POSIX_C_SOURCE 200809L
#include "../vb.h"
#include "../core/settings.h"
#include "job.h"
#include "../core/border.h"
#include "../core/seam_fit.h"
#include "../io/io_flipbook.h"
#include "../core/vb_internal.h" /* vb__hash64_* */

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <limits.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#define DEFAULT_MAX_TEXELS ((uint64_t)1 << 28)

typedef enum out_kind { OUT_NONE, OUT_KTX2, OUT_VDB, OUT_RAW, OUT_FLIPBOOK } out_kind;

static out_kind output_kind(const char* path)
{
    char ext[16];
    vb_path_ext(path, ext, sizeof(ext));
    if (!strcmp(ext, "ktx2"))
        return OUT_KTX2;
    if (!strcmp(ext, "vdb"))
        return OUT_VDB;
    if (!strcmp(ext, "raw"))
        return OUT_RAW;
    if (vb_flipbook_kind_of(path) != VB_FLIPBOOK_NONE) /* .png, .exr, OpenImageIO's (issue 12) */
        return OUT_FLIPBOOK;
    return OUT_NONE;
}

unsigned vb_bake_container(const char* output_path)
{
    static const unsigned in[] = {VB_IN_NONE, VB_IN_KTX2, VB_IN_VDB, VB_IN_RAW, VB_IN_FLIPBOOK};
    return in[output_path ? output_kind(output_path) : OUT_NONE];
}

/* What the bake will allocate past the grid, against the memory budget before any of it
 * (SPEC §6 exit 5): the texels' normals (12 bytes an active texel, with a mesh) and
 * tangents (16 bytes an active texel: vb_brick_tangent; the active set is not known yet,
 * and is a part of the present texels: counted a present texel), and the dense output
 * (unless .vdb) with its zstd buffer; named after the grid. */
static vb_result texel_budget(const vb_bake_job* job, const vb_bake_report* rep, vb_error* err)
{
    double bytes = (job->mesh_path ? 28.0 : 16.0) * (double)rep->grid.present;
    const vb_format_info* fi = vb_format_get(job->format);
    /* .ktx2 and .raw stream their dense bytes slab by slab (write_output): only a
     * flipbook's image is whole in memory */
    if (fi && job->output_path && output_kind(job->output_path) == OUT_FLIPBOOK) {
        double texels = (double)rep->dims[0] * rep->dims[1] * rep->dims[2];
        uint64_t max_texels = job->max_texels ? job->max_texels : DEFAULT_MAX_TEXELS;
        if (texels <= (double)max_texels) /* else --max-texels stops it, and says so */
            bytes += 2.0 * texels * fi->bytes;
    }
    return vb_budget_check(bytes >= 1.8e19 ? UINT64_MAX : (uint64_t)bytes, job->grid_path, "texel memory", err);
}

/* An output must never replace an input (SPEC §5).  Every file the job writes (OUT, a
 * .raw's .json, the depfile) is compared with every file it reads (the grid, the mesh
 * and each file the mesh references: glTF buffers, an OBJ's .mtl) by identity (device +
 * inode: symlinks and hard links meet) and by path text; a path that does not exist yet
 * cannot be an input.  The writes are compared with each other too (the depfile must not
 * be OUT or its .json).  Called before the read with MESH and GRID, and after the read
 * with every file read, before anything is written. */
typedef struct job_writes {
    const char* path[3];
    const char* what[3]; /* "output", "output's .json", "depfile" */
    int count;
    char json[PATH_MAX + 8]; /* OUT.json: a longer path cannot be opened anyway */
} job_writes;

static void job_writes_list(const vb_bake_job* job, out_kind kind, job_writes* w)
{
    memset(w, 0, sizeof(*w));
    if (job->output_path) {
        w->path[w->count] = job->output_path, w->what[w->count++] = "output";
        if (kind == OUT_RAW) {
            vb_raw_json_path(job->output_path, w->json, sizeof(w->json));
            w->path[w->count] = w->json, w->what[w->count++] = "output's .json";
        } else if (kind == OUT_FLIPBOOK) { /* the sidecar OUT.json */
            vb_flipbook_sidecar_path(job->output_path, w->json, sizeof(w->json));
            w->path[w->count] = w->json, w->what[w->count++] = "output's .json";
        }
    }
    if (job->depfile_path)
        w->path[w->count] = job->depfile_path, w->what[w->count++] = "depfile";
}

static int same_path(const char* a, const char* b)
{
    if (!strcmp(a, b) || vb_path_same_file(a, b))
        return 1;
    char* ca = vb_path_canonical(a);
    char* cb = vb_path_canonical(b);
    int same = ca && cb && !strcmp(ca, cb);
    vb_free(ca);
    vb_free(cb);
    return same;
}

static vb_result check_not_input(const vb_bake_job* job, out_kind kind, const char* const* reads, size_t nreads,
                                 vb_error* err)
{
    job_writes w;
    job_writes_list(job, kind, &w);
    for (int i = 0; i < w.count; ++i) {
        uint64_t dev, ino, d2, i2;
        int exists = vb_path_identity(w.path[i], &dev, &ino);
        for (size_t k = 0; k < nreads; ++k)
            if (reads[k] && (!strcmp(reads[k], w.path[i]) ||
                             (exists && vb_path_identity(reads[k], &d2, &i2) && d2 == dev && i2 == ino)))
                return vb_error_set(err, VB_E_USAGE, "%s: the %s would overwrite an input (%s)", w.path[i], w.what[i],
                                    reads[k]);
        for (int k = 0; k < i; ++k)
            if (same_path(w.path[i], w.path[k]))
                return vb_error_set(err, VB_E_USAGE, "%s: the %s would overwrite the %s (%s)", w.path[i], w.what[i],
                                    w.what[k], w.path[k]);
    }
    return VB_OK;
}

/* ------------------------------------------------------------------ inputs, up to date, depfile
 * The inputs hash covers every byte the bake reads (the mesh, the files it references, the
 * grid) and everything else the output's bytes depend on (generator, container, options),
 * so that an output holding the same hash is what the bake would write again. */

typedef struct input_files {
    uint64_t hash;
    char** paths;    /* the mesh and its files in reading order (the grid is added last) */
    uint64_t* sizes; /* their byte counts */
    size_t count, cap;
    char** refs; /* files the mesh names but the bake never reads (a glTF's images) */
    size_t ref_count, ref_cap;
    int failed; /* out of memory while recording */
} input_files;

/* Appends a copy of PATH to a list of *COUNT paths (room for *CAP); 0 on out of memory. */
static int paths_push(char*** paths, size_t* count, size_t* cap, const char* path)
{
    if (*count == *cap) {
        size_t grown_cap = *cap ? 2 * *cap : 8;
        char** grown = vb_realloc(*paths, *cap * sizeof(char*), grown_cap * sizeof(char*));
        if (!grown)
            return 0;
        *paths = grown;
        *cap = grown_cap;
    }
    size_t len = strlen(path) + 1;
    char* copy = vb_malloc(len);
    if (!copy)
        return 0;
    memcpy(copy, path, len);
    (*paths)[(*count)++] = copy;
    return 1;
}

/* Records a file whose bytes are in the hash. */
static void input_record(input_files* in, const char* path, uint64_t n)
{
    if (in->failed) /* after a failed growth paths and sizes may differ in room: add nothing */
        return;
    const size_t had = in->cap;
    if (!paths_push(&in->paths, &in->count, &in->cap, path)) {
        in->failed = 1;
        return;
    }
    uint64_t* sizes =
        in->cap == had ? in->sizes : vb_realloc(in->sizes, had * sizeof(uint64_t), in->cap * sizeof(uint64_t));
    if (!sizes) {
        vb_free(in->paths[--in->count]);
        in->failed = 1;
        return;
    }
    in->sizes = sizes;
    in->sizes[in->count - 1] = n;
}

static void input_add(input_files* in, const char* path, const uint8_t* data, size_t size)
{
    uint64_t n = size;
    in->hash = vb_hash64(&n, sizeof(n), in->hash); /* lengths keep file boundaries apart */
    in->hash = vb_hash64(data, size, in->hash);
    input_record(in, path, n);
}

/* input_add of a file read in 64 KiB pieces (the up-to-date check: nothing is held in
 * memory, a grid is never read whole just to be hashed).  The file is a regular one
 * (vb_file_open_regular: a FIFO is refused, never waited on) of at most MAX bytes, and of
 * exactly WANT unless WANT is UINT64_MAX, checked before any read; 0 if not, or if it
 * cannot be read whole (the full read then reports what is wrong). */
static int input_add_file(input_files* in, const char* path, uint64_t want, uint64_t max, uint8_t* buf, size_t buf_size)
{
    FILE* f = NULL;
    if (vb_file_open_regular(path, &f, NULL) != VB_OK)
        return 0;
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || st.st_size < 0 || (uint64_t)st.st_size > max ||
        (want != UINT64_MAX && (uint64_t)st.st_size != want)) {
        fclose(f);
        return 0;
    }
    const uint64_t n = (uint64_t)st.st_size;
    uint64_t got = 0, h = vb__hash64_start(vb_hash64(&n, sizeof(n), in->hash));
    for (size_t k; got <= n && (k = fread(buf, 1, buf_size, f)) > 0; got += k)
        h = vb__hash64_update(h, buf, k);
    const int ok = !ferror(f) && got == n;
    fclose(f);
    if (ok) {
        in->hash = vb__hash64_finish(h);
        input_record(in, path, n);
    }
    return ok;
}

static void on_mesh_file(void* user, const char* path, const uint8_t* data, size_t size)
{
    input_add(user, path, data, size);
}

static void on_mesh_reference(void* user, const char* path)
{
    input_files* in = user;
    if (!paths_push(&in->refs, &in->ref_count, &in->ref_cap, path))
        in->failed = 1;
}

static void inputs_free(input_files* in)
{
    for (size_t i = 0; i < in->count; ++i)
        vb_free(in->paths[i]);
    vb_free(in->paths);
    vb_free(in->sizes);
    for (size_t i = 0; i < in->ref_count; ++i)
        vb_free(in->refs[i]);
    vb_free(in->refs);
    memset(in, 0, sizeof(*in));
}

/* Everything but the input bytes that the output's bytes depend on: the settings' hash
 * fields come from the settings table (a setting that does not apply to the container: 0). */
static uint64_t option_hash(const vb_bake_job* job, out_kind kind)
{
    char key[768], fields[512];
    vb_bake_hash_fields(job, vb_bake_container(job->output_path), fields, sizeof(fields));
    snprintf(key, sizeof(key), "volbake-inputs/1|%s|%s|kind=%d%s",
             job->generator ? job->generator : "volbake " VB_VERSION_STRING, job->options_text ? job->options_text : "",
             (int)kind, fields);
    return vb_hash64(key, strlen(key), 0x696e70757473ull); /* "inputs" */
}

static int parse_hex64(const char* s, uint64_t* out)
{
    char* end = NULL;
    if (strlen(s) != 16)
        return 0;
    unsigned long long v = strtoull(s, &end, 16);
    if (!end || *end)
        return 0;
    *out = (uint64_t)v;
    return 1;
}

/* The inputs hash an existing output records; 0 when there is none or it cannot be read
 * (then the output is simply baked again), or when it has no VB_W_CODE_KEY: baked before
 * that key, its |w| may hold another code than this bake writes (README "Near chart
 * borders").  With `list`, also the files its mesh read (VB_MESH_FILES_KEY, vb_malloc'ed;
 * NULL when absent). */
static int recorded_inputs(const char* path, out_kind kind, uint64_t* hash, char** list)
{
    char value[64], coded[32];
    int found = 0, listed = 0, has_code = 0;
    char* lv = list ? (char*)vb_malloc(VB_MESH_FILES_MAX_VALUE) : NULL;
    if (list)
        *list = NULL;
    if (kind == OUT_KTX2) {
        if (vb_ktx2_read_key(path, "volbake.inputs", value, sizeof(value), &found, NULL) != VB_OK)
            found = 0;
        if (found && vb_ktx2_read_key(path, VB_W_CODE_KEY, coded, sizeof(coded), &has_code, NULL) != VB_OK)
            has_code = 0;
        if (found && lv &&
            vb_ktx2_read_key(path, VB_MESH_FILES_KEY, lv, VB_MESH_FILES_MAX_VALUE, &listed, NULL) != VB_OK)
            listed = 0;
    } else if (kind == OUT_VDB) {
        /* never an OpenVDB parse: a corrupt output would fail every later bake until
         * --force.  A file not stamped by volbake (another writer, any corruption) is
         * simply out of date (io_vdb_stamp.c). */
        const char* keys[3] = {"volbake.inputs", VB_W_CODE_KEY, VB_MESH_FILES_KEY};
        char* bufs[3] = {value, coded, lv};
        const size_t sizes[3] = {sizeof(value), sizeof(coded), VB_MESH_FILES_MAX_VALUE};
        int got[3] = {0, 0, 0};
        if (vb_vdb_stamped_keys(path, lv ? 3 : 2, keys, bufs, sizes, got, NULL) == VB_OK)
            found = got[0], has_code = got[1], listed = got[2];
    } else if (kind == OUT_RAW) {
        char* kv = NULL;
        if (vb_raw_read_report(path, &kv, NULL) == VB_OK) {
            found = vb_kv_lookup(kv, "volbake.inputs", value, sizeof(value));
            has_code = vb_kv_lookup(kv, VB_W_CODE_KEY, coded, sizeof(coded));
            listed = lv && vb_kv_lookup(kv, VB_MESH_FILES_KEY, lv, VB_MESH_FILES_MAX_VALUE);
        }
        vb_free(kv);
    }
    found = found && has_code && parse_hex64(value, hash);
    if (found && listed && lv)
        *list = lv;
    else
        vb_free(lv);
    return found;
}

/* ------------------------------------------------------------------ the mesh's files, stored
 * An up-to-date bake must not parse its mesh (issue 13: loading volbake-mesh.so and tinygltf
 * and parsing a 1 MB glTF cost 5x a process start) only to learn which files it references.
 * So the bake stores the files its glTF read after the mesh itself (VB_MESH_FILES_KEY):
 *     "PRIMITIVES SELECTED COUNT" and then " SIZE PATH" for each file, in reading order,
 * PATH relative to the mesh's folder with every byte outside '!'..'~', and '%', as %XX.
 * The check hashes the mesh's bytes, the listed files and the grid exactly as a bake does
 * (input_add).  The mesh's bytes decide which files it references (a glTF reads only its
 * buffers, and a missing one is an error), so when the whole hash equals the stored one the
 * list is the one the bake read and none of the inputs changed: the output is up to date,
 * with the depfile and report (primitive counts) of a full read.  A mismatch, an output
 * without the key (older outputs, OBJ meshes: a missing .mtl is skipped silently, so one
 * created later changes the inputs but not the .obj) or a list that breaks a rule below
 * falls back to the full read, whose outcome (bake again, or its error) decides.
 *
 * The list comes from an existing output, which could be hostile (a crafted .ktx2 naming
 * /etc/shadow).  It is only used to hash files and compare with a hash from the same file,
 * and it makes the check read nothing a crafted glTF next to the mesh could not make the
 * reader read (SPEC §3.2): each PATH is relative without a ".." component (the reader's
 * path rule) and stays in the mesh's folder after symlinks (vb_path_confined, unless
 * --follow-symlinks, as the reader); files are opened with vb_file_open_regular, so a FIFO,
 * socket or device is refused, never waited on; each must have exactly its stored size
 * (checked before reading), and at most MESH_FILES_MAX files and MESH_FILES_MAX_BYTES in
 * all are hashed (the reader's limit for one file), which bounds the time a crafted list can
 * cost to that of reading as much.  What it reveals is one bit (up to date or not) about
 * files the bake may read anyway. */
#define MESH_FILES_MAX 1024
#define MESH_FILES_MAX_BYTES ((uint64_t)4 << 30)

/* The folder the mesh reader resolves files in (io_gltf.cpp dir_of) and the prefix it
 * joins them with (real_path), both vb_malloc'ed. */
typedef struct mesh_dir {
    char* dir;
    char* prefix;
    size_t prefix_len;
} mesh_dir;

static int mesh_dir_of(const char* mesh_path, mesh_dir* d)
{
    const char* slash = strrchr(mesh_path, '/');
    size_t n = !slash ? 1 : slash == mesh_path ? 1 : (size_t)(slash - mesh_path);
    d->dir = (char*)vb_malloc(n + 1);
    d->prefix = (char*)vb_malloc(n + 2);
    if (!d->dir || !d->prefix) {
        vb_free(d->dir);
        vb_free(d->prefix);
        return 0;
    }
    memcpy(d->dir, slash ? mesh_path : ".", n);
    d->dir[n] = 0;
    d->prefix_len = (size_t)snprintf(d->prefix, n + 2, "%s%s", d->dir, d->dir[n - 1] == '/' ? "" : "/");
    return 1;
}

static void mesh_dir_free(mesh_dir* d)
{
    vb_free(d->dir);
    vb_free(d->prefix);
}

/* The value to store for the first NMESH files of IN (the mesh and its files), or NULL:
 * nothing is stored for an OBJ, a path the reader did not join to the mesh's folder, or a
 * list the check would refuse anyway (too many files, bytes or characters). */
static char* mesh_files_value(const vb_bake_job* job, const input_files* in, size_t nmesh, const vb_bake_report* rep)
{
    char ext[16];
    vb_path_ext(job->mesh_path, ext, sizeof(ext));
    if ((strcmp(ext, "gltf") && strcmp(ext, "glb")) || nmesh == 0 || nmesh - 1 > MESH_FILES_MAX || in->failed ||
        strcmp(in->paths[0], job->mesh_path))
        return NULL;
    mesh_dir d;
    if (!mesh_dir_of(job->mesh_path, &d))
        return NULL;
    vb_sb sb;
    memset(&sb, 0, sizeof(sb));
    vb_sb_printf(&sb, "%u %u %zu", rep->primitives, rep->primitives_selected, nmesh - 1);
    uint64_t total = 0;
    int ok = 1;
    for (size_t i = 1; ok && i < nmesh; ++i) {
        const char* rel = !strncmp(in->paths[i], d.prefix, d.prefix_len) ? in->paths[i] + d.prefix_len : "";
        total += in->sizes[i];
        ok = *rel && total <= MESH_FILES_MAX_BYTES;
        vb_sb_printf(&sb, " %llu ", (unsigned long long)in->sizes[i]);
        for (const unsigned char* c = (const unsigned char*)rel; ok && *c; ++c)
            if (*c > 0x20 && *c < 0x7f && *c != '%')
                vb_sb_bytes(&sb, c, 1);
            else
                vb_sb_printf(&sb, "%%%02X", *c);
    }
    mesh_dir_free(&d);
    if (!ok || sb.failed || !sb.data || sb.len >= VB_MESH_FILES_MAX_VALUE) {
        vb_sb_free(&sb);
        return NULL;
    }
    return sb.data;
}

/* The one space before the list's next word: 1 and *p past it. */
static int list_space(const char** p)
{
    if (**p != ' ' || (*p)[1] == ' ' || !(*p)[1])
        return 0;
    ++*p;
    return 1;
}

/* A decimal word of the list, at most MAX, as written (no sign, no leading zero): 1 and *p
 * past it. */
static int list_number(const char** p, uint64_t max, uint64_t* out)
{
    const char* s = *p;
    uint64_t v = 0;
    size_t n = 0;
    for (; s[n] >= '0' && s[n] <= '9'; ++n) {
        const uint64_t digit = (uint64_t)(s[n] - '0');
        if (digit > max || v > (max - digit) / 10)
            return 0;
        v = 10 * v + digit;
    }
    if (!n || (n > 1 && s[0] == '0') || (s[n] && s[n] != ' '))
        return 0;
    *p = s + n;
    *out = v;
    return 1;
}

static int hex_digit(char c)
{
    return c >= '0' && c <= '9'   ? c - '0'
           : c >= 'A' && c <= 'F' ? c - 'A' + 10
           : c >= 'a' && c <= 'f' ? c - 'a' + 10
                                  : -1;
}

/* A PATH word decoded into a vb_malloc'ed text; NULL unless it is one the reader could
 * have read: not empty, no NUL, not absolute, no ".." component (io_gltf.cpp path_refusal). */
static char* list_path(const char** p)
{
    const char* s = *p;
    size_t n = strcspn(s, " ");
    char* out = (char*)vb_malloc(n + 1);
    size_t len = 0;
    for (size_t i = 0; out && i < n; ++i) {
        int c = (unsigned char)s[i];
        if (c == '%') {
            int hi = i + 2 < n ? hex_digit(s[i + 1]) : -1, lo = hi >= 0 ? hex_digit(s[i + 2]) : -1;
            c = hi >= 0 && lo >= 0 ? 16 * hi + lo : 0;
            i += 2;
        }
        if (c == 0) {
            vb_free(out);
            return NULL;
        }
        out[len++] = (char)c;
    }
    if (!out || !len || out[0] == '/' || out[0] == '\\') {
        vb_free(out);
        return NULL;
    }
    out[len] = 0;
    for (const char* c = out; *c;) {
        size_t k = strcspn(c, "/\\");
        if (k == 2 && c[0] == '.' && c[1] == '.') {
            vb_free(out);
            return NULL;
        }
        c += k + (c[k] != 0);
    }
    *p = s + n;
    return out;
}

/* 1 when this bake's inputs, hashed as a bake does, give RECORDED: with a mesh, the files
 * the stored LIST names (NULL: not up to date), without one only the grid.  Then IN holds
 * them as a full read would (the mesh, its files, the grid) and REP the primitive counts.
 * 0 otherwise (IN is then to be freed): the full read decides. */
static int listed_inputs_match(const vb_bake_job* job, out_kind kind, const char* list, uint64_t recorded,
                               input_files* in, vb_bake_report* rep)
{
    const uint64_t any = UINT64_MAX, max_file = (uint64_t)4 << 30; /* vb_file_read_all's limit */
    uint64_t primitives = 0, selected = 0, count = 0, total = 0;
    const char* p = list ? list : "";
    if (job->mesh_path &&
        (!list || !list_number(&p, UINT32_MAX, &primitives) || !list_space(&p) ||
         !list_number(&p, primitives, &selected) || !list_space(&p) || !list_number(&p, MESH_FILES_MAX, &count)))
        return 0;
    const size_t buf_size = (size_t)64 << 10;
    uint8_t* buf = (uint8_t*)vb_malloc(buf_size);
    mesh_dir d = {NULL, NULL, 0};
    in->hash = option_hash(job, kind);
    int ok = buf != NULL;
    if (ok && job->mesh_path)
        ok = mesh_dir_of(job->mesh_path, &d) && input_add_file(in, job->mesh_path, any, max_file, buf, buf_size);
    for (uint64_t i = 0; ok && i < count; ++i) {
        uint64_t want;
        char* rel = NULL;
        char* path = NULL;
        ok = list_space(&p) && list_number(&p, MESH_FILES_MAX_BYTES, &want) &&
             (total += want) <= MESH_FILES_MAX_BYTES && list_space(&p) && (rel = list_path(&p)) != NULL &&
             (path = (char*)vb_malloc(d.prefix_len + strlen(rel) + 1)) != NULL;
        if (ok) {
            snprintf(path, d.prefix_len + strlen(rel) + 1, "%s%s", d.prefix, rel);
            /* stays in the folder after symlinks (SPEC §3.2); a regular file of its size */
            ok = vb_path_confined(path, d.dir, NULL) == VB_OK && input_add_file(in, path, want, want, buf, buf_size);
        }
        vb_free(rel);
        vb_free(path);
    }
    if (job->mesh_path)
        mesh_dir_free(&d);
    ok = ok && !*p && input_add_file(in, job->grid_path, any, max_file, buf, buf_size) && !in->failed &&
         in->hash == recorded;
    vb_free(buf);
    if (ok) {
        rep->primitives = (uint32_t)primitives;
        rep->primitives_selected = (uint32_t)selected;
    }
    return ok;
}

static int file_exists(const char* path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* The bytes a depfile path may hold: those GNU make and ninja both read back as the same
 * one file name (tested with make 4.3 and ninja 1.11, tests/cli/hostile/depfile_*.sh).
 * Letters, digits, bytes >= 0x80 (UTF-8) and "+,-./_@!(){}~" are written as they are;
 * space, '#' and ':' escaped with '\\', '$' doubled.  Anything else could start a recipe
 * (';', a newline), assign a variable ('='), end the word for ninja ("|&<>*?'\"`^"), glob
 * in make ("*?[]") or mean a pattern ('%'), so the bake refuses it (issue 10). */
static int depfile_char_ok(unsigned char c)
{
    return c >= 0x80 || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           (c && strchr("+,-./_@!(){}~ #:$", c));
}

/* VB_E_INPUT naming the path and the first byte a depfile cannot hold; make also expands
 * a '~' that starts a path and reads "x(y)" as an archive member, so those are refused. */
static vb_result depfile_check_path(const vb_bake_job* job, const char* p, vb_error* err)
{
    const size_t len = strlen(p);
    for (const char* c = p; *c; ++c)
        if (!depfile_char_ok((unsigned char)*c) || (c == p && *c == '~') || (*c == ')' && c == p + len - 1)) {
            char shown[300];
            size_t n = 0;
            for (const char* d = p; *d && n + 1 < sizeof(shown); ++d) /* one printable line */
                shown[n++] = (unsigned char)*d < 0x20 || *d == 0x7f ? '?' : *d;
            shown[n] = 0;
            unsigned char b = (unsigned char)*c;
            char what[16];
            snprintf(what, sizeof(what), b > 0x20 && b < 0x7f ? "'%c'" : "byte 0x%02x", b);
            return vb_error_set(err, VB_E_INPUT,
                                "%s: --depfile %s cannot name this file: it holds %s, which make or ninja would "
                                "misread",
                                shown, job->depfile_path, what);
        }
    return VB_OK;
}

/* Before any work: every path the depfile will name can be written safely. */
static vb_result depfile_check(const vb_bake_job* job, const input_files* in, vb_error* err)
{
    vb_result r = depfile_check_path(job, job->output_path, err);
    for (size_t i = 0; r == VB_OK && i < in->count; ++i)
        r = depfile_check_path(job, in->paths[i], err);
    return r;
}

/* A path in Makefile syntax (as `cc -MD` writes it): space, # and : escaped, $ doubled
 * (depfile_check refused every other special byte). */
static void depfile_path(vb_sb* sb, const char* p)
{
    for (; *p; ++p) {
        if (*p == ' ' || *p == '#' || *p == ':')
            vb_sb_printf(sb, "\\%c", *p);
        else if (*p == '$')
            vb_sb_printf(sb, "$$");
        else
            vb_sb_printf(sb, "%c", *p);
    }
}

static vb_result write_depfile(const vb_bake_job* job, const input_files* in, vb_error* err)
{
    vb_sb sb;
    memset(&sb, 0, sizeof(sb));
    depfile_path(&sb, job->output_path);
    vb_sb_printf(&sb, ":");
    for (size_t i = 0; i < in->count; ++i) {
        vb_sb_printf(&sb, " \\\n ");
        depfile_path(&sb, in->paths[i]);
    }
    vb_sb_printf(&sb, "\n");
    if (sb.failed || !sb.data) {
        vb_sb_free(&sb);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", job->depfile_path);
    }
    vb_result r = vb_file_write_atomic(job->depfile_path, sb.data, sb.len, err);
    vb_sb_free(&sb);
    return r;
}

/* core's texture messages ("texture: 20 x 20 x 12 = 4800 texels exceeds the limit ...")
 * name no file: the output's name instead (SPEC §6: the line names the file) */
static vb_result texture_error_names_output(vb_result r, const char* path, vb_error* err)
{
    static const char core[] = "texture: ";
    if (err && !strncmp(err->msg, core, sizeof(core) - 1)) {
        char msg[sizeof(err->msg)];
        snprintf(msg, sizeof(msg), "%s: %s", path, err->msg + sizeof(core) - 1);
        memcpy(err->msg, msg, sizeof(msg));
    }
    return r;
}

/* MESH_FILES: the value of VB_MESH_FILES_KEY, or NULL to store none; W_CODE: VB_W_CODE_KEY's */
static vb_result write_output(const vb_bake_job* job, out_kind kind, const vb_flipbook_plan_t* plan,
                              const vb_volume* vol, const float* tangents, const char* mesh_files, const char* w_code,
                              vb_bake_report* rep, vb_error* err)
{
    char index_min[64], w2t[16 * 26 + 1], writer[128], inputs[20], values[VB_SET_COUNT][32];
    const char* generator = job->generator ? job->generator : "volbake " VB_VERSION_STRING;
    snprintf(writer, sizeof(writer), "%s", generator);
    snprintf(inputs, sizeof(inputs), "%016llx", (unsigned long long)rep->inputs_hash);
    if (kind == OUT_VDB) {
        vb_kv meta[5 + VB_SET_COUNT] = {{"volbake.generator", writer},
                                        {"volbake.inputs", inputs},
                                        {"volbake.options", job->options_text ? job->options_text : ""},
                                        {VB_W_CODE_KEY, w_code}};
        size_t nmeta = 4 + vb_bake_metadata(job, VB_IN_VDB, meta + 4, values); /* volbake.tangent, ... */
        if (mesh_files)
            meta[nmeta].key = VB_MESH_FILES_KEY, meta[nmeta++].value = mesh_files;
        /* the tangents and the bricks die with the write (peak memory) */
        vb_vdb_tangent_options vopt = {job->bitangent, 1, job->bake.threads};
        vb_result r = vb_vdb_write_tangents(job->output_path, vol, tangents, &vopt, meta, nmeta, err);
        if (r == VB_OK)
            rep->output_bytes = vb__file_size(job->output_path);
        return r;
    }
    uint64_t max_texels = job->max_texels ? job->max_texels : DEFAULT_MAX_TEXELS;
    /* .ktx2 and .raw are packed slab by slab into the file, never whole in memory (issue
     * 13); a flipbook's image is made whole */
    vb_texture* tex = NULL;
    vb_texture head;
    vb_texture_slabs* slabs = NULL;
    vb_result r;
    if (kind == OUT_FLIPBOOK) {
        r = vb_texture_pack(vol, tangents, plan->packing, rep->grid.index_min, rep->grid.index_max, max_texels,
                            job->bake.threads, &tex, err);
    } else {
        r = vb_texture_plan(vol, job->format, rep->grid.index_min, rep->grid.index_max, max_texels, &head, err);
        if (r == VB_OK)
            r = vb_texture_slabs_create(vol, tangents, &head, job->bake.threads, &slabs, err);
        tex = &head;
    }
    if (r != VB_OK)
        return texture_error_names_output(r, job->output_path, err);
    snprintf(index_min, sizeof(index_min), "%d %d %d", tex->index_min[0], tex->index_min[1], tex->index_min[2]);
    size_t n = 0;
    for (int i = 0; i < 16; ++i)
        n += (size_t)snprintf(w2t + n, sizeof(w2t) - n, i ? " %.17g" : "%.17g", tex->world_to_texture[i]);
    if (kind == OUT_KTX2) {
        vb_kv kv[7 + VB_SET_COUNT] = {{"KTXwriter", writer},
                                      {"volbake.indexMin", index_min},
                                      {"volbake.inputs", inputs},
                                      {"volbake.worldToTexture", w2t},
                                      {"volbake.options", job->options_text ? job->options_text : ""},
                                      {VB_W_CODE_KEY, w_code}};
        size_t nkv = 6 + vb_bake_metadata(job, VB_IN_KTX2, kv + 6, values); /* volbake.tangent, ... */
        if (mesh_files) /* the writer sorts the keys (KTX 2.0 key/value data) */
            kv[nkv].key = VB_MESH_FILES_KEY, kv[nkv++].value = mesh_files;
        r = vb_ktx2_write_slabs(job->output_path, tex, slabs, kv, nkv, job->zstd_level, err);
        if (r == VB_OK)
            rep->output_bytes = vb__file_size(job->output_path);
    } else if (kind == OUT_FLIPBOOK) { /* the image, then its sidecar with the same keys */
        vb_kv kv[7 + VB_SET_COUNT] = {{"volbake.generator", writer},
                                      {"volbake.indexMin", index_min},
                                      {"volbake.inputs", inputs},
                                      {"volbake.worldToTexture", w2t},
                                      {"volbake.options", job->options_text ? job->options_text : ""},
                                      {VB_W_CODE_KEY, w_code}};
        size_t nkv = 6 + vb_bake_metadata(job, VB_IN_FLIPBOOK, kv + 6, values);
        if (mesh_files)
            kv[nkv].key = VB_MESH_FILES_KEY, kv[nkv++].value = mesh_files;
        r = vb_flipbook_write(job->output_path, plan, tex, kv, nkv, err);
        if (r == VB_OK)
            rep->output_bytes = vb__file_size(job->output_path);
    } else {
        rep->output_bytes = tex->data_bytes;
        /* no timings inside an output: its bytes must not depend on the run */
        char* json = vb__bake_output_json(rep, job, mesh_files, w_code);
        r = vb_raw_write_slabs(job->output_path, tex, slabs, json, err);
        vb_free(json);
    }
    vb_texture_slabs_free(slabs);
    if (tex != &head)
        vb_texture_free(tex);
    return r;
}

/* --border-tangents: mesh (given), or auto with a mesh and --seam-order lsq (the seed's and the
 * stencil-only orders keep the differences alone) */
static int use_border_tangents(const vb_bake_job* job)
{
    int lsq = job->bake.seam_order == 0 || job->bake.seam_order == VB_SEAM_LSQ;
    return job->mesh_path && (job->bake.border_tangents == VB_BORDER_TANGENTS_MESH ||
                              (job->bake.border_tangents == VB_BORDER_TANGENTS_AUTO && lsq));
}

vb_result vb_bake_run(const vb_bake_job* job, vb_bake_report* rep, vb_error* err)
{
    memset(rep, 0, sizeof(*rep));
    rep->format = job->format;
    double t_start = vb__now_seconds(), t = t_start;
    out_kind kind = OUT_NONE;
    if (job->output_path) {
        snprintf(rep->output_path, sizeof(rep->output_path), "%s", job->output_path);
        kind = output_kind(job->output_path);
        if (kind == OUT_NONE)
            return vb_error_set(err, VB_E_USAGE,
                                "%s: unknown output extension (use .ktx2, .vdb, .raw, or a flipbook: %s)",
                                job->output_path, vb_flipbook_extensions());
    } else if (!job->dry_run) {
        return vb_error_set(err, VB_E_USAGE, "no output given (-o OUT)");
    }
    if (job->depfile_path && !job->output_path)
        return vb_error_set(err, VB_E_USAGE, "--depfile needs an output");
    vb_flipbook_plan_t plan;
    memset(&plan, 0, sizeof(plan));
    if (kind == OUT_FLIPBOOK) { /* a -f the image cannot store: before any read (the grid comes later) */
        static const uint32_t one[3] = {1, 1, 1};
        vb_result r = vb_flipbook_plan(job->output_path, one, job->format, 0, &plan, err);
        if (r == VB_OK && !job->dry_run)
            r = vb_flipbook_check_replace(job->output_path, err);
        if (r != VB_OK)
            return r;
    } else if (job->tiles && job->output_path) {
        return vb_error_set(err, VB_E_USAGE, "%s: --tiles is for flipbook outputs (.png, .exr)", job->output_path);
    }
    {
        const char* named[2] = {job->mesh_path, job->grid_path};
        vb_result r = check_not_input(job, kind, named, 2, err);
        if (r != VB_OK)
            return r;
    }

    /* ---- read: every input's bytes once, hashed on the way (up-to-date check, depfile) */
    vb__job_progress(&job->hooks, "read", 0.0);
    vb_volume* vol = NULL;
    vb_mesh* mesh = NULL;
    float* tangents = NULL;
    uint8_t* grid_bytes = NULL;
    size_t grid_size = 0;
    char* stored_list = NULL; /* the files the output's bake read, when it stores them */
    char* mesh_files = NULL;  /* those this bake reads, to store */
    input_files in;
    memset(&in, 0, sizeof(in));
    in.hash = option_hash(job, kind);
    uint64_t recorded = 0;
    const int recorded_ok = job->output_path && !job->force && !job->dry_run && file_exists(job->output_path) &&
                            recorded_inputs(job->output_path, kind, &recorded, job->mesh_path ? &stored_list : NULL);
    /* no output to be up to date with: the grid's reader starts now and loads OpenVDB while
     * the inputs are read (issue 13) */
    vb_vdb_reader* reader = recorded_ok ? NULL : vb_vdb_reader_start(job->grid_path, kind == OUT_VDB && !job->dry_run);
    /* up to date by hashing alone (no mesh parse, no grid in memory), else the full read */
    const int listed = recorded_ok && listed_inputs_match(job, kind, stored_list, recorded, &in, rep);
    vb_result r = VB_OK;
    if (!listed) {
        inputs_free(&in);
        in.hash = option_hash(job, kind);
        r = vb_file_read_all(job->grid_path, 0, &grid_bytes, &grid_size, err);
    }
    if (r != VB_OK)
        goto done;
    if (!listed) /* the reader parses the grid while the mesh is read (issue 13) */
        vb_vdb_reader_send(reader, grid_bytes, grid_size);
    if (job->mesh_path && !listed) {
        vb_mesh_read_options mopt;
        memset(&mopt, 0, sizeof(mopt));
        mopt.all_primitives = job->active.all_primitives;
        mopt.for_bake = 1;
        /* the border tangents need the uvs: read when every selected primitive has them */
        if (use_border_tangents(job))
            mopt.want_texcoords = job->bake.border_tangents == VB_BORDER_TANGENTS_MESH ? 1 : 2;
        else if (job->bake.seam_fit == VB_SEAM_FIT_ON && !(job->bake.seam_order == 1 && job->bake.fill == VB_FILL_NONE))
            mopt.want_texcoords = 2; /* the seam fit's references (src/core/seam_fit.c) */
        mopt.on_file = on_mesh_file;
        mopt.on_reference = on_mesh_reference;
        mopt.on_file_user = &in;
        vb_mesh_info info;
        memset(&info, 0, sizeof(info));
        r = vb_mesh_read(job->mesh_path, &mopt, &mesh, &info, err);
        if (r != VB_OK)
            goto done;
        rep->primitives = info.primitives;
        if (mesh->triangle_count == 0) { /* an empty or line-only file: surely not the mesh meant */
            r = vb_error_set(err, VB_E_INPUT, "%s: no triangles", job->mesh_path);
            goto done;
        }
        for (size_t i = 0; i < mesh->primitive_count; ++i)
            rep->primitives_selected += (mesh->primitives[i].flags & VB_PRIM_SELECTED) != 0;
        mesh_files = mesh_files_value(job, &in, in.count, rep);
    }
    if (!listed)
        input_add(&in, job->grid_path, grid_bytes, grid_size);
    if (in.failed) {
        r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory", job->grid_path);
        goto done;
    }
    /* every file read is known now: none may be written (before any write, SPEC §5) */
    if ((r = check_not_input(job, kind, (const char* const*)in.paths, in.count, err)) != VB_OK ||
        (r = check_not_input(job, kind, (const char* const*)in.refs, in.ref_count, err)) != VB_OK)
        goto done;
    rep->inputs_hash = in.hash;
    rep->input_files = (uint32_t)in.count;
    if (job->depfile_path && job->output_path && (r = depfile_check(job, &in, err)) != VB_OK)
        goto done;
    if (listed || (recorded_ok && recorded == in.hash)) {
        /* the output is what this bake would write again: do no work (SPEC §5 determinism) */
        rep->up_to_date = 1;
        rep->output_bytes = vb__file_size(job->output_path);
        if (job->depfile_path)
            r = write_depfile(job, &in, err);
        rep->seconds_read = rep->seconds_total = vb__now_seconds() - t_start;
        goto done;
    }
    r = vb_vdb_read_veuv_memory_with(reader, grid_bytes, grid_size, job->grid_path, &vol, NULL, err);
    reader = NULL; /* ended by the read */
    if (r != VB_OK)
        goto done;
    vb_free(grid_bytes);
    grid_bytes = NULL;
    if (mesh && rep->primitives_selected == 0)
        vb__job_warn(&job->hooks, &rep->warnings,
                     "%s: no primitive uses a normal map: nothing to bake (--all-primitives bakes all)",
                     job->mesh_path);
    rep->invalid = vb_volume_drop_invalid(vol);
    if (rep->invalid)
        vb__job_warn(&job->hooks, &rep->warnings,
                     "%s: %llu texels have a NaN or infinite u or v and are treated as empty", job->grid_path,
                     (unsigned long long)rep->invalid);
    if (!vb_volume_uv_precision(vol, &rep->uv_precision)) {
        r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory", job->grid_path);
        goto done;
    }
    if (rep->uv_precision.bits < VB_UV_MIN_BITS)
        vb__job_warn(&job->hooks, &rep->warnings,
                     "%s: float32 uv keeps %.1f bits of the per-texel step (|uv| up to %g, steps ~%.3g): tangents "
                     "lose precision; remove the uv offset (e.g. wrap to [0,1)) when writing the grid",
                     job->grid_path, fmax(rep->uv_precision.bits, 0.0), rep->uv_precision.max_abs,
                     rep->uv_precision.step);
    vb_volume_compute_stats(vol, &rep->grid);
    if (rep->grid.present == 0) {
        r = vb_error_set(err, VB_E_INPUT, "%s: the grid has no present texels", job->grid_path);
        goto done;
    }
    for (int c = 0; c < 3; ++c)
        rep->dims[c] = (uint32_t)((int64_t)rep->grid.index_max[c] - rep->grid.index_min[c] + 1);
    if (kind == OUT_FLIPBOOK) { /* the tile grid and the image size (exit 2, 5), the engines' limits */
        if ((r = vb_flipbook_plan(job->output_path, rep->dims, job->format, job->tiles, &plan, err)) != VB_OK)
            goto done;
        char notes[2048];
        int count = vb_flipbook_engine_warnings(&plan, notes, sizeof(notes));
        for (char *line = notes, *next; count > 0 && line && *line; line = next) {
            next = strchr(line, '\n');
            if (next)
                *next++ = 0;
            vb__job_warn(&job->hooks, &rep->warnings, "%s: %s", job->output_path, line);
        }
    }
    if ((r = texel_budget(job, rep, err)) != VB_OK)
        goto done;
    double t_read = vb__now_seconds();
    rep->seconds_read = t_read - t;
    t = t_read;

    /* ---- active set */
    vb__job_progress(&job->hooks, "active set", 0.0);
    if (mesh) {
        vb_active_options aopt = job->active;
        aopt.threads = job->bake.threads;
        r = vb_active_set_compute(vol, mesh, &aopt, &rep->active, err);
        if (r != VB_OK)
            goto done;
        if (rep->active.triangles && rep->active.triangles_outside)
            vb__job_warn(&job->hooks, &rep->warnings, "%s: %llu of %llu triangles (%.1f%%) touch no texel of the grid",
                         job->mesh_path, (unsigned long long)rep->active.triangles_outside,
                         (unsigned long long)rep->active.triangles,
                         100.0 * (double)rep->active.triangles_outside / (double)rep->active.triangles);
        if (rep->active.degenerate_triangles)
            vb__job_warn(&job->hooks, &rep->warnings, "%s: %llu degenerate or non-finite triangles skipped",
                         job->mesh_path, (unsigned long long)rep->active.degenerate_triangles);
    } else {
        vb_volume_activate_all(vol);
    }
    vb_volume_compute_stats(vol, &rep->grid);
    /* the bricks without an active texel last (the seam sides' arrays end before them) */
    if (!vb__volume_sort_active_first(vol)) {
        r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory", job->grid_path);
        goto done;
    }
    vb__heap_give_back(); /* the active set's bins, before the kernel's tangents (peak memory) */
    double t_active = vb__now_seconds();
    rep->seconds_active_set = t_active - t;
    t = t_active;

    /* ---- tangents */
    vb__job_progress(&job->hooks, "bake", 0.0);
    /* 16 bytes an active texel (vb_brick_tangent; issue 13), every one written by the kernel */
    const size_t tangent_floats = vb_tangents_size(vol);
    tangents = (float*)vb_calloc(tangent_floats + 4, sizeof(float)); /* + 4: room even for none */
    vb__advise_huge(tangents, tangent_floats * sizeof(float));       /* written once by the kernel */
    if (!tangents) {
        r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory for %zu tangents", job->grid_path, tangent_floats / 4);
        goto done;
    }
    r = vb__tangents_bake_zeroed(vol, &job->bake, tangents, &rep->bake, err);
    if (r != VB_OK)
        goto done;
    if (rep->bake.unresolved)
        vb__job_warn(&job->hooks, &rep->warnings,
                     "%s: %llu texels have no defined tangent (zero uv gradient, no usable neighbour) and "
                     "are written as (0,0,0,0)",
                     job->grid_path, (unsigned long long)rep->bake.unresolved);
    if (mesh && use_border_tangents(job)) { /* src/core/border_tangents.c */
        rep->border_tangents = mesh->texcoords != NULL;
        r = vb_border_tangents_bake(vol, mesh, &job->bake, job->active.all_primitives, tangents, &rep->border, err);
        if (r != VB_OK)
            goto done;
    }
    /* peak memory (issue 13): the texels' normals (12 bytes a brick slot) are dead once the
     * kernel and the border tangents have read them (the seam sides never do; only a .vdb's
     * bitangent reads them after), so the seam sides' arrays below take their room */
    const vb_format packing = kind == OUT_FLIPBOOK ? plan.packing : job->format;
    const int sides = mesh && kind != OUT_VDB &&
                      (packing == VB_FORMAT_RGBA8 || packing == VB_FORMAT_RGBA16F || packing == VB_FORMAT_RGBA32F) &&
                      !(job->bake.seam_order == 1 && job->bake.fill == VB_FILL_NONE);
    /* the seam fit reads the normals after the sides (src/core/seam_fit.c) */
    const int fit = sides && mesh->texcoords && job->bake.seam_fit == VB_SEAM_FIT_ON;
    if (!(kind == OUT_VDB && job->bitangent) && !fit) {
        vb__volume_free_normals(vol);
        vb__heap_give_back();
    }
    double t_border = 0.0;               /* the seam sides' own stage (seconds.border_sides), not the kernel's */
    const char* w_code = VB_W_CODE_SIGN; /* what |w| holds (VB_W_CODE_KEY): decided here, written with the texels */
    if (sides) {
        /* the seam side in |w| (src/core/border.c; the seed's options keep w = +-1) */
        const double t_border0 = vb__now_seconds();
        size_t nt = vb_border_slots(vol); /* a prefix of the tangents: w = 0 past it */
        float* side = (float*)vb_malloc((nt + 1) * sizeof(float));
        if (!side) {
            r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory for %zu seam sides", job->grid_path, nt);
            goto done;
        }
        /* rgba16f and rgba32f also carry each texel's height over its own sheet (border.h) */
        float* height = NULL;
        w_code = packing == VB_FORMAT_RGBA8 ? VB_W_CODE_SIDE : VB_W_CODE_SIDE_HEIGHT;
        if (packing != VB_FORMAT_RGBA8 && !(height = (float*)vb_malloc((nt + 1) * sizeof(float)))) {
            vb_free(side);
            r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory for %zu seam heights", job->grid_path, nt);
            goto done;
        }
        r = vb_border_sides(vol, mesh, tangents, job->active.all_primitives, job->bake.threads, side, height, err);
        for (size_t i = 0; r == VB_OK && i < nt; ++i) {
            float* ti =
                vb_brick_tangent(tangents, vb_volume_brick(vol, i / VB_BRICK_TEXELS), (int)(i % VB_BRICK_TEXELS));
            if (ti && ti[3] != 0.0f) /* only the active texels have a tangent; 0 stays 0 */
                ti[3] *= height ? vb_side_height_to_w_magnitude(side[i], height[i]) : vb_side_to_w_magnitude(side[i]);
        }
        vb_free(height);
        vb_free(side);
        t_border = vb__now_seconds() - t_border0;
        if (r != VB_OK)
            goto done;
    }
    if (fit) { /* src/core/seam_fit.c */
        const double t_fit0 = vb__now_seconds();
        r = vb_seam_fit(vol, mesh, &job->bake, job->active.all_primitives, packing != VB_FORMAT_RGBA8, tangents,
                        &rep->seam_fit, err);
        rep->seconds_seam_fit = vb__now_seconds() - t_fit0;
        if (!(kind == OUT_VDB && job->bitangent)) {
            vb__volume_free_normals(vol);
            vb__heap_give_back();
        }
        if (r != VB_OK)
            goto done;
    }
    /* the mesh is dead too: freed before the write, which then has room for its own buffers
     * (the .vdb's trees) under the same peak */
    vb_mesh_free(mesh);
    mesh = NULL;
    double t_bake = vb__now_seconds();
    rep->seconds_border_sides = t_border;
    rep->seconds_bake = t_bake - t - t_border;
    t = t_bake;

    if (job->strict && rep->warnings) {
        r = vb_error_set(err, VB_E_INPUT, "%s: %u warning(s) and --strict", job->grid_path, rep->warnings);
        goto done;
    }

    /* ---- pack + write */
    if (!job->dry_run) {
        vb__job_progress(&job->hooks, "write", 0.0);
        r = write_output(job, kind, &plan, vol, tangents, mesh_files, w_code, rep, err);
        if (r == VB_OK && job->depfile_path)
            r = write_depfile(job, &in, err);
        if (r != VB_OK)
            goto done;
    } else if (kind != OUT_VDB) {
        rep->output_bytes = (uint64_t)rep->dims[0] * rep->dims[1] * rep->dims[2] * vb_format_get(job->format)->bytes;
    }
    rep->seconds_write = vb__now_seconds() - t;
    rep->seconds_total = vb__now_seconds() - t_start;
done:
    vb_vdb_reader_cancel(reader); /* a bake that failed before its read */
    vb_free(grid_bytes);
    vb_free(stored_list);
    vb_free(mesh_files);
    inputs_free(&in);
    vb_free(tangents);
    vb_mesh_free(mesh);
    vb_volume_free(vol);
    return r;
}
