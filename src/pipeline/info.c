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
#include "../io/io_internal.h"
#include "../io/io_flipbook.h"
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

/* volbake.wCode as written (info prints any value; "" when absent: a file baked before it) */
static void w_code(const char* kv, vb_info_report* rep)
{
    if (!vb_kv_lookup(kv, VB_W_CODE_KEY, rep->w_code, sizeof(rep->w_code)))
        rep->w_code[0] = 0;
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
    w_code(kv, rep);
    vb_texture_free(tex);
    if (!rep->keys)
        rep->keys = kv;
    else
        vb_free(kv);
    return VB_OK;
}

static vb_result info_vdb(const vb_info_job* job, vb_info_report* rep, vb_error* err)
{
    /* the description, the VEUV grid and the tangents from one OpenVDB helper (loaded once) */
    vb_volume* vol = NULL;
    vb_texture* tex = NULL;
    vb_result r = vb_vdb_read_whole(job->path, job->max_texels, &rep->vdb, &vol, &rep->veuv_info, &tex, err);
    if (r != VB_OK)
        return r;
    rep->keys = copy_text(rep->vdb->metadata);
    if (!rep->keys) {
        vb_volume_free(vol);
        vb_texture_free(tex);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", job->path);
    }
    if (vol) {
        rep->veuv_invalid = vb_volume_drop_invalid(vol);
        vb_volume_compute_stats(vol, &rep->veuv);
        vb_volume_free(vol);
        rep->has_veuv = 1;
    }
    if (tex) {
        vb_texture_compute_stats(tex, &rep->stats);
        rep->texture = *tex;
        rep->texture.data = NULL;
        rep->has_texture = 1;
        vb_texture_free(tex);
        tangent_name(rep->keys, rep->tangent);
        w_code(rep->keys, rep);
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

/* The extensions info hands to vb_image_read (which goes by content: PNG to libpng, KTX
 * refused, the rest to OpenImageIO). */
static int image_ext(const char* ext)
{
    static const char* const exts[] = {"png", "jpg",  "jpeg", "tif",  "tiff", "tga",   "exr", "bmp",
                                       "hdr", "webp", "ppm",  "pgm",  "pnm",  "psd",   "dpx", "sgi",
                                       "iff", "jp2",  "gif",  "heic", "ktx",  "basis", NULL};
    for (int i = 0; exts[i]; ++i)
        if (!strcmp(ext, exts[i]))
            return 1;
    return 0;
}

/* A .png or .exr with its sidecar OUT.json next to it is read as the flipbook it describes. */
static int flipbook_sidecar(const char* path)
{
    const char* dot = strrchr(path, '.');
    if (!dot || (strcmp(dot, ".png") && strcmp(dot, ".exr")))
        return 0;
    char side[4096];
    struct stat st;
    vb_flipbook_sidecar_path(path, side, sizeof(side));
    return stat(side, &st) == 0 && S_ISREG(st.st_mode);
}

static vb_result info_image(const vb_info_job* job, vb_info_report* rep, vb_error* err)
{
    vb_image* img = NULL;
    vb_result r = vb_image_read(job->path, 0, &img, err);
    if (r != VB_OK)
        return r;
    rep->image = *img;
    rep->image.pixels = NULL;
    if (img->channels >= 3) {
        const uint64_t n = (uint64_t)img->width * (uint64_t)img->height;
        double sum = 0;
        for (uint64_t i = 0; i < n; ++i) {
            double c[3];
            for (int k = 0; k < 3; ++k) {
                const uint64_t j = i * (uint64_t)img->channels + (uint64_t)k;
                c[k] = img->bits == 8    ? ((const uint8_t*)img->pixels)[j] / 255.0 * 2 - 1
                       : img->bits == 16 ? ((const uint16_t*)img->pixels)[j] / 65535.0 * 2 - 1
                                         : (double)((const float*)img->pixels)[j] * 2 - 1;
            }
            sum += sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
            rep->normal_negative_z += c[2] < 0;
        }
        rep->normal_mean_length = n ? sum / (double)n : 0;
    }
    vb_image_free(img);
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
    else if (image_ext(ext)) /* a volbake flipbook has its sidecar OUT.json; any other image is an image */
        rep->kind = flipbook_sidecar(job->path) ? VB_INFO_FLIPBOOK : VB_INFO_IMAGE;
    else
        return vb_error_set(err, VB_E_USAGE,
                            "%s: unknown extension (info reads .vdb, .ktx2, .raw, .gltf, .glb, .obj and images: .png, "
                            ".jpg, .tif, .tga, .exr, ...)",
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
        if (r == VB_OK && !(rep->ktx2 = (vb_ktx2_header*)vb_calloc(1, sizeof(*rep->ktx2))))
            r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory", job->path);
        if (r == VB_OK)
            r = vb_ktx2_parse_header(data, size, job->path, rep->ktx2, err);
        vb_free(data);
        if (r == VB_OK)
            r = read_texture(job->path, rep, err);
        break;
    }
    case VB_INFO_RAW:
        vb_raw_json_path(job->path, rep->raw_json_path, sizeof(rep->raw_json_path));
        r = read_texture(job->path, rep, err);
        break;
    case VB_INFO_FLIPBOOK: /* the sidecar OUT.json describes it */
        snprintf(rep->raw_json_path, sizeof(rep->raw_json_path), "%s.json", job->path);
        r = read_texture(job->path, rep, err);
        break;
    case VB_INFO_VDB: r = info_vdb(job, rep, err); break;
    case VB_INFO_MESH: r = info_mesh(job, rep, err); break;
    case VB_INFO_IMAGE: r = info_image(job, rep, err); break;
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
    vb_free(rep->ktx2);
    vb_info_kind kind = rep->kind;
    memset(rep, 0, sizeof(*rep));
    rep->kind = kind;
}
