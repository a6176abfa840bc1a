/* This file is part of volbake; see vb.h for version/license details */
/* Private to the eval job (SPEC §6 `eval`, src/pipeline/eval.c): the per-sample record,
 * the sampling context and the functions shared by its files (eval.c: vb_eval_memory and
 * vb_eval_run; eval_sample.c: the surface samples; eval_fetch.c: one sample, the shader's
 * fetches; eval_stats.c: the figures; eval_heatmap.c: the heatmap). */
#ifndef VB_PIPELINE_EVAL_INTERNAL_H
#define VB_PIPELINE_EVAL_INTERNAL_H

#include "../core/vec3.h"
#include "../vb.h"

#include <math.h>
#include <stdint.h>

#define DEFAULT_HEATMAP_SIZE 512
#define DEFAULT_HEATMAP_MAX_DEG 2.0
#define SAMPLES_PER_ITEM 1024

enum sample_flags {
    S_OUTSIDE = 1 << 0,   /* outside the texture or all 8 texels empty: in no figure */
    S_NEAR_SEAM = 1 << 1, /* within one voxel of a gap voxel */
    S_REF_UNDEF = 1 << 2, /* the reference tangent is undefined */
    S_GPU_NAN = 1 << 3,   /* the trilinear tangent is NaN or undefined */
    S_ZONE_NAN = 1 << 4,  /* the zone-aware tangent is NaN or undefined */
    S_GPU_W_OK = 1 << 5,  /* sign(w) agrees with the reference */
    S_ZONE_W_OK = 1 << 6,
    S_HAS_UV = 1 << 7,   /* uv holds the point's texture coordinate (heatmap) */
    S_BASE_NAN = 1 << 8, /* the mesh's interpolated TANGENT is undefined */
    S_BASE_W_OK = 1 << 9,
    S_COH_NAN = 1 << 10, /* the coherent fetch is undefined */
    S_COH_W_OK = 1 << 11,
};

/* the variants of a sample, in the report's order */
enum { V_GPU = 0, V_ZONE, V_BASE, V_COH, V_COUNT };

typedef struct sample_out {
    double gpu_deg, zone_deg, base_deg, coh_deg;
    float uv[2];
    uint32_t flags;
} sample_out;

/* The part of a triangle inside the texture's box, as a convex polygon in the triangle's
 * barycentrics (b1, b2), with the cumulative areas of its fan (p[0], p[i], p[i+1]). */
#define CLIP_MAX 9 /* a triangle clipped by six planes: at most 3 + 6 vertices */
typedef struct clip_poly {
    int n;
    double p[CLIP_MAX][2];
    double fan_cum[CLIP_MAX - 2];
} clip_poly;

typedef struct eval_ctx {
    const vb_mesh* mesh;
    const vb_volume* grid;
    const vb_texture* tex;
    vb_eval_ref ref;
    vb_tangent_def tangent;
    double b_sign; /* -1: B = -dP/dv (top-left uv origin), +1: bottom-left */
    vb_affine grid_w2i;
    uint32_t bytes;         /* per texel */
    const uint32_t* tris;   /* the sampled triangles */
    const double* cum;      /* their cumulative areas (the part inside the texture's box) */
    const int32_t* clip;    /* per sampled triangle: -1 whole, else its entry in polys */
    const clip_poly* polys; /* the parts inside the box of triangles that cross its faces */
    size_t tri_count;
    double area;
    const uint32_t* vert_tri; /* vertex sample j: its triangle (index into mesh) and corner */
    const uint8_t* vert_corner;
    uint64_t area_samples, total;
    uint64_t seed;
    int baseline; /* the mesh's TANGENT against the uv reference (V_BASE) */
    int heights;  /* |w| holds side and height (vb_eval_options.heights) */
    sample_out* out;
} eval_ctx;

/* ------------------------------------------------------------------ across the files */

/* eval_sample.c */
void vb__eval_item(void* p, size_t item, int thread);
double vb__eval_inside_part(const double* M, const vb_mesh* mesh, const uint32_t idx[3], clip_poly* poly);
/* eval_fetch.c */
void vb__eval_point(const eval_ctx* c, uint32_t tri, const double b[3], int vertex, sample_out* o);
/* eval_stats.c */
void vb__eval_figures(const sample_out* out, uint64_t total, int cls, int var, double* buf, vb_eval_stats* s);
/* eval_heatmap.c */
vb_result vb__eval_heatmap(const eval_ctx* c, const vb_eval_options* opt, vb_error* err);

#endif
