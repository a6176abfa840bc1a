/* This file is part of volbake; see vb.h for version/license details */
/* Wavefront .obj writer (synth --obj): one `o` per primitive, every vertex once, faces as
 * v/vt/vn triples.  %.9g reads back as the same float; vt holds 1 - v (OBJ's origin is
 * bottom-left), which is exact whenever v has at most 24 significant bits below 1. */
#include "../vb.h"

#include <stdio.h>

vb_result vb_obj_write(const char* path, const vb_mesh* m, const char* generator, vb_error* err)
{
    vb_output* o = NULL;
    vb_result r = vb_output_open(path, &o, err);
    if (r != VB_OK)
        return r;
    FILE* f = vb_output_file(o);
    fprintf(f, "# %s\n", generator ? generator : "volbake " VB_VERSION_STRING);
    for (size_t v = 0; v < m->vertex_count; ++v) {
        const float* p = &m->positions[3 * v];
        fprintf(f, "v %.9g %.9g %.9g\n", p[0], p[1], p[2]);
    }
    for (size_t v = 0; m->texcoords && v < m->vertex_count; ++v)
        fprintf(f, "vt %.9g %.9g\n", m->texcoords[2 * v], (double)(1.0f - m->texcoords[2 * v + 1]));
    for (size_t v = 0; v < m->vertex_count; ++v) {
        const float* n = &m->normals[3 * v];
        fprintf(f, "vn %.9g %.9g %.9g\n", n[0], n[1], n[2]);
    }
    for (size_t p = 0; p < m->primitive_count; ++p) {
        const vb_primitive* prim = &m->primitives[p];
        fprintf(f, "o primitive%zu\n", p);
        for (uint32_t t = prim->first_triangle; t < prim->first_triangle + prim->triangle_count; ++t) {
            const uint32_t* ix = &m->indices[3 * (size_t)t];
            fputc('f', f);
            for (int k = 0; k < 3; ++k) {
                unsigned long i = (unsigned long)ix[k] + 1; /* OBJ counts from 1 */
                if (m->texcoords)
                    fprintf(f, " %lu/%lu/%lu", i, i, i);
                else
                    fprintf(f, " %lu//%lu", i, i);
            }
            fputc('\n', f);
        }
    }
    if (ferror(f)) {
        vb_output_abort(o);
        return vb_error_set(err, VB_E_IO, "%s: write failed", path);
    }
    return vb_output_commit(o, err);
}
