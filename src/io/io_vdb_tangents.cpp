/* This file is part of volbake; see vb.h for version/license details */
/* Reading volbake's own .vdb outputs back (SPEC §5: `tangent` Vec3SGrid, `handedness`
 * FloatGrid) as a dense texture, and describing any .vdb for `volbake info`.  All of
 * OpenVDB stays in this file behind extern "C" calls; no exception crosses them.
 *
 * Decisions, written down where SPEC is silent:
 * - Files are parsed with io::Stream on an ifstream whose reads throw, like
 *   io_vdb.cpp's reader: OpenVDB does not check its reads, so a truncated file would
 *   otherwise loop over garbage counts; and the grid table is checked against the file
 *   size first, since OpenVDB leaks when a read throws.
 * - The texture covers the index box of the active `tangent` values (tiles included);
 *   w is the `handedness` value read by value there; inactive texels are (0,0,0,0).
 *   A file with no active tangent is a 1x1x1 texture holding one empty texel at index
 *   (0,0,0), so that every consumer sees a valid (if empty) texture.
 * - The two grids' transforms must agree to 1e-9 relative, as in io_vdb.cpp. */
#include "../vb.h"

#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <new>
#include <set>
#include <string>

#include "io_vdb_common.h"
#include "io_module.h"

namespace {

using vbvdb::affine_equal;
using vbvdb::affine_from_vdb;
using vbvdb::check_layout;
using vbvdb::grid_list;
using vbvdb::one_line;
using vbvdb::type_label;
inline void vdb_init() { vbvdb::init(); }

using openvdb::Coord;
using openvdb::CoordBBox;

const uint64_t kDefaultMaxTexels = uint64_t(1) << 28;

/* "key=value\n" lines, one a metadata entry (newlines in values become spaces). */
char* meta_lines(const openvdb::MetaMap& meta, const char* skip)
{
    std::string text;
    for (auto it = meta.beginMeta(); it != meta.endMeta(); ++it) {
        if (skip && it->first == skip)
            continue;
        std::string value = it->second ? it->second->str() : std::string();
        for (char& c : value)
            if (c == '\n' || c == '\r')
                c = ' ';
        text += it->first + "=" + value + "\n";
    }
    char* out = static_cast<char*>(vb_malloc(text.size() + 1));
    if (!out)
        throw std::bad_alloc();
    std::memcpy(out, text.c_str(), text.size() + 1);
    return out;
}

struct Parsed {
    openvdb::GridPtrVecPtr grids;
    openvdb::MetaMap::Ptr meta;
    uint32_t file_version = 0;
    openvdb::VersionId library;
    std::string uuid;
};

/* Opens and parses a whole .vdb file (VB_E_IO when it cannot be opened). */
vb_result parse_file(const char* path, Parsed& p, vb_error* err)
{
    std::ifstream is;
    vb_result rc = vbvdb::open_regular(path, is, err);
    if (rc == VB_OK)
        rc = check_layout(is, path, err);
    if (rc != VB_OK)
        return rc;
    try {
        is.exceptions(std::ios_base::failbit | std::ios_base::badbit | std::ios_base::eofbit);
        openvdb::io::Stream stream(is, /*delayLoad=*/false);
        p.grids = stream.getGrids();
        p.meta = stream.getMetadata();
        p.file_version = stream.fileVersion();
        p.library = stream.libraryVersion();
        p.uuid = stream.getUniqueTag();
    } catch (const std::exception&) {
        /* by the stream state, not the exception type: ios_base::failure has two ABIs */
        if (is.rdstate() != std::ios_base::goodbit)
            return vb_error_set(err, VB_E_INPUT, "%s: truncated or corrupt VDB file (read past the end)", path);
        throw;
    }
    if (!p.grids)
        return vb_error_set(err, VB_E_INPUT, "%s: corrupt VDB file (no grid table)", path);
    return VB_OK;
}

/* The grid named `name`; VB_E_INPUT when absent, repeated or of another type. */
template <class GridT>
vb_result find_grid(const Parsed& p, const char* path, const char* name, const char* type, typename GridT::Ptr* out,
                    vb_error* err)
{
    openvdb::GridBase::Ptr found;
    int count = 0;
    for (const openvdb::GridBase::Ptr& g : *p.grids)
        if (g && g->getName() == name && count++ == 0)
            found = g;
    if (count == 0)
        return vb_error_set(err, VB_E_INPUT, "%s: no `%s` %s: not a volbake tangent file (grids: %s)", path, name, type,
                            grid_list(*p.grids).c_str());
    if (count > 1)
        return vb_error_set(err, VB_E_INPUT, "%s: %d grids are named `%s`", path, count, name);
    *out = openvdb::gridPtrCast<GridT>(found);
    if (!*out)
        return vb_error_set(err, VB_E_INPUT, "%s: grid `%s` is a %s, expected a %s", path, name, type_label(*found),
                            type);
    return VB_OK;
}

vb_result grid_affine(const openvdb::GridBase& g, const char* path, vb_affine* out, vb_error* err)
{
    openvdb::math::MapBase::ConstPtr map = g.transform().baseMap();
    if (!map || !map->isLinear())
        return vb_error_set(err, VB_E_INPUT, "%s: grid `%s` has a non-affine transform (%s)", path, g.getName().c_str(),
                            map ? map->type().c_str() : "none");
    *out = affine_from_vdb(map->getAffineMap()->getMat4());
    return VB_OK;
}

inline void put_f32(uint8_t* p, float f)
{
    uint32_t u;
    std::memcpy(&u, &f, 4);
    p[0] = uint8_t(u), p[1] = uint8_t(u >> 8), p[2] = uint8_t(u >> 16), p[3] = uint8_t(u >> 24);
}

/* The texture of a parsed file's `tangent` and `handedness` grids (and its metadata lines) */
vb_result tangents_from(const Parsed& p, const char* path, uint64_t max_texels, vb_texture** out, char** kv_out,
                        vb_error* err)
{
    vb_result rc;
    openvdb::Vec3SGrid::Ptr tangent;
    openvdb::FloatGrid::Ptr handed;
    if ((rc = find_grid<openvdb::Vec3SGrid>(p, path, "tangent", "Vec3SGrid", &tangent, err)) != VB_OK ||
        (rc = find_grid<openvdb::FloatGrid>(p, path, "handedness", "FloatGrid", &handed, err)) != VB_OK)
        return rc;
    vb_affine i2w, i2w_h;
    if ((rc = grid_affine(*tangent, path, &i2w, err)) != VB_OK ||
        (rc = grid_affine(*handed, path, &i2w_h, err)) != VB_OK)
        return rc;
    if (!affine_equal(i2w, i2w_h))
        return vb_error_set(err, VB_E_INPUT, "%s: grids `tangent` and `handedness` have different transforms", path);

    CoordBBox box;
    const bool any = tangent->tree().evalActiveVoxelBoundingBox(box);
    if (!any)
        box = CoordBBox(Coord(0), Coord(0));
    uint32_t dims[3];
    uint64_t texels = 1;
    for (int a = 0; a < 3; ++a) {
        /* up to 2^32 across the int32 index range: that does not fit a uint32 dim (it
         * wrapped to 0, and the texture was written past its end) */
        const uint64_t n = uint64_t(int64_t(box.max()[a]) - int64_t(box.min()[a]) + 1);
        if (n > UINT32_MAX)
            return vb_error_set(err, VB_E_LIMIT, "%s: grid `tangent` spans %llu texels along %c (limit 2^32 - 1)", path,
                                (unsigned long long)n, "xyz"[a]);
        dims[a] = uint32_t(n);
        texels = texels > UINT64_MAX / dims[a] ? UINT64_MAX : texels * dims[a];
    }
    if (!max_texels)
        max_texels = kDefaultMaxTexels;
    if (texels > max_texels)
        return vb_error_set(err, VB_E_LIMIT, "%s: %u x %u x %u = %llu texels exceeds the limit of %llu", path, dims[0],
                            dims[1], dims[2], (unsigned long long)texels, (unsigned long long)max_texels);
    if (texels > SIZE_MAX / 16)
        return vb_error_set(err, VB_E_LIMIT, "%s: %u x %u x %u texels do not fit in memory", path, dims[0], dims[1],
                            dims[2]);
    if (vb_result rb = vb_budget_check(texels * 16, path, "texture memory", err))
        return rb; /* before allocating: the memory budget (SPEC §6 exit 5) */

    /* owned until handed out, also when an exception unwinds */
    std::unique_ptr<vb_texture, void (*)(vb_texture*)> tex(static_cast<vb_texture*>(vb_calloc(1, sizeof(vb_texture))),
                                                           vb_texture_free);
    uint8_t* data = tex ? static_cast<uint8_t*>(vb_calloc(size_t(texels), 16)) : nullptr; /* rgba32f 0 = empty */
    if (!data)
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory for %llu texels", path, (unsigned long long)texels);
    tex->format = VB_FORMAT_RGBA32F;
    tex->data = data;
    tex->data_bytes = size_t(texels) * 16;
    tex->index_to_world = i2w;
    for (int a = 0; a < 3; ++a) {
        tex->dims[a] = dims[a];
        tex->index_min[a] = box.min()[a];
    }
    if (!vb_world_to_texture(&i2w, tex->index_min, tex->dims, tex->world_to_texture))
        return vb_error_set(err, VB_E_INPUT, "%s: grid `tangent`: the transform is not invertible", path);

    openvdb::FloatGrid::ConstAccessor w_acc = handed->getConstAccessor();
    const Coord lo = box.min();
    auto store = [&](const Coord& c, const openvdb::Vec3s& t) {
        const size_t i = (size_t(c.z() - lo.z()) * dims[1] + size_t(c.y() - lo.y())) * dims[0] + size_t(c.x() - lo.x());
        uint8_t* q = data + 16 * i;
        put_f32(q, t[0]);
        put_f32(q + 4, t[1]);
        put_f32(q + 8, t[2]);
        put_f32(q + 12, w_acc.getValue(c));
    };
    for (auto it = tangent->tree().cbeginValueOn(); it; ++it) {
        if (it.isVoxelValue()) {
            store(it.getCoord(), *it);
        } else { /* an active tile: every voxel it covers */
            const CoordBBox tb = it.getBoundingBox();
            for (int32_t z = tb.min().z(); z <= tb.max().z(); ++z)
                for (int32_t y = tb.min().y(); y <= tb.max().y(); ++y)
                    for (int32_t x = tb.min().x(); x <= tb.max().x(); ++x)
                        store(Coord(x, y, z), *it);
        }
    }
    if (kv_out)
        *kv_out = p.meta ? meta_lines(*p.meta, nullptr) : nullptr;
    *out = tex.release();
    return VB_OK;
}

vb_result read_tangents(const char* path, uint64_t max_texels, vb_texture** out, char** kv_out, vb_error* err)
{
    Parsed p;
    vb_result rc = parse_file(path, p, err);
    return rc == VB_OK ? tangents_from(p, path, max_texels, out, kv_out, err) : rc;
}

/* Distinct non-zero stored values (voxels of every leaf, active or not, and tiles):
 * the zones of SPEC §3.1. */
template <class GridT> int64_t count_zones(const GridT& g)
{
    std::set<typename GridT::ValueType> seen;
    for (auto it = g.tree().cbeginValueAll(); it; ++it) {
        const typename GridT::ValueType v = *it;
        if (v != v || v == typename GridT::ValueType(0))
            continue; /* NaN has no place in an ordered set (and is no zone id) */
        seen.insert(v);
    }
    return int64_t(seen.size());
}

void describe_grid(const openvdb::GridBase& g, vb_vdb_grid_desc* d)
{
    std::snprintf(d->name, sizeof(d->name), "%s", g.getName().c_str());
    std::snprintf(d->type, sizeof(d->type), "%s", type_label(g));
    std::snprintf(d->value_type, sizeof(d->value_type), "%s", g.valueType().c_str());
    std::snprintf(d->grid_class, sizeof(d->grid_class), "%s",
                  openvdb::GridBase::gridClassToString(g.getGridClass()).c_str());
    if (g.valueType().compare(0, 4, "vec3") == 0)
        std::snprintf(d->vector_type, sizeof(d->vector_type), "%s",
                      openvdb::GridBase::vecTypeToString(g.getVectorType()).c_str());
    d->active_voxels = g.activeVoxelCount();
    d->leaf_count = g.baseTree().leafCount();
    d->active_tiles = g.baseTree().activeTileCount();
    const CoordBBox box = g.evalActiveVoxelBoundingBox();
    d->empty = box.empty();
    for (int a = 0; a < 3 && !d->empty; ++a) {
        d->index_min[a] = box.min()[a];
        d->index_max[a] = box.max()[a];
    }
    openvdb::math::MapBase::ConstPtr map = g.transform().baseMap();
    std::snprintf(d->map_type, sizeof(d->map_type), "%s", map ? map->type().c_str() : "none");
    d->linear = map && map->isLinear();
    if (d->linear)
        d->index_to_world = affine_from_vdb(map->getAffineMap()->getMat4());
    const openvdb::Vec3d vs = g.voxelSize();
    for (int a = 0; a < 3; ++a)
        d->voxel_size[a] = vs[a];
    d->zones = -1;
    if (g.getName() == "zone") {
        if (g.isType<openvdb::Int32Grid>())
            d->zones = count_zones(static_cast<const openvdb::Int32Grid&>(g));
        else if (g.isType<openvdb::FloatGrid>())
            d->zones = count_zones(static_cast<const openvdb::FloatGrid&>(g));
    }
    d->metadata = meta_lines(g, openvdb::GridBase::META_GRID_NAME);
}

/* Every grid of a parsed file (read only: before read_grids takes the VEUV trees apart) */
vb_result describe_parsed(const Parsed& p, const char* path, vb_vdb_desc** out, vb_error* err)
{
    vb_vdb_desc* d = static_cast<vb_vdb_desc*>(vb_calloc(1, sizeof(vb_vdb_desc)));
    size_t n = 0;
    for (const openvdb::GridBase::Ptr& g : *p.grids)
        n += g ? 1 : 0;
    if (d && n)
        d->grids = static_cast<vb_vdb_grid_desc*>(vb_calloc(n, sizeof(vb_vdb_grid_desc)));
    if (!d || (n && !d->grids)) {
        vb_vdb_desc_free(d);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    }
    try {
        d->file_version = p.file_version;
        d->library_major = p.library.first;
        d->library_minor = p.library.second;
        std::snprintf(d->uuid, sizeof(d->uuid), "%s", p.uuid.c_str());
        for (const openvdb::GridBase::Ptr& g : *p.grids)
            if (g)
                describe_grid(*g, &d->grids[d->grid_count++]);
        d->metadata = p.meta ? meta_lines(*p.meta, nullptr) : nullptr;
    } catch (...) {
        vb_vdb_desc_free(d);
        throw;
    }
    *out = d;
    return VB_OK;
}

vb_result describe(const char* path, vb_vdb_desc** out, vb_error* err)
{
    Parsed p;
    vb_result rc = parse_file(path, p, err);
    return rc == VB_OK ? describe_parsed(p, path, out, err) : rc;
}

/* vb_vdb_read_whole from one parse of the file (issue 13: `info` parsed it three times):
 * the description, then the VEUV grid when there is one (vbvdb::read_grids, which empties
 * the uv and zone trees), then the tangents when there are: the same results and the same
 * first error as vb_vdb_describe, vb_vdb_read_veuv and vb_vdb_read_tangents in turn. */
vb_result read_whole(const char* path, uint64_t max_texels, vb_vdb_desc** desc, vb_volume** vol, vb_vdb_info* info,
                     vb_texture** tex, vb_error* err)
{
    Parsed p;
    vb_result rc = parse_file(path, p, err);
    if (rc == VB_OK)
        rc = describe_parsed(p, path, desc, err);
    int has_uv = 0, has_u = 0, has_v = 0, has_tangent = 0;
    for (size_t i = 0; rc == VB_OK && i < (*desc)->grid_count; ++i) {
        const char* n = (*desc)->grids[i].name;
        has_uv |= !std::strcmp(n, "uv");
        has_u |= !std::strcmp(n, "u");
        has_v |= !std::strcmp(n, "v");
        has_tangent |= !std::strcmp(n, "tangent");
    }
    if (rc == VB_OK && (has_uv || (has_u && has_v)))
        rc = vbvdb::read_grids(*p.grids, path, vol, info, err);
    if (rc == VB_OK && has_tangent)
        rc = tangents_from(p, path, max_texels, tex, nullptr, err);
    return rc;
}

/* vbvdb::guarded_read (io_vdb_common.h) for path, with its size for read_bad_alloc */
template <class Fn> vb_result guarded(const char* path, vb_error* err, Fn&& fn)
{
    struct stat st;
    return vbvdb::guarded_read(path, stat(path, &st) == 0 ? uint64_t(st.st_size) : 0, err, fn);
}

} // namespace

extern "C" {

vb_result vbm_vdb_read_tangents(const char* path, uint64_t max_texels, vb_texture** out, char** kv_out, vb_error* err)
{
    *out = nullptr;
    if (kv_out)
        *kv_out = nullptr;
    return guarded(path, err, [&] { return read_tangents(path, max_texels, out, kv_out, err); });
}

vb_result vbm_vdb_describe(const char* path, vb_vdb_desc** out, vb_error* err)
{
    *out = nullptr;
    return guarded(path, err, [&] { return describe(path, out, err); });
}

vb_result vbm_vdb_read_whole(const char* path, uint64_t max_texels, vb_vdb_desc** desc, vb_volume** vol,
                             vb_vdb_info* info, vb_texture** tex, vb_error* err)
{
    *desc = nullptr;
    *vol = nullptr;
    *tex = nullptr;
    if (info)
        std::memset(info, 0, sizeof(*info));
    const vb_result rc = guarded(path, err, [&] { return read_whole(path, max_texels, desc, vol, info, tex, err); });
    if (rc != VB_OK) { /* nothing returned on an error, also one thrown midway */
        vb_vdb_desc_free(*desc);
        vb_volume_free(*vol);
        vb_texture_free(*tex);
        *desc = nullptr;
        *vol = nullptr;
        *tex = nullptr;
    }
    return rc;
}

} /* extern "C" */
