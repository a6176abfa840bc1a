/* This file is part of volbake; see vb.h for version/license details */
/* Replays inputs through a fuzz target without libFuzzer (make fuzz-replay, make test):
 *   replay [--isolate] PATH...
 * Each PATH is a file, or a directory whose regular files (not those starting with '.',
 * such as .gitkeep) are read in sorted (strcmp) order.  Every input goes to
 * LLVMFuzzerTestOneInput once; a finding aborts the process (or a sanitizer reports it).
 * Prints "replay: N inputs" and exits 0; 2 when a path cannot be read. */
#define _POSIX_C_SOURCE 200809L
#include "vb.h"

#include <dirent.h>
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

static int run_file(const char* path, size_t* count)
{
    FILE* f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "replay: %s: %s\n", path, strerror(errno));
        return 0;
    }
    size_t cap = 4096, n = 0;
    uint8_t* buf = (uint8_t*)malloc(cap);
    for (;;) {
        if (!buf) {
            fclose(f);
            fprintf(stderr, "replay: %s: out of memory\n", path);
            return 0;
        }
        n += fread(buf + n, 1, cap - n, f);
        if (n < cap)
            break;
        uint8_t* bigger = (uint8_t*)realloc(buf, cap * 2);
        if (!bigger)
            free(buf);
        buf = bigger;
        cap *= 2;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        fprintf(stderr, "replay: %s: read error\n", path);
        return 0;
    }
    /* an exact-size copy: ASan then sees a read past the input's end */
    uint8_t* exact = (uint8_t*)malloc(n ? n : 1);
    if (!exact) {
        free(buf);
        fprintf(stderr, "replay: %s: out of memory\n", path);
        return 0;
    }
    memcpy(exact, buf, n);
    free(buf);
    if (getenv("REPLAY_VERBOSE"))
        fprintf(stderr, "replay: %s (%zu bytes)\n", path, n);
    LLVMFuzzerTestOneInput(exact, n);
    free(exact);
    ++*count;
    return 1;
}

static int cmp_names(const void* a, const void* b) { return strcmp(*(char* const*)a, *(char* const*)b); }

static int run_dir(const char* dir, size_t* count)
{
    DIR* d = opendir(dir);
    if (!d) {
        fprintf(stderr, "replay: %s: %s\n", dir, strerror(errno));
        return 0;
    }
    char** names = NULL;
    size_t n = 0, cap = 0;
    int ok = 1;
    for (struct dirent* e; ok && (e = readdir(d)) != NULL;) {
        if (e->d_name[0] == '.')
            continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 64;
            char** bigger = (char**)realloc(names, cap * sizeof(char*));
            if (!bigger) {
                ok = 0;
                break;
            }
            names = bigger;
        }
        size_t len = strlen(dir) + 1 + strlen(e->d_name) + 1;
        names[n] = (char*)malloc(len);
        if (!names[n]) {
            ok = 0;
            break;
        }
        snprintf(names[n++], len, "%s/%s", dir, e->d_name);
    }
    closedir(d);
    if (!ok)
        fprintf(stderr, "replay: %s: out of memory\n", dir);
    if (n)
        qsort(names, n, sizeof(char*), cmp_names);
    for (size_t i = 0; i < n; ++i) {
        struct stat st;
        if (ok && stat(names[i], &st) == 0 && S_ISREG(st.st_mode))
            ok = run_file(names[i], count);
        free(names[i]);
    }
    free(names);
    return ok;
}

int main(int argc, char** argv)
{
    size_t count = 0;
    int ok = 1;
    int first = 1;
    /* --isolate: the .vdb readers parse in a helper process, this binary again, as in the
     * CLI (inputs that crash OpenVDB itself, tests/fuzz/isolated/) */
    if (argc > 1 && !strcmp(argv[1], VB_VDB_HELPER_COMMAND))
        return vb_vdb_helper_main(argc - 1, argv + 1);
    if (argc > 1 && !strcmp(argv[1], "--isolate")) {
        vb_vdb_isolate("/proc/self/exe");
        first = 2;
    }
    for (int i = first; i < argc && ok; ++i) {
        struct stat st;
        if (stat(argv[i], &st) != 0) {
            fprintf(stderr, "replay: %s: %s\n", argv[i], strerror(errno));
            ok = 0;
        } else if (S_ISDIR(st.st_mode)) {
            ok = run_dir(argv[i], &count);
        } else {
            ok = run_file(argv[i], &count);
        }
    }
    printf("replay: %zu inputs\n", count);
    return ok ? 0 : 2;
}
