/* This file is part of volbake; see vb.h for version/license details */
/* libFuzzer target: the .raw + .json reader.  The readers take a path, so the input is
 * split and written to a private temporary directory (made once per process):
 *   bytes 0..3  n, little-endian: the length of the .json part (clamped to what is there)
 *   next n      IN.json
 *   the rest    IN.raw
 * (an input shorter than 4 bytes is all .json, with an empty .raw).  Then vb_raw_read,
 * vb_raw_read_report and vb_texture_read (which adds the volbake.tangent fallback) run
 * on IN.raw, and their contract is checked as in fuzz_ktx2.c. */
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
static char g_raw[300], g_json[300];

static void cleanup(void)
{
    unlink(g_raw);
    unlink(g_json);
    rmdir(g_dir);
}

/* The directories of processes that died without running atexit (a crash, a fork-mode
 * job) carry their pid: remove those whose process is gone. */
static void sweep(const char* tmp)
{
    static const char prefix[] = "volbake-fuzz-raw.";
    static const char* const files[] = {"in.raw", "in.json"};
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
    snprintf(g_dir, sizeof(g_dir), "%s/volbake-fuzz-raw.%ld.XXXXXX", tmp, (long)getpid());
    if (!mkdtemp(g_dir)) {
        perror("fuzz_raw: mkdtemp");
        abort(); /* not a finding: the harness cannot run */
    }
    snprintf(g_raw, sizeof(g_raw), "%s/in.raw", g_dir);
    snprintf(g_json, sizeof(g_json), "%s/in.json", g_dir);
    atexit(cleanup);
}

static void write_file(const char* path, const uint8_t* p, size_t n)
{
    FILE* f = fopen(path, "wb");
    if (!f || (n && fwrite(p, 1, n, f) != n) || fclose(f) != 0) {
        perror(path);
        abort();
    }
}

static unsigned touch(const uint8_t* p, size_t n)
{
    unsigned s = 0;
    for (size_t i = 0; i < n; ++i)
        s += p[i];
    return s;
}

static void check_texture(const vb_texture* tex)
{
    const vb_format_info* info = vb_format_get(tex->format);
    require(info != NULL && tex->data != NULL);
    require(tex->dims[0] && tex->dims[1] && tex->dims[2]);
    require((uint64_t)tex->dims[0] * tex->dims[1] * tex->dims[2] * info->bytes == (uint64_t)tex->data_bytes);
    volatile unsigned sink = touch(tex->data, tex->data_bytes);
    (void)sink;
    float t[4];
    vb_unpack_texel(tex->format, tex->data + tex->data_bytes - info->bytes, t);
}

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    make_dir();
    size_t json_len = size, skip = 0;
    if (size >= 4) {
        uint32_t n = (uint32_t)data[0] | (uint32_t)data[1] << 8 | (uint32_t)data[2] << 16 | (uint32_t)data[3] << 24;
        skip = 4;
        json_len = n < size - 4 ? n : size - 4;
    }
    write_file(g_json, data + skip, json_len);
    write_file(g_raw, data + skip + json_len, size - skip - json_len);

    static vb_texture sentinel;
    vb_texture* tex = &sentinel;
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_raw_read(g_raw, &tex, &err);
    require((unsigned)r < VB_RESULT_COUNT);
    if (r == VB_OK) {
        require(tex != NULL && tex != &sentinel);
        check_texture(tex);
        vb_texture_free(tex);
    } else {
        require(tex == NULL && err.code != VB_OK && err.msg[0] != 0);
    }

    char* kv = (char*)"sentinel";
    vb_error err2 = {VB_OK, {0}};
    r = vb_raw_read_report(g_raw, &kv, &err2);
    if (r == VB_OK) {
        require(kv != NULL);
        char buf[16];
        (void)vb_kv_lookup(kv, "volbake.tangent", buf, sizeof(buf));
        vb_free(kv);
    } else {
        require(kv == NULL && err2.code != VB_OK);
    }

    tex = &sentinel;
    kv = (char*)"sentinel";
    vb_error err3 = {VB_OK, {0}};
    r = vb_texture_read(g_raw, &tex, &kv, &err3);
    if (r == VB_OK) {
        require(tex != NULL && tex != &sentinel && kv != NULL);
        check_texture(tex);
        vb_texture_free(tex);
        vb_free(kv);
    } else {
        require(tex == NULL && kv == NULL && err3.code != VB_OK);
    }
    return 0;
}
