/* This file is part of volbake; see vb.h for version/license details */
/* Wavefront OBJ reader (SPEC §3.2) on tinyobjloader (Debian's float build: real_t = float,
 * so TINYOBJLOADER_USE_DOUBLE stays undefined to match the library). */
#include "io_internal.h"
#include "io_mesh_file.h"
#include "io_module.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <istream>
#include <new>
#include <streambuf>
#include <string>
#include <unordered_map>
#include <vector>

#include <tiny_obj_loader.h>

namespace {

/* A read-only istream over caller memory (no copy of the file). */
struct MemoryBuf : std::streambuf {
    MemoryBuf(const char* data, size_t size)
    {
        char* p = const_cast<char*>(data); /* get area only: never written */
        setg(p, p, p + size);
    }
};

/* mtllib is a plain relative path: confined to the asset's directory like glTF URIs
 * (no absolute path, no ".." segment). */
bool mtl_path_ok(const std::string& s)
{
    if (s.empty() || s.find('\0') != std::string::npos || s[0] == '/' || s[0] == '\\' || (s.size() > 1 && s[1] == ':'))
        return false;
    return !vbmesh::has_parent_segment(s);
}

/* Materials only name a primitive's material id for OBJ (nothing selects by them), so a
 * missing, unreadable or refused .mtl is only a missing material: returning false makes
 * tinyobjloader fall back to the default material with a warning we drop. */
class ConfinedMtlReader : public tinyobj::MaterialReader {
public:
    ConfinedMtlReader(const char* base_dir, vb_mesh_info* info, const vb_mesh_read_options& opt)
        : base_dir_(base_dir), info_(info), opt_(opt)
    {
    }
    bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                    std::map<std::string, int>* names, std::string* warn, std::string* err) override
    {
        if (!base_dir_ || !mtl_path_ok(name))
            return false;
        std::string path = base_dir_;
        if (path.back() != '/')
            path += '/';
        path += name;
        uint8_t* data = NULL;
        size_t size = 0;
        /* SPEC §3.2 after symlinks too, unless --follow-symlinks (a refused .mtl is a missing one) */
        if (vb_path_confined(path.c_str(), base_dir_, NULL) != VB_OK ||
            vb_file_read_all(path.c_str(), 0, &data, &size, NULL) != VB_OK)
            return false;
        if (opt_.on_file)
            opt_.on_file(opt_.on_file_user, path.c_str(), data, size);
        std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
        vb_free(data);
        tinyobj::LoadMtl(names, materials, &in, warn, err);
        if (info_->external_files < sizeof(info_->external) / sizeof(info_->external[0]))
            snprintf(info_->external[info_->external_files], sizeof(info_->external[0]), "%s", path.c_str());
        info_->external_files++;
        return true;
    }

private:
    const char* base_dir_;
    vb_mesh_info* info_;
    const vb_mesh_read_options& opt_;
};

struct Corner {
    int v, t, n;
    bool operator==(const Corner& o) const { return v == o.v && t == o.t && n == o.n; }
};
struct CornerHash {
    size_t operator()(const Corner& c) const
    {
        return (size_t)c.v * 73856093u ^ (size_t)c.t * 19349663u ^ (size_t)c.n * 83492791u;
    }
};

/* tinyobjloader reads a number it cannot parse ("nan", "inf", "1x") as 0 without a word,
 * so every number of a v, vt and vn line is checked first: a finite decimal number in
 * full (strtod syntax without its nan/inf/hex forms), else an input error naming the line. */
vb_result check_numbers(const char* data, size_t size, const char* name, vb_error* err)
{
    size_t line = 1;
    for (size_t i = 0; i < size; ++line) {
        size_t end = i;
        while (end < size && data[end] != '\n')
            ++end;
        size_t p = i;
        auto blank = [&](size_t k) { return data[k] == ' ' || data[k] == '\t' || data[k] == '\r'; };
        while (p < end && blank(p))
            ++p;
        const bool vertex =
            end - p >= 2 && data[p] == 'v' &&
            (blank(p + 1) || ((data[p + 1] == 't' || data[p + 1] == 'n') && end - p >= 3 && blank(p + 2)));
        if (vertex) {
            p += data[p + 1] == 't' || data[p + 1] == 'n' ? 2 : 1;
            for (;;) {
                while (p < end && blank(p))
                    ++p;
                if (p == end || data[p] == '#')
                    break;
                size_t q = p;
                while (q < end && !blank(q) && data[q] != '#')
                    ++q;
                char tok[64];
                const size_t n = q - p;
                bool ok = n < sizeof(tok);
                for (size_t k = p; ok && k < q; ++k)
                    ok = strchr("0123456789+-.eE", data[k]) != nullptr;
                if (ok) {
                    memcpy(tok, data + p, n);
                    tok[n] = 0;
                    char* stop = nullptr;
                    const double v = strtod(tok, &stop);
                    ok = stop == tok + n && std::isfinite(v) && std::fabs(v) <= FLT_MAX;
                }
                if (!ok)
                    return vb_error_set(err, VB_E_INPUT, "%s: line %zu: \"%.*s\" is not a finite number", name, line,
                                        (int)std::min<size_t>(n, 32), data + p);
                p = q;
            }
        }
        i = end + 1;
    }
    return VB_OK;
}

vb_result read_obj(const char* data, size_t size, const char* name, const char* base_dir,
                   const vb_mesh_read_options& opt, vb_mesh** out, vb_mesh_info* info, vb_error* err)
{
    vb_result nrc = check_numbers(data, size, name, err);
    if (nrc != VB_OK)
        return nrc;
    MemoryBuf buf(data, size);
    std::istream in(&buf);
    ConfinedMtlReader mtl(base_dir, info, opt);
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, terr;
    if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &terr, &in, &mtl, /*triangulate*/ true,
                          /*default_vcols_fallback*/ false))
        return vb_error_set(err, VB_E_INPUT, "%s: %s", name,
                            vbmesh::first_line(terr, "tinyobjloader could not parse it").c_str()); /* names the line */

    const int texcoord_set = opt.uv_set_given ? opt.uv_set : 0;
    if (opt.want_texcoords && texcoord_set != 0)
        return vb_error_set(err, VB_E_INPUT, "%s: OBJ has one texture coordinate set; TEXCOORD_%d does not exist", name,
                            texcoord_set);
    if (opt.want_tangents)
        return vb_error_set(err, VB_E_INPUT, "%s: OBJ has no tangents (TANGENT)", name);

    const int nv = (int)(attrib.vertices.size() / 3), nt = (int)(attrib.texcoords.size() / 2),
              nn = (int)(attrib.normals.size() / 3);
    std::vector<Corner> verts; /* unique (v, vt, vn) in first-seen order */
    std::vector<uint32_t> indices;
    std::vector<vb_primitive> prims;
    bool uv_missing = false; /* want_texcoords 2: a face without vt (then no texcoords) */

    for (size_t s = 0; s < shapes.size(); ++s) {
        const tinyobj::shape_t& sh = shapes[s];
        if (!sh.lines.indices.empty() || !sh.points.indices.empty())
            info->primitives_skipped++; /* line and point elements are never baked */
        if (sh.mesh.indices.empty())
            continue;
        vb_primitive prim{};
        prim.first_triangle = (uint32_t)(indices.size() / 3);
        prim.material = sh.mesh.material_ids.empty() ? -1 : sh.mesh.material_ids[0];
        prim.mesh = -1;
        prim.node = -1;
        /* OBJ has no marker for a tangent-space normal map (an .mtl "bump"/"norm" map may be a
         * height map or a normal map in any space), so every OBJ primitive counts as
         * normal-mapped and selected (SPEC §2 "selected primitive"). */
        prim.flags = VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED;
        prim.texcoord_set = texcoord_set;

        /* vertices are deduplicated per shape, so primitives own their vertices as in glTF */
        std::unordered_map<Corner, uint32_t, CornerHash> seen;
        size_t at = 0;
        for (size_t f = 0; f < sh.mesh.num_face_vertices.size(); ++f) {
            const size_t fv = sh.mesh.num_face_vertices[f];
            if (at + fv > sh.mesh.indices.size())
                return vb_error_set(err, VB_E_INPUT, "%s: shape %zu: truncated face list", name, s);
            uint32_t corner[256];
            for (size_t k = 0; k < fv; ++k) {
                const tinyobj::index_t& ix = sh.mesh.indices[at + k];
                /* tinyobjloader only warns about indices past the end */
                if (ix.vertex_index < 0 || ix.vertex_index >= nv || ix.texcoord_index < -1 || ix.texcoord_index >= nt ||
                    ix.normal_index < -1 || ix.normal_index >= nn)
                    return vb_error_set(err, VB_E_INPUT,
                                        "%s: shape %zu face %zu refers to a v/vt/vn that does not exist", name, s, f);
                if (opt.want_texcoords == 2 && ix.texcoord_index < 0)
                    uv_missing = true;
                else if (opt.want_texcoords && ix.texcoord_index < 0)
                    return vb_error_set(err, VB_E_INPUT, "%s: shape %zu face %zu has no texture coordinates (vt)", name,
                                        s, f);
                const Corner c = {ix.vertex_index, ix.texcoord_index, ix.normal_index};
                auto it = seen.find(c);
                if (it == seen.end()) {
                    if (verts.size() >= UINT32_MAX)
                        return vb_error_set(err, VB_E_LIMIT, "%s: more than 2^32 vertices", name);
                    it = seen.emplace(c, (uint32_t)verts.size()).first;
                    verts.push_back(c);
                }
                corner[k] = it->second;
            }
            at += fv;
            for (size_t k = 2; k < fv; ++k) { /* already triangles; a fan if tinyobjloader left a polygon */
                indices.push_back(corner[0]);
                indices.push_back(corner[k - 1]);
                indices.push_back(corner[k]);
            }
        }
        prim.triangle_count = (uint32_t)(indices.size() / 3 - prim.first_triangle);
        prims.push_back(prim);
        info->primitives++;
        info->primitives_selected++;
    }

    vb_mesh* mesh = nullptr;
    vb_result rc = vb_mesh_create(verts.size(), indices.size() / 3, prims.size(), opt.want_texcoords && !uv_missing, 0,
                                  &mesh, err);
    if (rc != VB_OK)
        return rc;
    bool missing_normals = false;
    for (size_t i = 0; i < verts.size(); ++i) {
        const Corner& c = verts[i];
        for (int k = 0; k < 3; ++k)
            mesh->positions[3 * i + k] = attrib.vertices[3 * (size_t)c.v + k];
        if (c.n >= 0) {
            float* n = &mesh->normals[3 * i];
            for (int k = 0; k < 3; ++k)
                n[k] = attrib.normals[3 * (size_t)c.n + k];
            const double l = std::sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
            for (int k = 0; k < 3; ++k)
                n[k] = l > 0.0 && std::isfinite(l) ? (float)(n[k] / l) : 0.0f;
        } else {
            missing_normals = true;
        }
        if (mesh->texcoords && c.t >= 0) {
            mesh->texcoords[2 * i] = attrib.texcoords[2 * (size_t)c.t];
            /* vt has a bottom-left origin; vb_mesh texcoords are always glTF's (top-left) */
            mesh->texcoords[2 * i + 1] = 1.0f - attrib.texcoords[2 * (size_t)c.t + 1];
        }
        const float* p = &mesh->positions[3 * i];
        const float* uv = mesh->texcoords ? &mesh->texcoords[2 * i] : p;
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]) || !std::isfinite(uv[0]) ||
            !std::isfinite(uv[1])) {
            vb_mesh_free(mesh);
            return vb_error_set(err, VB_E_INPUT, "%s: v %d or its vt is not finite", name, c.v + 1);
        }
    }
    std::copy(indices.begin(), indices.end(), mesh->indices);
    std::copy(prims.begin(), prims.end(), mesh->primitives);
    if (missing_normals) {
        /* area-weighted normals where vn is absent; given vn are kept */
        std::vector<float> given(mesh->normals, mesh->normals + 3 * verts.size());
        vb_mesh_compute_normals(mesh);
        for (size_t i = 0; i < verts.size(); ++i)
            if (verts[i].n >= 0)
                std::copy(&given[3 * i], &given[3 * i + 3], &mesh->normals[3 * i]);
        mesh->normals_computed = 1;
    }
    *out = mesh;
    return VB_OK;
}

vb_result guarded_read(const void* data, size_t size, const char* name, const char* base_dir,
                       const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info, vb_error* err)
{
    *out = NULL;
    vb_mesh_info local_info;
    if (!info)
        info = &local_info;
    memset(info, 0, sizeof(*info));
    vb_mesh_read_options o;
    memset(&o, 0, sizeof(o));
    if (opt)
        o = *opt;
    return vbmesh::guarded(
        name, err, [&]() { return read_obj(static_cast<const char*>(data), size, name, base_dir, o, out, info, err); });
}

} /* namespace */

extern "C" {

vb_result vbm_obj_read_memory(const void* data, size_t size, const char* name, const vb_mesh_read_options* opt,
                              vb_mesh** out, vb_mesh_info* info, vb_error* err)
{
    /* from memory there is no directory: mtllib is never read */
    return guarded_read(data, size, name ? name : "<memory>", NULL, opt, out, info, err);
}

vb_result vbm_obj_read(const char* path, const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info,
                       vb_error* err)
{
    return vbmesh::read_file(path, opt, out, err, [&](const uint8_t* data, size_t size, const char* dir) {
        return guarded_read(data, size, path, dir, opt, out, info, err);
    });
}

} /* extern "C" */
