/* This file is part of volbake; see vb.h for version/license details */
/* The OpenVDB baseline of `volbake bench` (SPEC §7): openvdb::tools::gradient on the
 * same dense grid the bake kernel runs on. */
#include "io_internal.h"
#include "io_module.h"

#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/GridOperators.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <mutex>
#include <vector>

/* Table 8's floors: a process that has OpenVDB reads the file into its trees, then writes
 * the grids back (what any OpenVDB tool pays; issue 13).  out_path NULL: the read only (the
 * helper's "floor" kind, io_vdb_isolate.c: a process that loads OpenVDB and reads). */
extern "C" vb_result vbm_vdb_bench_read_write(const char* path, const char* out_path, double* read_s, double* write_s,
                                              vb_error* err)
{
    try {
        static std::once_flag once;
        std::call_once(once, [] { openvdb::initialize(); });
        auto t0 = std::chrono::steady_clock::now();
        std::ifstream is(path, std::ios_base::in | std::ios_base::binary);
        if (!is)
            return vb_error_set(err, VB_E_IO, "%s: cannot open", path);
        openvdb::io::Stream in(is, /*delayLoad=*/false);
        openvdb::GridPtrVecPtr grids = in.getGrids();
        auto t1 = std::chrono::steady_clock::now();
        *read_s = std::chrono::duration<double>(t1 - t0).count();
        *write_s = 0;
        if (!grids || !out_path)
            return grids ? VB_OK : vb_error_set(err, VB_E_INPUT, "%s: no grids", path);
        openvdb::io::File out(out_path);
        out.setCompression(openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK);
        out.setGridStatsMetadataEnabled(false);
        out.write(*grids);
        out.close();
        auto t2 = std::chrono::steady_clock::now();
        *read_s = std::chrono::duration<double>(t1 - t0).count();
        *write_s = std::chrono::duration<double>(t2 - t1).count();
        return VB_OK;
    } catch (const std::exception& e) {
        return vb_error_set(err, VB_E_INTERNAL, "%s: openvdb read/write baseline: %s", path, e.what());
    } catch (...) {
        return vb_error_set(err, VB_E_INTERNAL, "%s: openvdb read/write baseline: unknown exception", path);
    }
}

extern "C" vb_result vbm_vdb_bench_gradient(const float* u, int n, int repeats, double* median_seconds, vb_error* err)
{
    try {
        static std::once_flag once;
        std::call_once(once, [] { openvdb::initialize(); });
        openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
        {
            openvdb::FloatGrid::Accessor acc = grid->getAccessor();
            for (int k = 0; k < n; ++k)
                for (int j = 0; j < n; ++j)
                    for (int i = 0; i < n; ++i)
                        acc.setValueOn(openvdb::Coord(i, j, k), u[(size_t)i + (size_t)n * ((size_t)j + (size_t)n * k)]);
        }
        std::vector<double> t;
        for (int r = 0; r < (repeats > 0 ? repeats : 1); ++r) {
            auto t0 = std::chrono::steady_clock::now();
            openvdb::Vec3SGrid::Ptr g = openvdb::tools::gradient(*grid);
            auto t1 = std::chrono::steady_clock::now();
            if (g->activeVoxelCount() == 0)
                return vb_error_set(err, VB_E_INTERNAL, "openvdb gradient produced nothing");
            t.push_back(std::chrono::duration<double>(t1 - t0).count());
        }
        std::sort(t.begin(), t.end());
        *median_seconds = t[t.size() / 2];
        return VB_OK;
    } catch (const std::exception& e) {
        return vb_error_set(err, VB_E_INTERNAL, "openvdb gradient baseline: %s", e.what());
    } catch (...) {
        return vb_error_set(err, VB_E_INTERNAL, "openvdb gradient baseline: unknown exception");
    }
}
