/* This file is part of volbake; see vb.h for version/license details */
/* Private to the pipeline jobs: the clock and the hooks every job uses the same way. */
#ifndef VB_PIPELINE_JOB_H
#define VB_PIPELINE_JOB_H

#include "../vb.h"
#include "../io/io_internal.h" /* the JSON text builder of the reports */

/* Monotonic seconds. */
double vb__now_seconds(void);
/* Counts a warning and hands the one-line message to the hooks (if any). */
void vb__job_warn(const vb_job_hooks* hooks, uint32_t* warnings, const char* fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
void vb__job_progress(const vb_job_hooks* hooks, const char* stage, double fraction);

/* encode --resolution auto (issue 14): the near-border share to reach (the encode report's
 * target_near_border_share) */
#define VB__ENCODE_AUTO_TARGET 0.10

/* A .raw output's .json report (vb_bake_report_json for the output) with the files its
 * mesh read (VB_MESH_FILES_KEY; NULL: none stored). */
char* vb__bake_output_json(const vb_bake_report* rep, const vb_bake_job* job, const char* mesh_files,
                           const char* w_code);

/* One output against every file a mesh read reads or names (its buffers, an .mtl, a glTF's
 * images: the normal map among them): attached to the read's options, it notes the first
 * such file the output is (by name or by file identity: SPEC §5, inputs are never outputs). */
typedef struct vb_output_guard {
    const char* output;
    char hit[512]; /* "" = none */
} vb_output_guard;
void vb__output_guard_attach(vb_output_guard* g, const char* output, vb_mesh_read_options* mopt);
/* VB_OK, or the usage error "OUTPUT: the WHAT would overwrite an input (FILE)". */
vb_result vb__output_guard_result(const vb_output_guard* g, const char* what, vb_error* err);

/* Bytes of a file just written (0 if it cannot be stat'ed: reports are informative). */
uint64_t vb__file_size(const char* path);

#endif
