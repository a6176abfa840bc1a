/* This file is part of volbake; see vb.h for version/license details */
/* Atomic outputs (SPEC §5): write a temporary in the target folder, fsync, rename.
 * Temporaries are registered so a signal handler can remove them (no partial output). */
#define _GNU_SOURCE /* mkostemp */
#define _POSIX_C_SOURCE 200809L
#define _XOPEN_SOURCE 700 /* realpath */
#include "../vb.h"
#include "io_internal.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdatomic.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

struct vb_output {
    FILE* f;
    char* path;
    char* temp;
    long slot; /* -1: not registered (never 0, which is a real slot) */
};

/* Registered temporaries, read by the signal handler without locks: chunks of slots that
 * are linked once and never freed, so the handler always walks valid memory, and there is
 * no fixed limit (a full registry grows by a chunk; only an out-of-memory fails the open). */
#define TEMP_CHUNK 64
typedef struct temp_chunk {
    _Atomic(char*) slot[TEMP_CHUNK];
    _Atomic(struct temp_chunk*) next;
} temp_chunk;
static temp_chunk g_temps;
static pthread_mutex_t g_temps_lock = PTHREAD_MUTEX_INITIALIZER;
/* Set by the signal handler before it reads any slot.  A thread frees a temporary's name
 * only after clearing its slot and then seeing this still 0 (both sequentially consistent),
 * so the handler never unlinks through a freed name: once it runs, names are kept (the
 * process is ending). */
static atomic_int g_cleaning;

/* Returns the slot, or -1 when no chunk can be added (out of memory). */
static long register_temp(char* path)
{
    pthread_mutex_lock(&g_temps_lock);
    long slot = -1, base = 0;
    for (temp_chunk* c = &g_temps; slot < 0; c = atomic_load(&c->next), base += TEMP_CHUNK) {
        for (int i = 0; i < TEMP_CHUNK; ++i)
            if (!atomic_load(&c->slot[i])) {
                atomic_store(&c->slot[i], path);
                slot = base + i;
                break;
            }
        if (slot < 0 && !atomic_load(&c->next)) {
            /* plain calloc: the registry outlives any allocator a library user installs */
            temp_chunk* grown = (temp_chunk*)calloc(1, sizeof(temp_chunk));
            if (!grown)
                break;
            atomic_store(&c->next, grown);
        }
    }
    pthread_mutex_unlock(&g_temps_lock);
    return slot;
}

static void unregister_temp(long slot)
{
    if (slot < 0)
        return;
    pthread_mutex_lock(&g_temps_lock);
    temp_chunk* c = &g_temps;
    for (; slot >= TEMP_CHUNK && c; slot -= TEMP_CHUNK)
        c = atomic_load(&c->next);
    if (c)
        atomic_store(&c->slot[slot], NULL);
    pthread_mutex_unlock(&g_temps_lock);
}

/* Frees a temporary's name after unregister_temp, unless a signal's cleanup may be reading
 * it (then it is left: the process is ending). */
static void free_temp_name(char* name)
{
    if (!atomic_load(&g_cleaning))
        vb_free(name);
}

/* Another thread may create or commit a temporary while a signal's cleanup runs (a batch
 * with -j2): it could create its file after the handler's walk, or from a name the handler
 * read before mkstemp filled it in.  So after creating a temporary, and before a rename, a
 * thread checks the flag behind a full fence (its file name must be visible to the handler
 * or the flag to it); once the cleanup has begun it removes its own temporary and waits
 * for the process to end instead of going on. */
static void stop_if_cleaning(const char* own_temp)
{
    atomic_thread_fence(memory_order_seq_cst);
    if (!atomic_load(&g_cleaning))
        return;
    if (own_temp)
        unlink(own_temp);
    for (;;)
        pause();
}

void vb_output_cleanup_all(void)
{
    atomic_store(&g_cleaning, 1);
    for (temp_chunk* c = &g_temps; c; c = atomic_load(&c->next))
        for (int i = 0; i < TEMP_CHUNK; ++i) {
            char* p = atomic_load(&c->slot[i]);
            if (p)
                unlink(p);
        }
}

/* ------------------------------------------------------------------ the process umask
 * umask() can only be read by setting it, which would change the mode of files other
 * threads create meanwhile.  It is read once: by vb_output_init at start-up (before any
 * thread), else from /proc/self/status (Linux), else with umask() under a once-guard. */
static mode_t g_umask;
static int g_umask_known;
static pthread_once_t g_umask_once = PTHREAD_ONCE_INIT;

static void umask_lazy(void)
{
    if (g_umask_known)
        return;
    FILE* f = fopen("/proc/self/status", "re");
    char line[256];
    while (f && fgets(line, sizeof(line), f))
        if (!strncmp(line, "Umask:", 6)) {
            g_umask = (mode_t)strtoul(line + 6, NULL, 8) & 0777;
            g_umask_known = 1;
            break;
        }
    if (f)
        fclose(f);
    if (!g_umask_known) {
        g_umask = umask(022);
        umask(g_umask);
        g_umask_known = 1;
    }
}

static mode_t process_umask(void)
{
    pthread_once(&g_umask_once, umask_lazy);
    return g_umask;
}

/* SIGINT and SIGTERM, and every other signal whose default action ends the process and
 * that a user or the system sends in practice: SIGHUP (a closed terminal or ssh session),
 * SIGQUIT, SIGALRM (timeout(1), alarm), SIGUSR1/2, SIGPIPE (a closed reader), SIGXFSZ
 * (ulimit -f), SIGXCPU (ulimit -t).  The handler removes the temporaries (SPEC §5) and
 * re-raises with the default action, so the exit status is the signal's. */
static const int g_cleanup_signals[] = {SIGINT,  SIGTERM, SIGHUP,  SIGQUIT, SIGALRM,
                                        SIGUSR1, SIGUSR2, SIGPIPE, SIGXFSZ, SIGXCPU};

static void on_signal(int sig)
{
    int saved = errno;
    vb_output_cleanup_all();
    signal(sig, SIG_DFL);
    raise(sig); /* blocked inside the handler: delivered on return, with the default action */
    errno = saved;
}

void vb_output_init(void)
{
    g_umask = umask(022);
    umask(g_umask);
    g_umask_known = 1;
    struct sigaction sa;
    memset(&sa, 0, sizeof(sa));
    sa.sa_handler = on_signal;
    sigfillset(&sa.sa_mask); /* one cleanup at a time */
    for (size_t i = 0; i < sizeof(g_cleanup_signals) / sizeof(g_cleanup_signals[0]); ++i) {
        struct sigaction old;
        /* a signal ignored by the parent (nohup, a shell's background job) stays ignored */
        if (sigaction(g_cleanup_signals[i], NULL, &old) == 0 && old.sa_handler == SIG_IGN)
            continue;
        sigaction(g_cleanup_signals[i], &sa, NULL);
    }
}

static char* dup_str(const char* s)
{
    size_t n = strlen(s) + 1;
    char* d = (char*)vb_malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

/* The temporary's name: short and fixed (not derived from the output's name), so that any
 * name the file system accepts for the output works, 255 bytes included (issue 10). */
#define TEMP_NAME ".volbake-XXXXXX"

vb_result vb_output_check(const char* path, vb_error* err)
{
    size_t len = strlen(path);
    if (len == 0 || path[len - 1] == '/')
        return vb_error_set(err, VB_E_IO, "%s: names a folder, not a file", path);
    /* rename() would replace a device or FIFO node itself (as root: /dev/full, or
     * /dev/stdout's symlink); stat follows symlinks, so a link to a regular file is
     * replaced as before and a link to anything else is refused */
    struct stat st;
    if (stat(path, &st) == 0 && !S_ISREG(st.st_mode))
        return vb_error_set(err, VB_E_IO, "%s: exists and is not a regular file (%s): not replaced", path,
                            S_ISDIR(st.st_mode) ? "a directory" : "a device, FIFO or socket");
    const char* slash = strrchr(path, '/');
    char* dir = slash ? dup_str(path) : NULL;
    if (slash && !dir)
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    if (dir)
        dir[slash == path ? 1 : slash - path] = 0; /* "/x" lives in "/" */
    int e = 0;
    if (stat(dir ? dir : ".", &st) != 0)
        e = errno;
    else if (!S_ISDIR(st.st_mode))
        e = ENOTDIR;
    else if (access(dir ? dir : ".", W_OK | X_OK) != 0)
        e = errno;
    vb_free(dir);
    if (e)
        return vb_error_set(err, VB_E_IO, "%s: cannot create a file in its folder: %s", path, strerror(e));
    return VB_OK;
}

vb_result vb_output_open(const char* path, vb_output** out, vb_error* err)
{
    *out = NULL;
    vb_result checked = vb_output_check(path, err);
    if (checked != VB_OK)
        return checked;
    vb_output* o = (vb_output*)vb_calloc(1, sizeof(vb_output));
    if (o)
        o->slot = -1;
    /* the temporary sits next to the target so that rename() stays on one file system */
    const char* slash = strrchr(path, '/');
    size_t dir_len = slash ? (size_t)(slash - path) + 1 : 0;
    size_t temp_size = dir_len + sizeof(TEMP_NAME);
    if (!o || !(o->path = dup_str(path)) || !(o->temp = (char*)vb_malloc(temp_size))) {
        vb_output_abort(o);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    }
    memcpy(o->temp, path, dir_len);
    memcpy(o->temp + dir_len, TEMP_NAME, sizeof(TEMP_NAME));
    /* registered before it exists (mkstemp only fills in the X's), so that no signal
     * between the creation and the registration can leave it behind */
    if ((o->slot = register_temp(o->temp)) < 0) {
        vb_free(o->temp); /* not created: nothing to remove */
        o->temp = NULL;
        vb_output_abort(o);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory registering its temporary", path);
    }
    /* close-on-exec from the start: another job's thread may spawn the OpenVDB helper
     * (io_vdb_isolate.c) between a mkstemp and an fcntl, and the helper would inherit it */
    int fd = mkostemp(o->temp, O_CLOEXEC);
    if (fd >= 0)
        stop_if_cleaning(o->temp);
    if (fd < 0) {
        int e = errno;
        unregister_temp(o->slot); /* before the name is freed: the handler may read it */
        o->slot = -1;
        free_temp_name(o->temp); /* not created: nothing to remove */
        o->temp = NULL;
        vb_output_abort(o);
        return vb_error_set(err, VB_E_IO, "%s: cannot create a file in its folder: %s", path, strerror(e));
    }
    /* mkstemp makes 0600; outputs get the usual umask-respecting mode.  A file system that
     * has no modes (vfat, some network mounts) refuses the change: the output is still
     * written; any other failure is an I/O error. */
    if (fchmod(fd, 0666 & ~process_umask()) != 0 && errno != EPERM && errno != ENOTSUP && errno != EOPNOTSUPP) {
        int e = errno;
        close(fd);
        vb_output_abort(o);
        return vb_error_set(err, VB_E_IO, "%s: cannot set the mode of its temporary: %s", path, strerror(e));
    }
    o->f = fdopen(fd, "wb");
    if (!o->f) {
        int e = errno;
        close(fd);
        vb_output_abort(o);
        return vb_error_set(err, VB_E_IO, "%s: cannot open: %s", path, strerror(e));
    }
    *out = o;
    return VB_OK;
}

FILE* vb_output_file(vb_output* o) { return o->f; }
const char* vb_output_temp_path(const vb_output* o) { return o->temp; }
const char* vb_output_path(const vb_output* o) { return o->path; }

static void output_free(vb_output* o)
{
    unregister_temp(o->slot);
    free_temp_name(o->temp);
    vb_free(o->path);
    vb_free(o);
}

vb_result vb_output_commit(vb_output* o, vb_error* err)
{
    int ok = o->f && fflush(o->f) == 0 && !ferror(o->f);
    int e = errno;
    if (ok && fsync(fileno(o->f)) != 0 && errno != EINVAL)
        ok = 0, e = errno;
    if (o->f && fclose(o->f) != 0 && ok)
        ok = 0, e = errno;
    o->f = NULL;
    if (ok)
        stop_if_cleaning(o->temp);
    if (ok && rename(o->temp, o->path) != 0)
        ok = 0, e = errno;
    if (!ok) {
        unlink(o->temp);
        vb_error_set(err, VB_E_IO, "%s: cannot write: %s", o->path, strerror(e));
        output_free(o);
        return VB_E_IO;
    }
    output_free(o);
    return VB_OK;
}

void vb_output_abort(vb_output* o)
{
    if (!o)
        return;
    if (o->f)
        fclose(o->f);
    if (o->temp)
        unlink(o->temp);
    output_free(o);
}

vb_result vb_file_write_atomic(const char* path, const void* data, size_t size, vb_error* err)
{
    vb_output* o;
    vb_result r = vb_output_open(path, &o, err);
    if (r != VB_OK)
        return r;
    if (size && fwrite(data, 1, size, vb_output_file(o)) != size) {
        int e = errno;
        vb_output_abort(o);
        return vb_error_set(err, VB_E_IO, "%s: cannot write: %s", path, strerror(e));
    }
    return vb_output_commit(o, err);
}

/* Inputs are opened O_NONBLOCK, checked with fstat, and only then made blocking: a plain
 * open() of a FIFO waits for a writer that may never come (issue 10), and a FIFO or device
 * has no size to check against limits. */
vb_result vb_file_open_regular(const char* path, FILE** out, vb_error* err)
{
    *out = NULL;
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return vb_error_set(err, VB_E_IO, "%s: cannot open: %s", path, strerror(errno));
    struct stat st;
    memset(&st, 0, sizeof(st));
    int flags = fcntl(fd, F_GETFL);
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || flags < 0 || fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) {
        int dir = S_ISDIR(st.st_mode);
        close(fd);
        return vb_error_set(err, VB_E_IO, "%s: not a regular file%s", path, dir ? " (a directory)" : "");
    }
    FILE* f = fdopen(fd, "rb");
    if (!f) {
        int e = errno;
        close(fd);
        return vb_error_set(err, VB_E_IO, "%s: cannot open: %s", path, strerror(e));
    }
    *out = f;
    return VB_OK;
}

vb_result vb_file_check_regular(const char* path, vb_error* err)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return vb_error_set(err, VB_E_IO, "%s: cannot open: %s", path, strerror(errno));
    if (!S_ISREG(st.st_mode))
        return vb_error_set(err, VB_E_IO, "%s: not a regular file%s", path,
                            S_ISDIR(st.st_mode) ? " (a directory)" : "");
    return VB_OK;
}

vb_result vb_file_read_all(const char* path, size_t max_bytes, uint8_t** data, size_t* size, vb_error* err)
{
    *data = NULL;
    *size = 0;
    if (max_bytes == 0)
        max_bytes = (size_t)4 << 30;
    FILE* f;
    vb_result r = vb_file_open_regular(path, &f, err);
    if (r != VB_OK)
        return r;
    struct stat st;
    if (fstat(fileno(f), &st) != 0) {
        fclose(f);
        return vb_error_set(err, VB_E_IO, "%s: not a regular file", path);
    }
    if ((uint64_t)st.st_size > max_bytes) {
        fclose(f);
        return vb_error_set(err, VB_E_LIMIT, "%s: file too large (%lld bytes, limit %zu)", path, (long long)st.st_size,
                            max_bytes);
    }
    size_t n = (size_t)st.st_size;
    uint8_t* buf = (uint8_t*)vb_malloc(n + 1);
    if (!buf) {
        fclose(f);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory reading %zu bytes", path, n);
    }
    size_t got = n ? fread(buf, 1, n, f) : 0;
    int bad = got != n || ferror(f);
    fclose(f);
    if (bad) {
        vb_free(buf);
        return vb_error_set(err, VB_E_IO, "%s: read error", path);
    }
    buf[n] = 0; /* convenient for text formats */
    *data = buf;
    *size = n;
    return VB_OK;
}

/* Process-wide (the CLI's common --follow-symlinks): see vb_path_confined. */
static volatile int g_follow_symlinks;

void vb_set_follow_symlinks(int on) { g_follow_symlinks = on; }

/* SPEC §3.2: a file an asset references resolves inside the asset's directory.  The URI
 * text is checked by the readers; this checks where the kernel really goes, after every
 * symlink (a link to a file or a directory inside the folder can point anywhere). */
vb_result vb_path_confined(const char* file, const char* dir, vb_error* err)
{
    if (g_follow_symlinks)
        return VB_OK;
    char* real_dir = realpath(dir, NULL);
    char* real_file = real_dir ? realpath(file, NULL) : NULL;
    if (!real_file) {
        int e = errno;
        free(real_dir);
        return vb_error_set(err, VB_E_IO, "%s: cannot open: %s", file, strerror(e));
    }
    size_t n = strlen(real_dir);
    int inside = strncmp(real_file, real_dir, n) == 0 && (real_file[n] == '/' || (n == 1 && real_dir[0] == '/'));
    vb_result r = VB_OK;
    if (!inside)
        r = vb_error_set(err, VB_E_INPUT,
                         "%s: a symlink leads outside the asset's directory (to %s); --follow-symlinks allows it", file,
                         real_file);
    free(real_file);
    free(real_dir);
    return r;
}

int vb_path_same_file(const char* a, const char* b)
{
    struct stat sa, sb;
    if (stat(a, &sa) != 0 || stat(b, &sb) != 0)
        return 0;
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

const char* vb_path_ext(const char* path, char* buf, size_t buf_size)
{
    const char* slash = strrchr(path, '/');
    const char* dot = strrchr(slash ? slash + 1 : path, '.');
    size_t i = 0;
    if (dot && buf_size)
        for (const char* p = dot + 1; *p && i + 1 < buf_size; ++p)
            buf[i++] = (char)tolower((unsigned char)*p);
    if (buf_size)
        buf[i] = 0;
    return buf;
}

/* ------------------------------------------------------------------ which file a path names */

int vb_path_identity(const char* path, uint64_t* dev, uint64_t* ino)
{
    struct stat st;
    if (!path || stat(path, &st) != 0)
        return 0;
    *dev = (uint64_t)st.st_dev;
    *ino = (uint64_t)st.st_ino;
    return 1;
}

/* Lexical clean-up of an absolute path: "//" and "/./" collapse, "/x/.." goes. */
static void normalize_abs(char* p)
{
    char* out = p;
    const char* s = p;
    while (*s) {
        while (*s == '/')
            ++s;
        if (!*s)
            break;
        const char* e = s;
        while (*e && *e != '/')
            ++e;
        size_t len = (size_t)(e - s);
        if (len == 1 && s[0] == '.') {
        } else if (len == 2 && s[0] == '.' && s[1] == '.') {
            while (out > p && *--out != '/') {
            }
        } else {
            *out++ = '/';
            memmove(out, s, len);
            out += len;
        }
        s = e;
    }
    if (out == p)
        *out++ = '/';
    *out = 0;
}

char* vb_path_canonical(const char* path)
{
    /* the folder through realpath (symlinked folders meet), the last name as written */
    const char* slash = strrchr(path, '/');
    const char* base = slash ? slash + 1 : path;
    char* dir = slash ? (slash == path ? strdup("/") : strndup(path, (size_t)(slash - path))) : strdup(".");
    if (!dir)
        return NULL;
    char* real = realpath(dir, NULL);
    char* abs = NULL;
    if (!real && dir[0] != '/') { /* a folder that does not exist yet: relative to the cwd */
        char cwd[4096];
        if (getcwd(cwd, sizeof(cwd))) {
            size_t n = strlen(cwd) + strlen(dir) + 2;
            if ((abs = (char*)malloc(n)))
                snprintf(abs, n, "%s/%s", cwd, dir);
        }
    }
    const char* d = real ? real : abs ? abs : dir;
    size_t n = strlen(d) + strlen(base) + 2;
    char* out = (char*)vb_malloc(n);
    if (out) {
        snprintf(out, n, "%s/%s", d, base);
        if (out[0] == '/')
            normalize_abs(out);
    }
    free(real);
    free(abs);
    free(dir);
    return out;
}

vb_result vb__mesh_file_read(const char* path, const vb_mesh_read_options* opt, uint8_t** data, size_t* size,
                             vb_error* err)
{
    *data = NULL;
    *size = 0;
    vb_result rc = vb_file_read_all(path, 0, data, size, err);
    if (rc == VB_OK && opt && opt->on_file)
        opt->on_file(opt->on_file_user, path, *data, *size);
    return rc;
}
