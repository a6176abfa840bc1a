/* This file is part of volbake; see vb.h for version/license details */
/* Private to the io layer: the C++ adapters as modules loaded on demand (issue 13, SPEC §7).
 *
 * Linking OpenVDB costs every process about 60 ms before main (loading and relocating
 * OpenVDB, TBB, Boost, blosc and log4cplus; openvdb::initialize itself is cheap), and
 * libstdc++ with tinygltf/tinyobjloader a few ms more: more than the whole run of
 * `--version`, `info` of a .ktx2 or an up-to-date bake.  So the volbake binary is C only,
 * and the adapters are two shared modules found next to the executable (or in
 * ../lib/volbake from its directory, where `make install` puts them):
 *   volbake-vdb.so   io_vdb.cpp, io_vdb_tangents.cpp, io_vdb_mesh_band.cpp,
 *                    io_vdb_bench.cpp (OpenVDB, TBB, Imath);
 *   volbake-mesh.so  io_gltf.cpp, io_obj.cpp (tinygltf, tinyobjloader).
 * Each is used through one function returning its table below (its other symbols keep
 * default visibility: OpenVDB's template statics must unify with libopenvdb's, a hidden
 * copy crashes openvdb::initialize), and calls back into the executable's core (linked
 * whole and exported).
 * The public vb_vdb_* and vb_*_read entry points (io_module.c) load a module at their first
 * call.  A binary that links the adapters' objects itself (the unit tests, the fuzzers)
 * uses them directly: the table functions are weak references. */
#ifndef VB_IO_MODULE_H
#define VB_IO_MODULE_H

#include "../vb.h"

#ifdef __cplusplus
extern "C" {
#endif

#define VB_MODULE_ABI 2u /* 2: vb_vdb_module.read_whole */
/* The struct sizes both sides must agree on (a module from another build is refused). */
#define VB_MODULE_LAYOUT                                                                                               \
    ((uint64_t)sizeof(vb_brick) | (uint64_t)sizeof(vb_texture) << 12 | (uint64_t)sizeof(vb_mesh) << 24 |               \
     (uint64_t)sizeof(vb_vdb_info) << 36 | (uint64_t)sizeof(vb_vdb_desc) << 44 |                                       \
     ((uint64_t)sizeof(vb_mesh_read_options) << 52 ^ (uint64_t)sizeof(vb_vdb_tangent_options)                          \
                                                         << 28)) /* ^: 64 bits full */

typedef struct vb_module_head {
    uint32_t abi;                 /* VB_MODULE_ABI */
    uint64_t layout;              /* VB_MODULE_LAYOUT */
    const char* version;          /* VB_VERSION_STRING */
    void (*guard_uncaught)(void); /* vb_guard_uncaught for this module's libstdc++ users */
} vb_module_head;

typedef struct vb_vdb_module {
    vb_module_head head;
    vb_result (*read_veuv)(const char* path, vb_volume** out, vb_vdb_info* info, vb_error* err);
    vb_result (*read_veuv_memory)(const void* data, size_t size, const char* name, vb_volume** out, vb_vdb_info* info,
                                  vb_error* err);
    vb_result (*write_veuv)(const char* path, const vb_volume* vol, const vb_kv* meta, size_t meta_count,
                            vb_error* err);
    vb_result (*write_tangents)(const char* path, const vb_volume* vol, const float* tangents,
                                const vb_vdb_tangent_options* opt, const vb_kv* meta, size_t meta_count, vb_error* err);
    vb_result (*read_tangents)(const char* path, uint64_t max_texels, vb_texture** out, char** kv_out, vb_error* err);
    vb_result (*describe)(const char* path, vb_vdb_desc** out, vb_error* err);
    vb_result (*mesh_band)(const vb_mesh* mesh, const uint8_t* use, const vb_affine* index_to_world, double band,
                           int threads, vb_band_texel** out, size_t* count, vb_error* err);
    vb_result (*bench_gradient)(const float* u, int n, int repeats, double* median_seconds, vb_error* err);
    vb_result (*bench_read_write)(const char* path, const char* out_path, double* read_s, double* write_s,
                                  vb_error* err);
    void (*preload)(void); /* openvdb::initialize (the prestarted helper, io_vdb_isolate.c) */
    vb_result (*read_whole)(const char* path, uint64_t max_texels, vb_vdb_desc** desc, vb_volume** vol,
                            vb_vdb_info* info, vb_texture** tex, vb_error* err); /* one parse */
    /* read_veuv_memory of size bytes read from fd (the helper's memfd, io_vdb_isolate.c) */
    vb_result (*read_veuv_fd)(int fd, size_t size, const char* name, vb_volume** out, vb_vdb_info* info, vb_error* err);
} vb_vdb_module;

typedef struct vb_mesh_module {
    vb_module_head head;
    vb_result (*gltf_read)(const char* path, const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info,
                           vb_error* err);
    vb_result (*gltf_read_memory)(const void* data, size_t size, const char* name, const char* base_dir,
                                  const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info, vb_error* err);
    vb_result (*obj_read)(const char* path, const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info,
                          vb_error* err);
    vb_result (*obj_read_memory)(const void* data, size_t size, const char* name, const vb_mesh_read_options* opt,
                                 vb_mesh** out, vb_mesh_info* info, vb_error* err);
} vb_mesh_module;

/* volbake-oiio.so (io_oiio.cpp): OpenImageIO, ~0.4 s and 131 MB of start-up (SPEC §7), so
 * loaded only by a non-PNG image read or an image write by extension (issue 12). */
typedef struct vb_oiio_module {
    vb_module_head head;
    vb_result (*image_read)(const char* path, uint64_t max_pixels, vb_image** out, vb_error* err);
    vb_result (*image_write)(const char* path, int width, int height, int channels, int bits, const void* pixels,
                             vb_error* err);
} vb_oiio_module;

#define VB_MODULE_EXPORT __attribute__((visibility("default")))
/* The one symbol of each module (io_vdb.cpp, io_gltf.cpp). */
VB_MODULE_EXPORT const vb_vdb_module* vb_vdb_module_table(void);
VB_MODULE_EXPORT const vb_mesh_module* vb_mesh_module_table(void);
VB_MODULE_EXPORT const vb_oiio_module* vb_oiio_module_table(void);

/* io_terminate.cpp, inside each module */
void vbm_guard_uncaught(void);

/* The adapters' entry points, behind the tables (hidden in the modules). */
vb_result vbm_vdb_read_veuv(const char* path, vb_volume** out, vb_vdb_info* info, vb_error* err);
vb_result vbm_vdb_read_veuv_memory(const void* data, size_t size, const char* name, vb_volume** out, vb_vdb_info* info,
                                   vb_error* err);
vb_result vbm_vdb_read_veuv_fd(int fd, size_t size, const char* name, vb_volume** out, vb_vdb_info* info,
                               vb_error* err);
vb_result vbm_vdb_write_veuv(const char* path, const vb_volume* vol, const vb_kv* meta, size_t meta_count,
                             vb_error* err);
vb_result vbm_vdb_write_tangents(const char* path, const vb_volume* vol, const float* tangents,
                                 const vb_vdb_tangent_options* opt, const vb_kv* meta, size_t meta_count,
                                 vb_error* err);
vb_result vbm_vdb_read_tangents(const char* path, uint64_t max_texels, vb_texture** out, char** kv_out, vb_error* err);
vb_result vbm_vdb_describe(const char* path, vb_vdb_desc** out, vb_error* err);
vb_result vbm_vdb_mesh_band(const vb_mesh* mesh, const uint8_t* use, const vb_affine* index_to_world, double band,
                            int threads, vb_band_texel** out, size_t* count, vb_error* err);
void vbm_vdb_preload(void);
vb_result vbm_vdb_read_whole(const char* path, uint64_t max_texels, vb_vdb_desc** desc, vb_volume** vol,
                             vb_vdb_info* info, vb_texture** tex, vb_error* err);
vb_result vbm_vdb_bench_gradient(const float* u, int n, int repeats, double* median_seconds, vb_error* err);
vb_result vbm_vdb_bench_read_write(const char* path, const char* out_path, double* read_s, double* write_s,
                                   vb_error* err);
vb_result vbm_gltf_read(const char* path, const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info,
                        vb_error* err);
vb_result vbm_gltf_read_memory(const void* data, size_t size, const char* name, const char* base_dir,
                               const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info, vb_error* err);
vb_result vbm_obj_read(const char* path, const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info,
                       vb_error* err);
vb_result vbm_obj_read_memory(const void* data, size_t size, const char* name, const vb_mesh_read_options* opt,
                              vb_mesh** out, vb_mesh_info* info, vb_error* err);
vb_result vbm_oiio_read(const char* path, uint64_t max_pixels, vb_image** out, vb_error* err);
vb_result vbm_oiio_write(const char* path, int width, int height, int channels, int bits, const void* pixels,
                         vb_error* err);
/* io_module.c: an image through the OpenImageIO module (io_image.c dispatches to it) */
vb_result vb__oiio_image_read(const char* path, uint64_t max_pixels, vb_image** out, vb_error* err);

#ifdef __cplusplus
}
#endif

#endif
