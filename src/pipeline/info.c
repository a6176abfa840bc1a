/* This file is part of volbake; see vb.h for version/license details */
/* The info job: describes any volbake input or output (SPEC §6 `info`), by extension.
 *
 * Decisions, written down where SPEC is silent:
 * - A .vdb is described grid by grid whatever it holds.  When it has VEUV grids (`uv`,
 *   or `u` and `v`) it is also read exactly as `bake` reads it, so that info fails
 *   (exit 3) on what bake would refuse; when it has a `tangent` grid it is read as a
 *   texture for the texel statistics.  Other .vdb files are described only (exit 0).
 * - Texel statistics decode every texel (vb_unpack_texel); present means w != 0.
 * - A mesh is read as bake reads it without --all-primitives: a primitive needs
 *   tangents when it is selected for the bake (a tangent-space normal map in glTF;
 *   every OBJ primitive, OBJ having no normal-map marker). */
#define _POSIX_C_SOURCE 200809L
#include "../vb.h"
#include "../core/settings.h"

#include <errno.h>
#include <math.h>
#include <string.h>
#include <sys/stat.h>

void vb_texture_compute_stats(const vb_texture* tex, vb_texture_stats* out)
{
    memset(out, 0, sizeof(*out));
    const vb_format_info* f = tex ? vb_format_get(tex->format) : NULL;
    if (!f || !tex->data)
        return;
    out->texels = (uint64_t)tex->dims[0] * tex->dims[1] * tex->dims[2];
    double lmin = INFINITY, lmax = 0.0;
    size_t i = 0;
    for (uint32_t z = 0; z < tex->dims[2]; ++z)
        for (uint32_t y = 0; y < tex->dims[1]; ++y)
            for (uint32_t x = 0; x < tex->dims[0]; ++x, ++i) {
                float t[4];
                vb_unpack_texel(tex->format, tex->data + i * f->bytes, t);
                int finite = isfinite(t[0]) && isfinite(t[1]) && isfinite(t[2]) && isfinite(t[3]);
                out->nonfinite += !finite;
                if (t[3] == 0.0f)
                    continue;
                const int32_t idx[3] = {(int32_t)(tex->index_min[0] + (int64_t)x),
                                        (int32_t)(tex->index_min[1] + (int64_t)y),
                                        (int32_t)(tex->index_min[2] + (int64_t)z)};
                for (int a = 0; a < 3; ++a) {
                    if (!out->present || idx[a] < out->present_min[a])
                        out->present_min[a] = idx[a];
                    if (!out->present || idx[a] > out->present_max[a])
                        out->present_max[a] = idx[a];
                }
                out->present++;
                out->positive += t[3] > 0.0f;
                out->negative += t[3] < 0.0f;
                if (!finite)
                    continue;
                double len = sqrt((double)t[0] * t[0] + (double)t[1] * t[1] + (double)t[2] * t[2]);
                out->zero_vector += len == 0.0;
                lmin = len < lmin ? len : lmin;
                lmax = len > lmax ? len : lmax;
            }
    out->length_min = lmin == INFINITY ? 0.0 : lmin;
    out->length_max = lmax;
}

static char* copy_text(const char* s)
{
    size_t n = s ? strlen(s) : 0;
    char* c = (char*)vb_malloc(n + 1);
    if (c) {
        if (n)
            memcpy(c, s, n);
        c[n] = 0;
    }
    return c;
}

/* volbake.tangent's name when it is one the settings table knows (else left empty) */
static void tangent_name(const char* kv, char out[8])
{
    char v[16];
    vb_setting_value t;
    const vb_setting* s = vb_setting_get(VB_SET_TANGENT);
    if (vb_kv_lookup(kv, s->meta_key, v, sizeof(v)) && vb_setting_parse(s, v, &t, NULL, 0))
        snprintf(out, 8, "%s", vb_setting_name_of(s, t.i));
}

/* The texture description and statistics; the texels themselves are dropped. */
static vb_result read_texture(const char* path, vb_info_report* rep, vb_error* err)
{
    vb_texture* tex = NULL;
    char* kv = NULL;
    vb_result r = vb_texture_read(path, &tex, &kv, err);
    if (r != VB_OK)
        return r;
    vb_texture_compute_stats(tex, &rep->stats);
    rep->texture = *tex;
    rep->texture.data = NULL;
    rep->has_texture = 1;
    tangent_name(kv, rep->tangent);
    vb_texture_free(tex);
    if (!rep->keys)
        rep->keys = kv;
    else
        vb_free(kv);
    return VB_OK;
}

static vb_result info_vdb(const vb_info_job* job, vb_info_report* rep, vb_error* err)
{
    vb_result r = vb_vdb_describe(job->path, &rep->vdb, err);
    if (r != VB_OK)
        return r;
    int has_uv = 0, has_u = 0, has_v = 0, has_tangent = 0;
    for (size_t i = 0; i < rep->vdb->grid_count; ++i) {
        const char* n = rep->vdb->grids[i].name;
        has_uv |= !strcmp(n, "uv");
        has_u |= !strcmp(n, "u");
        has_v |= !strcmp(n, "v");
        has_tangent |= !strcmp(n, "tangent");
    }
    rep->keys = copy_text(rep->vdb->metadata);
    if (!rep->keys)
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", job->path);
    if (has_uv || (has_u && has_v)) {
        vb_volume* vol = NULL;
        r = vb_vdb_read_veuv(job->path, &vol, &rep->veuv_info, err);
        if (r != VB_OK)
            return r;
        rep->veuv_invalid = vb_volume_drop_invalid(vol);
        vb_volume_compute_stats(vol, &rep->veuv);
        vb_volume_free(vol);
        rep->has_veuv = 1;
    }
    if (has_tangent) {
        vb_texture* tex = NULL;
        r = vb_vdb_read_tangents(job->path, job->max_texels, &tex, NULL, err);
        if (r != VB_OK)
            return r;
        vb_texture_compute_stats(tex, &rep->stats);
        rep->texture = *tex;
        rep->texture.data = NULL;
        rep->has_texture = 1;
        vb_texture_free(tex);
        tangent_name(rep->keys, rep->tangent);
    }
    return VB_OK;
}

static vb_result info_mesh(const vb_info_job* job, vb_info_report* rep, vb_error* err)
{
    vb_mesh_read_options opt;
    memset(&opt, 0, sizeof(opt));
    vb_mesh* mesh = NULL;
    vb_result r = vb_mesh_read(job->path, &opt, &mesh, &rep->mesh_info, err);
    if (r != VB_OK)
        return r;
    rep->vertices = mesh->vertex_count;
    rep->triangles = mesh->triangle_count;
    rep->normals_computed = mesh->normals_computed;
    rep->primitive_count = mesh->primitive_count;
    if (mesh->primitive_count) {
        rep->primitives = (vb_primitive*)vb_malloc(mesh->primitive_count * sizeof(vb_primitive));
        if (!rep->primitives) {
            vb_mesh_free(mesh);
            return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", job->path);
        }
        memcpy(rep->primitives, mesh->primitives, mesh->primitive_count * sizeof(vb_primitive));
    }
    for (size_t i = 0; i < mesh->primitive_count; ++i)
        rep->needs_tangents += (mesh->primitives[i].flags & VB_PRIM_SELECTED) != 0;
    vb_mesh_free(mesh);
    return VB_OK;
}

vb_result vb_info_run(const vb_info_job* job, vb_info_report* rep, vb_error* err)
{
    memset(rep, 0, sizeof(*rep));
    char ext[16];
    vb_path_ext(job->path, ext, sizeof(ext));
    if (!strcmp(ext, "vdb"))
        rep->kind = VB_INFO_VDB;
    else if (!strcmp(ext, "ktx2"))
        rep->kind = VB_INFO_KTX2;
    else if (!strcmp(ext, "raw"))
        rep->kind = VB_INFO_RAW;
    else if (!strcmp(ext, "gltf") || !strcmp(ext, "glb") || !strcmp(ext, "obj"))
        rep->kind = VB_INFO_MESH;
    else
        return vb_error_set(err, VB_E_USAGE, "%s: unknown extension (info reads .vdb, .ktx2, .raw, .gltf, .glb, .obj)",
                            job->path);
    struct stat st;
    if (stat(job->path, &st) != 0)
        return vb_error_set(err, VB_E_IO, "%s: cannot open: %s", job->path, strerror(errno));
    if (S_ISDIR(st.st_mode))
        return vb_error_set(err, VB_E_IO, "%s: cannot open: is a directory", job->path);
    rep->file_bytes = (uint64_t)st.st_size;

    vb_result r = VB_OK;
    switch (rep->kind) {
    case VB_INFO_KTX2: {
        uint8_t* data = NULL;
        size_t size = 0;
        r = vb_file_read_all(job->path, 0, &data, &size, err);
        if (r == VB_OK)
            r = vb_ktx2_parse_header(data, size, job->path, &rep->ktx2, err);
        vb_free(data);
        if (r == VB_OK)
            r = read_texture(job->path, rep, err);
        break;
    }
    case VB_INFO_RAW:
        vb_raw_json_path(job->path, rep->raw_json_path, sizeof(rep->raw_json_path));
        r = read_texture(job->path, rep, err);
        break;
    case VB_INFO_VDB: r = info_vdb(job, rep, err); break;
    case VB_INFO_MESH: r = info_mesh(job, rep, err); break;
    }
    if (r != VB_OK)
        vb_info_report_free(rep);
    return r;
}

void vb_info_report_free(vb_info_report* rep)
{
    if (!rep)
        return;
    vb_free(rep->keys);
    vb_vdb_desc_free(rep->vdb);
    vb_free(rep->primitives);
    vb_info_kind kind = rep->kind;
    memset(rep, 0, sizeof(*rep));
    rep->kind = kind;
}

/* ------------------------------------------------------------------ JSON */

static void json_i3(vb_sb* sb, const char* key, const int32_t v[3])
{
    vb_json_begin(sb, key, '[');
    for (int i = 0; i < 3; ++i)
        vb_json_i64(sb, NULL, v[i]);
    vb_json_end(sb, ']');
}

static void json_u(vb_sb* sb, const char* key, const uint32_t* v, int n)
{
    vb_json_begin(sb, key, '[');
    for (int i = 0; i < n; ++i)
        vb_json_u64(sb, NULL, v[i]);
    vb_json_end(sb, ']');
}

static void json_nums(vb_sb* sb, const char* key, const double* v, int n)
{
    vb_json_begin(sb, key, '[');
    for (int i = 0; i < n; ++i)
        vb_json_num(sb, NULL, v[i]);
    vb_json_end(sb, ']');
}

/* "key=value\n" lines as one object (in their order) */
static void json_kv(vb_sb* sb, const char* key, const char* lines)
{
    vb_json_begin(sb, key, '{');
    for (const char* p = lines; p && *p;) {
        const char* eol = strchr(p, '\n');
        size_t len = eol ? (size_t)(eol - p) : strlen(p);
        const char* eq = (const char*)memchr(p, '=', len);
        if (eq) {
            char k[256], v[4096];
            snprintf(k, sizeof(k), "%.*s", (int)(eq - p), p);
            snprintf(v, sizeof(v), "%.*s", (int)(len - (size_t)(eq - p) - 1), eq + 1);
            vb_json_str(sb, k, v);
        }
        p += len + (eol ? 1 : 0);
    }
    vb_json_end(sb, '}');
}

static void json_ktx2(vb_sb* sb, const vb_ktx2_header* h)
{
    char buf[32];
    vb_json_begin(sb, "ktx2", '{');
    vb_json_u64(sb, "vk_format", h->vk_format);
    vb_json_str(sb, "vk_format_name", vb_ktx2_value_name(VB_KTX2_VK_FORMAT, h->vk_format, buf, sizeof(buf)));
    vb_json_u64(sb, "type_size", h->type_size);
    vb_json_u64(sb, "pixel_width", h->pixel_width);
    vb_json_u64(sb, "pixel_height", h->pixel_height);
    vb_json_u64(sb, "pixel_depth", h->pixel_depth);
    vb_json_u64(sb, "layer_count", h->layer_count);
    vb_json_u64(sb, "face_count", h->face_count);
    vb_json_u64(sb, "level_count", h->level_count);
    vb_json_u64(sb, "supercompression", h->supercompression);
    vb_json_str(sb, "supercompression_name", vb_ktx2_value_name(VB_KTX2_SCHEME, h->supercompression, buf, sizeof(buf)));
    vb_json_begin(sb, "index", '{');
    vb_json_u64(sb, "dfd_offset", h->dfd_offset);
    vb_json_u64(sb, "dfd_length", h->dfd_length);
    vb_json_u64(sb, "kvd_offset", h->kvd_offset);
    vb_json_u64(sb, "kvd_length", h->kvd_length);
    vb_json_u64(sb, "sgd_offset", h->sgd_offset);
    vb_json_u64(sb, "sgd_length", h->sgd_length);
    vb_json_end(sb, '}');
    vb_json_begin(sb, "level0", '{');
    vb_json_u64(sb, "offset", h->level_offset);
    vb_json_u64(sb, "length", h->level_length);
    vb_json_u64(sb, "uncompressed_length", h->level_uncompressed);
    vb_json_end(sb, '}');
    if (!h->has_dfd) {
        vb_json_raw(sb, "dfd", "null");
        vb_json_end(sb, '}');
        return;
    }
    vb_json_begin(sb, "dfd", '{');
    vb_json_u64(sb, "total_size", h->dfd_total);
    vb_json_u64(sb, "vendor_id", h->dfd_vendor);
    vb_json_u64(sb, "descriptor_type", h->dfd_type);
    vb_json_u64(sb, "version", h->dfd_version);
    vb_json_u64(sb, "block_size", h->dfd_block_size);
    vb_json_u64(sb, "color_model", h->color_model);
    vb_json_str(sb, "color_model_name", vb_ktx2_value_name(VB_KTX2_COLOR_MODEL, h->color_model, buf, sizeof(buf)));
    vb_json_u64(sb, "primaries", h->primaries);
    vb_json_str(sb, "primaries_name", vb_ktx2_value_name(VB_KTX2_PRIMARIES, h->primaries, buf, sizeof(buf)));
    vb_json_u64(sb, "transfer", h->transfer);
    vb_json_str(sb, "transfer_name", vb_ktx2_value_name(VB_KTX2_TRANSFER, h->transfer, buf, sizeof(buf)));
    vb_json_u64(sb, "flags", h->flags);
    json_u(sb, "texel_block", h->texel_block, 4);
    json_u(sb, "bytes_plane", h->bytes_plane, 8);
    vb_json_u64(sb, "sample_count", h->sample_count);
    vb_json_begin(sb, "samples", '[');
    for (uint32_t s = 0; s < h->sample_count && s < VB_KTX2_MAX_SAMPLES; ++s) {
        const vb_ktx2_sample* p = &h->samples[s];
        vb_json_begin(sb, NULL, '{');
        vb_json_u64(sb, "bit_offset", p->bit_offset);
        vb_json_u64(sb, "bit_length", p->bit_length);
        vb_json_u64(sb, "channel", p->channel);
        vb_json_begin(sb, "qualifiers", '[');
        static const char* const q[4] = {"LINEAR", "EXPONENT", "SIGNED", "FLOAT"};
        for (int b = 0; b < 4; ++b)
            if (p->qualifiers & (0x10u << b))
                vb_json_str(sb, NULL, q[b]);
        vb_json_end(sb, ']');
        vb_json_u64(sb, "sample_position", p->position);
        vb_json_u64(sb, "lower", p->lower);
        vb_json_u64(sb, "upper", p->upper);
        vb_json_end(sb, '}');
    }
    vb_json_end(sb, ']');
    vb_json_end(sb, '}');
    vb_json_end(sb, '}');
}

static void json_texture(vb_sb* sb, const vb_info_report* rep)
{
    const vb_texture* t = &rep->texture;
    const vb_format_info* f = vb_format_get(t->format);
    const vb_texture_stats* s = &rep->stats;
    vb_json_begin(sb, "texture", '{');
    vb_json_str(sb, "format", f->name);
    vb_json_u64(sb, "vk_format", f->vk_format);
    vb_json_str(sb, "vk_format_name", f->vk_name);
    vb_json_u64(sb, "bytes_per_texel", f->bytes);
    json_u(sb, "dims", t->dims, 3);
    json_i3(sb, "index_min", t->index_min);
    int32_t imax[3];
    for (int a = 0; a < 3; ++a)
        imax[a] = (int32_t)(t->index_min[a] + (int64_t)t->dims[a] - 1);
    json_i3(sb, "index_max", imax);
    double i2w[16];
    vb_affine_to_mat4(&t->index_to_world, i2w);
    json_nums(sb, "index_to_world", i2w, 16);
    json_nums(sb, "world_to_texture", t->world_to_texture, 16);
    vb_json_str(sb, "tangent", rep->tangent[0] ? rep->tangent : NULL);
    vb_json_end(sb, '}');
    vb_json_begin(sb, "texels", '{');
    vb_json_u64(sb, "total", s->texels);
    vb_json_u64(sb, "present", s->present);
    vb_json_u64(sb, "empty", s->texels - s->present);
    vb_json_u64(sb, "handedness_positive", s->positive);
    vb_json_u64(sb, "handedness_negative", s->negative);
    vb_json_u64(sb, "nonfinite", s->nonfinite);
    vb_json_u64(sb, "zero_vector", s->zero_vector);
    vb_json_num(sb, "length_min", s->length_min);
    vb_json_num(sb, "length_max", s->length_max);
    if (s->present) {
        json_i3(sb, "present_index_min", s->present_min);
        json_i3(sb, "present_index_max", s->present_max);
    } else {
        vb_json_raw(sb, "present_index_min", "null");
        vb_json_raw(sb, "present_index_max", "null");
    }
    vb_json_end(sb, '}');
}

static void json_vdb(vb_sb* sb, const vb_info_report* rep)
{
    const vb_vdb_desc* d = rep->vdb;
    vb_json_begin(sb, "vdb", '{');
    vb_json_u64(sb, "file_version", d->file_version);
    char lib[32];
    snprintf(lib, sizeof(lib), "%u.%u", d->library_major, d->library_minor);
    vb_json_str(sb, "library_version", lib);
    vb_json_str(sb, "uuid", d->uuid);
    json_kv(sb, "metadata", d->metadata);
    vb_json_begin(sb, "grids", '[');
    for (size_t i = 0; i < d->grid_count; ++i) {
        const vb_vdb_grid_desc* g = &d->grids[i];
        vb_json_begin(sb, NULL, '{');
        vb_json_str(sb, "name", g->name);
        vb_json_str(sb, "type", g->type);
        vb_json_str(sb, "value_type", g->value_type);
        vb_json_str(sb, "class", g->grid_class);
        vb_json_str(sb, "vector_type", g->vector_type[0] ? g->vector_type : NULL);
        vb_json_u64(sb, "active_voxels", g->active_voxels);
        vb_json_u64(sb, "leaf_count", g->leaf_count);
        vb_json_u64(sb, "active_tiles", g->active_tiles);
        if (g->empty) {
            vb_json_raw(sb, "index_min", "null");
            vb_json_raw(sb, "index_max", "null");
        } else {
            json_i3(sb, "index_min", g->index_min);
            json_i3(sb, "index_max", g->index_max);
        }
        vb_json_str(sb, "map_type", g->map_type);
        vb_json_bool(sb, "linear", g->linear);
        if (g->linear) {
            double m[16];
            vb_affine_to_mat4(&g->index_to_world, m);
            json_nums(sb, "index_to_world", m, 16);
        } else {
            vb_json_raw(sb, "index_to_world", "null");
        }
        json_nums(sb, "voxel_size", g->voxel_size, 3);
        if (g->zones >= 0)
            vb_json_i64(sb, "zones", g->zones);
        json_kv(sb, "metadata", g->metadata);
        vb_json_end(sb, '}');
    }
    vb_json_end(sb, ']');
    vb_json_end(sb, '}');
    if (rep->has_veuv) {
        const vb_volume_stats* v = &rep->veuv;
        vb_json_begin(sb, "veuv", '{');
        vb_json_str(sb, "uv_source", rep->veuv_info.uv_source);
        vb_json_str(sb, "zone_source", rep->veuv_info.zone_source);
        vb_json_u64(sb, "present", v->present);
        vb_json_u64(sb, "invalid", rep->veuv_invalid);
        vb_json_u64(sb, "zones", v->zones);
        vb_json_u64(sb, "tiles_expanded", rep->veuv_info.tiles_expanded);
        if (v->present) {
            json_i3(sb, "index_min", v->index_min);
            json_i3(sb, "index_max", v->index_max);
            uint32_t dims[3];
            for (int a = 0; a < 3; ++a)
                dims[a] = (uint32_t)((int64_t)v->index_max[a] - v->index_min[a] + 1);
            json_u(sb, "dims", dims, 3);
        }
        vb_json_end(sb, '}');
    }
}

static void json_mesh(vb_sb* sb, const vb_info_report* rep)
{
    vb_json_begin(sb, "mesh", '{');
    vb_json_u64(sb, "vertices", rep->vertices);
    vb_json_u64(sb, "triangles", rep->triangles);
    vb_json_bool(sb, "normals_computed", rep->normals_computed);
    vb_json_u64(sb, "primitives_skipped", rep->mesh_info.primitives_skipped);
    vb_json_u64(sb, "primitives_needing_tangents", rep->needs_tangents);
    vb_json_begin(sb, "external_files", '[');
    for (uint32_t i = 0; i < rep->mesh_info.external_files && i < 8; ++i)
        vb_json_str(sb, NULL, rep->mesh_info.external[i]);
    vb_json_end(sb, ']');
    vb_json_begin(sb, "primitives", '[');
    for (size_t i = 0; i < rep->primitive_count; ++i) {
        const vb_primitive* p = &rep->primitives[i];
        int needs = (p->flags & VB_PRIM_SELECTED) != 0;
        vb_json_begin(sb, NULL, '{');
        vb_json_u64(sb, "index", i);
        vb_json_i64(sb, "mesh", p->mesh);
        vb_json_i64(sb, "node", p->node);
        vb_json_i64(sb, "material", p->material);
        vb_json_u64(sb, "triangles", p->triangle_count);
        vb_json_bool(sb, "normal_map", (p->flags & VB_PRIM_NORMAL_MAP) != 0);
        vb_json_bool(sb, "needs_tangents", needs);
        if (needs)
            vb_json_i64(sb, "texcoord_set", p->texcoord_set);
        else
            vb_json_raw(sb, "texcoord_set", "null");
        vb_json_end(sb, '}');
    }
    vb_json_end(sb, ']');
    vb_json_end(sb, '}');
}

char* vb_info_report_json(const vb_info_report* rep, const vb_info_job* job)
{
    static const char* const kinds[] = {"vdb", "ktx2", "raw", "mesh"};
    vb_sb sb;
    memset(&sb, 0, sizeof(sb));
    vb_json_begin(&sb, NULL, '{');
    vb_json_str(&sb, "schema", "volbake.info/1");
    vb_json_str(&sb, "generator", job->generator ? job->generator : "volbake " VB_VERSION_STRING);
    vb_json_str(&sb, "path", job->path);
    vb_json_str(&sb, "kind", kinds[rep->kind]);
    vb_json_u64(&sb, "bytes", rep->file_bytes);
    if (rep->kind == VB_INFO_VDB) {
        vb_json_str(&sb, "content", rep->has_veuv && rep->has_texture ? "veuv+tangents"
                                    : rep->has_veuv                   ? "veuv"
                                    : rep->has_texture                ? "tangents"
                                                                      : "other");
        json_vdb(&sb, rep);
    }
    if (rep->kind == VB_INFO_KTX2)
        json_ktx2(&sb, &rep->ktx2);
    if (rep->kind == VB_INFO_RAW)
        vb_json_str(&sb, "json_path", rep->raw_json_path);
    if (rep->has_texture)
        json_texture(&sb, rep);
    if (rep->kind != VB_INFO_MESH)
        json_kv(&sb, "keys", rep->keys);
    if (rep->kind == VB_INFO_MESH)
        json_mesh(&sb, rep);
    vb_json_end(&sb, '}');
    return sb.failed ? NULL : sb.data;
}
