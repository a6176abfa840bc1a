/* This file is part of volbake; see vb.h for version/license details */
/* The encode job (`volbake encode MESH -o GRID.vdb`, issue 4): a VEUV grid (SPEC §3.1) from
 * a mesh's own uvs.  read -> charts -> band (OpenVDB meshToVolume) -> texels (closest
 * triangle, uv rule, zones) -> fidelity -> write.
 *
 * Grid: a uniform voxel h = longest side of the mesh's box / resolution, placed like synth's
 * (the box centre on a voxel corner, so texels sit off the symmetry planes).  Band default
 * 3 texels: a voxel a triangle touches has its 8 corners within sqrt(3) texels of the
 * triangle, and the central differences need one ring more (sqrt(3) + 1 < 3). */
#define _POSIX_C_SOURCE 200809L
#include "../vb.h"
#include "job.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_RESOLUTION 128
#define DEFAULT_BAND 3.0
#define MAX_TEXELS_ESTIMATE ((uint64_t)1 << 31)
/* --uv-weld default, in texels of a VB_UV_WELD_TEXTURE^2 texture (issue 14): half a texel, so
 * two uvs that name the same texel of the normal map are one, and the uv moves by at most a
 * quarter texel (the cluster's mean) */
#define DEFAULT_UV_WELD 0.5
/* --resolution auto (issue 14): the near-border share to reach, the cap on the estimated
 * working set of a rung (measured: about 200 bytes per texel at the peak of encode) */
#define AUTO_TARGET VB__ENCODE_AUTO_TARGET /* job.h: the report states it too */
#define AUTO_BYTES_PER_TEXEL 200.0
#define AUTO_MEMORY_CAP (2.0 * 1024 * 1024 * 1024)

/* The content hash stored in the grid: each triangle's corner positions and uvs in order,
 * so that a .gltf and an .obj of the same mesh (whose loaders number the vertices
 * differently) give the same grid bytes. */
static uint64_t mesh_hash(const vb_mesh* m)
{
    uint64_t h = 0x656e636f6465ull; /* "encode" */
    for (size_t t = 0; t < m->triangle_count; ++t)
        for (int k = 0; k < 3; ++k) {
            size_t v = m->indices[3 * t + k];
            h = vb_hash64(&m->positions[3 * v], 3 * sizeof(float), h);
            h = vb_hash64(&m->texcoords[2 * v], 2 * sizeof(float), h);
        }
    return h;
}

/* Triangles with area and uv area take part; the others cannot carry a uv map. */
static uint8_t* usable_triangles(const vb_mesh* m, uint64_t* skipped)
{
    uint8_t* use = vb_malloc(m->triangle_count ? m->triangle_count : 1);
    if (!use)
        return NULL;
    *skipped = 0;
    for (size_t t = 0; t < m->triangle_count; ++t) {
        const uint32_t* ix = &m->indices[3 * t];
        double e0[3], e1[3], n[3];
        for (int k = 0; k < 3; ++k) {
            e0[k] = (double)m->positions[3 * (size_t)ix[1] + k] - m->positions[3 * (size_t)ix[0] + k];
            e1[k] = (double)m->positions[3 * (size_t)ix[2] + k] - m->positions[3 * (size_t)ix[0] + k];
        }
        n[0] = e0[1] * e1[2] - e0[2] * e1[1];
        n[1] = e0[2] * e1[0] - e0[0] * e1[2];
        n[2] = e0[0] * e1[1] - e0[1] * e1[0];
        double area2 = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        use[t] = area2 > 0.0 && vb_triangle_uv_area2(m, t) != 0.0;
        *skipped += !use[t];
    }
    return use;
}

/* Coincident triangles (issue 10 item 13): a triangle whose three corner positions, as a
 * set, equal an earlier used triangle's covers the same surface, so it can win no texel that
 * the earlier one (the smaller index wins ties) does not already hold.  Left out before the
 * band, the texels and the surface walk, so that their cost follows the distinct surface, not
 * how many times a file lists it (a 60 KB glTF can list one primitive 1000 times).  Returns
 * the count left out; *uv_differs = how many of them also had other uvs (those uvs are lost:
 * a point in space has one uv). */
typedef struct tri_key {
    float p[9]; /* the three corners, sorted */
    uint32_t t;
} tri_key;

static int cmp_corner(const float* a, const float* b)
{
    for (int k = 0; k < 3; ++k)
        if (a[k] != b[k])
            return a[k] < b[k] ? -1 : 1;
    return 0;
}

static int cmp_tri_key(const void* pa, const void* pb)
{
    const tri_key *a = pa, *b = pb;
    for (int k = 0; k < 9; ++k)
        if (a->p[k] != b->p[k])
            return a->p[k] < b->p[k] ? -1 : 1;
    return a->t < b->t ? -1 : (a->t > b->t ? 1 : 0);
}

static int coincident_triangles(const vb_mesh* m, uint8_t* use, uint64_t* left_out, uint64_t* uv_differs)
{
    *left_out = *uv_differs = 0;
    size_t n = 0;
    for (size_t t = 0; t < m->triangle_count; ++t)
        n += use[t] != 0;
    tri_key* k = vb_malloc((n ? n : 1) * sizeof(tri_key));
    if (!k)
        return 0;
    n = 0;
    for (size_t t = 0; t < m->triangle_count; ++t) {
        if (!use[t])
            continue;
        const float* c[3];
        for (int i = 0; i < 3; ++i)
            c[i] = &m->positions[3 * (size_t)m->indices[3 * t + i]];
        for (int i = 1; i < 3; ++i) /* insertion sort of three corners */
            for (int j = i; j > 0 && cmp_corner(c[j], c[j - 1]) < 0; --j) {
                const float* x = c[j];
                c[j] = c[j - 1], c[j - 1] = x;
            }
        for (int i = 0; i < 3; ++i)
            for (int a = 0; a < 3; ++a)
                k[n].p[3 * i + a] = c[i][a] + 0.0f; /* -0 == +0 */
        k[n++].t = (uint32_t)t;
    }
    qsort(k, n, sizeof(tri_key), cmp_tri_key);
    for (size_t i = 1, first = 0; i < n; ++i) {
        if (memcmp(k[i].p, k[first].p, sizeof(k[i].p)) != 0) {
            first = i;
            continue;
        }
        use[k[i].t] = 0; /* k[first].t is the smallest index of the group */
        ++*left_out;
        /* the same uv at each position? */
        int same = 1;
        for (int a = 0; a < 3 && same; ++a) {
            uint32_t va = m->indices[3 * (size_t)k[i].t + a];
            int found = 0;
            for (int b = 0; b < 3 && !found; ++b) {
                uint32_t vb = m->indices[3 * (size_t)k[first].t + b];
                found = !cmp_corner(&m->positions[3 * (size_t)va], &m->positions[3 * (size_t)vb]) &&
                        m->texcoords[2 * (size_t)va] == m->texcoords[2 * (size_t)vb] &&
                        m->texcoords[2 * (size_t)va + 1] == m->texcoords[2 * (size_t)vb + 1];
            }
            same = found;
        }
        *uv_differs += !same;
    }
    vb_free(k);
    return 1;
}

/* 10x OpenVDB's least determinant of an affine map (3e-15, math/Maps.h) */
#define MIN_VOXEL_VOLUME 3e-14

static vb_result grid_transform(const vb_encode_job* job, const vb_mesh* m, const uint8_t* use, vb_affine* xf,
                                double* h_out, vb_error* err)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t t = 0; t < m->triangle_count; ++t)
        for (int k = 0; k < 3 && use[t]; ++k)
            for (int a = 0; a < 3; ++a) {
                double p = m->positions[3 * (size_t)m->indices[3 * t + k] + a];
                lo[a] = fmin(lo[a], p);
                hi[a] = fmax(hi[a], p);
            }
    double longest = fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2]));
    int res = job->resolution ? job->resolution : DEFAULT_RESOLUTION;
    double h = job->voxel_size > 0.0 ? job->voxel_size : longest / res;
    if (!(h > 0.0) || !isfinite(h))
        return vb_error_set(err, VB_E_INPUT, "%s: the mesh has no extent to encode", job->mesh_path);
    /* OpenVDB refuses an affine map whose determinant is below 3e-15 ("nearly singular
     * matrix", Maps.h): check the voxel size here, where the mesh can be named (SPEC §6
     * exit 3), with a margin, rather than fail writing the output */
    if (h * h * h < MIN_VOXEL_VOLUME)
        return vb_error_set(err, VB_E_INPUT,
                            "%s: voxel size %g is below %g, the least an OpenVDB grid holds (the mesh is %g wide; "
                            "scale it up or give a larger --voxel-size)",
                            job->mesh_path, h, cbrt(MIN_VOXEL_VOLUME), longest);
    double band = job->band > 0.0 ? job->band : DEFAULT_BAND;
    /* a rough count (two sheets of the band over the box's faces) before anything is allocated */
    double cells = 1.0;
    for (int a = 0; a < 3; ++a)
        cells *= (hi[a] - lo[a]) / h + 2.0 * band + 2.0;
    if (cells > 1e15 || (double)MAX_TEXELS_ESTIMATE < 2.0 * band * pow(cells, 2.0 / 3.0) * 6.0 / 4.0)
        return vb_error_set(err, VB_E_LIMIT, "%s: voxel size %g gives too many texels for this mesh", job->mesh_path,
                            h);
    memset(xf, 0, sizeof(*xf));
    xf->a[0] = xf->a[4] = xf->a[8] = h;
    for (int a = 0; a < 3; ++a)
        xf->b[a] = 0.5 * (lo[a] + hi[a]) - 0.5 * h;
    *h_out = h;
    return VB_OK;
}

/* Voxels the triangles touch (exact overlap), each once; gap = a corner texel missing,
 * seam = all present but of more than one zone. */
static int cmp_u64(const void* a, const void* b)
{
    uint64_t x = *(const uint64_t*)a, y = *(const uint64_t*)b;
    return x < y ? -1 : (x > y ? 1 : 0);
}

/* Margin of the clips in surface_voxels: index coordinates are below 2^21, so rounding in
 * the clip is far below it. */
#define CLIP_MARGIN 1e-6

/* The convex polygon p (n corners, a triangle's part) clipped to lo - m <= x[axis] <= hi + m. */
static int clip_axis(double (*p)[3], int n, int axis, double lo, double hi, double (*out)[3])
{
    return vb_clip_convex_axis(p, n, axis, lo - CLIP_MARGIN, hi + CLIP_MARGIN, 1, 9, out);
}

/* The voxel range [*first, *last] along axis that polygon p spans, within [lo, hi]; 0 if none. */
static int clip_range(double (*p)[3], int n, int axis, double lo, double hi, double* first, double* last)
{
    double a = INFINITY, b = -INFINITY;
    for (int i = 0; i < n; ++i)
        a = fmin(a, p[i][axis]), b = fmax(b, p[i][axis]);
    *first = fmax(lo, floor(a - CLIP_MARGIN));
    *last = fmin(hi, floor(b + CLIP_MARGIN));
    return *first <= *last;
}

static vb_result surface_voxels(const vb_mesh* m, const uint8_t* use, const vb_volume* vol, vb_encode_report* rep,
                                vb_error* err)
{
    vb_affine inv;
    vb_affine_invert(vb_volume_transform(vol), &inv);
    size_t cap = 1024, n = 0;
    uint64_t* keys = vb_malloc(cap * sizeof(uint64_t));
    if (!keys)
        return vb_error_set(err, VB_E_NOMEM, "encode: out of memory");
    const int64_t off = (int64_t)1 << 20;
    for (size_t t = 0; t < m->triangle_count; ++t) {
        if (!use[t])
            continue;
        double v[3][3], lo[3], hi[3];
        for (int k = 0; k < 3; ++k) {
            const float* p = &m->positions[3 * (size_t)m->indices[3 * t + k]];
            double pw[3] = {p[0], p[1], p[2]};
            vb_affine_apply(&inv, pw, v[k]);
        }
        for (int a = 0; a < 3; ++a) {
            lo[a] = floor(fmin(v[0][a], fmin(v[1][a], v[2][a])));
            hi[a] = floor(fmax(v[0][a], fmax(v[1][a], v[2][a])));
        }
        const double half[3] = {0.5, 0.5, 0.5};
        /* Only the rows the triangle crosses (issue 10 item 13): the triangle clipped to each
         * z slab, then to each y row of it, gives the x range; the walk of the whole bounding
         * box was cubic in the grid for one long sliver.  The clips are widened by a margin
         * (rounding), and the exact overlap test still decides, so the voxels are the same. */
        double tri[9][3], slab[9][3], row[9][3];
        memcpy(tri, v, sizeof(v));
        for (double z = lo[2]; z <= hi[2]; ++z) {
            int ns = clip_axis(tri, 3, 2, z, z + 1.0, slab);
            double ylo, yhi;
            if (!ns || !clip_range(slab, ns, 1, lo[1], hi[1], &ylo, &yhi))
                continue;
            for (double y = ylo; y <= yhi; ++y) {
                int nr = clip_axis(slab, ns, 1, y, y + 1.0, row);
                double xlo, xhi;
                if (!nr || !clip_range(row, nr, 0, lo[0], hi[0], &xlo, &xhi))
                    continue;
                for (double x = xlo; x <= xhi; ++x) {
                    double c[3] = {x + 0.5, y + 0.5, z + 0.5};
                    if (!vb_triangle_box_overlap(c, half, v[0], v[1], v[2]))
                        continue;
                    if (n == cap) {
                        uint64_t* grown = vb_realloc(keys, cap * sizeof(uint64_t), 2 * cap * sizeof(uint64_t));
                        if (!grown) {
                            vb_free(keys);
                            return vb_error_set(err, VB_E_NOMEM, "encode: out of memory");
                        }
                        keys = grown;
                        cap *= 2;
                    }
                    keys[n++] = ((uint64_t)((int64_t)z + off) << 42) | ((uint64_t)((int64_t)y + off) << 21) |
                                (uint64_t)((int64_t)x + off);
                }
            }
        }
    }
    qsort(keys, n, sizeof(uint64_t), cmp_u64);
    const uint64_t mask = (1u << 21) - 1;
    for (size_t i = 0; i < n; ++i) {
        if (i && keys[i] == keys[i - 1])
            continue;
        int32_t x = (int32_t)((int64_t)(keys[i] & mask) - off), y = (int32_t)((int64_t)((keys[i] >> 21) & mask) - off),
                z = (int32_t)((int64_t)(keys[i] >> 42) - off);
        rep->surface_voxels++;
        int32_t first = 0;
        int gap = 0, seam = 0;
        for (int k = 0; k < 8; ++k) {
            int32_t zone = vb_volume_get(vol, x + (k & 1), y + ((k >> 1) & 1), z + (k >> 2), NULL, NULL);
            if (zone == 0)
                gap = 1;
            else if (first == 0)
                first = zone;
            else if (zone != first)
                seam = 1;
        }
        rep->gap_voxels += gap;
        rep->seam_voxels += !gap && seam;
    }
    vb_free(keys);
    return VB_OK;
}

static void fmt_g(char* buf, size_t size, double x) { snprintf(buf, size, "%.17g", x); }

static vb_result write_grid(const vb_encode_job* job, const vb_volume* vol, const vb_encode_report* rep, vb_error* err)
{
    char hash[20], uv_set[16], band[40], charts[24], voxel[40], zones[24];
    snprintf(hash, sizeof(hash), "%016llx", (unsigned long long)rep->mesh_hash);
    if (job->uv_set_given)
        snprintf(uv_set, sizeof(uv_set), "%d", job->uv_set);
    else
        snprintf(uv_set, sizeof(uv_set), "normalTexture");
    fmt_g(band, sizeof(band), rep->band);
    fmt_g(voxel, sizeof(voxel), rep->voxel_size);
    snprintf(charts, sizeof(charts), "%u", rep->charts);
    snprintf(zones, sizeof(zones), "%u", rep->zones);
    const vb_kv meta[] = {
        {"volbake.generator", job->generator ? job->generator : "volbake " VB_VERSION_STRING},
        {"volbake.encode.mesh_hash", hash},
        {"volbake.encode.uv_set", uv_set},
        {"volbake.encode.uv_rule", vb_uv_rule_name(rep->rule)},
        {"volbake.encode.band", band},
        {"volbake.encode.voxel_size", voxel},
        {"volbake.encode.charts", charts},
        {"volbake.encode.zones", zones},
    };
    return vb_vdb_write_veuv(job->output_path, vol, meta, sizeof(meta) / sizeof(meta[0]), err);
}

vb_result vb_encode_run(const vb_encode_job* job, vb_encode_report* rep, vb_error* err)
{
    memset(rep, 0, sizeof(*rep));
    const double t0 = vb__now_seconds();
    rep->rule = job->rule;
    rep->alt_rule = job->rule == VB_UV_RULE_CLOSEST ? VB_UV_RULE_PLANE : VB_UV_RULE_CLOSEST;
    if (!job->mesh_path || (!job->output_path && !job->dry_run))
        return vb_error_set(err, VB_E_USAGE, "encode: a mesh and an output are required");
    if (job->output_path) {
        char ext[16];
        if (strcmp(vb_path_ext(job->output_path, ext, sizeof(ext)), "vdb") != 0)
            return vb_error_set(err, VB_E_USAGE, "%s: the grid is written as OpenVDB: use a .vdb name",
                                job->output_path);
        if (vb_path_same_file(job->mesh_path, job->output_path) || !strcmp(job->mesh_path, job->output_path))
            return vb_error_set(err, VB_E_USAGE, "%s: the output would overwrite an input", job->output_path);
    }
    vb_mesh_read_options mo;
    memset(&mo, 0, sizeof(mo));
    mo.want_texcoords = 1;
    mo.all_primitives = 1;
    mo.uv_set = job->uv_set;
    mo.uv_set_given = job->uv_set_given;
    vb_output_guard guard; /* a glTF buffer, an .mtl or an image named like the grid */
    vb__output_guard_attach(&guard, job->output_path, &mo);
    vb_mesh* read_mesh = NULL;
    vb_mesh_info mi;
    uint8_t* use = NULL;
    vb_charts ch;
    memset(&ch, 0, sizeof(ch));
    vb_band_texel* band = NULL;
    size_t band_count = 0;
    vb_volume *vol = NULL, *alt = NULL;
    vb__job_progress(&job->hooks, "read", 0.0);
    vb_result rc = VB_OK;
    const vb_mesh* mesh = job->mesh;
    if (mesh) {
        memset(&mi, 0, sizeof(mi));
        mi.primitives = (uint32_t)mesh->primitive_count;
        if (!mesh->texcoords) {
            rc = vb_error_set(err, VB_E_INPUT, "%s: the mesh has no texture coordinates", job->mesh_path);
            goto done;
        }
    } else if ((rc = vb_mesh_read(job->mesh_path, &mo, &read_mesh, &mi, err)) != VB_OK ||
               (rc = vb__output_guard_result(&guard, "output", err)) != VB_OK) {
        goto done;
    } else {
        mesh = read_mesh;
    }
    rep->vertices = mesh->vertex_count;
    rep->triangles = mesh->triangle_count;
    rep->primitives = mi.primitives;
    rep->mesh_hash = mesh_hash(mesh);
    if (mesh->triangle_count == 0) {
        rc = vb_error_set(err, VB_E_INPUT, "%s: no triangles to encode", job->mesh_path);
        goto done;
    }
    if (!(use = usable_triangles(mesh, &rep->triangles_skipped))) {
        rc = vb_error_set(err, VB_E_NOMEM, "encode: out of memory");
        goto done;
    }
    if (rep->triangles_skipped == rep->triangles) {
        rc = vb_error_set(err, VB_E_INPUT, "%s: every triangle has zero area in space or in uv", job->mesh_path);
        goto done;
    }
    if (rep->triangles_skipped)
        vb__job_warn(&job->hooks, &rep->warnings, "%s: %llu of %llu triangles have zero area in space or uv: left out",
                     job->mesh_path, (unsigned long long)rep->triangles_skipped, (unsigned long long)rep->triangles);
    uint64_t uv_differs = 0;
    if (!coincident_triangles(mesh, use, &rep->triangles_coincident, &uv_differs)) {
        rc = vb_error_set(err, VB_E_NOMEM, "encode: out of memory");
        goto done;
    }
    if (uv_differs)
        vb__job_warn(&job->hooks, &rep->warnings,
                     "%s: %llu triangles lie on an earlier triangle with other uvs: the first one's uvs are kept",
                     job->mesh_path, (unsigned long long)uv_differs);
    const double t_read = vb__now_seconds();
    rep->seconds_read = t_read - t0;

    vb__job_progress(&job->hooks, "charts", 0.0);
    rep->uv_weld_texels = job->uv_weld_given ? job->uv_weld : DEFAULT_UV_WELD;
    if ((rc = vb_mesh_charts_welded(mesh, use, rep->uv_weld_texels / VB_UV_WELD_TEXTURE, &ch, err)) != VB_OK)
        goto done;
    rep->uv_welded = ch.uv_welded;
    rep->charts = ch.count;
    rep->chart_info = vb_calloc(ch.count ? ch.count : 1, sizeof(vb_encode_chart));
    if (!rep->chart_info) {
        rc = vb_error_set(err, VB_E_NOMEM, "encode: out of memory");
        goto done;
    }
    for (uint32_t c = 0; c < ch.count; ++c) {
        rep->chart_info[c].triangles = ch.triangles[c];
        rep->chart_info[c].mirrored = ch.mirrored[c];
        rep->charts_mirrored += ch.mirrored[c];
    }
    rep->band = job->band > 0.0 ? job->band : DEFAULT_BAND;
    const double t_charts = vb__now_seconds();
    rep->seconds_charts = t_charts - t_read;

    /* --resolution auto (issue 14): the smallest rung of the ladder whose near-border share
     * is at most AUTO_TARGET, stopping before a rung whose texels (extrapolated from the
     * last, as the square of the resolution) would pass AUTO_MEMORY_CAP. */
    static const int ladder[] = {64, 96, 128, 192, 256, 384, 512};
    const int rungs = job->resolution_auto ? (int)(sizeof(ladder) / sizeof(ladder[0])) : 1;
    vb_affine xf;
    for (int r = 0; r < rungs; ++r) {
        vb_encode_job at = *job;
        if (job->resolution_auto) {
            if (r > 0) {
                double ratio = (double)ladder[r] / ladder[r - 1];
                if ((double)rep->texels * ratio * ratio * AUTO_BYTES_PER_TEXEL > AUTO_MEMORY_CAP) {
                    rep->auto_memory_stop = 1;
                    break;
                }
            }
            at.resolution = ladder[r];
            at.voxel_size = 0.0;
        }
        vb_volume_free(vol);
        vb_volume_free(alt);
        vol = alt = NULL;
        rep->surface_voxels = rep->gap_voxels = rep->seam_voxels = 0;
        if ((rc = grid_transform(&at, mesh, use, &xf, &rep->voxel_size, err)) != VB_OK)
            goto done;
        rep->resolution = at.voxel_size > 0.0 ? 0 : (at.resolution ? at.resolution : DEFAULT_RESOLUTION);
        const double t_b0 = vb__now_seconds();
        vb__job_progress(&job->hooks, "band", 0.0);
        if ((rc = vb_vdb_mesh_band(mesh, use, &xf, rep->band, job->threads, &band, &band_count, err)) != VB_OK)
            goto done;
        const double t_b1 = vb__now_seconds();
        rep->seconds_band += t_b1 - t_b0;
        vb__job_progress(&job->hooks, "texels", 0.0);
        vb_encode_stats es;
        if ((rc = vb_encode_volume(mesh, &ch, &xf, band, band_count, job->rule, job->threads, &vol, &alt, &es, err)) !=
            VB_OK)
            goto done;
        vb_free(band);
        band = NULL;
        rep->texels = es.texels;
        rep->zones = es.zones;
        rep->charts_split = es.charts_split;
        rep->reassigned = es.reassigned;
        if ((rc = surface_voxels(mesh, use, vol, rep, err)) != VB_OK)
            goto done;
        rep->near_border_share =
            rep->surface_voxels ? (double)(rep->seam_voxels + rep->gap_voxels) / (double)rep->surface_voxels : 0.0;
        rep->seconds_texels += vb__now_seconds() - t_b1;
        if (job->resolution_auto) {
            rep->auto_tried[rep->auto_count].resolution = at.resolution;
            rep->auto_tried[rep->auto_count].near_border_share = rep->near_border_share;
            rep->auto_tried[rep->auto_count].texels = rep->texels;
            rep->auto_count++;
            if (rep->near_border_share <= AUTO_TARGET)
                break;
        }
    }
    /* the zones of every chart, for the report */
    {
        vb_chart_zones* cz = vb_calloc(ch.count ? ch.count : 1, sizeof(vb_chart_zones));
        if (!cz) {
            rc = vb_error_set(err, VB_E_NOMEM, "encode: out of memory");
            goto done;
        }
        if ((rc = vb_encode_zone_plan(&ch, rep->voxel_size, cz, err)) != VB_OK) {
            vb_free(cz);
            goto done;
        }
        for (uint32_t c = 0; c < ch.count; ++c) {
            rep->chart_info[c].zones = cz[c];
            rep->chart_info[c].self_seam = cz[c].zones > 1;
            rep->charts_too_small += cz[c].too_small != 0;
        }
        vb_free(cz);
    }
    vb_volume_stats vs;
    vb_volume_compute_stats(vol, &vs);
    for (int a = 0; a < 3; ++a) {
        rep->index_min[a] = vs.index_min[a];
        rep->dims[a] = rep->texels ? (uint32_t)(vs.index_max[a] - vs.index_min[a] + 1) : 0;
    }
    const double t_band = t_charts + rep->seconds_band;
    const double t_texels = vb__now_seconds();
    (void)t_band;

    vb__job_progress(&job->hooks, "fidelity", 0.0);
    vb_fidelity* per_chart = vb_calloc(ch.count ? ch.count : 1, sizeof(vb_fidelity));
    if (!per_chart) {
        rc = vb_error_set(err, VB_E_NOMEM, "encode: out of memory");
        goto done;
    }
    rc = vb_encode_fidelity(mesh, &ch, vol, use, &rep->fidelity, per_chart, err);
    for (uint32_t c = 0; rc == VB_OK && c < ch.count; ++c)
        rep->chart_info[c].fidelity = per_chart[c];
    vb_free(per_chart);
    if (rc != VB_OK || (rc = vb_encode_fidelity(mesh, &ch, alt, use, &rep->fidelity_alt, NULL, err)) != VB_OK)
        goto done;
    if (rep->gap_voxels)
        vb__job_warn(&job->hooks, &rep->warnings,
                     "%s: %llu of %llu voxels the surface touches miss a corner texel (band %g is too thin)",
                     job->mesh_path, (unsigned long long)rep->gap_voxels, (unsigned long long)rep->surface_voxels,
                     rep->band);
    if (rep->fidelity.unreconstructed)
        vb__job_warn(&job->hooks, &rep->warnings, "%s: %llu vertices have no texel of their zone around them",
                     job->mesh_path, (unsigned long long)rep->fidelity.unreconstructed);
    const double t_fid = vb__now_seconds();
    rep->seconds_fidelity = t_fid - t_texels;
    if (job->strict && rep->warnings) {
        rc = vb_error_set(err, VB_E_INPUT, "%s: %u warning%s and --strict", job->mesh_path, rep->warnings,
                          rep->warnings == 1 ? "" : "s");
        goto done;
    }

    if (!job->dry_run) {
        vb__job_progress(&job->hooks, "write", 0.0);
        if ((rc = write_grid(job, vol, rep, err)) != VB_OK)
            goto done;
        snprintf(rep->output_path, sizeof(rep->output_path), "%s", job->output_path);
        rep->output_bytes = vb__file_size(job->output_path);
    }
    rep->seconds_write = vb__now_seconds() - t_fid;
    rep->seconds_total = vb__now_seconds() - t0;
done:
    vb_free(use);
    vb_free(band);
    vb_charts_free(&ch);
    vb_volume_free(vol);
    vb_volume_free(alt);
    vb_mesh_free(read_mesh);
    return rc;
}

void vb_encode_report_free(vb_encode_report* rep)
{
    if (!rep)
        return;
    vb_free(rep->chart_info);
    rep->chart_info = NULL;
}

void vb_encode_split_reason(const vb_chart_zones* z, char* buf, size_t size)
{
    if (z->zones <= 1) {
        snprintf(buf, size, "%s",
                 z->seams_small ? "whole: its self-seam jumps are under 2 texels of a 2048^2 texture" : "whole");
        return;
    }
    int n = snprintf(buf, size, "meets itself across %u seam edge%s (smallest jump %.4g): %u cut%s", z->seams,
                     z->seams == 1 ? "" : "s", fmin(z->min_jump[0], z->min_jump[1]), z->cuts[0] + z->cuts[1],
                     z->cuts[0] + z->cuts[1] == 1 ? "" : "s");
    for (int a = 0; a < 2 && n > 0 && (size_t)n < size; ++a)
        if (z->cuts[a])
            n += snprintf(buf + n, size - (size_t)n, ", %s = %.4g%s", a ? "v" : "u", z->first_cut[a],
                          z->cuts[a] > 1 ? " and more" : "");
    if (z->seams_narrow && n > 0 && (size_t)n < size)
        snprintf(buf + n, size - (size_t)n, "; %u seam edge%s within 2 grid texels' uv of the cut", z->seams_narrow,
                 z->seams_narrow == 1 ? "" : "s");
}
