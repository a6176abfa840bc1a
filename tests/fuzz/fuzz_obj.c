/* This file is part of volbake; see vb.h for version/license details */
/* libFuzzer target: the Wavefront OBJ reader from memory.
 *   byte 0     the read options (bit 0 want_texcoords, 1 want_tangents, 2 uv_set_given,
 *              3-4 uv_set, 7 opt = NULL)
 *   the rest   the .obj text
 * From memory mtllib is never opened (info->external_files stays 0).  The mesh is
 * checked as in fuzz_gltf.c, plus what the OBJ reader promises: finite positions and
 * uvs, every primitive selected. */
#include "vb.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

static void require(int ok)
{
    if (!ok)
        abort();
}

static void check_mesh(const vb_mesh* m, const vb_mesh_read_options* opt)
{
    const int want_uv = opt && opt->want_texcoords;
    require(m->vertex_count == 0 || (m->positions && m->normals));
    require(!want_uv || m->vertex_count == 0 || m->texcoords);
    for (size_t i = 0; i < 3 * m->triangle_count; ++i)
        require(m->indices[i] < m->vertex_count);
    for (size_t p = 0; p < m->primitive_count; ++p) {
        const vb_primitive* pr = &m->primitives[p];
        require((uint64_t)pr->first_triangle + pr->triangle_count <= m->triangle_count);
        require(pr->flags & VB_PRIM_SELECTED);
    }
    for (size_t i = 0; i < 3 * m->vertex_count; ++i)
        require(isfinite(m->positions[i]) && !isnan(m->normals[i]));
    if (m->texcoords)
        for (size_t i = 0; i < 2 * m->vertex_count; ++i)
            require(isfinite(m->texcoords[i]));
}

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    if (size < 1)
        return 0;
    const uint8_t o = data[0];
    vb_mesh_read_options opt;
    memset(&opt, 0, sizeof(opt));
    opt.want_texcoords = o & 1;
    opt.want_tangents = (o >> 1) & 1;
    opt.uv_set_given = (o >> 2) & 1;
    opt.uv_set = (o >> 3) & 3;
    const vb_mesh_read_options* use = (o & 0x80) ? NULL : &opt;

    static vb_mesh sentinel;
    vb_mesh* mesh = &sentinel;
    vb_mesh_info info;
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_obj_read_memory(data + 1, size - 1, "fuzz.obj", use, &mesh, &info, &err);
    require((unsigned)r < VB_RESULT_COUNT);
    require(info.external_files == 0);
    if (r != VB_OK) {
        require(mesh == NULL && err.code != VB_OK && err.msg[0] != 0);
        return 0;
    }
    require(mesh != NULL && mesh != &sentinel);
    check_mesh(mesh, use);
    vb_mesh_compute_normals(mesh);
    vb_mesh_free(mesh);
    return 0;
}
