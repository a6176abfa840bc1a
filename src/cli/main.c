/* This file is part of volbake; see vb.h for version/license details */
/* volbake COMMAND [OPTIONS] ARGS: the command table dispatches and lists commands. */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"
#include "../core/vb_internal.h" /* vb__kernel_force */

#include <signal.h>
#include <stdlib.h>
#include <string.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

static const vb_command g_commands[] = {
    {"bake", cmd_bake, cmd_bake_usage, "bake a mesh's VEUV grid into a packed 3D tangent texture"},
    {"synth", cmd_synth, cmd_synth_usage, "write analytic test assets (glTF with exact TANGENT + VEUV grid)"},
    {"encode", cmd_encode, cmd_encode_usage, "build a VEUV grid from a mesh's own uvs"},
    {"eval", cmd_eval, cmd_eval_usage, "angular error of a baked texture sampled on the surface"},
    {"info", cmd_info, cmd_info_usage, "describe a volbake input or output"},
    {"diff", cmd_diff, cmd_diff_usage, "compare two tangent textures (angle statistics)"},
    {"bench", cmd_bench, cmd_bench_usage, "run time against error, with in-process baselines"},
};
#define COMMAND_COUNT (sizeof(g_commands) / sizeof(g_commands[0]))

static void usage(FILE* f)
{
    fprintf(f,
            "usage: volbake COMMAND [OPTIONS] ARGS\n"
            "       volbake help COMMAND | volbake COMMAND --help | volbake --version\n\n"
            "Commands:\n");
    for (size_t i = 0; i < COMMAND_COUNT; ++i)
        fprintf(f, "  %-8s %s\n", g_commands[i].name, g_commands[i].summary);
    fprintf(f, "  %-8s %s\n", "help", "show a command's options");
    fprintf(f,
            "\nExit status: 0 ok, 1 comparison failed, 2 usage, 3 invalid input, 4 I/O, 5 limit.\n"
            "See volbake(1).\n");
}

static const vb_command* find(const char* name)
{
    for (size_t i = 0; i < COMMAND_COUNT; ++i)
        if (!strcmp(g_commands[i].name, name))
            return &g_commands[i];
    return NULL;
}

int main(int argc, char** argv)
{
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    const char* cmd = argv[1];
    if (!strcmp(cmd, VB_VDB_HELPER_COMMAND)) /* internal: the isolated OpenVDB reader */
        return vb_vdb_helper_main(argc - 1, argv + 1);
    if (!strcmp(cmd, "--version") || !strcmp(cmd, "-V")) {
        printf("volbake %s\n", VB_VERSION_STRING);
        return 0;
    }
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(cmd, "help")) {
        if (argc < 3) {
            usage(stdout);
            return 0;
        }
        const vb_command* c = find(argv[2]);
        if (!c) {
            fprintf(stderr, "volbake: error: unknown command '%s'\n", argv[2]);
            usage(stderr);
            return 2;
        }
        c->usage(stdout);
        return 0;
    }
    const vb_command* c = find(cmd);
    if (!c) {
        fprintf(stderr, "volbake: error: unknown command '%s'\n", cmd);
        usage(stderr);
        return 2;
    }
    cli_memory_default(); /* --max-memory replaces it */
#ifdef __GLIBC__
    /* zlib inside OpenVDB's writer allocates and frees per chunk; without top padding
     * glibc trims the heap each time (a dense 192^3 write: 13.8 s, 1.5 s with it) */
    mallopt(M_TOP_PAD, 64 << 20);
#endif
    vb_output_init(); /* signals remove partial outputs (SPEC §5), then the process dies of them */
    vb_guard_uncaught();
    /* every .vdb is parsed in a helper process, this executable again (io_vdb_isolate.c);
     * VOLBAKE_VDB_IN_PROCESS=1 parses here (profiling, debuggers) */
    const char* in_process = getenv("VOLBAKE_VDB_IN_PROCESS");
    if (!(in_process && !strcmp(in_process, "1")))
        vb_vdb_isolate("/proc/self/exe");
    /* tests: VOLBAKE_TEST_KERNEL names the tangent kernel every bake runs (all are
     * byte-identical: tests/cli/bake/kernels.sh compares them on the samples) */
    const char* kernel = getenv("VOLBAKE_TEST_KERNEL");
    if (kernel && *kernel) {
        int k = vb__kernel_force(kernel);
        if (k) {
            cli_error("VOLBAKE_TEST_KERNEL='%s': %s", kernel,
                      k == -1 ? "not available on this CPU or build" : "not scalar, simd, avx2 or avx512");
            return 2;
        }
        cli_note("tangent kernel %s (VOLBAKE_TEST_KERNEL)", vb__kernel_best_name());
    }
    g_command = c->name;
    return c->run(argc - 1, argv + 1);
}
