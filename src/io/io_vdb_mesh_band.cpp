/* This file is part of volbake; see vb.h for version/license details */
/* The band of texels around a mesh and a closest triangle for each, from OpenVDB's own
 * tools (issue 4): openvdb::tools::meshToVolume with an unsigned distance field and its
 * closest-polygon index grid.  The mesh goes in as index-space points, so any affine
 * grid transform works; the distance grid itself is not kept. */
#include "io_vdb_common.h"
#include "io_module.h"

#include <openvdb/tools/MeshToVolume.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <vector>

extern "C" vb_result vbm_vdb_mesh_band(const vb_mesh* mesh, const uint8_t* use, const vb_affine* index_to_world,
                                       double band, int threads, vb_band_texel** out, size_t* count, vb_error* err)
{
    *out = nullptr;
    *count = 0;
    vb_affine inv;
    if (!vb_affine_invert(index_to_world, &inv))
        return vb_error_set(err, VB_E_USAGE, "encode: the grid transform is not invertible");
    if (!(band >= 1.0 && band <= 64.0))
        return vb_error_set(err, VB_E_USAGE, "encode: band %g out of range [1, 64]", band);
    try {
        vbvdb::init();
        std::vector<openvdb::Vec3s> points(mesh->vertex_count);
        for (size_t v = 0; v < mesh->vertex_count; ++v) {
            const double p[3] = {mesh->positions[3 * v], mesh->positions[3 * v + 1], mesh->positions[3 * v + 2]};
            double q[3];
            vb_affine_apply(&inv, p, q);
            points[v] = openvdb::Vec3s((float)q[0], (float)q[1], (float)q[2]);
        }
        std::vector<openvdb::Vec3I> tris;
        std::vector<uint32_t> tri_id; /* polygon index -> mesh triangle */
        for (size_t t = 0; t < mesh->triangle_count; ++t) {
            if (use && !use[t])
                continue;
            const uint32_t* ix = &mesh->indices[3 * t];
            tris.emplace_back(ix[0], ix[1], ix[2]);
            tri_id.push_back((uint32_t)t);
        }
        if (tris.empty())
            return vb_error_set(err, VB_E_INPUT, "encode: no triangle to encode");
        openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> adapter(points, tris);
        openvdb::Int32Grid index_grid(0);
        openvdb::FloatGrid::Ptr dist;
        const float width = (float)band;
        auto run = [&] {
            dist = openvdb::tools::meshToVolume<openvdb::FloatGrid>(
                adapter, *openvdb::math::Transform::createLinearTransform(), width, width,
                openvdb::tools::UNSIGNED_DISTANCE_FIELD, &index_grid);
        };
        if (threads > 0) {
            /* more than TBB's own limit only makes it print a warning */
            tbb::task_arena arena(std::min(threads, tbb::this_task_arena::max_concurrency()));
            arena.execute(run);
        } else {
            run();
        }
        std::vector<vb_band_texel> texels;
        texels.reserve(index_grid.activeVoxelCount());
        for (auto it = index_grid.cbeginValueOn(); it; ++it) {
            if (!it.isVoxelValue())
                continue; /* meshToVolume writes voxels only */
            const int32_t poly = *it;
            if (poly < 0 || (size_t)poly >= tri_id.size())
                continue;
            const openvdb::Coord c = it.getCoord();
            texels.push_back(vb_band_texel{{c.x(), c.y(), c.z()}, tri_id[(size_t)poly]});
        }
        vb_band_texel* arr = (vb_band_texel*)vb_malloc((texels.size() + 1) * sizeof(vb_band_texel));
        if (!arr)
            return vb_error_set(err, VB_E_NOMEM, "encode: out of memory for %zu texels", texels.size());
        std::copy(texels.begin(), texels.end(), arr);
        *out = arr;
        *count = texels.size();
        return VB_OK;
    } catch (const std::bad_alloc&) {
        return vb_error_set(err, VB_E_NOMEM, "encode: out of memory in openvdb::tools::meshToVolume");
    } catch (const std::exception& e) {
        return vb_error_set(err, VB_E_INTERNAL, "encode: openvdb::tools::meshToVolume: %s",
                            vbvdb::one_line(e.what()).c_str());
    }
}
