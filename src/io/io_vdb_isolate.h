/* This file is part of volbake; see vb.h for version/license details */
/* Private to the OpenVDB adapters: the isolated parse of src/io/io_vdb_isolate.c.  When a
 * helper is registered (vb_vdb_isolate), each reader entry point hands its whole call to a
 * helper process and returns what it sends back; in the helper (and without one) the
 * entry points parse in this process. */
#ifndef VB_IO_VDB_ISOLATE_H
#define VB_IO_VDB_ISOLATE_H

#include "../vb.h"

#ifdef __cplusplus
extern "C" {
#endif

/* VOLBAKE_DEBUG_VDB_TIMES=FILE: appends "SIDE PID EVENT SECONDS" to FILE (the timeline of a
 * read, io_vdb_isolate.c; io_module.c marks each parse by the module as "reader parse") */
void vb__vdb_debug_mark(const char* side, const char* event);
/* 1 when a helper is registered: the entry points call the functions below */
int vb__vdb_isolated(void);
/* path != NULL: the file; else data/size (copied to the helper), name in messages */
/* pre: a reader from vb_vdb_reader_start (or NULL), always consumed */
vb_result vb__vdb_isolated_veuv(vb_vdb_reader* pre, const char* path, const void* data, size_t size, const char* name,
                                vb_volume** out, vb_vdb_info* info, vb_error* err);
vb_result vb__vdb_isolated_tangents(const char* path, uint64_t max_texels, vb_texture** out, char** kv_out,
                                    vb_error* err);
/* io_module.c: the OpenVDB module loaded and initialised (the prestarted helper); errors are
 * left to the read, which meets them again */
void vb__vdb_preload(void);
vb_result vb__vdb_isolated_describe(const char* path, vb_vdb_desc** out, vb_error* err);
/* vb_vdb_read_whole in one helper; vb__vdb_read_whole_here: in this process (the helper's
 * side, and without a helper) */
vb_result vb__vdb_isolated_whole(const char* path, uint64_t max_texels, vb_vdb_desc** desc, vb_volume** vol,
                                 vb_vdb_info* info, vb_texture** tex, vb_error* err);
/* vb_vdb_read_veuv_memory of size bytes read from fd, in this process (the helper's side:
 * the parent's memfd, read a window at a time, never mapped whole) */
vb_result vb__vdb_read_veuv_fd_here(int fd, size_t size, const char* name, vb_volume** out, vb_vdb_info* info,
                                    vb_error* err);
vb_result vb__vdb_read_whole_here(const char* path, uint64_t max_texels, vb_vdb_desc** desc, vb_volume** vol,
                                  vb_vdb_info* info, vb_texture** tex, vb_error* err);

#ifdef __cplusplus
}
#endif

#endif
