/* This file is part of volbake; see vb.h for version/license details */
/* The in-memory triangle mesh shared by the readers, synth and the active set. */
#include "vb_internal.h"

#include <math.h>
#include <string.h>

static uint64_t mesh_bytes(size_t vertex_count, size_t triangle_count, int with_texcoords, int with_tangents)
{
    double per_vertex = (6.0 + (with_texcoords ? 2.0 : 0.0) + (with_tangents ? 4.0 : 0.0)) * sizeof(float);
    double b = per_vertex * (double)vertex_count + 3.0 * sizeof(uint32_t) * (double)triangle_count;
    return b >= 1.8e19 ? UINT64_MAX : (uint64_t)b;
}

vb_result vb_mesh_create(size_t vertex_count, size_t triangle_count, size_t primitive_count, int with_texcoords,
                         int with_tangents, vb_mesh** out, vb_error* err)
{
    *out = NULL;
    /* the arrays against the memory budget first (SPEC §6 exit 5); the caller names the file */
    uint64_t bytes = mesh_bytes(vertex_count, triangle_count, with_texcoords, with_tangents);
    vb_result rb = vb_budget_check(bytes, "mesh", "memory for its arrays", err);
    if (rb != VB_OK)
        return rb;
    vb_mesh* m = (vb_mesh*)vb_calloc(1, sizeof(vb_mesh));
    if (!m)
        return vb_error_set(err, VB_E_NOMEM, "out of memory allocating a mesh");
    m->vertex_count = vertex_count;
    m->triangle_count = triangle_count;
    m->primitive_count = primitive_count;
    m->positions = (float*)vb_calloc(vertex_count * 3, sizeof(float));
    m->normals = (float*)vb_calloc(vertex_count * 3, sizeof(float));
    m->indices = (uint32_t*)vb_calloc(triangle_count * 3, sizeof(uint32_t));
    m->primitives = (vb_primitive*)vb_calloc(primitive_count ? primitive_count : 1, sizeof(vb_primitive));
    if (with_texcoords)
        m->texcoords = (float*)vb_calloc(vertex_count * 2, sizeof(float));
    if (with_tangents)
        m->tangents = (float*)vb_calloc(vertex_count * 4, sizeof(float));
    if (!m->positions || !m->normals || !m->indices || !m->primitives || (with_texcoords && !m->texcoords) ||
        (with_tangents && !m->tangents)) {
        vb_mesh_free(m);
        return vb_error_set(err, VB_E_NOMEM, "out of memory allocating a mesh of %zu vertices", vertex_count);
    }
    *out = m;
    return VB_OK;
}

void vb_mesh_free(vb_mesh* m)
{
    if (!m)
        return;
    vb_free(m->positions);
    vb_free(m->normals);
    vb_free(m->texcoords);
    vb_free(m->tangents);
    vb_free(m->indices);
    vb_free(m->primitives);
    vb_free(m);
}

void vb_mesh_compute_normals(vb_mesh* m)
{
    memset(m->normals, 0, m->vertex_count * 3 * sizeof(float));
    for (size_t t = 0; t < m->triangle_count; ++t) {
        const uint32_t* idx = &m->indices[3 * t];
        if (idx[0] >= m->vertex_count || idx[1] >= m->vertex_count || idx[2] >= m->vertex_count)
            continue;
        const float* p0 = &m->positions[3 * idx[0]];
        const float* p1 = &m->positions[3 * idx[1]];
        const float* p2 = &m->positions[3 * idx[2]];
        float e1[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
        float e2[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
        /* the cross product's length is twice the area: area weighting for free */
        float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < 3; ++c)
                m->normals[3 * idx[k] + c] += n[c];
    }
    for (size_t v = 0; v < m->vertex_count; ++v) {
        float* n = &m->normals[3 * v];
        float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (len > 0.0f && isfinite(len)) {
            n[0] /= len;
            n[1] /= len;
            n[2] /= len;
        } else {
            n[0] = n[1] = n[2] = 0.0f;
        }
    }
}
