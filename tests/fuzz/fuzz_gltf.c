/* This file is part of volbake; see vb.h for version/license details */
/* libFuzzer target: the glTF 2.0 reader from memory (.gltf with data: URIs, or .glb).
 *   byte 0     the read options (bit 0 want_texcoords, 1 want_tangents, 2 for_bake,
 *              3 all_primitives, 4 uv_set_given, 5-6 uv_set, 7 opt = NULL)
 *   the rest   the file
 * base_dir is NULL: no external file may be read (info->external_files stays 0).  The
 * mesh that comes back is checked for what every consumer relies on: indices inside
 * the vertices, primitives inside the triangles, the optional arrays as requested. */
#include "vb.h"

#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

static void require(int ok)
{
    if (!ok)
        abort();
}

static float touch(const float* p, size_t n)
{
    float s = 0.0f;
    for (size_t i = 0; i < n; ++i)
        s += p[i];
    return s;
}

static void check_mesh(const vb_mesh* m, const vb_mesh_read_options* opt)
{
    const int want_uv = opt && opt->want_texcoords, want_tan = opt && opt->want_tangents;
    require(m->vertex_count == 0 || (m->positions && m->normals));
    require(!want_uv || m->vertex_count == 0 || m->texcoords);
    require(!want_tan || m->vertex_count == 0 || m->tangents);
    require(m->triangle_count == 0 || m->indices);
    for (size_t i = 0; i < 3 * m->triangle_count; ++i)
        require(m->indices[i] < m->vertex_count);
    for (size_t p = 0; p < m->primitive_count; ++p) {
        const vb_primitive* pr = &m->primitives[p];
        require((uint64_t)pr->first_triangle + pr->triangle_count <= m->triangle_count);
    }
    volatile float sink = touch(m->positions, 3 * m->vertex_count) + touch(m->normals, 3 * m->vertex_count);
    if (m->texcoords)
        sink += touch(m->texcoords, 2 * m->vertex_count);
    if (m->tangents)
        sink += touch(m->tangents, 4 * m->vertex_count);
    (void)sink;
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
    opt.for_bake = (o >> 2) & 1;
    opt.all_primitives = (o >> 3) & 1;
    opt.uv_set_given = (o >> 4) & 1;
    opt.uv_set = (o >> 5) & 3;
    const vb_mesh_read_options* use = (o & 0x80) ? NULL : &opt;

    static vb_mesh sentinel;
    vb_mesh* mesh = &sentinel;
    vb_mesh_info info;
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_gltf_read_memory(data + 1, size - 1, "fuzz.gltf", NULL, use, &mesh, &info, &err);
    require((unsigned)r < VB_RESULT_COUNT);
    require(info.external_files == 0); /* from memory nothing is read from disk */
    if (r != VB_OK) {
        require(mesh == NULL && err.code != VB_OK && err.msg[0] != 0);
        return 0;
    }
    require(mesh != NULL && mesh != &sentinel);
    check_mesh(mesh, use);
    vb_mesh_compute_normals(mesh); /* the core on whatever the reader accepted */
    vb_mesh_free(mesh);
    return 0;
}
