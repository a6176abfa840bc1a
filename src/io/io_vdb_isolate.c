/* This file is part of volbake; see vb.h for version/license details */
/* Isolated OpenVDB parsing: a corrupt .vdb is exit 3 whatever the library does (SPEC §6).
 *
 * OpenVDB 10 trusts the chunk sizes inside tree data (io::unzipFromStream copies a "raw"
 * chunk of any stored length into a fixed-size leaf buffer): one bit flipped in a valid
 * file can corrupt the heap ("double free or corruption", SIGSEGV).  The chunks lie inside
 * the leaf buffers of every grid type OpenVDB knows, so validating them would mean parsing
 * the whole format ourselves.  Instead, with a helper registered (vb_vdb_isolate, done by
 * the CLI), every reader entry point (vb_vdb_read_veuv[_memory], vb_vdb_read_tangents,
 * vb_vdb_describe) runs in a helper process:
 * - the helper is this same executable (/proc/self/exe: the same inode even if the file
 *   was replaced since, so the same struct layouts), started with posix_spawn (safe while
 *   other threads run, unlike fork with TBB), argv {exe, VB_VDB_HELPER_COMMAND, kind, path,
 *   arg}, stdin/stdout/stderr on /dev/null, fd 3 a socket for the result, fd 4 one that
 *   sends the input bytes for the from-memory reader, no other descriptor;
 * - the helper calls the in-process reader and writes its result (the error, or the
 *   volume / texture / description) to fd 3, framed by a magic and an end marker;
 * - the parent reads the result, waits, and rebuilds the object, checking every count and
 *   size against the bytes it got (a corrupted helper may write anything): the parent's
 *   own memory never sees OpenVDB's parse;
 * - a helper killed by SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL, SIGSYS or SIGTRAP, or that
 *   exits without a complete result, means a corrupt file: VB_E_INPUT "FILE: corrupt
 *   OpenVDB file (the reader crashed: signal N, NAME)".  Another signal (SIGKILL from the
 *   OOM killer, a SIGTERM meant for the process group) is VB_E_NOMEM or VB_E_IO.
 * Cost: one process start (OpenVDB, TBB and Boost are loaded again) and one copy of the
 * result; measured in man/volbake.1 (ENVIRONMENT, VOLBAKE_VDB_IN_PROCESS).
 * The bytes go through shared memory (issue 13): a socket moves them a 200 KB buffer at a
 * time, and on a busy machine every turn waits for the scheduler (a 160^3 grid, 18 MB in
 * and 50 MB out, paid 1.5-2 s that way against a 1.1 s parse).  So the input bytes are
 * written to a memfd the helper maps (fd 4), and the helper writes its result, sized in a
 * first pass, into a second memfd (fd 5) the parent maps after the helper has exited;
 * either side falls back to the socket when a memfd cannot hold the bytes (RLIMIT_FSIZE,
 * `ulimit -f`, applies to memfds: the size is checked against it first, SIGXFSZ ignored in
 * the helper).  The parent reads the result in chunks and frees each chunk of the memfd
 * once copied (FALLOC_FL_PUNCH_HOLE), so the grid is not held twice. */
#define _GNU_SOURCE
#include "io_vdb_isolate.h"

#include "../core/vb_internal.h"
#include "io_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <stddef.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char** environ;

static const char* volatile g_helper; /* set once, before any thread starts */

void vb_vdb_isolate(const char* helper_exe) { g_helper = helper_exe; }

int vb__vdb_isolated(void) { return g_helper != NULL; }

/* VOLBAKE_DEBUG_VDB_TIMES=FILE: both sides append "SIDE PID EVENT SECONDS" lines (CLOCK_MONOTONIC,
 * one clock for both processes) to FILE, the timeline of a read (issue 13: what the
 * helper's time is made of, and how much of it the parent's own work hides). */
void vb__vdb_debug_mark(const char* side, const char* event)
{
    const char* path = getenv("VOLBAKE_DEBUG_VDB_TIMES");
    if (!path || !*path)
        return;
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    char line[160];
    const int n = snprintf(line, sizeof(line), "%s %ld %s %.6f\n", side, (long)getpid(), event,
                           (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec);
    const int fd = open(path, O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
    if (fd >= 0) {
        if (n > 0)
            (void)!write(fd, line, (size_t)n);
        close(fd);
    }
}

/* ------------------------------------------------------------------ the result format
 * Same executable on both sides: native byte order and struct layouts.
 *   "VBVDBR1\n", int32 result, uint32 message bytes, message,
 *   then on VB_OK the payload of the kind, then "VBVDBEND". */
static const char kMagic[8] = {'V', 'B', 'V', 'D', 'B', 'R', '1', '\n'};
static const char kEnd[8] = {'V', 'B', 'V', 'D', 'B', 'E', 'N', 'D'};
/* The pull offer (issue 13): "VBVDBP1\n", uint64 address, uint64 size of the whole result
 * in the helper's memory; the parent copies it with process_vm_readv and answers one
 * byte on the socket, 'K' (done: the helper exits) or 'F' (send it the other way). */
static const char kPull[8] = {'V', 'B', 'V', 'D', 'B', 'P', '1', '\n'};
#define PULL_OFFER_BYTES 24
/* The direct pull of a volume (issue 13): "VBVDBP2\n", uint64 address and uint64 size of
 * the result's head (the frame above without the bricks: magic .. brick count, end
 * marker), then (16 more bytes) uint64 address of the brick table, uint64 its count n:
 * n entries of int32 origin[3], uint32 0, uint64 address of the brick's u, v, zone (3 *
 * 2 KB, contiguous in vb_brick).  The parent copies each brick from the helper's volume
 * straight into its own (process_vm_readv, one vector a brick): no result buffer on
 * either side, one copy instead of three.  Same replies as kPull. */
static const char kPull2[8] = {'V', 'B', 'V', 'D', 'B', 'P', '2', '\n'};
#define PULL2_MORE_BYTES 16
#define BRICK_PAYLOAD (3 * VB_BRICK_TEXELS * 4)
_Static_assert(offsetof(vb_brick, v) == offsetof(vb_brick, u) + VB_BRICK_TEXELS * 4 &&
                   offsetof(vb_brick, zone) == offsetof(vb_brick, v) + VB_BRICK_TEXELS * 4,
               "kPull2 copies u, v and zone of a brick as one vector");
/* The go of a reader started ahead (vb_vdb_reader_start, below) */
static const char kGo[8] = {'V', 'B', 'V', 'D', 'B', 'G', '1', '\n'};

/* f: a stream; else mem: a buffer of the size a first pass (f and mem NULL) counted */
typedef struct writer {
    FILE* f;
    uint8_t* mem;
    size_t pos;
} writer;

static void put(writer* w, const void* p, size_t n)
{
    if (n && w->f)
        fwrite(p, 1, n, w->f);
    else if (n && w->mem)
        memcpy(w->mem + w->pos, p, n);
    w->pos += n;
}
static void put_u64(writer* w, uint64_t v) { put(w, &v, sizeof(v)); }
/* a string, or NULL (length UINT64_MAX) */
static void put_text(writer* w, const char* s)
{
    put_u64(w, s ? (uint64_t)strlen(s) : UINT64_MAX);
    if (s)
        put(w, s, strlen(s));
}

typedef struct reader {
    const uint8_t* p;
    size_t left;
    int ok;
} reader;

static int get(reader* r, void* dst, size_t n)
{
    if (!r->ok || n > r->left)
        return r->ok = 0;
    if (n)
        memcpy(dst, r->p, n);
    r->p += n;
    r->left -= n;
    return 1;
}
static uint64_t get_u64(reader* r)
{
    uint64_t v = 0;
    get(r, &v, sizeof(v));
    return v;
}
/* *out: a vb_malloc'ed copy, or NULL for a NULL string; 0 on a short or huge length */
static int get_text(reader* r, char** out)
{
    *out = NULL;
    uint64_t n = get_u64(r);
    if (!r->ok || n == UINT64_MAX)
        return r->ok;
    if (n > r->left)
        return r->ok = 0;
    char* s = (char*)vb_malloc((size_t)n + 1);
    if (!s)
        return r->ok = 0;
    get(r, s, (size_t)n);
    s[n] = 0;
    if (memchr(s, 0, (size_t)n)) /* a NUL inside: not what the helper would write */
        r->ok = 0;
    *out = s;
    return r->ok;
}

/* ------------------------------------------------------------------ the helper */

static void put_volume(writer* w, const vb_volume* vol, const vb_vdb_info* info)
{
    put(w, vb_volume_transform(vol), sizeof(vb_affine));
    put(w, info, sizeof(*info));
    const size_t n = vb_volume_brick_count(vol);
    put_u64(w, n);
    for (size_t i = 0; i < n; ++i) {
        const vb_brick* b = vb_volume_brick_const(vol, i);
        put(w, b->origin, sizeof(b->origin));
        put(w, b->u, sizeof(b->u));
        put(w, b->v, sizeof(b->v));
        put(w, b->zone, sizeof(b->zone));
    }
}

static void put_texture(writer* w, const vb_texture* t, const char* kv)
{
    const int32_t format = (int32_t)t->format;
    put(w, &format, sizeof(format));
    put(w, t->dims, sizeof(t->dims));
    put(w, t->index_min, sizeof(t->index_min));
    put(w, &t->index_to_world, sizeof(t->index_to_world));
    put(w, t->world_to_texture, sizeof(t->world_to_texture));
    put_u64(w, t->data_bytes);
    put(w, t->data, t->data_bytes);
    put_text(w, kv);
}

static void put_desc(writer* w, const vb_vdb_desc* d)
{
    put(w, &d->file_version, sizeof(d->file_version));
    put(w, &d->library_major, sizeof(d->library_major));
    put(w, &d->library_minor, sizeof(d->library_minor));
    put(w, d->uuid, sizeof(d->uuid));
    put_u64(w, d->grid_count);
    for (size_t i = 0; i < d->grid_count; ++i) {
        put(w, &d->grids[i], sizeof(d->grids[i])); /* the metadata pointer is replaced on reading */
        put_text(w, d->grids[i].metadata);
    }
    put_text(w, d->metadata);
}

/* The whole result (the frame of the format above).  whole (kind "whole"): the
 * description, then uint64 1 and the volume or 0, then uint64 1 and the texture or 0. */
static void put_result(writer* w, int32_t code, uint32_t msg_bytes, const char* msg, const vb_volume* vol,
                       const vb_vdb_info* info, const vb_texture* tex, const char* kv, const vb_vdb_desc* desc,
                       int whole)
{
    put(w, kMagic, sizeof(kMagic));
    put(w, &code, sizeof(code));
    put(w, &msg_bytes, sizeof(msg_bytes));
    put(w, msg, msg_bytes);
    if (code == VB_OK && whole) {
        put_desc(w, desc);
        put_u64(w, vol != NULL);
        if (vol)
            put_volume(w, vol, info);
        put_u64(w, tex != NULL);
        if (tex)
            put_texture(w, tex, kv);
    } else if (code == VB_OK) {
        if (vol)
            put_volume(w, vol, info);
        else if (tex)
            put_texture(w, tex, kv);
        else if (desc)
            put_desc(w, desc);
    }
    put(w, kEnd, sizeof(kEnd));
}

/* Sends an offer (bytes) on the socket and waits for the parent's reply: 1 on 'K' */
static int offer_and_wait(const uint8_t* offer, size_t bytes)
{
    char reply = 0;
    ssize_t n;
    if (send(3, offer, bytes, MSG_NOSIGNAL) == (ssize_t)bytes)
        while ((n = recv(3, &reply, 1, 0)) < 0 && errno == EINTR)
            ;
    return reply == 'K';
}

/* kPull2: the volume's bricks offered where they are (1: the parent copied them) */
static int offer_pull_direct(int32_t code, const vb_volume* vol, const vb_vdb_info* info)
{
    const size_t n = vb_volume_brick_count(vol);
    uint8_t head[sizeof(kMagic) + 8 + sizeof(vb_affine) + sizeof(vb_vdb_info) + 8 + sizeof(kEnd)];
    writer w = {NULL, head, 0};
    const uint32_t msg_bytes = 0;
    const uint64_t n64 = (uint64_t)n;
    put(&w, kMagic, sizeof(kMagic));
    put(&w, &code, sizeof(code));
    put(&w, &msg_bytes, sizeof(msg_bytes));
    put(&w, vb_volume_transform(vol), sizeof(vb_affine));
    put(&w, info, sizeof(*info));
    put_u64(&w, n64);
    put(&w, kEnd, sizeof(kEnd));
    uint8_t* table = n ? (uint8_t*)vb_malloc(n * 24) : NULL;
    if (n && !table)
        return 0;
    for (size_t i = 0; i < n; ++i) {
        const vb_brick* b = vb_volume_brick_const(vol, i);
        const uint32_t zero = 0;
        const uint64_t at = (uint64_t)(uintptr_t)b->u;
        memcpy(table + 24 * i, b->origin, 12);
        memcpy(table + 24 * i + 12, &zero, 4);
        memcpy(table + 24 * i + 16, &at, 8);
    }
    uint8_t offer[PULL_OFFER_BYTES + PULL2_MORE_BYTES];
    const uint64_t head_at = (uint64_t)(uintptr_t)head, head_size = (uint64_t)w.pos,
                   table_at = (uint64_t)(uintptr_t)table;
    memcpy(offer, kPull2, 8);
    memcpy(offer + 8, &head_at, 8);
    memcpy(offer + 16, &head_size, 8);
    memcpy(offer + 24, &table_at, 8);
    memcpy(offer + 32, &n64, 8);
    const int done = offer_and_wait(offer, sizeof(offer));
    vb_free(table);
    return done;
}

/* 1 when the parent copied the result (counted in *count) out of this process's memory
 * (issue 13: a memfd is shared memory, which Linux keeps in 4 KB pages; writing a 38 MB
 * result there and mapping it again cost ~0.2 s of page faults; the parent's
 * process_vm_readv is one copy, from 2 MB pages); 0: deliver it the other way.
 * VOLBAKE_TEST_VDB_NO_PULL=1 (tests) skips it, so the memfd and socket paths stay tested;
 * =2 makes the parent refuse the offer (as where process_vm_readv is not allowed). */
static int offer_pull(const writer* count, int32_t code, uint32_t msg_bytes, const char* msg, const vb_volume* vol,
                      const vb_vdb_info* info, const vb_texture* tex, const char* kv, const vb_vdb_desc* desc,
                      int whole)
{
    const char* no_pull = getenv("VOLBAKE_TEST_VDB_NO_PULL");
    if ((no_pull && !strcmp(no_pull, "1")) || count->pos == 0)
        return 0;
    if (code == VB_OK && vol && !whole)
        return offer_pull_direct(code, vol, info);
    uint8_t* buf = (uint8_t*)vb_malloc(count->pos);
    if (!buf)
        return 0;
    writer w = {NULL, buf, 0};
    put_result(&w, code, msg_bytes, msg, vol, info, tex, kv, desc, whole);
    uint8_t offer[PULL_OFFER_BYTES];
    const uint64_t addr = (uint64_t)(uintptr_t)buf, size = (uint64_t)count->pos;
    memcpy(offer, kPull, 8);
    memcpy(offer + 8, &addr, 8);
    memcpy(offer + 16, &size, 8);
    char reply = 0;
    ssize_t n;
    if (send(3, offer, sizeof(offer), MSG_NOSIGNAL) == (ssize_t)sizeof(offer))
        while ((n = recv(3, &reply, 1, 0)) < 0 && errno == EINTR)
            ;
    vb_free(buf);
    return reply == 'K';
}

/* The helper's side of the go: 1 with the budget set, 0 when the parent closed or sent
 * something else (the helper then exits) */
static int helper_await_go(void)
{
    static char source[128];
    uint8_t go[28];
    uint32_t source_bytes = 0;
    size_t got = 0;
    while (got < sizeof(go)) {
        ssize_t n = recv(3, go + got, sizeof(go) - got, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return 0;
        got += (size_t)n;
    }
    memcpy(&source_bytes, go + 24, 4);
    if (memcmp(go, kGo, 8) || source_bytes > 127)
        return 0;
    for (got = 0; got < source_bytes;) {
        ssize_t n = recv(3, source + got, source_bytes - got, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return 0;
        got += (size_t)n;
    }
    source[source_bytes] = 0;
    uint64_t limit = 0, used = 0;
    memcpy(&limit, go + 8, 8);
    memcpy(&used, go + 16, 8);
    vb_budget_set_limit(limit, source);
    vb_budget_add(used);
    return 1;
}

int vb_vdb_helper_main(int argc, char** argv)
{
    /* argv: VB_VDB_HELPER_COMMAND kind path arg budget-limit budget-used budget-source */
    if (argc != 7)
        return 2;
    vb__vdb_debug_mark("helper", "main");
    const int prestart = !strcmp(argv[1], "prestart"); /* vb_vdb_reader_start: the budget comes with the go */
    /* the parent's memory budget (exit 5 on a tile that expands past it), with what the
     * parent already holds counted */
    if (!prestart) {
        vb_budget_set_limit(strtoull(argv[4], NULL, 10), argv[6]);
        vb_budget_add(strtoull(argv[5], NULL, 10));
    }
    /* a crash here is an expected outcome on a corrupt file: no core dump */
    struct rlimit no_core = {0, 0};
    setrlimit(RLIMIT_CORE, &no_core);
    const char* fault = getenv("VOLBAKE_TEST_VDB_READER_SIGNAL"); /* tests: a reader that crashes */
    if (fault && atoi(fault) > 0)
        raise(atoi(fault));
    signal(SIGXFSZ, SIG_IGN); /* a memfd past `ulimit -f`: EFBIG, then the socket */
    /* Short of memory (ulimit -v), a library throws where nothing catches it: log4cplus's
     * constructor when OpenVDB loads (its thread), TBB's threads while parsing.  Both must
     * be exit 5, which the parent reports as memory, not std::terminate's SIGABRT, which it
     * reads as a corrupt file: the module loads first, before the file is touched (an abort
     * in dlopen is exit 5: io_module.c), and the modules' terminate guard covers the parse. */
    vb_guard_uncaught();
    vb__vdb_preload();

    const char* kind = argv[1];
    if (prestart) { /* OpenVDB loaded and initialised (above) while the parent reads its inputs */
        vb__vdb_debug_mark("helper", "preloaded");
        if (!helper_await_go())
            return 0;
        vb__vdb_debug_mark("helper", "go");
        kind = "veuv-memory";
    }
    const char* path = argv[2];
    const unsigned long long arg = strtoull(argv[3], NULL, 10);
    vb_error err = {VB_OK, {0}};
    vb_result r = VB_E_USAGE;
    vb_volume* vol = NULL;
    vb_vdb_info info;
    memset(&info, 0, sizeof(info));
    vb_texture* tex = NULL;
    char* kv = NULL;
    vb_vdb_desc* desc = NULL;
    if (!strcmp(kind, "veuv")) {
        r = vb_vdb_read_veuv(path, &vol, &info, &err);
    } else if (!strcmp(kind, "veuv-memory")) {
        size_t size = 0, cap = 0;
        uint8_t* data = NULL;
        struct stat in_st;
        void* map = MAP_FAILED;
        if (fstat(4, &in_st) == 0 && S_ISREG(in_st.st_mode)) { /* the parent's memfd, read a window at a */
            r = vb__vdb_read_veuv_fd_here(4, (size_t)in_st.st_size, path, &vol, &info, &err); /* time, not mapped */
            close(4);
            map = NULL;
        }
        while (map == MAP_FAILED) { /* else the bytes come through the socket */
            if (size == cap) {
                size_t grown = cap ? 2 * cap : (1u << 20);
                uint8_t* p = (uint8_t*)vb_realloc(data, cap, grown);
                if (!p)
                    return 3;
                data = p;
                cap = grown;
            }
            ssize_t n = read(4, data + size, cap - size);
            if (n < 0 && errno == EINTR)
                continue;
            if (n < 0)
                return 3;
            if (n == 0)
                break;
            size += (size_t)n;
        }
        if (map == MAP_FAILED) {
            close(4);
            r = vb_vdb_read_veuv_memory(data, size, path, &vol, &info, &err);
        }
        vb_free(data);
    } else if (!strcmp(kind, "tangents")) {
        r = vb_vdb_read_tangents(path, arg >> 1, &tex, (arg & 1) ? &kv : NULL, &err);
    } else if (!strcmp(kind, "describe")) {
        r = vb_vdb_describe(path, &desc, &err);
    } else if (!strcmp(kind, "whole")) {
        r = vb__vdb_read_whole_here(path, arg, &desc, &vol, &info, &tex, &err);
    } else if (!strcmp(kind, "floor")) {
        /* bench table 8's process floor: OpenVDB loaded, the file read into its trees, no
         * result (a process of its own, spawned by the bench, fds 3.. unused) */
        double read_s = 0, write_s = 0;
        return vb_vdb_bench_read_write(path, NULL, &read_s, &write_s, &err) == VB_OK ? 0 : 3;
    } else {
        vb_error_set(&err, VB_E_USAGE, "%s: unknown reader kind '%s'", path, kind);
    }
    vb__vdb_debug_mark("helper", "parsed");
    const int whole = !strcmp(kind, "whole");
    const int32_t code = (int32_t)r;
    const uint32_t msg_bytes = r == VB_OK ? 0 : (uint32_t)strlen(err.msg);
    /* pass 0 counts the bytes, pass 1 writes them into the memfd (fd 5); when that cannot
     * be done, the socket (fd 3) gets them */
    writer count = {NULL, NULL, 0};
    int failed = 0, in_memfd = 0;
    for (int pass = 0; pass < 2 && !in_memfd; ++pass) {
        writer w = count;
        FILE* f = NULL;
        void* map = MAP_FAILED;
        if (pass == 1) {
            struct rlimit fs;
            const int fits = getrlimit(RLIMIT_FSIZE, &fs) == 0 &&
                             (fs.rlim_cur == RLIM_INFINITY || (uint64_t)fs.rlim_cur >= (uint64_t)count.pos);
            if (fits && count.pos && ftruncate(5, (off_t)count.pos) == 0)
                /* MAP_POPULATE: the pages in one call, not a fault each (issue 13) */
                map = mmap(NULL, count.pos, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_POPULATE, 5, 0);
            if (map != MAP_FAILED) {
                w.mem = (uint8_t*)map;
                in_memfd = 1;
            } else {
                static char buf[1 << 20];
                if (!(f = fdopen(3, "wb")))
                    return 3;
                setvbuf(f, buf, _IOFBF, sizeof(buf));
                w.f = f;
            }
        }
        w.pos = 0;
        put_result(&w, code, msg_bytes, err.msg, vol, &info, tex, kv, desc, whole);
        if (pass == 0 && offer_pull(&w, code, msg_bytes, err.msg, vol, &info, tex, kv, desc, whole))
            break; /* the parent copied it */
        if (pass == 0)
            count = w;
        else if (f)
            failed = fflush(f) != 0 || ferror(f);
        else
            failed = munmap(map, count.pos) != 0;
    }
    vb__vdb_debug_mark("helper", "delivered");
    vb_volume_free(vol);
    vb_texture_free(tex);
    vb_free(kv);
    vb_vdb_desc_free(desc);
    vb__vdb_debug_mark("helper", "freed");
    return failed ? 3 : 0;
}

/* ------------------------------------------------------------------ the parent */

/* A connected socket pair, close-on-exec, both ends numbered above the helper's 0..4.
 * Sockets, not files: a file-size limit (RLIMIT_FSIZE, ulimit -f) applies to memfds and
 * temporaries, and send(MSG_NOSIGNAL) cannot raise SIGPIPE when the helper dies. */
static int socket_pair(int fd[2])
{
    int raw[2];
    if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, raw) != 0)
        return 0;
    for (int i = 0; i < 2; ++i) {
        fd[i] = raw[i] < 10 ? fcntl(raw[i], F_DUPFD_CLOEXEC, 10) : raw[i];
        if (fd[i] != raw[i])
            close(raw[i]);
    }
    if (fd[0] < 0 || fd[1] < 0) {
        if (fd[0] >= 0)
            close(fd[0]);
        if (fd[1] >= 0)
            close(fd[1]);
        fd[0] = fd[1] = -1;
        return 0;
    }
    return 1;
}

static int send_all(int fd, const void* data, size_t size)
{
    const uint8_t* p = (const uint8_t*)data;
    while (size) {
        ssize_t n = send(fd, p, size > (1u << 30) ? (1u << 30) : size, MSG_NOSIGNAL);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return 0;
        p += n;
        size -= (size_t)n;
    }
    return 1;
}

static int is_crash(int sig)
{
    return sig == SIGSEGV || sig == SIGABRT || sig == SIGBUS || sig == SIGFPE || sig == SIGILL || sig == SIGSYS ||
           sig == SIGTRAP;
}

/* The result of a helper run, read until the helper closed its end: the socket's bytes in
 * buf, or (memfd >= 0) the result memfd mapped at buf. */
typedef struct run {
    uint8_t* buf;
    size_t size, cap;
    reader rd;
    int memfd;         /* the result memfd while mapped, else -1 */
    int pulled;        /* buf was copied out of the helper (pull_result) */
    size_t released;   /* bytes of it already freed (run_consumed) */
    vb_volume* direct; /* the volume pulled brick by brick (kPull2); buf then holds its head */
} run;

static void run_free(run* x)
{
    if (x->memfd >= 0) {
        if (x->size)
            munmap(x->buf, x->size);
        close(x->memfd);
    } else {
        vb_free(x->buf);
    }
    vb_volume_free(x->direct);
    memset(x, 0, sizeof(*x));
    x->memfd = -1;
}

/* Frees the pages of the result memfd that the reader has passed: the copy being built
 * and the result are then not both held whole (issue 13, peak memory). */
static void run_consumed(run* x)
{
    if (x->memfd < 0 && !x->pulled)
        return;
    const size_t page = (size_t)sysconf(_SC_PAGESIZE);
    const size_t done = ((size_t)(x->rd.p - x->buf) / page) * page;
    if (done <= x->released + (4u << 20))
        return;
    if (x->pulled) { /* the buffer's own whole pages go back */
        x->released = vb__release_pages(x->buf, x->released, done, 0);
        return;
    }
    if (fallocate(x->memfd, FALLOC_FL_PUNCH_HOLE | FALLOC_FL_KEEP_SIZE, (off_t)x->released,
                  (off_t)(done - x->released)) == 0)
        x->released = done;
}

/* The helper's pull offer (kPull): its result copied into x->buf with process_vm_readv
 * (1), not possible (0: a kernel or sandbox without it, EPERM), or over the memory budget
 * (-1).  The copy is ours: what the helper does with its memory afterwards cannot change
 * it, and every count in it is checked as for the other paths. */
static int pull_result(pid_t pid, const uint8_t* offer, run* x)
{
    uint64_t addr = 0, size = 0;
    memcpy(&addr, offer + 8, 8);
    memcpy(&size, offer + 16, 8);
    const char* refuse = getenv("VOLBAKE_TEST_VDB_NO_PULL"); /* 2: as a kernel without it (tests) */
    if (size == 0 || size > (uint64_t)SSIZE_MAX || addr == 0 || (refuse && !strcmp(refuse, "2")))
        return 0;
    if (vb_budget_check(size, "", "", NULL) != VB_OK)
        return -1;
    uint8_t* buf = (uint8_t*)vb_malloc((size_t)size);
    if (!buf)
        return -1;
#ifdef MADV_HUGEPAGE
    {
        const size_t huge = (size_t)2 << 20;
        const uintptr_t lo = ((uintptr_t)buf + huge - 1) & ~(uintptr_t)(huge - 1);
        const uintptr_t hi = ((uintptr_t)buf + (size_t)size) & ~(uintptr_t)(huge - 1);
        if (hi > lo) /* 2 MB pages: a fault each 2 MB, not each 4 KB (as volume.c's bricks) */
            (void)madvise((void*)lo, hi - lo, MADV_HUGEPAGE);
    }
#endif
    size_t done = 0;
    while (done < (size_t)size) {
        struct iovec local = {buf + done, (size_t)size - done};
        struct iovec remote = {(void*)(uintptr_t)(addr + done), (size_t)size - done};
        ssize_t n = process_vm_readv(pid, &local, 1, &remote, 1, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            vb_free(buf);
            return 0;
        }
        done += (size_t)n;
    }
    vb_free(x->buf);
    x->buf = buf;
    x->size = x->cap = (size_t)size;
    x->pulled = 1;
    return 1;
}

/* size bytes at the helper's address into local: 1, or 0 when they cannot be read whole */
static int pull_bytes(pid_t pid, void* local, uint64_t addr, size_t size)
{
    size_t done = 0;
    while (done < size) {
        struct iovec l = {(uint8_t*)local + done, size - done};
        struct iovec r = {(void*)(uintptr_t)(addr + done), size - done};
        ssize_t n = process_vm_readv(pid, &l, 1, &r, 1, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return 0;
        done += (size_t)n;
    }
    return 1;
}

/* The kPull2 offer: the helper's head into x->buf and its bricks into a new volume x->direct
 * (1); 0: not possible (as pull_result), or the table is not one the helper would send
 * (then it sends the result the other way, where the same checks fail as they would);
 * -1: over the memory budget.  The counts and origins are checked as for the other paths. */
static int pull_direct(pid_t pid, const uint8_t* offer, const uint8_t* more, run* x)
{
    uint64_t head_at = 0, head_size = 0, table_at = 0, n = 0;
    memcpy(&head_at, offer + 8, 8);
    memcpy(&head_size, offer + 16, 8);
    memcpy(&table_at, more, 8);
    memcpy(&n, more + 8, 8);
    const char* refuse = getenv("VOLBAKE_TEST_VDB_NO_PULL");
    const uint64_t want_head = sizeof(kMagic) + 8 + sizeof(vb_affine) + sizeof(vb_vdb_info) + 8 + sizeof(kEnd);
    if ((refuse && !strcmp(refuse, "2")) || head_size != want_head || (n && !table_at) ||
        n > (UINT64_MAX / 2) / (24 + sizeof(vb_brick)))
        return 0;
    if (vb_budget_check(n * (24 + BRICK_PAYLOAD), "", "", NULL) != VB_OK)
        return -1;
    uint8_t* head = (uint8_t*)vb_malloc((size_t)head_size);
    uint8_t* table = n ? (uint8_t*)vb_malloc((size_t)n * 24) : NULL;
    if (!head || (n && !table)) {
        vb_free(head);
        vb_free(table);
        return -1;
    }
    int ok =
        pull_bytes(pid, head, head_at, (size_t)head_size) && (!n || pull_bytes(pid, table, table_at, (size_t)n * 24));
    reader rd = {head, (size_t)head_size, 1};
    char magic[8], end[8];
    int32_t code = -1;
    uint32_t msg_bytes = 1;
    vb_affine xform;
    vb_vdb_info info;
    get(&rd, magic, 8);
    get(&rd, &code, 4);
    get(&rd, &msg_bytes, 4);
    get(&rd, &xform, sizeof(xform));
    get(&rd, &info, sizeof(info));
    const uint64_t count = get_u64(&rd);
    get(&rd, end, 8);
    ok = ok && rd.ok && !memcmp(magic, kMagic, 8) && !memcmp(end, kEnd, 8) && code == VB_OK && msg_bytes == 0 &&
         count == n;
    vb_volume* vol = NULL;
    vb_error e;
    if (ok && vb_volume_create(&xform, &vol, &e) != VB_OK)
        ok = -1;
    if (ok == 1 && !vb__volume_reserve(vol, (size_t)n))
        ok = -1;
    enum { BATCH = 512 }; /* under IOV_MAX (1024) */
    struct iovec local[BATCH], remote[BATCH];
    size_t queued = 0;
    for (uint64_t i = 0; ok == 1 && i < n; ++i) {
        int32_t o[3];
        uint64_t at = 0;
        memcpy(o, table + 24 * i, 12);
        memcpy(&at, table + 24 * i + 16, 8);
        if ((o[0] | o[1] | o[2]) & (VB_BRICK_DIM - 1) || vb_volume_brick_find(vol, o[0], o[1], o[2])) {
            ok = 0;
            break;
        }
        vb_brick* b = vb_volume_brick_at(vol, o[0], o[1], o[2], 1);
        if (!b) {
            ok = -1;
            break;
        }
        local[queued].iov_base = b->u; /* u, v, zone: contiguous in vb_brick */
        local[queued].iov_len = BRICK_PAYLOAD;
        remote[queued].iov_base = (void*)(uintptr_t)at;
        remote[queued].iov_len = BRICK_PAYLOAD;
        if (++queued == BATCH || i + 1 == n) {
            ssize_t got;
            while ((got = process_vm_readv(pid, local, queued, remote, queued, 0)) < 0 && errno == EINTR)
                ;
            if (got != (ssize_t)(queued * BRICK_PAYLOAD))
                ok = 0; /* a partial or failed copy: the other way */
            queued = 0;
        }
    }
    vb_free(table);
    if (ok != 1) {
        vb_volume_free(vol);
        vb_free(head);
        return ok;
    }
    vb_free(x->buf);
    x->buf = head;
    x->size = x->cap = (size_t)head_size;
    x->pulled = 1;
    x->direct = vol;
    return 1;
}

/* fd moved above the helper's 0..5, close-on-exec; -1 stays -1 */
static int high_fd(int fd)
{
    if (fd < 0 || fd >= 10)
        return fd;
    int moved = fcntl(fd, F_DUPFD_CLOEXEC, 10);
    close(fd);
    return moved;
}

/* A memfd holding data (the helper maps it), or -1 (then the socket carries the bytes):
 * a memfd is a file to RLIMIT_FSIZE, and this process's SIGXFSZ handler ends the run. */
static int input_memfd(const void* data, size_t size)
{
    struct rlimit fs;
    if (getrlimit(RLIMIT_FSIZE, &fs) != 0 || (fs.rlim_cur != RLIM_INFINITY && (uint64_t)fs.rlim_cur < size))
        return -1;
    int fd = high_fd(memfd_create("volbake-vdb-input", MFD_CLOEXEC));
    if (fd < 0)
        return -1;
    const uint8_t* p = (const uint8_t*)data;
    size_t left = size;
    while (left) {
        ssize_t n = write(fd, p, left > (1u << 30) ? (1u << 30) : left);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            close(fd);
            return -1;
        }
        p += n;
        left -= (size_t)n;
    }
    return fd;
}

/* After the helper exited without a byte on the socket: its result in the memfd res_fd,
 * mapped into x (1; 0: none there; -1: it does not fit the memory budget). */
static int map_result(int res_fd, run* x)
{
    struct stat st;
    if (res_fd < 0 || fstat(res_fd, &st) != 0 || st.st_size <= 0)
        return 0;
    if (vb_budget_check((uint64_t)st.st_size, "", "", NULL) != VB_OK)
        return -1;
    void* map = mmap(NULL, (size_t)st.st_size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, res_fd, 0);
    if (map == MAP_FAILED)
        return 0;
    vb_free(x->buf);
    x->buf = (uint8_t*)map;
    x->size = x->cap = (size_t)st.st_size;
    x->memfd = res_fd;
    return 1;
}

/* 1 when all was read; 0 on out of memory (the receive buffer counts against the memory
 * budget: the helper checked the grids' size against it, the copy here must fit too), -1
 * on a read error (the helper's death is seen by waitpid) */
static int receive_all(int fd, run* x)
{
    for (;;) {
        if (x->size == x->cap) {
            size_t grown = x->cap ? 2 * x->cap : (1u << 16);
            uint8_t* p =
                vb_budget_check(grown, "", "", NULL) == VB_OK ? (uint8_t*)vb_realloc(x->buf, x->cap, grown) : NULL;
            if (!p)
                return 0;
            x->buf = p;
            x->cap = grown;
        }
        ssize_t n = recv(fd, x->buf + x->size, x->cap - x->size, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return n == 0 ? 1 : -1;
        x->size += (size_t)n;
    }
}

/* Starts the helper with argv, its fd 3 out_fd, 4 in_fd and 5 res_fd (-1: none): 0, or
 * posix_spawn's error number. */
static int spawn_helper(char** argv, int out_fd, int in_fd, int res_fd, pid_t* pid_out)
{
    posix_spawn_file_actions_t fa;
    posix_spawnattr_t attr;
    posix_spawn_file_actions_init(&fa);
    posix_spawnattr_init(&attr);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_adddup2(&fa, out_fd, 3);
    if (in_fd >= 0)
        posix_spawn_file_actions_adddup2(&fa, in_fd, 4);
    if (res_fd >= 0)
        posix_spawn_file_actions_adddup2(&fa, res_fd, 5);
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 34))
    /* other threads' descriptors (outputs being written) stay out of the helper */
    posix_spawn_file_actions_addclosefrom_np(&fa, 6);
#endif
    sigset_t none, all;
    sigemptyset(&none);
    sigfillset(&all);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setsigdefault(&attr, &all);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
    /* the helper's environment: ours, with glibc's malloc in 2 MB pages (issue 13: OpenVDB's
     * trees and the result are written once; in 4 KB pages each first touch is a page
     * fault, ~30 us on a virtual machine, and a 256^3 torus paid 18700 of them: 0.62 s of
     * CPU, 0.42 s with the tunable), and under ASan the options below */
    static char tunable[] = "glibc.malloc.hugetlb=1";
    size_t env_count = 0;
    while (environ[env_count])
        ++env_count;
    char** envp = (char**)vb_malloc((env_count + 3) * sizeof(char*));
    char* tunables_text = NULL;
    if (envp) {
        size_t k = 0;
        const char* old_tunables = NULL;
        for (size_t e = 0; e < env_count; ++e) {
            if (!strncmp(environ[e], "GLIBC_TUNABLES=", 15))
                old_tunables = environ[e] + 15;
#if defined(__SANITIZE_ADDRESS__)
            else if (!strncmp(environ[e], "ASAN_OPTIONS=", 13))
                continue;
#endif
            else
                envp[k++] = environ[e];
        }
        /* a hugetlb setting the user chose stands */
        const int keep = old_tunables && strstr(old_tunables, "glibc.malloc.hugetlb=");
        const size_t len = 15 + (old_tunables ? strlen(old_tunables) + 1 : 0) + sizeof(tunable);
        if ((tunables_text = (char*)vb_malloc(len)) != NULL) {
            if (keep)
                snprintf(tunables_text, len, "GLIBC_TUNABLES=%s", old_tunables);
            else
                snprintf(tunables_text, len, "GLIBC_TUNABLES=%s%s%s", old_tunables ? old_tunables : "",
                         old_tunables && *old_tunables ? ":" : "", tunable);
            envp[k++] = tunables_text;
        }
#if defined(__SANITIZE_ADDRESS__)
        /* an ASan build (make asan): a crash or an oversized allocation on a corrupt file must
         * reach this process as a signal or a failed allocation, as in a release build, not as
         * ASan's report and exit 1 */
        static char asan_options[] =
            "ASAN_OPTIONS=allocator_may_return_null=1:handle_segv=0:handle_sigbus=0:"
            "handle_abort=0:handle_sigfpe=0:handle_sigill=0:detect_leaks=0";
        envp[k++] = asan_options;
#endif
        envp[k] = NULL;
    }
    pid_t pid = 0;
    int rc = posix_spawn(&pid, g_helper, &fa, &attr, argv, envp ? envp : environ);
    vb_free(envp);
    vb_free(tunables_text);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
    *pid_out = pid;
    return rc;
}

/* The result of the running helper pid: data sent on in_fd0 first (>= 0), then its result
 * read from out_fd0 (or pulled, or from the memfd res_fd), and its exit status.  Closes
 * out_fd0, in_fd0 and res_fd. */
static vb_result collect(pid_t pid, int out_fd0, int in_fd0, int res_fd, const void* data, size_t size,
                         const char* name, run* x, vb_error* err)
{
    /* the helper reads all of its input before it writes: no deadlock; a helper that dies
     * early makes send fail (EPIPE), and waitpid tells why */
    if (in_fd0 >= 0) {
        (void)send_all(in_fd0, data, size);
        close(in_fd0);
    }
    /* the first bytes: the helper's pull offer, or the start of its result on the socket */
    uint8_t head[PULL_OFFER_BYTES];
    size_t head_bytes = 0;
    while (head_bytes < sizeof(head)) {
        ssize_t n = recv(out_fd0, head + head_bytes, sizeof(head) - head_bytes, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            break;
        head_bytes += (size_t)n;
    }
    int received = 0;
    const int direct = head_bytes == sizeof(head) && !memcmp(head, kPull2, sizeof(kPull2));
    uint8_t more[PULL2_MORE_BYTES];
    size_t more_bytes = 0;
    while (direct && more_bytes < sizeof(more)) {
        ssize_t n = recv(out_fd0, more + more_bytes, sizeof(more) - more_bytes, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            break;
        more_bytes += (size_t)n;
    }
    if (direct && more_bytes < sizeof(more))
        head_bytes = 0; /* the helper is gone: waitpid tells why */
    if (head_bytes == sizeof(head) && (direct || !memcmp(head, kPull, sizeof(kPull)))) {
        const int pulled = direct ? pull_direct(pid, head, more, x) : pull_result(pid, head, x);
        /* over the budget: the helper sends it the other way, where the same check fails */
        const char reply = pulled > 0 ? 'K' : 'F';
        (void)send(out_fd0, &reply, 1, MSG_NOSIGNAL);
        head_bytes = 0;
        if (pulled > 0) {
            char drain[64]; /* nothing more comes: wait for the helper to close its end */
            ssize_t n;
            while ((n = recv(out_fd0, drain, sizeof(drain), 0)) > 0 || (n < 0 && errno == EINTR))
                ;
            received = 1;
        }
    }
    if (head_bytes) { /* the stream's first bytes */
        x->cap = 1u << 16;
        if (!(x->buf = (uint8_t*)vb_malloc(x->cap))) {
            received = 0;
            head_bytes = 0;
        } else {
            memcpy(x->buf, head, head_bytes);
            x->size = head_bytes;
        }
    }
    if (!x->pulled)
        received = receive_all(out_fd0, x);
    const int receive_errno = errno;
    close(out_fd0);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR) {
            run_free(x);
            if (res_fd >= 0)
                close(res_fd);
            return vb_error_set(err, VB_E_IO, "%s: lost the OpenVDB reader: %s", name, strerror(errno));
        }
    }
    /* nothing on the socket from a helper that exited: its result is in the memfd */
    const int mapped = received > 0 && x->size == 0 && WIFEXITED(status) ? map_result(res_fd, x) : 0;
    if (mapped <= 0 && res_fd >= 0)
        close(res_fd);
    if (mapped < 0) {
        run_free(x);
        return vb_error_set(err, VB_E_LIMIT,
                            "%s: out of memory receiving the grids from the OpenVDB reader (--max-memory)", name);
    }
    if (received <= 0 && !(WIFSIGNALED(status) && is_crash(WTERMSIG(status)))) {
        /* we stopped reading: the helper died of SIGPIPE, not of the file */
        run_free(x);
        if (received < 0)
            return vb_error_set(err, VB_E_IO, "%s: lost the OpenVDB reader's result: %s", name,
                                strerror(receive_errno));
        return vb_error_set(err, VB_E_LIMIT,
                            "%s: out of memory receiving the grids from the OpenVDB reader "
                            "(--max-memory)",
                            name);
    }
    if (WIFSIGNALED(status)) {
        run_free(x);
        const int sig = WTERMSIG(status);
        if (is_crash(sig))
            return vb_error_set(err, VB_E_INPUT, "%s: corrupt OpenVDB file (the reader crashed: signal %d, %s)", name,
                                sig, strsignal(sig));
        if (sig == SIGKILL)
            return vb_error_set(err, VB_E_NOMEM, "%s: the OpenVDB reader was killed (signal 9: out of memory?)", name);
        return vb_error_set(err, VB_E_IO, "%s: the OpenVDB reader was stopped by signal %d (%s)", name, sig,
                            strsignal(sig));
    }
    if (x->size == 0) {
        const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        run_free(x);
        if (code == vb_result_exit_code(VB_E_NOMEM)) /* its terminate guard (io_terminate.cpp) */
            return vb_error_set(err, VB_E_NOMEM,
                                "%s: out of memory in the OpenVDB reader (loading OpenVDB, or on a library thread)",
                                name);
        return vb_error_set(err, VB_E_INPUT, "%s: corrupt OpenVDB file (the reader exited with status %d, no result)",
                            name, code);
    }
    /* a complete result: magic, code, message, ..., end marker last */
    x->rd.p = x->buf;
    x->rd.left = x->size;
    x->rd.ok = 1;
    char magic[8];
    int32_t code = 0;
    uint32_t msg_bytes = 0;
    get(&x->rd, magic, 8);
    get(&x->rd, &code, 4);
    get(&x->rd, &msg_bytes, 4);
    const int framed = x->rd.ok && !memcmp(magic, kMagic, 8) && x->size >= 8 &&
                       !memcmp(x->buf + x->size - 8, kEnd, 8) && x->rd.left >= 8 && msg_bytes <= x->rd.left - 8 &&
                       code >= 0 && code < VB_RESULT_COUNT;
    if (!framed) { /* a complete result stands even if the exit status does not (LSan at exit) */
        const int ex = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        run_free(x);
        return vb_error_set(err, VB_E_INPUT,
                            "%s: corrupt OpenVDB file (the reader exited with status %d, no complete result)", name,
                            ex);
    }
    x->rd.left -= 8; /* the end marker */
    if (code != VB_OK) {
        char msg[sizeof(err->msg)];
        const size_t n = msg_bytes < sizeof(msg) - 1 ? msg_bytes : sizeof(msg) - 1;
        get(&x->rd, msg, n);
        msg[n] = 0;
        for (size_t i = 0; i < n; ++i)
            if (msg[i] == '\n' || msg[i] == '\r' || msg[i] == 0)
                msg[i] = ' ';
        run_free(x);
        return vb_error_set(err, (vb_result)code, "%s", n ? msg : "unknown error in the OpenVDB reader");
    }
    x->rd.p += msg_bytes;
    x->rd.left -= msg_bytes;
    return VB_OK;
}

/* Runs the helper on (kind, path, arg) and reads its result; on VB_OK x->rd is at the
 * payload.  Every failure of the helper itself becomes a message naming `name`. */
static vb_result run_helper(const char* kind, const char* path, const char* name, unsigned long long arg,
                            const void* data, size_t size, run* x, vb_error* err)
{
    memset(x, 0, sizeof(*x));
    x->memfd = -1;
    int out_fd[2] = {-1, -1}, in_fd[2] = {-1, -1}; /* [0] ours, [1] the helper's */
    if (!path)                                     /* the input bytes: a memfd when one can hold them */
        in_fd[1] = input_memfd(data, size);
    if (!socket_pair(out_fd) || (!path && in_fd[1] < 0 && !socket_pair(in_fd))) {
        int e = errno;
        for (int i = 0; i < 2; ++i) {
            if (out_fd[i] >= 0)
                close(out_fd[i]);
            if (in_fd[i] >= 0)
                close(in_fd[i]);
        }
        return vb_error_set(err, VB_E_IO, "%s: cannot connect to the OpenVDB reader: %s", name, strerror(e));
    }
    /* the result: a memfd the helper sizes and fills (none: the socket) */
    const int res_fd = high_fd(memfd_create("volbake-vdb-result", MFD_CLOEXEC));
    char arg_text[32];
    snprintf(arg_text, sizeof(arg_text), "%llu", arg);
    /* execve takes char*: writable copies */
    char exe_name[] = "volbake", command[] = VB_VDB_HELPER_COMMAND, kind_text[16];
    snprintf(kind_text, sizeof(kind_text), "%s", kind);
    const char* target = path ? path : name;
    char* target_text = (char*)vb_malloc(strlen(target) + 1);
    if (!target_text) {
        for (int i = 0; i < 2; ++i) {
            close(out_fd[i]);
            if (in_fd[i] >= 0)
                close(in_fd[i]);
        }
        if (res_fd >= 0)
            close(res_fd);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", name);
    }
    memcpy(target_text, target, strlen(target) + 1);
    char limit_text[32], used_text[32], source_text[128];
    snprintf(limit_text, sizeof(limit_text), "%llu", (unsigned long long)vb_budget_limit());
    snprintf(used_text, sizeof(used_text), "%llu", (unsigned long long)vb_budget_used());
    snprintf(source_text, sizeof(source_text), "%s", vb_budget_source());
    char* argv[] = {exe_name, command, kind_text, target_text, arg_text, limit_text, used_text, source_text, NULL};

    pid_t pid = 0;
    int rc = spawn_helper(argv, out_fd[1], in_fd[1], res_fd, &pid);
    vb_free(target_text);
    close(out_fd[1]);
    if (in_fd[1] >= 0)
        close(in_fd[1]);
    if (rc != 0) {
        close(out_fd[0]);
        if (in_fd[0] >= 0)
            close(in_fd[0]);
        if (res_fd >= 0)
            close(res_fd);
        return vb_error_set(err, rc == ENOMEM || rc == EAGAIN ? VB_E_NOMEM : VB_E_IO,
                            "%s: cannot start the OpenVDB reader (%s): %s", name, g_helper, strerror(rc));
    }
    return collect(pid, out_fd[0], in_fd[0], res_fd, data, size, name, x, err);
}

/* ------------------------------------------------------------------ a reader started ahead
 * Issue 13: the helper pays ~130 ms of CPU before it can parse (the dynamic loader
 * relocating OpenVDB, TBB and Boost, bound now, then openvdb::initialize).  A bake starts
 * it before it reads its inputs (vb_vdb_reader_start): the helper (kind "prestart") loads
 * and initialises OpenVDB on the other core while the parent reads the grid's bytes and
 * the mesh, then waits on fd 3 for the go:
 *   "VBVDBG1\n", uint64 budget limit, uint64 budget used, uint32 source bytes, source
 * sent once the grid's bytes are in its input memfd (fd 4); from there it is the
 * veuv-memory run above, with the budget the parent has at the go, as a helper started
 * there.  The go is given as soon as the bytes are read (vb_vdb_reader_send: the bake,
 * before it parses the mesh), so the helper parses on the other core while the parent
 * parses the mesh; the read collects (a bake's budget holds no volume before the read,
 * so the helper's checks are those of a go given at the read).  An unused reader (the bake failed before its read) is killed and reaped: no
 * process is left, and no file (memfds only).  When the go cannot be given (the helper
 * died, the bytes do not fit a memfd), the read starts a helper of its own, as without a
 * reader: the same outcomes and messages. */
struct vb_vdb_reader {
    pid_t pid;
    int sock;      /* our end of its fd 3 */
    int in_fd;     /* its input memfd (fd 4) */
    int res_fd;    /* its result memfd (fd 5), or -1 */
    char* name;    /* the name given to vb_vdb_reader_start (its messages') */
    int load_here; /* this process loads the OpenVDB module too, while the helper parses */
    int sent;      /* vb_vdb_reader_send: 1 the go is given, -1 it could not be, 0 not yet */
    const void* sent_data;
    size_t sent_size;
};

/* vb_vdb_reader_start's load_here: the module this process needs anyway (a bake to .vdb
 * writes with it) loaded on a thread of its own while this one waits for the helper
 * (issue 13: ~130 ms of the write moved under the helper's parse); joined before the read
 * returns, so no thread outlives it.  A failure to load is met, and reported, again where
 * the module is used. */
static void* preload_thread(void* unused)
{
    (void)unused;
    vb__vdb_preload();
    return NULL;
}

void vb_vdb_reader_cancel(vb_vdb_reader* p)
{
    if (!p)
        return;
    if (p->pid > 0) {
        kill(p->pid, SIGKILL); /* our own child: it loaded OpenVDB, and parsed at most what it was sent */
        while (waitpid(p->pid, NULL, 0) < 0 && errno == EINTR)
            ;
        vb__vdb_debug_mark("parent", "reaped");
    }
    if (p->sock >= 0)
        close(p->sock);
    if (p->in_fd >= 0)
        close(p->in_fd);
    if (p->res_fd >= 0)
        close(p->res_fd);
    vb_free(p->name);
    vb_free(p);
}

vb_vdb_reader* vb_vdb_reader_start(const char* name, int load_here)
{
    if (!g_helper || !name)
        return NULL;
    vb_vdb_reader* p = (vb_vdb_reader*)vb_calloc(1, sizeof(*p));
    if (!p)
        return NULL;
    p->sock = p->in_fd = p->res_fd = -1;
    const size_t len = strlen(name) + 1;
    int out_fd[2] = {-1, -1};
    if (!(p->name = (char*)vb_malloc(len)) || !socket_pair(out_fd) ||
        (p->in_fd = high_fd(memfd_create("volbake-vdb-input", MFD_CLOEXEC))) < 0) {
        if (out_fd[0] >= 0)
            close(out_fd[0]), close(out_fd[1]);
        vb_vdb_reader_cancel(p);
        return NULL;
    }
    memcpy(p->name, name, len);
    p->load_here = load_here;
    p->sock = out_fd[0];
    p->res_fd = high_fd(memfd_create("volbake-vdb-result", MFD_CLOEXEC));
    char exe_name[] = "volbake", command[] = VB_VDB_HELPER_COMMAND, kind[] = "prestart", zero[] = "0",
         source[] = "prestart";
    char* argv[] = {exe_name, command, kind, p->name, zero, zero, zero, source, NULL};
    vb__vdb_debug_mark("parent", "prestart");
    const int rc = spawn_helper(argv, out_fd[1], p->in_fd, p->res_fd, &p->pid);
    close(out_fd[1]);
    if (rc != 0) {
        p->pid = 0;
        vb_vdb_reader_cancel(p);
        return NULL;
    }
    return p;
}

/* 1: the bytes are in the reader's input memfd and it has its go; 0: it cannot take them */
static int reader_go(vb_vdb_reader* p, const void* data, size_t size)
{
    struct rlimit fs; /* a memfd is a file to RLIMIT_FSIZE (input_memfd) */
    if (getrlimit(RLIMIT_FSIZE, &fs) != 0 || (fs.rlim_cur != RLIM_INFINITY && (uint64_t)fs.rlim_cur < size))
        return 0;
    const uint8_t* b = (const uint8_t*)data;
    for (size_t left = size; left;) {
        ssize_t n = write(p->in_fd, b, left > (1u << 30) ? (1u << 30) : left);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return 0;
        b += n;
        left -= (size_t)n;
    }
    uint8_t go[8 + 8 + 8 + 4 + 128];
    const uint64_t limit = vb_budget_limit(), used = vb_budget_used();
    const char* source = vb_budget_source();
    uint32_t source_bytes = source ? (uint32_t)strlen(source) : 0;
    if (source_bytes > 127)
        source_bytes = 127;
    memcpy(go, kGo, 8);
    memcpy(go + 8, &limit, 8);
    memcpy(go + 16, &used, 8);
    memcpy(go + 24, &source_bytes, 4);
    if (source_bytes)
        memcpy(go + 28, source, source_bytes);
    return send_all(p->sock, go, 28 + source_bytes);
}

void vb_vdb_reader_send(vb_vdb_reader* p, const void* data, size_t size)
{
    if (!p || p->sent)
        return;
    p->sent = reader_go(p, data, size) ? 1 : -1;
    p->sent_data = data;
    p->sent_size = size;
    if (p->sent == 1) {
        close(p->in_fd); /* the helper has its own */
        p->in_fd = -1;
        vb__vdb_debug_mark("parent", "go");
    }
}

static vb_result bad_result(run* x, const char* name, vb_error* err)
{
    run_free(x);
    return vb_error_set(err, VB_E_INPUT, "%s: corrupt OpenVDB file (the reader's result is inconsistent)", name);
}

/* The volume of a result at x's reader into *out (VB_OK), else an error with x freed.
 * last: the volume ends the result (its bytes must be all that is left), and x is freed
 * before the bricks are sorted (the result and the grid are not both held longer). */
static vb_result take_volume(run* x, const char* name, int last, vb_volume** out, vb_vdb_info* info, vb_error* err)
{
    vb_affine xform;
    vb_vdb_info got;
    get(&x->rd, &xform, sizeof(xform));
    get(&x->rd, &got, sizeof(got));
    const uint64_t n = get_u64(&x->rd);
    got.uv_source[sizeof(got.uv_source) - 1] = 0;
    got.zone_source[sizeof(got.zone_source) - 1] = 0;
    if (x->direct) { /* pulled brick by brick (pull_direct): the head's count must match */
        if (!x->rd.ok || x->rd.left || n != vb_volume_brick_count(x->direct))
            return bad_result(x, name, err);
        vb_volume* vol = x->direct;
        x->direct = NULL;
        run_free(x);
        vb_volume_sort_bricks(vol);
        vb__vdb_debug_mark("parent", "bricks");
        if (info)
            *info = got;
        *out = vol;
        return VB_OK;
    }
    const size_t brick_bytes = 3 * sizeof(int32_t) + 3 * VB_BRICK_TEXELS * 4;
    if (!x->rd.ok || n > x->rd.left / brick_bytes || (last && n * brick_bytes != x->rd.left))
        return bad_result(x, name, err);
    vb_volume* vol = NULL;
    vb_result r = vb_volume_create(&xform, &vol, err);
    if (r != VB_OK) {
        run_free(x);
        return r;
    }
    if (!vb__volume_reserve(vol, (size_t)n)) { /* one block, in 2 MB pages where possible */
        vb_volume_free(vol);
        run_free(x);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory reading the grid", name);
    }
    for (uint64_t i = 0; i < n; ++i) {
        int32_t o[3];
        get(&x->rd, o, sizeof(o));
        if ((o[0] | o[1] | o[2]) & (VB_BRICK_DIM - 1) || vb_volume_brick_find(vol, o[0], o[1], o[2])) {
            vb_volume_free(vol);
            return bad_result(x, name, err);
        }
        vb_brick* b = vb_volume_brick_at(vol, o[0], o[1], o[2], 1);
        if (!b) {
            vb_volume_free(vol);
            run_free(x);
            return vb_error_set(err, VB_E_NOMEM, "%s: out of memory reading the grid", name);
        }
        get(&x->rd, b->u, sizeof(b->u));
        get(&x->rd, b->v, sizeof(b->v));
        get(&x->rd, b->zone, sizeof(b->zone));
        run_consumed(x);
    }
    if (last)
        run_free(x);
    vb_volume_sort_bricks(vol);
    vb__vdb_debug_mark("parent", "bricks");
    if (info)
        *info = got;
    *out = vol;
    return VB_OK;
}

/* The texture (and its key/values when kv_out) of a result at x's reader: VB_OK, else an
 * error with x freed.  The caller checks that nothing is left. */
static vb_result take_texture(run* x, const char* path, vb_texture** out, char** kv_out, vb_error* err)
{
    vb_texture* t = (vb_texture*)vb_calloc(1, sizeof(vb_texture));
    if (!t) {
        run_free(x);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    }
    int32_t format = 0;
    get(&x->rd, &format, sizeof(format));
    get(&x->rd, t->dims, sizeof(t->dims));
    get(&x->rd, t->index_min, sizeof(t->index_min));
    get(&x->rd, &t->index_to_world, sizeof(t->index_to_world));
    get(&x->rd, t->world_to_texture, sizeof(t->world_to_texture));
    const uint64_t bytes = get_u64(&x->rd);
    const vb_format_info* fi = x->rd.ok && format >= 0 ? vb_format_get((vb_format)format) : NULL;
    uint64_t want = fi ? fi->bytes : 0;
    for (int a = 0; a < 3 && want; ++a)
        want = t->dims[a] && want <= UINT64_MAX / t->dims[a] ? want * t->dims[a] : 0;
    /* the in-process reader's checks, again on what came back (a helper gone wrong) */
    if (!fi || !want || want != bytes || bytes > x->rd.left || vb_world_to_texture_problem(t->world_to_texture)) {
        vb_texture_free(t);
        return bad_result(x, path, err);
    }
    t->format = (vb_format)format;
    t->data_bytes = (size_t)bytes;
    t->data = (uint8_t*)vb_malloc((size_t)bytes);
    if (!t->data) {
        vb_texture_free(t);
        run_free(x);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory for %llu texels", path,
                            (unsigned long long)(bytes / fi->bytes));
    }
    get(&x->rd, t->data, (size_t)bytes);
    char* kv = NULL;
    get_text(&x->rd, &kv);
    if (!x->rd.ok) {
        vb_free(kv);
        vb_texture_free(t);
        return bad_result(x, path, err);
    }
    if (kv_out)
        *kv_out = kv;
    else
        vb_free(kv);
    *out = t;
    return VB_OK;
}

/* The description of a result at x's reader: VB_OK, else an error with x freed.  The
 * caller checks that nothing is left. */
static vb_result take_desc(run* x, const char* path, vb_vdb_desc** out, vb_error* err)
{
    vb_vdb_desc* d = (vb_vdb_desc*)vb_calloc(1, sizeof(vb_vdb_desc));
    if (!d) {
        run_free(x);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    }
    get(&x->rd, &d->file_version, sizeof(d->file_version));
    get(&x->rd, &d->library_major, sizeof(d->library_major));
    get(&x->rd, &d->library_minor, sizeof(d->library_minor));
    get(&x->rd, d->uuid, sizeof(d->uuid));
    d->uuid[sizeof(d->uuid) - 1] = 0;
    const uint64_t n = get_u64(&x->rd);
    if (!x->rd.ok || n > x->rd.left / (sizeof(vb_vdb_grid_desc) + 8)) {
        vb_vdb_desc_free(d);
        return bad_result(x, path, err);
    }
    if (n && !(d->grids = (vb_vdb_grid_desc*)vb_calloc((size_t)n, sizeof(vb_vdb_grid_desc)))) {
        vb_vdb_desc_free(d);
        run_free(x);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    }
    for (uint64_t i = 0; i < n && x->rd.ok; ++i) {
        vb_vdb_grid_desc* g = &d->grids[d->grid_count++];
        get(&x->rd, g, sizeof(*g));
        g->metadata = NULL;
        g->name[sizeof(g->name) - 1] = 0;
        g->type[sizeof(g->type) - 1] = 0;
        g->value_type[sizeof(g->value_type) - 1] = 0;
        g->grid_class[sizeof(g->grid_class) - 1] = 0;
        g->vector_type[sizeof(g->vector_type) - 1] = 0;
        g->map_type[sizeof(g->map_type) - 1] = 0;
        get_text(&x->rd, &g->metadata);
    }
    get_text(&x->rd, &d->metadata);
    if (!x->rd.ok) {
        vb_vdb_desc_free(d);
        return bad_result(x, path, err);
    }
    *out = d;
    return VB_OK;
}

vb_result vb__vdb_isolated_veuv(vb_vdb_reader* pre, const char* path, const void* data, size_t size, const char* name,
                                vb_volume** out, vb_vdb_info* info, vb_error* err)
{
    *out = NULL;
    if (info)
        memset(info, 0, sizeof(*info));
    if (!name)
        name = path ? path : "(memory)";
    run x;
    vb_result r;
    vb__vdb_debug_mark("parent", "read");
    if (pre && !pre->sent && !path && !strcmp(pre->name, name))
        vb_vdb_reader_send(pre, data, size);
    if (pre && pre->sent == 1 && !path && !strcmp(pre->name, name) && pre->sent_data == data &&
        pre->sent_size == size) {
        memset(&x, 0, sizeof(x));
        x.memfd = -1;
        pthread_t loader;
        const int loading = pre->load_here && pthread_create(&loader, NULL, preload_thread, NULL) == 0;
        r = collect(pre->pid, pre->sock, -1, pre->res_fd, NULL, 0, name, &x, err);
        if (loading) {
            pthread_join(loader, NULL);
            vb__vdb_debug_mark("parent", "loaded");
        }
        vb_free(pre->name);
        vb_free(pre);
    } else {
        vb_vdb_reader_cancel(pre);
        vb__vdb_debug_mark("parent", "spawn");
        r = run_helper(path ? "veuv" : "veuv-memory", path, name, 0, data, size, &x, err);
    }
    vb__vdb_debug_mark("parent", "collected");
    if (r != VB_OK)
        return r;
    if ((r = take_volume(&x, name, 1, out, info, err)) != VB_OK)
        return r;
    run_free(&x);
    return VB_OK;
}

vb_result vb__vdb_isolated_tangents(const char* path, uint64_t max_texels, vb_texture** out, char** kv_out,
                                    vb_error* err)
{
    *out = NULL;
    if (kv_out)
        *kv_out = NULL;
    if (max_texels > (UINT64_MAX >> 2))
        max_texels = UINT64_MAX >> 2;
    run x;
    vb_result r =
        run_helper("tangents", path, path, (unsigned long long)(max_texels << 1 | (kv_out ? 1 : 0)), NULL, 0, &x, err);
    if (r != VB_OK)
        return r;
    if ((r = take_texture(&x, path, out, kv_out, err)) != VB_OK)
        return r;
    if (!x.rd.ok || x.rd.left) {
        vb_texture_free(*out);
        *out = NULL;
        if (kv_out) {
            vb_free(*kv_out);
            *kv_out = NULL;
        }
        return bad_result(&x, path, err);
    }
    run_free(&x);
    return VB_OK;
}

vb_result vb__vdb_isolated_describe(const char* path, vb_vdb_desc** out, vb_error* err)
{
    *out = NULL;
    run x;
    vb_result r = run_helper("describe", path, path, 0, NULL, 0, &x, err);
    if (r != VB_OK)
        return r;
    if ((r = take_desc(&x, path, out, err)) != VB_OK)
        return r;
    if (!x.rd.ok || x.rd.left) {
        vb_vdb_desc_free(*out);
        *out = NULL;
        return bad_result(&x, path, err);
    }
    run_free(&x);
    return VB_OK;
}

vb_result vb__vdb_isolated_whole(const char* path, uint64_t max_texels, vb_vdb_desc** desc, vb_volume** vol,
                                 vb_vdb_info* info, vb_texture** tex, vb_error* err)
{
    *desc = NULL;
    *vol = NULL;
    *tex = NULL;
    if (max_texels > (UINT64_MAX >> 2))
        max_texels = UINT64_MAX >> 2;
    run x;
    vb_result r = run_helper("whole", path, path, (unsigned long long)max_texels, NULL, 0, &x, err);
    if (r != VB_OK)
        return r;
    if ((r = take_desc(&x, path, desc, err)) != VB_OK)
        return r;
    if (get_u64(&x.rd) == 1 && x.rd.ok)
        r = take_volume(&x, path, 0, vol, info, err);
    if (r == VB_OK && get_u64(&x.rd) == 1 && x.rd.ok)
        r = take_texture(&x, path, tex, NULL, err);
    if (r == VB_OK && (!x.rd.ok || x.rd.left))
        r = bad_result(&x, path, err);
    run_free(&x);
    if (r != VB_OK) {
        vb_vdb_desc_free(*desc);
        vb_volume_free(*vol);
        vb_texture_free(*tex);
        *desc = NULL;
        *vol = NULL;
        *tex = NULL;
    }
    return r;
}
