/* This file is part of volbake; see vb.h for version/license details */
/* glTF 2.0 writer: PATH (.gltf JSON) + <stem>.bin, for synth and tests.  Plain C, no
 * tinygltf: the bytes are ours and deterministic (floats as "%.9g", which round-trips
 * float32 exactly, and as little-endian bits in the .bin). */
#include "../vb.h"
#include "io_internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* Text and bytes are built in vb_sb (json_out.c), the one string builder. */
static void sb_float(vb_sb* b, float f) { vb_sb_printf(b, "%.9g", (double)f); }

static void sb_le32(vb_sb* b, uint32_t v)
{
    const uint8_t bytes[4] = {(uint8_t)v, (uint8_t)(v >> 8), (uint8_t)(v >> 16), (uint8_t)(v >> 24)};
    vb_sb_bytes(b, bytes, 4);
}

static void sb_floats(vb_sb* b, const float* f, size_t n)
{
    for (size_t i = 0; i < n; ++i) {
        uint32_t bits;
        memcpy(&bits, &f[i], 4);
        sb_le32(b, bits);
    }
}

static int all_finite(const float* f, size_t n)
{
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(f[i]))
            return 0;
    return 1;
}

/* The .bin next to PATH: the last component's extension replaced (or ".bin" appended). */
static vb_result bin_path_of(const char* path, char* out, size_t out_size, vb_error* err)
{
    const char* slash = strrchr(path, '/');
    const char* name = slash ? slash + 1 : path;
    const char* dot = strrchr(name, '.');
    size_t stem = dot && dot != name ? (size_t)(dot - path) : strlen(path);
    if (dot && strcmp(dot, ".bin") == 0)
        return vb_error_set(err, VB_E_USAGE, "%s: the .gltf and its .bin would be the same file", path);
    if (stem + 5 > out_size)
        return vb_error_set(err, VB_E_USAGE, "%s: path too long", path);
    memcpy(out, path, stem);
    memcpy(out + stem, ".bin", 5);
    return VB_OK;
}

/* A file name as a URI: everything but RFC 3986 unreserved characters percent-encoded
 * ('+' too: tinygltf decodes it as a space). */
static void sb_uri_component(vb_sb* b, const char* s)
{
    static const char hex[] = "0123456789ABCDEF";
    for (const unsigned char* p = (const unsigned char*)s; *p; ++p) {
        if ((*p >= 'A' && *p <= 'Z') || (*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9') || *p == '-' ||
            *p == '.' || *p == '_' || *p == '~') {
            vb_sb_bytes(b, p, 1);
        } else {
            const char esc[3] = {'%', hex[*p >> 4], hex[*p & 15]};
            vb_sb_bytes(b, esc, 3);
        }
    }
}

typedef struct view {
    size_t offset, length;
    int target;
} view;

vb_result vb_gltf_write(const char* path, const vb_mesh* mesh, const vb_gltf_write_options* opt, vb_error* err)
{
    static const vb_gltf_write_options defaults = {NULL, NULL};
    if (!opt)
        opt = &defaults;
    char bin_path[4096];
    vb_result rc = bin_path_of(path, bin_path, sizeof(bin_path), err);
    if (rc != VB_OK)
        return rc;

    const size_t nv = mesh->vertex_count;
    if (nv > UINT32_MAX)
        return vb_error_set(err, VB_E_LIMIT, "%s: more than 2^32 vertices", path);
    if (!all_finite(mesh->positions, 3 * nv) || (mesh->normals && !all_finite(mesh->normals, 3 * nv)) ||
        (mesh->texcoords && !all_finite(mesh->texcoords, 2 * nv)) ||
        (mesh->tangents && !all_finite(mesh->tangents, 4 * nv)))
        return vb_error_set(err, VB_E_INPUT, "%s: the mesh has non-finite vertex data", path);
    for (size_t i = 0; i < 3 * mesh->triangle_count; ++i)
        if (mesh->indices[i] >= nv)
            return vb_error_set(err, VB_E_INPUT, "%s: the mesh has an index out of range", path);
    size_t written_prims = 0; /* glTF accessors hold at least one element: empty primitives are left out */
    for (size_t p = 0; p < mesh->primitive_count; ++p) {
        const vb_primitive* pr = &mesh->primitives[p];
        if ((size_t)pr->first_triangle + pr->triangle_count > mesh->triangle_count)
            return vb_error_set(err, VB_E_INPUT, "%s: primitive %zu is past the triangles", path, p);
        written_prims += pr->triangle_count > 0;
    }
    const int has_data = nv > 0 && written_prims > 0;

    /* ---- the .bin: one tightly packed view per attribute, then every index */
    vb_sb bin = {0};
    view views[5];
    int view_count = 0;
    int acc_position = -1, acc_normal = -1, acc_texcoord = -1, acc_tangent = -1;
    if (has_data) {
        const struct {
            const float* data;
            size_t comps;
            int* accessor;
        } attrs[4] = {{mesh->positions, 3, &acc_position},
                      {mesh->normals, 3, &acc_normal},
                      {mesh->texcoords, 2, &acc_texcoord},
                      {mesh->tangents, 4, &acc_tangent}};
        for (int a = 0; a < 4; ++a) {
            if (!attrs[a].data)
                continue;
            views[view_count] = (view){bin.len, 4 * attrs[a].comps * nv, 34962 /* ARRAY_BUFFER */};
            *attrs[a].accessor = view_count++;
            sb_floats(&bin, attrs[a].data, attrs[a].comps * nv);
        }
        views[view_count++] = (view){bin.len, 12 * mesh->triangle_count, 34963 /* ELEMENT_ARRAY_BUFFER */};
        for (size_t i = 0; i < 3 * mesh->triangle_count; ++i)
            sb_le32(&bin, mesh->indices[i]);
    }

    /* ---- the JSON */
    vb_sb js = {0};
    vb_sb_printf(&js, "{\n  \"asset\": {\"version\": \"2.0\"");
    if (opt->generator) {
        vb_sb_printf(&js, ", \"generator\": ");
        vb_sb_json_string(&js, opt->generator);
    }
    vb_sb_printf(&js, "},\n  \"scene\": 0,\n  \"scenes\": [{\"nodes\": [0]}],\n");
    vb_sb_printf(&js, "  \"nodes\": [%s],\n", has_data ? "{\"mesh\": 0}" : "{}");
    if (has_data) {
        const int material = opt->normal_map_uri != NULL;
        vb_sb_printf(&js, "  \"meshes\": [{\"primitives\": [");
        int acc = view_count - 1; /* attribute accessors are numbered like their views */
        const char* sep = "\n";
        for (size_t p = 0; p < mesh->primitive_count; ++p) {
            if (!mesh->primitives[p].triangle_count)
                continue;
            vb_sb_printf(&js, "%s    {\"attributes\": {\"POSITION\": %d", sep, acc_position);
            if (acc_normal >= 0)
                vb_sb_printf(&js, ", \"NORMAL\": %d", acc_normal);
            if (acc_texcoord >= 0)
                vb_sb_printf(&js, ", \"TEXCOORD_0\": %d", acc_texcoord);
            if (acc_tangent >= 0)
                vb_sb_printf(&js, ", \"TANGENT\": %d", acc_tangent);
            vb_sb_printf(&js, "}, \"indices\": %d%s, \"mode\": 4}", acc++, material ? ", \"material\": 0" : "");
            sep = ",\n";
        }
        vb_sb_printf(&js, "\n  ]}],\n");
        if (material) {
            vb_sb_printf(&js, "  \"materials\": [{\"normalTexture\": {\"index\": 0}}],\n");
            vb_sb_printf(&js, "  \"textures\": [{\"sampler\": 0, \"source\": 0}],\n");
            vb_sb_printf(&js,
                         "  \"samplers\": [{\"magFilter\": 9729, \"minFilter\": 9987, \"wrapS\": 10497, "
                         "\"wrapT\": 10497}],\n");
            vb_sb_printf(&js, "  \"images\": [{\"uri\": ");
            vb_sb_json_string(&js, opt->normal_map_uri);
            vb_sb_printf(&js, "}],\n");
        }

        vb_sb_printf(&js, "  \"accessors\": [\n");
        float lo[3], hi[3];
        for (int c = 0; c < 3; ++c)
            lo[c] = hi[c] = mesh->positions[c];
        for (size_t v = 1; v < nv; ++v)
            for (int c = 0; c < 3; ++c) {
                const float x = mesh->positions[3 * v + c];
                lo[c] = x < lo[c] ? x : lo[c];
                hi[c] = x > hi[c] ? x : hi[c];
            }
        vb_sb_printf(&js,
                     "    {\"bufferView\": %d, \"componentType\": 5126, \"count\": %zu, \"type\": \"VEC3\", \"min\": [",
                     acc_position, nv);
        for (int c = 0; c < 3; ++c) {
            sb_float(&js, lo[c]);
            vb_sb_printf(&js, c < 2 ? ", " : "], \"max\": [");
        }
        for (int c = 0; c < 3; ++c) {
            sb_float(&js, hi[c]);
            vb_sb_printf(&js, c < 2 ? ", " : "]}");
        }
        if (acc_normal >= 0)
            vb_sb_printf(&js,
                         ",\n    {\"bufferView\": %d, \"componentType\": 5126, \"count\": %zu, \"type\": \"VEC3\"}",
                         acc_normal, nv);
        if (acc_texcoord >= 0)
            vb_sb_printf(&js,
                         ",\n    {\"bufferView\": %d, \"componentType\": 5126, \"count\": %zu, \"type\": \"VEC2\"}",
                         acc_texcoord, nv);
        if (acc_tangent >= 0)
            vb_sb_printf(&js,
                         ",\n    {\"bufferView\": %d, \"componentType\": 5126, \"count\": %zu, \"type\": \"VEC4\"}",
                         acc_tangent, nv);
        for (size_t p = 0; p < mesh->primitive_count; ++p) {
            const vb_primitive* pr = &mesh->primitives[p];
            if (!pr->triangle_count)
                continue;
            vb_sb_printf(&js,
                         ",\n    {\"bufferView\": %d, \"byteOffset\": %zu, \"componentType\": 5125, \"count\": %zu, "
                         "\"type\": \"SCALAR\"}",
                         view_count - 1, (size_t)12 * pr->first_triangle, (size_t)3 * pr->triangle_count);
        }
        vb_sb_printf(&js, "\n  ],\n  \"bufferViews\": [");
        for (int v = 0; v < view_count; ++v)
            vb_sb_printf(&js, "%s\n    {\"buffer\": 0, \"byteOffset\": %zu, \"byteLength\": %zu, \"target\": %d}",
                         v ? "," : "", views[v].offset, views[v].length, views[v].target);
        const char* slash = strrchr(bin_path, '/');
        vb_sb_printf(&js, "\n  ],\n  \"buffers\": [{\"byteLength\": %zu, \"uri\": \"", bin.len);
        sb_uri_component(&js, slash ? slash + 1 : bin_path);
        vb_sb_printf(&js, "\"}],\n");
    }
    /* drop the last ",\n" so that the object closes cleanly */
    if (js.len >= 2 && !js.failed)
        js.len -= 2;
    vb_sb_printf(&js, "\n}\n");

    if (bin.failed || js.failed) {
        vb_free(bin.data);
        vb_free(js.data);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    }
    /* the .bin first, so that a reader never finds a .gltf whose buffer is not there yet */
    rc = has_data ? vb_file_write_atomic(bin_path, bin.data, bin.len, err) : VB_OK;
    if (rc == VB_OK) {
        rc = vb_file_write_atomic(path, js.data, js.len, err);
        if (rc != VB_OK && has_data)
            remove(bin_path); /* no half-written pair left behind (SPEC §5) */
    }
    vb_free(bin.data);
    vb_free(js.data);
    return rc;
}
