/* This file is part of volbake; see vb.h for version/license details */
/* libFuzzer target: the OpenVDB readers (the input is the whole .vdb file).
 * vb_vdb_read_veuv_memory on every input.  Inputs that name a tangent grid (they contain
 * "tangent" or "handedness": a grid name is stored as text) are also written to a
 * private temporary directory and read by the path-only readers of volbake's outputs,
 * vb_vdb_read_tangents and vb_vdb_describe (`volbake info`).
 * Known: OpenVDB 10 itself trusts the chunk sizes of compressed data; see README.md. */
#define _POSIX_C_SOURCE 200809L
#include "vb.h"

#include <dirent.h>
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

static void require(int ok)
{
    if (!ok)
        abort();
}

static char g_dir[256];
static char g_path[300];

static void cleanup(void)
{
    unlink(g_path);
    rmdir(g_dir);
}

/* The directories of processes that died without running atexit (a crash, a fork-mode
 * job) carry their pid: remove those whose process is gone. */
static void sweep(const char* tmp)
{
    static const char prefix[] = "volbake-fuzz-vdb.";
    static const char* const files[] = {"in.vdb"};
    DIR* d = opendir(tmp);
    for (struct dirent* e; d && (e = readdir(d)) != NULL;) {
        char* end;
        if (strncmp(e->d_name, prefix, sizeof(prefix) - 1) != 0)
            continue;
        long pid = strtol(e->d_name + sizeof(prefix) - 1, &end, 10);
        if (pid <= 0 || *end != '.' || kill((pid_t)pid, 0) == 0 || errno != ESRCH)
            continue;
        char path[512];
        for (size_t i = 0; i < sizeof(files) / sizeof(files[0]); ++i) {
            snprintf(path, sizeof(path), "%s/%s/%s", tmp, e->d_name, files[i]);
            unlink(path);
        }
        snprintf(path, sizeof(path), "%s/%s", tmp, e->d_name);
        rmdir(path);
    }
    if (d)
        closedir(d);
}

static void make_dir(void)
{
    if (g_dir[0])
        return;
    /* tmpfs if there is one: rewriting files on a disk (ext4 with discard) was 25x slower here */
    const char* tmp = getenv("TMPDIR");
    if (!tmp || !*tmp)
        tmp = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    sweep(tmp);
    snprintf(g_dir, sizeof(g_dir), "%s/volbake-fuzz-vdb.%ld.XXXXXX", tmp, (long)getpid());
    if (!mkdtemp(g_dir)) {
        perror("fuzz_vdb: mkdtemp");
        abort(); /* not a finding: the harness cannot run */
    }
    snprintf(g_path, sizeof(g_path), "%s/in.vdb", g_dir);
    atexit(cleanup);
}

static int contains(const uint8_t* data, size_t size, const char* word)
{
    const size_t n = strlen(word);
    for (size_t i = 0; i + n <= size; ++i)
        if (data[i] == (uint8_t)word[0] && !memcmp(data + i, word, n))
            return 1;
    return 0;
}

static void read_veuv(const uint8_t* data, size_t size)
{
    static char sentinel_byte; /* vb_volume is opaque: any non-NULL address */
    vb_volume* const sentinel = (vb_volume*)(void*)&sentinel_byte;
    vb_volume* vol = sentinel;
    vb_vdb_info info;
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_vdb_read_veuv_memory(data, size, "fuzz.vdb", &vol, &info, &err);
    require((unsigned)r < VB_RESULT_COUNT);
    if (r != VB_OK) {
        require(vol == NULL && err.code != VB_OK && err.msg[0] != 0);
        return;
    }
    require(vol != NULL && vol != sentinel);
    vb_volume_stats st;
    vb_volume_compute_stats(vol, &st);
    (void)vb_volume_drop_invalid(vol);
    vb_volume_free(vol);
}

static void read_path(const uint8_t* data, size_t size)
{
    make_dir();
    FILE* f = fopen(g_path, "wb");
    if (!f || (size && fwrite(data, 1, size, f) != size) || fclose(f) != 0) {
        perror(g_path);
        abort();
    }

    static vb_texture tex_sentinel;
    vb_texture* tex = &tex_sentinel;
    char* kv = NULL;
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_vdb_read_tangents(g_path, (uint64_t)1 << 22, &tex, &kv, &err);
    if (r == VB_OK) {
        const vb_format_info* fi = vb_format_get(tex->format);
        require(tex != &tex_sentinel && fi && kv);
        require((uint64_t)tex->dims[0] * tex->dims[1] * tex->dims[2] * fi->bytes == (uint64_t)tex->data_bytes);
        vb_texture_free(tex);
        vb_free(kv);
    } else {
        require(tex == NULL && kv == NULL && err.code != VB_OK);
    }

    vb_vdb_desc* desc = NULL;
    vb_error err2 = {VB_OK, {0}};
    if (vb_vdb_describe(g_path, &desc, &err2) == VB_OK)
        vb_vdb_desc_free(desc);
    else
        require(desc == NULL && err2.code != VB_OK);
}

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    read_veuv(data, size);
    if (contains(data, size, "tangent") || contains(data, size, "handedness"))
        read_path(data, size);
    return 0;
}
