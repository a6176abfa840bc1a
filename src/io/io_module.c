/* This file is part of volbake; see vb.h for version/license details */
/* The public entry points of the C++ adapters, each loading its module at the first call
 * (io_module.h: why, and which module holds what).  The .vdb readers hand their call to
 * the helper process first when one is registered (io_vdb_isolate.c), so a parent that
 * only reads .vdb files never loads OpenVDB; the helper, this executable again, loads it.
 *
 * A module is found next to the executable (/proc/self/exe: the build tree, build/ and
 * build/CONFIG/), else in ../lib/volbake from the executable's directory (`make install`:
 * PREFIX/bin and PREFIX/lib/volbake).  A missing or unloadable module is VB_E_IO naming it
 * (exit 4, SPEC §6); a build without OpenVDB (make WITH_VDB=0) refuses .vdb files with
 * VB_E_UNSUPPORTED (exit 3). */
#define _GNU_SOURCE
#include "io_internal.h"
#include "io_module.h"
#include "io_vdb_isolate.h"

#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef VB_WITH_VDB
#define VB_WITH_VDB 1
#endif

/* Linked into this binary (the unit tests, the fuzzers) they are used directly. */
#pragma weak vb_vdb_module_table
#pragma weak vb_mesh_module_table
#pragma weak vb_oiio_module_table

typedef struct module_slot {
    const char* file;   /* "volbake-vdb.so" */
    const char* what;   /* "the OpenVDB module" */
    const char* symbol; /* its table function */
    pthread_once_t once;
    const void* table;              /* NULL: failed, see error */
    char error[2 * PATH_MAX + 512]; /* "PATH: cannot load the OpenVDB module: WHY" */
} module_slot;

#if VB_WITH_VDB
static module_slot g_vdb = {
    "volbake-vdb.so", "the OpenVDB module", "vb_vdb_module_table", PTHREAD_ONCE_INIT, NULL, {0}};
#endif
static module_slot g_mesh = {
    "volbake-mesh.so", "the glTF/OBJ module", "vb_mesh_module_table", PTHREAD_ONCE_INIT, NULL, {0}};
static module_slot g_oiio = {
    "volbake-oiio.so", "the OpenImageIO module", "vb_oiio_module_table", PTHREAD_ONCE_INIT, NULL, {0}};
static volatile int g_guard; /* vb_guard_uncaught was called: every module loaded installs it */

static int is_file(const char* path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* Checks the table of a module against this binary; NULL and slot->error when it differs. */
static const void* check_table(module_slot* slot, const char* path, const vb_module_head* head)
{
    if (!head || head->abi != VB_MODULE_ABI || head->layout != VB_MODULE_LAYOUT || !head->version ||
        strcmp(head->version, VB_VERSION_STRING) != 0) {
        snprintf(slot->error, sizeof(slot->error), "%s: %.40s is from another volbake build (want %s); reinstall it",
                 path, slot->what, VB_VERSION_STRING);
        return NULL;
    }
    if (g_guard && head->guard_uncaught)
        head->guard_uncaught();
    return head;
}

/* log4cplus (OpenVDB's) starts a thread in its constructor and lets the std::system_error
 * escape when it cannot (ulimit -v): std::terminate's abort inside dlopen, before any guard
 * of ours exists.  Short of memory is the only cause seen: exit 5 (SPEC §6), outputs
 * removed, one line of ours after libstdc++'s, not a crash. */
static void aborted_in_dlopen(int sig)
{
    (void)sig;
    static const char msg[] = "volbake: error: out of memory loading a module (a library's constructor aborted)\n";
    vb_output_cleanup_all();
    ssize_t ignored = write(2, msg, sizeof(msg) - 1);
    (void)ignored;
    _exit(5);
}

static void load(module_slot* slot, const vb_module_head* linked)
{
    if (linked) {
        slot->table = check_table(slot, "(linked)", linked);
        return;
    }
    char exe[PATH_MAX], path[PATH_MAX + 64];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
    if (n <= 0) {
        snprintf(slot->error, sizeof(slot->error), "/proc/self/exe: cannot find the executable to load %.32s from",
                 slot->file);
        return;
    }
    exe[n] = 0;
    char* slash = strrchr(exe, '/');
    *slash = 0; /* readlink gives an absolute path */
    snprintf(path, sizeof(path), "%s/%.32s", exe, slot->file);
    if (!is_file(path)) {
        char installed[PATH_MAX + 64];
        snprintf(installed, sizeof(installed), "%s/../lib/volbake/%.32s", exe, slot->file);
        if (!is_file(installed)) {
            snprintf(slot->error, sizeof(slot->error), "%s: %.40s is missing (nor in %s/../lib/volbake)", path,
                     slot->what, exe);
            return;
        }
        memcpy(path, installed, sizeof(installed));
    }
    struct sigaction on_abort, old_abort;
    memset(&on_abort, 0, sizeof(on_abort));
    on_abort.sa_handler = aborted_in_dlopen;
    sigemptyset(&on_abort.sa_mask);
    sigaction(SIGABRT, &on_abort, &old_abort);
    void* h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    sigaction(SIGABRT, &old_abort, NULL);
    if (!h) {
        const char* why = dlerror();
        /* dlerror names the file first: keep only its reason (one line, STYLE §3) */
        const char* colon = why ? strstr(why, ": ") : NULL;
        snprintf(slot->error, sizeof(slot->error), "%s: cannot load %.40s: %.400s", path, slot->what,
                 colon ? colon + 2
                 : why ? why
                       : "unknown error");
        return;
    }
    const vb_module_head* (*table_fn)(void) = NULL;
    *(void**)&table_fn = dlsym(h, slot->symbol);
    if (!table_fn) {
        snprintf(slot->error, sizeof(slot->error), "%s: not %.40s (no %.40s)", path, slot->what, slot->symbol);
        return;
    }
    slot->table = check_table(slot, path, table_fn());
}

/* A module that failed to load: VB_E_IO, or VB_E_NOMEM when the loader ran out of memory
 * (ulimit -v: its mmap fails, "failed to map segment from shared object"), SPEC §6 exit 5 */
static vb_result load_error(const module_slot* slot)
{
    const int memory = strstr(slot->error, "failed to map segment") || strstr(slot->error, "Cannot allocate memory");
    return memory ? VB_E_NOMEM : VB_E_IO;
}

#if VB_WITH_VDB
static void load_vdb(void) { load(&g_vdb, vb_vdb_module_table ? &vb_vdb_module_table()->head : NULL); }
#endif

static void load_mesh(void) { load(&g_mesh, vb_mesh_module_table ? &vb_mesh_module_table()->head : NULL); }

/* *m: the module, or VB_E_IO naming it; `file` names the input or output in the message of
 * a build without OpenVDB. */
static vb_result vdb(const char* file, const vb_vdb_module** m, vb_error* err)
{
    *m = NULL;
#if !VB_WITH_VDB
    return vb_error_set(err, VB_E_UNSUPPORTED,
                        "%s: OpenVDB is not supported: volbake was built without it (WITH_VDB=0)",
                        file ? file : "(memory)");
#else
    (void)file;
    pthread_once(&g_vdb.once, load_vdb);
    if (!(*m = (const vb_vdb_module*)g_vdb.table))
        return vb_error_set(err, load_error(&g_vdb), "%s", g_vdb.error);
    return VB_OK;
#endif
}

static vb_result mesh(const vb_mesh_module** m, vb_error* err)
{
    pthread_once(&g_mesh.once, load_mesh);
    if (!(*m = (const vb_mesh_module*)g_mesh.table))
        return vb_error_set(err, load_error(&g_mesh), "%s", g_mesh.error);
    return VB_OK;
}

void vb_guard_uncaught(void)
{
    /* the terminate handler belongs to libstdc++, which only the modules load */
    g_guard = 1;
}

/* ------------------------------------------------------------------ OpenVDB */

vb_result vb_vdb_read_veuv(const char* path, vb_volume** out, vb_vdb_info* info, vb_error* err)
{
    *out = NULL;
    if (vb__vdb_isolated()) /* OpenVDB may corrupt memory on a corrupt file: io_vdb_isolate.c */
        return vb__vdb_isolated_veuv(NULL, path, NULL, 0, path, out, info, err);
    const vb_vdb_module* m;
    vb_result r = vdb(path, &m, err);
    vb__vdb_debug_mark("reader", "parse");
    return r == VB_OK ? m->read_veuv(path, out, info, err) : r;
}

vb_result vb__vdb_read_veuv_fd_here(int fd, size_t size, const char* name, vb_volume** out, vb_vdb_info* info,
                                    vb_error* err)
{
    *out = NULL;
    const vb_vdb_module* m;
    vb_result r = vdb(name, &m, err);
    vb__vdb_debug_mark("reader", "parse");
    return r == VB_OK ? m->read_veuv_fd(fd, size, name, out, info, err) : r;
}

vb_result vb_vdb_read_veuv_memory(const void* data, size_t size, const char* name, vb_volume** out, vb_vdb_info* info,
                                  vb_error* err)
{
    return vb_vdb_read_veuv_memory_with(NULL, data, size, name, out, info, err);
}

vb_result vb_vdb_read_veuv_memory_with(vb_vdb_reader* reader, const void* data, size_t size, const char* name,
                                       vb_volume** out, vb_vdb_info* info, vb_error* err)
{
    *out = NULL;
    if (!name)
        name = "(memory)";
    if (vb__vdb_isolated())
        return vb__vdb_isolated_veuv(reader, NULL, data, data ? size : 0, name, out, info, err);
    vb_vdb_reader_cancel(reader);
    const vb_vdb_module* m;
    vb_result r = vdb(name, &m, err);
    vb__vdb_debug_mark("reader", "parse");
    return r == VB_OK ? m->read_veuv_memory(data, size, name, out, info, err) : r;
}

void vb__vdb_preload(void)
{
#if VB_WITH_VDB
    const vb_vdb_module* m;
    vb_error e;
    if (vdb(NULL, &m, &e) == VB_OK)
        m->preload();
#endif
}

vb_result vb_vdb_write_veuv(const char* path, const vb_volume* vol, const vb_kv* meta, size_t meta_count, vb_error* err)
{
    const vb_vdb_module* m;
    vb_result r = vdb(path, &m, err);
    return r == VB_OK ? m->write_veuv(path, vol, meta, meta_count, err) : r;
}

vb_result vb_vdb_write_tangents(const char* path, const vb_volume* vol, const float* tangents,
                                const vb_vdb_tangent_options* opt, const vb_kv* meta, size_t meta_count, vb_error* err)
{
    const vb_vdb_module* m;
    vb_result r = vdb(path, &m, err);
    return r == VB_OK ? m->write_tangents(path, vol, tangents, opt, meta, meta_count, err) : r;
}

vb_result vb_vdb_read_tangents(const char* path, uint64_t max_texels, vb_texture** out, char** kv_out, vb_error* err)
{
    *out = NULL;
    if (kv_out)
        *kv_out = NULL;
    if (vb__vdb_isolated())
        return vb__vdb_isolated_tangents(path, max_texels, out, kv_out, err);
    const vb_vdb_module* m;
    vb_result r = vdb(path, &m, err);
    vb__vdb_debug_mark("reader", "parse");
    return r == VB_OK ? m->read_tangents(path, max_texels, out, kv_out, err) : r;
}

vb_result vb_vdb_describe(const char* path, vb_vdb_desc** out, vb_error* err)
{
    *out = NULL;
    if (vb__vdb_isolated())
        return vb__vdb_isolated_describe(path, out, err);
    const vb_vdb_module* m;
    vb_result r = vdb(path, &m, err);
    vb__vdb_debug_mark("reader", "parse");
    return r == VB_OK ? m->describe(path, out, err) : r;
}

/* one parse for the three reads (issue 13: `info` parsed the file three times) */
vb_result vb__vdb_read_whole_here(const char* path, uint64_t max_texels, vb_vdb_desc** desc, vb_volume** vol,
                                  vb_vdb_info* info, vb_texture** tex, vb_error* err)
{
    *desc = NULL;
    *vol = NULL;
    *tex = NULL;
    const vb_vdb_module* m;
    vb_result r = vdb(path, &m, err);
    vb__vdb_debug_mark("reader", "parse");
    return r == VB_OK ? m->read_whole(path, max_texels, desc, vol, info, tex, err) : r;
}

vb_result vb_vdb_read_whole(const char* path, uint64_t max_texels, vb_vdb_desc** desc, vb_volume** vol,
                            vb_vdb_info* info, vb_texture** tex, vb_error* err)
{
    *desc = NULL;
    if (vb__vdb_isolated()) /* one helper for the three parses: OpenVDB loaded once */
        return vb__vdb_isolated_whole(path, max_texels, desc, vol, info, tex, err);
    return vb__vdb_read_whole_here(path, max_texels, desc, vol, info, tex, err);
}

void vb_vdb_desc_free(vb_vdb_desc* desc)
{
    if (!desc)
        return;
    for (size_t i = 0; i < desc->grid_count; ++i)
        vb_free(desc->grids[i].metadata);
    vb_free(desc->grids);
    vb_free(desc->metadata);
    vb_free(desc);
}

vb_result vb_vdb_mesh_band(const vb_mesh* mesh_in, const uint8_t* use, const vb_affine* index_to_world, double band,
                           int threads, vb_band_texel** out, size_t* count, vb_error* err)
{
    *out = NULL;
    *count = 0;
    const vb_vdb_module* m;
    vb_result r = vdb("encode", &m, err);
    return r == VB_OK ? m->mesh_band(mesh_in, use, index_to_world, band, threads, out, count, err) : r;
}

vb_result vb_vdb_bench_gradient(const float* u, int n, int repeats, double* median_seconds, vb_error* err)
{
    const vb_vdb_module* m;
    vb_result r = vdb("bench", &m, err);
    return r == VB_OK ? m->bench_gradient(u, n, repeats, median_seconds, err) : r;
}

vb_result vb_vdb_bench_read_write(const char* path, const char* out_path, double* read_s, double* write_s,
                                  vb_error* err)
{
    const vb_vdb_module* m;
    vb_result r = vdb("bench", &m, err);
    return r == VB_OK ? m->bench_read_write(path, out_path, read_s, write_s, err) : r;
}

/* ------------------------------------------------------------------ meshes */

vb_result vb_mesh_read(const char* path, const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info,
                       vb_error* err)
{
    *out = NULL;
    char buf[16];
    const char* ext = vb_path_ext(path, buf, sizeof(buf));
    if (strcmp(ext, "gltf") == 0 || strcmp(ext, "glb") == 0)
        return vb_gltf_read(path, opt, out, info, err);
    if (strcmp(ext, "obj") == 0)
        return vb_obj_read(path, opt, out, info, err);
    return vb_error_set(err, VB_E_UNSUPPORTED, "%s: unknown mesh format (expected .gltf, .glb or .obj)", path);
}

vb_result vb_gltf_read(const char* path, const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info,
                       vb_error* err)
{
    *out = NULL;
    const vb_mesh_module* m;
    vb_result r = mesh(&m, err);
    return r == VB_OK ? m->gltf_read(path, opt, out, info, err) : r;
}

vb_result vb_gltf_read_memory(const void* data, size_t size, const char* name, const char* base_dir,
                              const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info, vb_error* err)
{
    *out = NULL;
    const vb_mesh_module* m;
    vb_result r = mesh(&m, err);
    return r == VB_OK ? m->gltf_read_memory(data, size, name, base_dir, opt, out, info, err) : r;
}

vb_result vb_obj_read(const char* path, const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info,
                      vb_error* err)
{
    *out = NULL;
    const vb_mesh_module* m;
    vb_result r = mesh(&m, err);
    return r == VB_OK ? m->obj_read(path, opt, out, info, err) : r;
}

vb_result vb_obj_read_memory(const void* data, size_t size, const char* name, const vb_mesh_read_options* opt,
                             vb_mesh** out, vb_mesh_info* info, vb_error* err)
{
    *out = NULL;
    const vb_mesh_module* m;
    vb_result r = mesh(&m, err);
    return r == VB_OK ? m->obj_read_memory(data, size, name, opt, out, info, err) : r;
}

/* ------------------------------------------------------------------ images */

static void load_oiio(void) { load(&g_oiio, vb_oiio_module_table ? &vb_oiio_module_table()->head : NULL); }

/* The OpenImageIO module, or VB_E_IO naming it and the package its library comes from. */
static vb_result oiio(const vb_oiio_module** m, vb_error* err)
{
    pthread_once(&g_oiio.once, load_oiio);
    if (!(*m = (const vb_oiio_module*)g_oiio.table)) /* a library it needs is missing: say which package */
        return vb_error_set(err, load_error(&g_oiio), "%s%s", g_oiio.error,
                            strstr(g_oiio.error, "libOpenImageIO") ? " (install Debian's libopenimageio2.4)" : "");
    return VB_OK;
}

vb_result vb__oiio_image_read(const char* path, uint64_t max_pixels, vb_image** out, vb_error* err)
{
    *out = NULL;
    const vb_oiio_module* m;
    vb_result r = oiio(&m, err);
    return r == VB_OK ? m->image_read(path, max_pixels, out, err) : r;
}

vb_result vb_image_write_oiio(const char* path, int width, int height, int channels, int bits, const void* pixels,
                              vb_error* err)
{
    const vb_oiio_module* m;
    vb_result r = oiio(&m, err);
    return r == VB_OK ? m->image_write(path, width, height, channels, bits, pixels, err) : r;
}
