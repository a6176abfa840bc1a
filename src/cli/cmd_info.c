/* This file is part of volbake; see vb.h for version/license details */
/* volbake info FILE: describes a volbake input or output (the work is in pipeline/info.c). */
#include "cli.h"

#include <string.h>

void cmd_info_usage(FILE* f)
{
    fprintf(f,
            "usage: volbake info [OPTIONS] FILE\n\n"
            "Describes a volbake input or output, by extension:\n"
            "  .vdb         grids (type, transform, index box, active voxels, zones); a VEUV grid\n"
            "               is also read as bake reads it, a tangent grid as a texture\n"
            "  .ktx2        header, level index, DFD, keys and texel statistics\n"
            "  .raw         its .json and texel statistics\n"
            "  .gltf .glb .obj  primitives, triangles, which need tangents (normal map, TEXCOORD_n)\n"
            "Exit status: 0 ok, 2 unknown extension, 3 invalid file, 4 I/O (missing file).\n\n" CLI_COMMON_HELP);
}

static void print_box(const int32_t lo[3], const int32_t hi[3])
{
    printf("(%d,%d,%d)..(%d,%d,%d) = %lld x %lld x %lld", lo[0], lo[1], lo[2], hi[0], hi[1], hi[2],
           (long long)hi[0] - lo[0] + 1, (long long)hi[1] - lo[1] + 1, (long long)hi[2] - lo[2] + 1);
}

/* world = A * index + b, one row a line */
static void print_affine(const char* label, const vb_affine* m)
{
    for (int r = 0; r < 3; ++r)
        printf("  %-18s[ %12.6g %12.6g %12.6g | %12.6g ]\n", r == 0 ? label : "", m->a[3 * r], m->a[3 * r + 1],
               m->a[3 * r + 2], m->b[r]);
}

static void print_keys(const char* title, const char* lines)
{
    if (!lines || !*lines)
        return;
    printf("%s\n", title);
    for (const char* p = lines; *p;) {
        const char* eol = strchr(p, '\n');
        int len = eol ? (int)(eol - p) : (int)strlen(p);
        const char* eq = memchr(p, '=', (size_t)len);
        if (eq)
            printf("  %.*s = %.*s\n", (int)(eq - p), p, (int)(len - (eq - p) - 1), eq + 1);
        p += len + (eol ? 1 : 0);
    }
}

static void print_ktx2(const vb_ktx2_header* h)
{
    char b1[32], b2[32], b3[32];
    printf("  vkFormat          %u %s (typeSize %u)\n", h->vk_format,
           vb_ktx2_value_name(VB_KTX2_VK_FORMAT, h->vk_format, b1, sizeof(b1)), h->type_size);
    printf("  pixels            %u x %u x %u, layers %u, faces %u, levels %u\n", h->pixel_width, h->pixel_height,
           h->pixel_depth, h->layer_count, h->face_count, h->level_count);
    printf("  supercompression  %s (%u)\n", vb_ktx2_value_name(VB_KTX2_SCHEME, h->supercompression, b1, sizeof(b1)),
           h->supercompression);
    printf("  index             DFD %u+%u, KVD %u+%u, SGD %llu+%llu\n", h->dfd_offset, h->dfd_length, h->kvd_offset,
           h->kvd_length, (unsigned long long)h->sgd_offset, (unsigned long long)h->sgd_length);
    printf("  level 0           at %llu, %llu bytes (%llu uncompressed)\n", (unsigned long long)h->level_offset,
           (unsigned long long)h->level_length, (unsigned long long)h->level_uncompressed);
    if (!h->has_dfd) {
        printf("  DFD               no basic block\n");
        return;
    }
    printf("  DFD               basic v%u, %u bytes, %s, %s, %s, flags %u, block %ux%ux%ux%u, bytesPlane0 %u\n",
           h->dfd_version, h->dfd_total, vb_ktx2_value_name(VB_KTX2_COLOR_MODEL, h->color_model, b1, sizeof(b1)),
           vb_ktx2_value_name(VB_KTX2_PRIMARIES, h->primaries, b2, sizeof(b2)),
           vb_ktx2_value_name(VB_KTX2_TRANSFER, h->transfer, b3, sizeof(b3)), h->flags, h->texel_block[0],
           h->texel_block[1], h->texel_block[2], h->texel_block[3], h->bytes_plane[0]);
    static const char channels[16] = {'R', 'G', 'B', '3', '4', '5', '6', '7', '8', '9', 'a', 'b', 'c', 'd', 'e', 'A'};
    for (uint32_t s = 0; s < h->sample_count && s < VB_KTX2_MAX_SAMPLES; ++s) {
        const vb_ktx2_sample* p = &h->samples[s];
        printf("    sample %u        bits %u..%u %c%s%s%s%s, lower 0x%08x, upper 0x%08x\n", s, p->bit_offset,
               p->bit_offset + p->bit_length - 1, channels[p->channel & 15], p->qualifiers & 0x80 ? " FLOAT" : "",
               p->qualifiers & 0x40 ? " SIGNED" : "", p->qualifiers & 0x20 ? " EXPONENT" : "",
               p->qualifiers & 0x10 ? " LINEAR" : "", p->lower, p->upper);
    }
}

static void print_texture(const vb_info_report* rep)
{
    const vb_texture* t = &rep->texture;
    const vb_format_info* f = vb_format_get(t->format);
    const vb_texture_stats* s = &rep->stats;
    int32_t hi[3];
    for (int a = 0; a < 3; ++a)
        hi[a] = (int32_t)(t->index_min[a] + (int64_t)t->dims[a] - 1);
    printf("texture: %s (%s, %u bytes a texel), index box ", f->name, f->vk_name, f->bytes);
    print_box(t->index_min, hi);
    printf("\n");
    print_affine("index_to_world", &t->index_to_world);
    printf("  %-18s", "world_to_texture");
    for (int i = 0; i < 16; ++i)
        printf("%s%.9g", i ? " " : "", t->world_to_texture[i]);
    printf(" (column-major)\n");
    printf("  %-18s%s\n", "tangent", rep->tangent[0] ? rep->tangent : "unknown");
    printf("texels: %llu, %llu present (w +1: %llu, w -1: %llu), %llu empty\n", (unsigned long long)s->texels,
           (unsigned long long)s->present, (unsigned long long)s->positive, (unsigned long long)s->negative,
           (unsigned long long)(s->texels - s->present));
    if (s->present) {
        printf("  present box       ");
        print_box(s->present_min, s->present_max);
        printf("\n  |xyz|             %.6g .. %.6g, %llu zero\n", s->length_min, s->length_max,
               (unsigned long long)s->zero_vector);
    }
    if (s->nonfinite)
        printf("  NaN/Inf           %llu texels\n", (unsigned long long)s->nonfinite);
}

static void print_vdb(const vb_info_report* rep)
{
    const vb_vdb_desc* d = rep->vdb;
    printf("  OpenVDB file version %u, written by library %u.%u, %zu grid%s\n", d->file_version, d->library_major,
           d->library_minor, d->grid_count, d->grid_count == 1 ? "" : "s");
    print_keys("file metadata:", d->metadata);
    for (size_t i = 0; i < d->grid_count; ++i) {
        const vb_vdb_grid_desc* g = &d->grids[i];
        printf("grid %s: %s (%s), class %s%s%s\n", g->name[0] ? g->name : "(unnamed)", g->type, g->value_type,
               g->grid_class, g->vector_type[0] ? ", vector type " : "", g->vector_type);
        printf("  active            %llu voxels (%llu leaves, %llu active tiles)", (unsigned long long)g->active_voxels,
               (unsigned long long)g->leaf_count, (unsigned long long)g->active_tiles);
        if (!g->empty) {
            printf(", index box ");
            print_box(g->index_min, g->index_max);
        }
        printf("\n");
        if (g->zones >= 0)
            printf("  zones             %lld distinct non-zero ids\n", (long long)g->zones);
        printf("  transform         %s, voxel size (%.6g, %.6g, %.6g)\n", g->map_type, g->voxel_size[0],
               g->voxel_size[1], g->voxel_size[2]);
        if (g->linear)
            print_affine("index_to_world", &g->index_to_world);
    }
    if (rep->has_veuv) {
        const vb_volume_stats* v = &rep->veuv;
        printf("VEUV: %llu present texels in %u zone%s (uv from %s, zones from %s)", (unsigned long long)v->present,
               v->zones, v->zones == 1 ? "" : "s", rep->veuv_info.uv_source, rep->veuv_info.zone_source);
        if (v->present) {
            printf(", index box ");
            print_box(v->index_min, v->index_max);
        }
        printf("\n");
        if (rep->veuv_invalid)
            printf("  invalid           %llu texels with NaN/Inf uv (treated as empty)\n",
                   (unsigned long long)rep->veuv_invalid);
        if (rep->veuv_info.tiles_expanded)
            printf("  tiles             %llu texels from tiles\n", (unsigned long long)rep->veuv_info.tiles_expanded);
    }
}

static void print_mesh(const vb_info_report* rep)
{
    printf("  %zu vertices, %zu triangles, %zu primitive%s (%u skipped: not triangles), normals %s\n", rep->vertices,
           rep->triangles, rep->primitive_count, rep->primitive_count == 1 ? "" : "s",
           rep->mesh_info.primitives_skipped, rep->normals_computed ? "computed for some" : "read");
    for (uint32_t i = 0; i < rep->mesh_info.external_files && i < 8; ++i)
        printf("  external file     %s\n", rep->mesh_info.external[i]);
    for (size_t i = 0; i < rep->primitive_count; ++i) {
        const vb_primitive* p = &rep->primitives[i];
        printf("primitive %zu: mesh %d, node %d, material %d, %u triangles, ", i, p->mesh, p->node, p->material,
               p->triangle_count);
        if (p->flags & VB_PRIM_SELECTED)
            printf("%sneeds tangents (TEXCOORD_%d)\n", p->flags & VB_PRIM_NORMAL_MAP ? "normal map, " : "",
                   p->texcoord_set);
        else
            printf("no normal map\n");
    }
    printf("%u of %zu primitives need tangents\n", rep->needs_tangents, rep->primitive_count);
}

int cmd_info(int argc, char** argv)
{
    cli_common common = {0, 0, -1, 0};
    int rc = cli_parse_options(argc, argv, "info", NULL, &common, cmd_info_usage);
    if (rc >= 0)
        return rc;
    if (argc - optind != 1)
        return cli_usage_error(cmd_info_usage, "expected one file (got %d)", argc - optind);
    vb_info_job job;
    memset(&job, 0, sizeof(job));
    job.path = argv[optind];
    job.generator = cli_generator(&common);

    vb_info_report rep;
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_info_run(&job, &rep, &err);
    if (r != VB_OK)
        return cli_fail(r, &err);
    if (common.json) {
        char* json = vb_info_report_json(&rep, &job);
        cli_print_json(json, common.json);
        vb_free(json);
        vb_info_report_free(&rep);
        return json ? 0 : vb_result_exit_code(VB_E_NOMEM);
    }
    static const char* const kinds[] = {"OpenVDB", "KTX 2.0", "raw texture", "mesh"};
    printf("%s: %s, %llu bytes\n", job.path, kinds[rep.kind], (unsigned long long)rep.file_bytes);
    if (rep.kind == VB_INFO_KTX2)
        print_ktx2(&rep.ktx2);
    if (rep.kind == VB_INFO_RAW)
        printf("  description       %s\n", rep.raw_json_path);
    if (rep.kind == VB_INFO_VDB)
        print_vdb(&rep);
    if (rep.kind == VB_INFO_MESH)
        print_mesh(&rep);
    if (rep.kind == VB_INFO_KTX2 || rep.kind == VB_INFO_RAW)
        print_keys("keys:", rep.keys);
    if (rep.has_texture)
        print_texture(&rep);
    vb_info_report_free(&rep);
    return 0;
}
