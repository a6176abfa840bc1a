/* This file is part of volbake; see vb.h for version/license details */
/* Atomic outputs (SPEC §5): write a temporary in the target folder, fsync, rename.
 * Temporaries are registered so a signal handler can remove them (no partial output). */
#define _XOPEN_SOURCE 700 /* realpath */
#include "../vb.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

struct vb_output {
    FILE* f;
    char* path;
    char* temp;
    int slot;
};

/* Registered temporaries: fixed slots so that the signal handler needs no locks. */
#define MAX_TEMPS 64
static char* volatile g_temps[MAX_TEMPS];
static pthread_mutex_t g_temps_lock = PTHREAD_MUTEX_INITIALIZER;

static int register_temp(char* path)
{
    pthread_mutex_lock(&g_temps_lock);
    int slot = -1;
    for (int i = 0; i < MAX_TEMPS && slot < 0; ++i)
        if (!g_temps[i]) {
            g_temps[i] = path;
            slot = i;
        }
    pthread_mutex_unlock(&g_temps_lock);
    return slot;
}

static void unregister_temp(int slot)
{
    if (slot < 0)
        return;
    pthread_mutex_lock(&g_temps_lock);
    g_temps[slot] = NULL;
    pthread_mutex_unlock(&g_temps_lock);
}

void vb_output_cleanup_all(void)
{
    for (int i = 0; i < MAX_TEMPS; ++i) {
        char* p = g_temps[i];
        if (p)
            unlink(p);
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

vb_result vb_output_open(const char* path, vb_output** out, vb_error* err)
{
    *out = NULL;
    vb_output* o = (vb_output*)vb_calloc(1, sizeof(vb_output));
    size_t n = strlen(path);
    if (!o || !(o->path = dup_str(path)) || !(o->temp = (char*)vb_malloc(n + 32))) {
        vb_output_abort(o);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    }
    /* the temporary sits next to the target so that rename() stays on one file system */
    const char* slash = strrchr(path, '/');
    size_t dir_len = slash ? (size_t)(slash - path) + 1 : 0;
    memcpy(o->temp, path, dir_len);
    snprintf(o->temp + dir_len, n + 32 - dir_len, ".%s.XXXXXX", path + dir_len);
    int fd = mkstemp(o->temp);
    if (fd < 0) {
        int e = errno;
        vb_free(o->temp);
        o->temp = NULL;
        vb_output_abort(o);
        return vb_error_set(err, VB_E_IO, "%s: cannot create a file in its folder: %s", path, strerror(e));
    }
    /* mkstemp makes 0600; outputs get the usual umask-respecting mode */
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    o->f = fdopen(fd, "wb");
    if (!o->f) {
        close(fd);
        unlink(o->temp);
        vb_output_abort(o);
        return vb_error_set(err, VB_E_IO, "%s: cannot open: %s", path, strerror(errno));
    }
    o->slot = register_temp(o->temp);
    *out = o;
    return VB_OK;
}

FILE* vb_output_file(vb_output* o) { return o->f; }
const char* vb_output_temp_path(const vb_output* o) { return o->temp; }
const char* vb_output_path(const vb_output* o) { return o->path; }

static void output_free(vb_output* o)
{
    unregister_temp(o->slot);
    vb_free(o->temp);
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
        return vb_error_set(err, VB_E_IO, "%s: not a regular file%s", path, S_ISDIR(st.st_mode) ? " (a directory)" : "");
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
        return vb_error_set(err, VB_E_LIMIT, "%s: file too large (%lld bytes, limit %zu)", path,
                            (long long)st.st_size, max_bytes);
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
                         "%s: a symlink leads outside the asset's directory (to %s); --follow-symlinks allows it",
                         file, real_file);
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
