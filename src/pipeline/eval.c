/* This file is part of volbake; see vb.h for version/license details */
/* The eval job (SPEC §6 `eval`): the baked tangent texture sampled on the mesh's surface
 * the way a shader samples it, against a reference tangent.
 *
 * Per sample point p on a triangle (barycentrics b):
 *   shading normal n = normalize(sum b_i N_i) (the mesh's interpolated vertex normal);
 *   gpu:        c = M * p (SPEC §5), the 8 texels around c * dims - 0.5 (texel centres at
 *               (i + 0.5) / n, clamp-to-edge), decoded (vb_unpack_texel), trilinearly
 *               weighted, then made orthogonal to n and normalized; w = sign(sum weight * w).
 *               Weights are exact (doubles): the 8-bit sub-texel weights of common GPUs are
 *               not emulated.
 *   zone_aware: the same with only the corners of the point's zone, weights renormalized;
 *               the point's zone is that of the nearest present corner texel of GRID (in
 *               index space, as a nearest-filtered zone fetch would pick it; a vertex
 *               sample looks it up a hair inside its own triangle, see vb__eval_point);
 *   reference:  VB_EVAL_REF_TANGENTS: sum b_i T_i orthogonalized, w = sign(sum b_i w_i);
 *               VB_EVAL_REF_UV: the triangle's exact dP/du (or grad u) from its TEXCOORD,
 *               orthogonalized, w = sign(dot(cross(n, t), B)) with B = -dP/dv (dpdu) or
 *               -grad v (gradu), negated for a bottom-left uv origin (as the bake, SPEC §4).
 *   class:      near_seam when the point's voxel or one of its 6 face neighbours is a gap
 *               voxel (8 corner texels not all present and of one zone, SPEC §1), else
 *               interior; outside when c is outside [0,1]^3 or all 8 texels are empty.
 *   coherent:   the seam-aware fetch of the README's shader (coherent_fetch): the largest
 *               same-chart cluster of the 8 texels, weights renormalized; its plane test
 *               (VOLBAKE_HEIGHTS) only when the texture's volbake.wCode is side+height, as
 *               README tells loaders (sign, side, an unknown code or none: without).
 *   baseline:   with VB_EVAL_REF_UV and a mesh TANGENT: sum b_i T_i orthogonalized,
 *               w = sign(sum b_i w_i), against the same reference (per-vertex MikkTSpace).
 * Samples: `samples` area-uniform points (a counter-based hash of (seed, i), so the set does
 * not depend on the thread count; the triangle by binary search in the cumulative areas,
 * then the uniform barycentrics of Osada et al. 2002, "Shape distributions", §4.2); or,
 * with sample_vertices, every vertex of the sampled triangles once (at its first
 * triangle, in index order) and no area samples.
 */
#define _POSIX_C_SOURCE 200809L
#include "../vb.h"
#include "../core/stats.h"
#include "../core/settings.h"
#include "job.h"
#include "eval_internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define DEFAULT_SAMPLES 100000
#define DEFAULT_SEED 0x766f6c62616b6531ull /* "volbake1" */

/* ------------------------------------------------------------------ in memory */

vb_result vb_eval_memory(const vb_mesh* mesh, const vb_volume* grid, const vb_texture* tex,
                         const vb_eval_options* opt_in, vb_eval_report* rep, vb_error* err)
{
    vb_eval_options opt;
    if (opt_in)
        opt = *opt_in;
    else
        memset(&opt, 0, sizeof(opt));
    memset(rep, 0, sizeof(*rep));
    if (!mesh || !grid || !tex)
        return vb_error_set(err, VB_E_USAGE, "eval: missing mesh, grid or texture");
    const vb_format_info* fi = vb_format_get(tex->format);
    if (!fi || !tex->data || tex->data_bytes < (size_t)tex->dims[0] * tex->dims[1] * tex->dims[2] * fi->bytes)
        return vb_error_set(err, VB_E_USAGE, "eval: the texture has no (or too few) texels");
    if (opt.ref == VB_EVAL_REF_TANGENTS && !mesh->tangents)
        return vb_error_set(err, VB_E_INPUT, "eval: the mesh has no TANGENT (--ref uv compares with its uv map)");
    if ((opt.ref == VB_EVAL_REF_UV || opt.heatmap_rgb) && !mesh->texcoords)
        return vb_error_set(err, VB_E_INPUT, "eval: the mesh has no TEXCOORD (needed by --ref uv and --heatmap)");

    eval_ctx c;
    memset(&c, 0, sizeof(c));
    c.mesh = mesh;
    c.grid = grid;
    c.tex = tex;
    c.ref = opt.ref;
    c.tangent = opt.tangent;
    c.b_sign = opt.uv_origin == VB_UV_BOTTOM_LEFT ? 1.0 : -1.0;
    c.bytes = fi->bytes;
    c.seed = opt.seed ? opt.seed : DEFAULT_SEED;
    c.heights = opt.heights;
    if (!vb_affine_invert(vb_volume_transform(grid), &c.grid_w2i))
        return vb_error_set(err, VB_E_INPUT, "eval: the grid transform is not invertible");

    /* the sampled triangles: selected (or all), with a positive finite area */
    vb_result r = VB_OK;
    uint32_t* tris = (uint32_t*)vb_malloc((mesh->triangle_count + 1) * sizeof(uint32_t));
    int32_t* clip = (int32_t*)vb_malloc((mesh->triangle_count + 1) * sizeof(int32_t));
    clip_poly* polys = NULL;
    size_t poly_count = 0, poly_cap = 0;
    uint64_t off_box = 0;
    double area_outside = 0.0;
    double* cum = (double*)vb_malloc((mesh->triangle_count + 1) * sizeof(double));
    uint32_t* first_tri = (uint32_t*)vb_malloc((mesh->vertex_count + 1) * sizeof(uint32_t));
    uint8_t* first_corner = (uint8_t*)vb_malloc(mesh->vertex_count + 1);
    uint32_t* vert_tri = NULL;
    uint8_t* vert_corner = NULL;
    double* buf = NULL;
    if (!tris || !clip || !cum || !first_tri || !first_corner) {
        r = vb_error_set(err, VB_E_NOMEM, "eval: out of memory for %zu triangles", mesh->triangle_count);
        goto done;
    }
    for (size_t v = 0; v < mesh->vertex_count; ++v)
        first_tri[v] = UINT32_MAX;
    double area = 0.0;
    for (size_t pi = 0; pi < mesh->primitive_count; ++pi) {
        const vb_primitive* pr = &mesh->primitives[pi];
        if (!opt.all_primitives && !(pr->flags & VB_PRIM_SELECTED))
            continue;
        if ((size_t)pr->first_triangle + pr->triangle_count > mesh->triangle_count) {
            r = vb_error_set(err, VB_E_USAGE, "eval: primitive %zu runs past the mesh's triangles", pi);
            goto done;
        }
        for (uint32_t t = pr->first_triangle; t < pr->first_triangle + pr->triangle_count; ++t) {
            const uint32_t* idx = &mesh->indices[3 * (size_t)t];
            if (idx[0] >= mesh->vertex_count || idx[1] >= mesh->vertex_count || idx[2] >= mesh->vertex_count) {
                r = vb_error_set(err, VB_E_USAGE, "eval: triangle %u has a vertex index out of range", t);
                goto done;
            }
            double e[2][3];
            for (int a = 0; a < 3; ++a) {
                e[0][a] = (double)mesh->positions[3 * (size_t)idx[1] + a] - mesh->positions[3 * (size_t)idx[0] + a];
                e[1][a] = (double)mesh->positions[3 * (size_t)idx[2] + a] - mesh->positions[3 * (size_t)idx[0] + a];
            }
            double x[3];
            cross3(e[0], e[1], x);
            double ta = 0.5 * sqrt(dot3(x, x));
            if (!(ta > 0.0) || !isfinite(ta))
                continue; /* degenerate: no area to sample, and no normal */
            clip_poly part;
            double fraction = vb__eval_inside_part(tex->world_to_texture, mesh, idx, &part);
            area_outside += ta * (1.0 - fraction);
            if (!(fraction > 0.0)) {
                ++off_box; /* no sample of it can be measured: its area must not draw them */
                continue;
            }
            clip[c.tri_count] = -1;
            if (fraction < 1.0) {
                if (poly_count == poly_cap) {
                    size_t cap = poly_cap ? 2 * poly_cap : 64;
                    clip_poly* grown =
                        (clip_poly*)vb_realloc(polys, poly_cap * sizeof(clip_poly), cap * sizeof(clip_poly));
                    if (!grown) {
                        r = vb_error_set(err, VB_E_NOMEM, "eval: out of memory for %zu clipped triangles", cap);
                        goto done;
                    }
                    polys = grown, poly_cap = cap;
                }
                polys[poly_count] = part;
                clip[c.tri_count] = (int32_t)poly_count++;
            }
            area += ta * fraction;
            tris[c.tri_count] = t;
            cum[c.tri_count++] = area;
            for (int k = 0; k < 3; ++k)
                if (first_tri[idx[k]] == UINT32_MAX) {
                    first_tri[idx[k]] = t;
                    first_corner[idx[k]] = (uint8_t)k;
                }
        }
    }
    rep->triangles_off_texture = off_box;
    if (c.tri_count == 0) {
        if (off_box)
            r = vb_error_set(err, VB_E_INPUT,
                             "eval: none of %llu triangles reaches the texture's box: nothing "
                             "measured",
                             (unsigned long long)off_box);
        else
            r = vb_error_set(err, VB_E_INPUT,
                             "eval: no triangle to sample (no primitive with a normal map and a "
                             "non-zero area; --all-primitives samples all)");
        goto done;
    }
    /* vertex samples in vertex-index order */
    size_t nv = 0;
    for (size_t v = 0; v < mesh->vertex_count; ++v)
        nv += first_tri[v] != UINT32_MAX;
    vert_tri = (uint32_t*)vb_malloc((nv + 1) * sizeof(uint32_t));
    vert_corner = (uint8_t*)vb_malloc(nv + 1);
    if (!vert_tri || !vert_corner) {
        r = vb_error_set(err, VB_E_NOMEM, "eval: out of memory for %zu vertices", nv);
        goto done;
    }
    nv = 0;
    for (size_t v = 0; v < mesh->vertex_count; ++v)
        if (first_tri[v] != UINT32_MAX) {
            vert_tri[nv] = first_tri[v];
            vert_corner[nv++] = first_corner[v];
        }

    c.tris = tris;
    c.cum = cum;
    c.clip = clip;
    c.polys = polys;
    c.area = area;
    c.vert_tri = vert_tri;
    c.vert_corner = vert_corner;
    /* area-uniform samples by default: what a user sees is area, and unwelded meshes (three
     * vertices a triangle) would weight corners over area; vertex samples on request */
    if (opt.sample_vertices) {
        c.area_samples = 0;
    } else {
        c.area_samples = opt.samples ? opt.samples : DEFAULT_SAMPLES;
        nv = 0;
    }
    c.baseline = opt.ref == VB_EVAL_REF_UV && mesh->tangents != NULL;
    c.total = c.area_samples + nv;
    if (c.total > SIZE_MAX / sizeof(sample_out)) {
        r = vb_error_set(err, VB_E_LIMIT, "eval: %llu samples do not fit in memory", (unsigned long long)c.total);
        goto done;
    }
    c.out = (sample_out*)vb_malloc((size_t)c.total * sizeof(sample_out));
    buf = (double*)vb_malloc((size_t)c.total * sizeof(double));
    if (!c.out || !buf) {
        r = vb_error_set(err, VB_E_NOMEM, "eval: out of memory for %llu samples", (unsigned long long)c.total);
        goto done;
    }
    vb_parallel_for((size_t)((c.total + SAMPLES_PER_ITEM - 1) / SAMPLES_PER_ITEM), opt.threads, vb__eval_item, &c);

    rep->samples = c.total;
    rep->area_samples = c.area_samples;
    rep->vertex_samples = nv;
    rep->triangles = c.tri_count;
    rep->area = area;
    rep->area_outside = area_outside;
    for (uint64_t i = 0; i < c.total; ++i)
        rep->outside += (c.out[i].flags & S_OUTSIDE) != 0;
    rep->has_baseline = c.baseline;
    rep->heights = c.heights;
    for (int var = 0; var < V_COUNT; ++var) {
        vb_eval_figures* fg = var == V_GPU    ? &rep->gpu
                              : var == V_ZONE ? &rep->zone_aware
                              : var == V_BASE ? &rep->baseline
                                              : &rep->coherent;
        if (var == V_BASE && !c.baseline)
            continue;
        vb__eval_figures(c.out, c.total, 0, var, buf, &fg->all);
        vb__eval_figures(c.out, c.total, 1, var, buf, &fg->interior);
        vb__eval_figures(c.out, c.total, 2, var, buf, &fg->near_seam);
    }
    if (opt.heatmap_rgb)
        r = vb__eval_heatmap(&c, &opt, err);
done:
    vb_free(c.out);
    vb_free(buf);
    vb_free(tris);
    vb_free(clip);
    vb_free(polys);
    vb_free(cum);
    vb_free(first_tri);
    vb_free(first_corner);
    vb_free(vert_tri);
    vb_free(vert_corner);
    return r;
}

/* ------------------------------------------------------------------ the job */

/* The texture's M against the one the grid's transform gives for the same box: a
 * texture baked from another grid is evaluated, but the figures then mean little. */
static int same_transform(const vb_volume* grid, const vb_texture* tex)
{
    double m[16], scale = 0.0, diff = 0.0;
    if (!vb_world_to_texture(vb_volume_transform(grid), tex->index_min, tex->dims, m))
        return 0;
    for (int i = 0; i < 16; ++i) {
        scale = fmax(scale, fabs(m[i]));
        diff = fmax(diff, fabs(m[i] - tex->world_to_texture[i]));
    }
    return diff <= 1e-6 * scale;
}

vb_result vb_eval_run(const vb_eval_job* job, vb_eval_report* rep, vb_error* err)
{
    memset(rep, 0, sizeof(*rep));
    double t_start = vb__now_seconds();
    if (!job->mesh_path || !job->grid_path || !job->tangents_path)
        return vb_error_set(err, VB_E_USAGE, "eval: needs MESH, GRID and TANGENTS");
    if (job->heatmap_path) {
        const char* inputs[3] = {job->mesh_path, job->grid_path, job->tangents_path};
        for (int i = 0; i < 3; ++i)
            if (vb_path_same_file(inputs[i], job->heatmap_path) || !strcmp(inputs[i], job->heatmap_path))
                return vb_error_set(err, VB_E_USAGE, "%s: the heatmap would overwrite an input", job->heatmap_path);
    }
    vb_eval_options opt = job->eval;
    opt.heatmap_rgb = NULL;

    vb__job_progress(&job->hooks, "read", 0.0);
    vb_volume* grid = NULL;
    vb_mesh* mesh = NULL;
    vb_texture* tex = NULL;
    char* kv = NULL;
    uint8_t* rgb = NULL;
    vb_result r = vb_vdb_read_veuv(job->grid_path, &grid, NULL, err);
    if (r != VB_OK)
        goto done;
    uint64_t invalid = vb_volume_drop_invalid(grid); /* as the bake: NaN/Inf uv is empty (SPEC §4) */
    if (invalid)
        vb__job_warn(&job->hooks, &rep->warnings,
                     "%s: %llu texels have a NaN or infinite u or v and are treated as empty", job->grid_path,
                     (unsigned long long)invalid);

    r = vb_texture_read(job->tangents_path, &tex, &kv, err);
    if (r != VB_OK)
        goto done;
    rep->format = tex->format;
    memcpy(rep->dims, tex->dims, sizeof(rep->dims));
    if (!same_transform(grid, tex))
        vb__job_warn(&job->hooks, &rep->warnings,
                     "%s: its world->texture matrix is not the one %s's transform gives: was it baked from "
                     "another grid?",
                     job->tangents_path, job->grid_path);

    /* the definition the texture was baked with (SPEC §6: read from its metadata) */
    char value[512];
    if (job->tangent_given) {
        rep->tangent_source = 2;
    } else {
        opt.tangent = VB_TANGENT_DPDU;
        const vb_setting* ts = vb_setting_get(VB_SET_TANGENT);
        vb_setting_value tv;
        if (vb_kv_lookup(kv, ts->meta_key, value, sizeof(value))) {
            if (vb_setting_parse(ts, value, &tv, NULL, 0))
                opt.tangent = (vb_tangent_def)tv.i;
            else
                vb__job_warn(&job->hooks, &rep->warnings, "%s: unknown volbake.tangent '%s': dpdu assumed",
                             job->tangents_path, value);
            rep->tangent_source = 1;
        } else if (opt.ref == VB_EVAL_REF_UV) {
            vb__job_warn(&job->hooks, &rep->warnings,
                         "%s: no volbake.tangent in its metadata: dpdu assumed (--tangent sets it)",
                         job->tangents_path);
        }
    }
    if (!job->uv_origin_given) { /* volbake.uvOrigin, or an older file's options text (settings table) */
        vb_setting_value origin;
        vb_texture_setting(kv, VB_SET_UV_ORIGIN, &origin);
        opt.uv_origin = (vb_uv_origin)origin.i;
    }
    rep->tangent = opt.tangent;
    /* what |w| holds, as README tells loaders: the heights only for side+height; a texture
     * without the key was baked before it and may hold any code, so the safe reading */
    if (!vb_kv_lookup(kv, VB_W_CODE_KEY, rep->w_code, sizeof(rep->w_code)))
        rep->w_code[0] = 0;
    else if (strcmp(rep->w_code, VB_W_CODE_SIGN) && strcmp(rep->w_code, VB_W_CODE_SIDE) &&
             strcmp(rep->w_code, VB_W_CODE_SIDE_HEIGHT))
        vb__job_warn(&job->hooks, &rep->warnings, "%s: unknown %s '%s': read without heights", job->tangents_path,
                     VB_W_CODE_KEY, rep->w_code);
    opt.heights = !strcmp(rep->w_code, VB_W_CODE_SIDE_HEIGHT);

    vb_mesh_read_options mopt;
    memset(&mopt, 0, sizeof(mopt));
    mopt.all_primitives = opt.all_primitives;
    mopt.want_tangents = opt.ref == VB_EVAL_REF_TANGENTS;
    mopt.want_texcoords = opt.ref == VB_EVAL_REF_UV || job->heatmap_path != NULL;
    vb_output_guard guard;
    vb__output_guard_attach(&guard, job->heatmap_path, &mopt);
    vb_mesh_info info;
    memset(&info, 0, sizeof(info));
    if (opt.ref == VB_EVAL_REF_UV) {
        /* the baseline row: the mesh's own TANGENT, when every selected primitive has one */
        mopt.want_tangents = 1;
        vb_error quiet = {VB_OK, {0}};
        r = vb_mesh_read(job->mesh_path, &mopt, &mesh, &info, &quiet);
        if (r != VB_OK) {
            mopt.want_tangents = 0;
            r = vb_mesh_read(job->mesh_path, &mopt, &mesh, &info, err);
        }
    } else {
        r = vb_mesh_read(job->mesh_path, &mopt, &mesh, &info, err);
    }
    if (r != VB_OK) {
        size_t len = err ? strlen(err->msg) : 0;
        if (len && mopt.want_tangents && strstr(err->msg, "no TANGENT"))
            snprintf(err->msg + len, sizeof(err->msg) - len, " (--ref uv compares with its uv map instead)");
        goto done;
    }
    if ((r = vb__output_guard_result(&guard, "heatmap", err)) != VB_OK)
        goto done;
    rep->primitives = info.primitives;
    for (size_t i = 0; i < mesh->primitive_count; ++i)
        rep->primitives_selected += (mesh->primitives[i].flags & VB_PRIM_SELECTED) != 0;
    if (rep->primitives_selected == 0) {
        r = vb_error_set(err, VB_E_INPUT,
                         "%s: no primitive uses a normal map: nothing to evaluate "
                         "(--all-primitives evaluates all)",
                         job->mesh_path);
        goto done;
    }
    double t_read = vb__now_seconds();
    rep->seconds_read = t_read - t_start;

    vb__job_progress(&job->hooks, "eval", 0.0);
    if (job->heatmap_path) {
        uint32_t size = opt.heatmap_size ? opt.heatmap_size : DEFAULT_HEATMAP_SIZE;
        opt.heatmap_size = size;
        if (!(rgb = (uint8_t*)vb_malloc((size_t)size * size * 3))) {
            r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory for a %u x %u image", job->heatmap_path, size, size);
            goto done;
        }
        opt.heatmap_rgb = rgb;
    }
    /* the report's file fields survive vb_eval_memory, which clears the report */
    vb_eval_report files = *rep;
    r = vb_eval_memory(mesh, grid, tex, &opt, rep, err);
    rep->format = files.format;
    memcpy(rep->dims, files.dims, sizeof(rep->dims));
    rep->tangent = files.tangent;
    rep->tangent_source = files.tangent_source;
    memcpy(rep->w_code, files.w_code, sizeof(rep->w_code));
    rep->primitives = files.primitives;
    rep->primitives_selected = files.primitives_selected;
    rep->warnings = files.warnings;
    rep->seconds_read = files.seconds_read;
    if (r == VB_E_INPUT && rep->triangles == 0 && rep->triangles_off_texture && err) {
        err->code = VB_OK; /* the same failure, said with the files it concerns */
        r = vb_error_set(err, VB_E_INPUT,
                         "%s: none of %llu triangles of %s reaches the texture's box: nothing measured (is it "
                         "baked from %s?)",
                         job->tangents_path, (unsigned long long)rep->triangles_off_texture, job->mesh_path,
                         job->grid_path);
    }
    if (r != VB_OK)
        goto done;
    if (rep->gpu.all.measured == 0 && rep->zone_aware.all.measured == 0) {
        /* no figure to compare with a threshold: passing would be a lie (exit 3, not 0) */
        if (rep->outside == rep->samples)
            r = vb_error_set(err, VB_E_INPUT,
                             "%s: none of %llu samples falls inside the texture on a present texel: nothing measured "
                             "(is it baked from %s?)",
                             job->tangents_path, (unsigned long long)rep->samples, job->grid_path);
        else /* none with a reference: the mesh's TEXCOORD / TANGENT is degenerate, not the texture */
            r = vb_error_set(
                err, VB_E_INPUT,
                "%s: no sample could be measured (%llu samples: %llu outside, %llu NaN, %llu without a "
                "reference tangent)",
                rep->zone_aware.all.ref_undefined == rep->samples - rep->outside ? job->mesh_path : job->tangents_path,
                (unsigned long long)rep->samples, (unsigned long long)rep->outside,
                (unsigned long long)rep->zone_aware.all.nan, (unsigned long long)rep->zone_aware.all.ref_undefined);
        goto done;
    }
    if (rep->area_outside > 0.0) /* a texture that covers only part of the mesh says so */
        vb__job_warn(&job->hooks, &rep->warnings,
                     "%s: %.2f%% of the sampled surface lies outside the texture's box (not sampled)", job->mesh_path,
                     100.0 * rep->area_outside / (rep->area + rep->area_outside));
    if (rep->outside)
        vb__job_warn(&job->hooks, &rep->warnings,
                     "%s: %llu of %llu samples (%.2f%%) fall outside the texture or on empty texels", job->mesh_path,
                     (unsigned long long)rep->outside, (unsigned long long)rep->samples,
                     100.0 * (double)rep->outside / (double)rep->samples);
    double t_eval = vb__now_seconds();
    rep->seconds_eval = t_eval - t_read;
    if (rgb) {
        vb__job_progress(&job->hooks, "write", 0.0);
        r = vb_png_write_rgb8(job->heatmap_path, opt.heatmap_size, opt.heatmap_size, rgb, err);
    }
    rep->seconds_total = vb__now_seconds() - t_start;
done:
    vb_free(rgb);
    vb_free(kv);
    vb_texture_free(tex);
    vb_mesh_free(mesh);
    vb_volume_free(grid);
    return r;
}
