/* This file is part of volbake; see vb.h for version/license details */
/* OpenVDB adapter: reads VEUV grids (SPEC §3.1), writes VEUV and tangent grids (SPEC §5)
 * with byte-identical output across runs (SPEC §4).  All of OpenVDB stays in this file,
 * behind the extern "C" calls of vb.h; no exception crosses that boundary.
 *
 * Decisions, written down where SPEC is silent:
 * - Readers parse with io::Stream on an istream (std::ifstream or a buffer), so files
 *   and memory take one code path.  Every grid of the file is parsed (VEUV files hold
 *   few grids); OpenVDB's delayed loading is off (io::Stream would copy the input to a
 *   temporary file).  From a buffer or a file descriptor (the bake's read helper), the
 *   values of the grids used are read a leaf at a time instead (DeferredArchive: peak
 *   memory, issue 13), through a second stream over the same bytes.
 * - With a `zone` grid its background must be 0; presence is zone != 0 over every
 *   stored value (leaf voxels active or not, tiles active or not).  Without one, the
 *   active topology of `uv` (or the union of `u` and `v`) is zone 1.  Tiles expand to
 *   bricks, at most 2^31 texels in all (VB_E_LIMIT).
 * - Transforms must agree to 1e-9 relative (writers round the same transform alike).
 * - Writers: ZIP + active-mask compression (every OpenVDB build reads zlib, Blosc is
 *   optional; zlib's output is deterministic), no grid statistics metadata
 *   (file_mem_bytes reports in-memory sizes), the exact AffineMap in every grid, and the
 *   random header UUID replaced by a hash of the file's other bytes (SPEC §4).  The
 *   archive is written seekable into memory, so the file keeps its grid offsets
 *   (io::File and pyopenvdb read it by grid name), then written atomically.
 * - Known limit: OpenVDB 10 trusts the chunk sizes it reads (io::unzipFromStream copies a
 *   "raw" chunk of any stored length into a fixed buffer), so a crafted file can still
 *   corrupt memory inside the library; truncation and garbage counts are caught here, and
 *   the CLI runs every reader below in a helper process (io_vdb_isolate.c), so such a
 *   crash is exit 3 there. */
#include "../core/vb_internal.h"
#include "io_internal.h"

#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <climits>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <new>
#include <sstream>
#include <streambuf>
#include <string>
#include <system_error>
#include <vector>

#include "io_vdb_common.h"
#include "io_module.h"

namespace {

using openvdb::Coord;
using openvdb::CoordBBox;

std::once_flag g_vdb_once;

void vdb_init()
{
    std::call_once(g_vdb_once, [] { openvdb::initialize(); });
}

/* OpenVDB's exception texts may span lines; messages are one line (STYLE §3). */
std::string one_line(const char* s)
{
    std::string r(s ? s : "");
    for (char& c : r)
        if (c == '\n' || c == '\r' || c == '\t')
            c = ' ';
    while (!r.empty() && r.back() == ' ')
        r.pop_back();
    return r;
}

/* Our slot is x + 8*(y + 8*z), x fastest; a VDB leaf's offset is (x<<6)|(y<<3)|z. */
inline openvdb::Index vdb_offset(int slot)
{
    return openvdb::Index(((slot & 7) << 6) | (((slot >> 3) & 7) << 3) | (slot >> 6));
}

/* Whole leaves at a time (issue 13: no per-voxel getValue): a leaf buffer in VDB order to
 * our slot order is the transpose of x and z; the loops are plain enough to vectorize. */
template <class T, class Fn> inline void for_each_slot(const T* leaf_values, Fn&& fn)
{
    for (int z = 0; z < VB_BRICK_DIM; ++z)
        for (int y = 0; y < VB_BRICK_DIM; ++y)
            for (int x = 0; x < VB_BRICK_DIM; ++x)
                fn(x + VB_BRICK_DIM * (y + VB_BRICK_DIM * z), leaf_values[(x << 6) | (y << 3) | z]);
}

inline Coord slot_coord(const vb_brick* b, int slot)
{
    return Coord(b->origin[0] + (slot & 7), b->origin[1] + ((slot >> 3) & 7), b->origin[2] + (slot >> 6));
}

/* OpenVDB matrices act on row vectors (world = index * M, translation in row 3);
 * vb_affine is world = A * index + b with A row-major. */
vb_affine affine_from_vdb(const openvdb::math::Mat4d& m)
{
    vb_affine r;
    for (int row = 0; row < 3; ++row) {
        for (int col = 0; col < 3; ++col)
            r.a[3 * row + col] = m(col, row);
        r.b[row] = m(3, row);
    }
    return r;
}

openvdb::math::Mat4d affine_to_vdb(const vb_affine& a)
{
    openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
    for (int row = 0; row < 3; ++row) {
        for (int col = 0; col < 3; ++col)
            m(col, row) = a.a[3 * row + col];
        m(3, row) = a.b[row];
    }
    return m;
}

bool affine_equal(const vb_affine& x, const vb_affine& y)
{
    double lin = 0.0, all = 0.0;
    for (int i = 0; i < 9; ++i)
        lin = std::max(lin, std::max(std::fabs(x.a[i]), std::fabs(y.a[i])));
    all = lin;
    for (int i = 0; i < 3; ++i)
        all = std::max(all, std::max(std::fabs(x.b[i]), std::fabs(y.b[i])));
    for (int i = 0; i < 9; ++i)
        if (!(std::fabs(x.a[i] - y.a[i]) <= 1e-9 * lin))
            return false;
    for (int i = 0; i < 3; ++i)
        if (!(std::fabs(x.b[i] - y.b[i]) <= 1e-9 * all))
            return false;
    return true;
}

const char* type_label(const openvdb::GridBase& g)
{
    if (g.isType<openvdb::FloatGrid>())
        return "FloatGrid";
    if (g.isType<openvdb::DoubleGrid>())
        return "DoubleGrid";
    if (g.isType<openvdb::Int32Grid>())
        return "Int32Grid";
    if (g.isType<openvdb::Int64Grid>())
        return "Int64Grid";
    if (g.isType<openvdb::BoolGrid>())
        return "BoolGrid";
    if (g.isType<openvdb::MaskGrid>())
        return "MaskGrid";
    if (g.isType<openvdb::Vec3SGrid>())
        return "Vec3SGrid";
    if (g.isType<openvdb::Vec3DGrid>())
        return "Vec3DGrid";
    if (g.isType<openvdb::Vec3IGrid>())
        return "Vec3IGrid";
    /* GridBase::type() returns a temporary; the tree's type name is a static string */
    return g.baseTree().type().c_str();
}

/* ------------------------------------------------------------------ reading */

/* A read-only, seekable streambuf over size bytes of a file descriptor, read a window at a
 * time (pread).  The helper's parse of the parent's memfd (io_vdb_isolate.c; issue 13, peak
 * memory): a mapping of the input stayed resident beside OpenVDB's trees, all of it by the
 * end of the parse. */
class FdBuf : public std::streambuf {
public:
    FdBuf(int fd, size_t size) : fd_(fd), size_(off_type(size)), buf_(kWindow) { setg(nullptr, nullptr, nullptr); }
    bool failed() const { return failed_; } /* a read error (errno), not the end */

protected:
    int_type underflow() override
    {
        if (gptr() < egptr())
            return traits_type::to_int_type(*gptr());
        const off_type at = window_ + (egptr() - eback());
        return fill(at) ? traits_type::to_int_type(*gptr()) : traits_type::eof();
    }
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override
    {
        if (!(which & std::ios_base::in))
            return pos_type(off_type(-1));
        const off_type cur = window_ + (gptr() - eback());
        const off_type pos = (dir == std::ios_base::beg ? 0 : dir == std::ios_base::cur ? cur : size_) + off;
        if (pos < 0 || pos > size_)
            return pos_type(off_type(-1));
        if (pos >= window_ && pos <= window_ + (egptr() - eback()))
            setg(eback(), eback() + (pos - window_), egptr()); /* inside the window */
        else {
            window_ = pos;
            setg(buf_.data(), buf_.data(), buf_.data()); /* read at the next underflow */
        }
        return pos_type(pos);
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override
    {
        return seekoff(off_type(pos), std::ios_base::beg, which);
    }

private:
    static const size_t kWindow = size_t(1) << 20;
    bool fill(off_type at)
    {
        if (at >= size_)
            return false;
        const size_t want = size_t(std::min<off_type>(off_type(buf_.size()), size_ - at));
        ssize_t got;
        do
            got = pread(fd_, buf_.data(), want, off_t(at));
        while (got < 0 && errno == EINTR);
        if (got <= 0) {
            failed_ = got < 0;
            return false;
        }
        window_ = at;
        setg(buf_.data(), buf_.data(), buf_.data() + got);
        return true;
    }
    int fd_;
    off_type size_, window_ = 0; /* the file offset of eback() */
    std::vector<char> buf_;
    bool failed_ = false;
};

/* A read-only streambuf over caller memory (no copy). */
class MemoryBuf : public std::streambuf {
public:
    MemoryBuf(const void* data, size_t size)
    {
        char* p = static_cast<char*>(const_cast<void*>(data));
        setg(p, p, p + size);
    }

protected:
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override
    {
        if (!(which & std::ios_base::in))
            return pos_type(off_type(-1));
        off_type base = dir == std::ios_base::beg   ? 0
                        : dir == std::ios_base::cur ? gptr() - eback()
                                                    : egptr() - eback();
        off_type pos = base + off;
        if (pos < 0 || pos > egptr() - eback())
            return pos_type(off_type(-1));
        setg(eback(), eback() + pos, egptr());
        return pos_type(pos);
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override
    {
        return seekoff(off_type(pos), std::ios_base::beg, which);
    }
};

const uint64_t kMaxTileTexels = uint64_t(1) << 31;

/* Peak memory (issue 13): a grid whose leaf values are read a leaf at a time, when the
 * brick that needs them is filled, not all at once with the tree (a 256^3 DamagedHelmet
 * grid's trees held 66 MB beside the bricks made from them; the topology is a few MB).
 * Archive::readGrid reads the metadata, transform and topology as for any grid (leaves
 * made with PartialCreate: no value buffer) and calls readBuffers, which here only keeps
 * where the values start and the stream's settings for this grid.  load() then reads the
 * leaves' buffers in the file's order (Tree::readBuffers: the tree's leaf order), up to the
 * one asked for, from a stream of its own over the same bytes, which throws on a short
 * read as the parse's stream does (read_stream). */
class Deferred {
public:
    virtual ~Deferred() = default;
    /* buf: the file's bytes from offset 0, held until the grid is freed */
    virtual void start(std::unique_ptr<std::streambuf> buf) = 0;
    /* 1 when a read stopped short (the stream's state, not the exception's type) */
    virtual bool short_read() const = 0;
};

template <class GridT> class DeferredValues final : public GridT, public Deferred {
public:
    using LeafT = typename GridT::TreeType::LeafNodeType;
    using GridT::readBuffers;
    void readBuffers(std::istream& is) override
    {
        meta_ = openvdb::io::getStreamMetadataPtr(is);
        compression_ = openvdb::io::getDataCompression(is);
        file_version_ = openvdb::io::getFormatVersion(is);
        library_version_ = openvdb::io::getLibraryVersion(is);
        values_at_ = is.tellg();
    }
    void start(std::unique_ptr<std::streambuf> buf) override
    {
        buf_ = std::move(buf);
        is_.reset(new std::istream(buf_.get()));
        is_->exceptions(std::ios_base::failbit | std::ios_base::badbit | std::ios_base::eofbit);
        if (meta_)
            openvdb::io::setStreamMetadataPtr(*is_, meta_, /*transfer=*/true);
        openvdb::io::setVersion(*is_, library_version_, file_version_);
        openvdb::io::setDataCompression(*is_, compression_);
        openvdb::io::setGridBackgroundValuePtr(*is_, &this->tree().background());
        is_->seekg(values_at_);
        leaves_.reserve(this->tree().leafCount());
        for (auto it = this->tree().beginLeaf(); it; ++it)
            leaves_.push_back(it.getLeaf());
    }
    /* leaf (of this tree, not yet freed) with its values */
    void load(const LeafT* leaf)
    {
        while (leaf->buffer().empty() && next_ < leaves_.size())
            leaves_[next_++]->readBuffers(*is_, this->saveFloatAsHalf());
    }
    bool short_read() const override { return is_ && is_->rdstate() != std::ios_base::goodbit; }

private:
    openvdb::io::StreamMetadata::Ptr meta_;
    uint32_t compression_ = 0, file_version_ = 0;
    openvdb::VersionId library_version_;
    std::streamoff values_at_ = 0;
    std::unique_ptr<std::streambuf> buf_;
    std::unique_ptr<std::istream> is_;
    std::vector<LeafT*> leaves_;
    size_t next_ = 0; /* leaves_[0, next_) have been read */
};

/* The leaves of grid's tree when it defers its values (DeferredValues), else nothing to do */
template <class GridT> class LeafLoader {
public:
    explicit LeafLoader(GridT& g) : deferred_(dynamic_cast<DeferredValues<GridT>*>(&g)) {}
    void load(const typename GridT::TreeType::LeafNodeType* leaf)
    {
        if (deferred_)
            deferred_->load(leaf);
    }

private:
    DeferredValues<GridT>* deferred_;
};

/* The reader of the file's grids with the values of `uv`, `u`, `v` and `zone` deferred
 * (DeferredValues; the other grids are read whole, as io::Stream reads every grid).  Only
 * for a file with grid offsets (each grid's end, to go on to the next without reading its
 * values), which check_layout has checked against the file's size; else (0 returned) the
 * caller reads with io::Stream. */
class DeferredArchive final : public openvdb::io::Archive {
public:
    openvdb::io::Archive::Ptr copy() const override { return openvdb::io::Archive::Ptr(new DeferredArchive(*this)); }
    /* reopen: a new streambuf over the same bytes, for each deferred grid */
    bool read(std::istream& is, const std::function<std::unique_ptr<std::streambuf>()>& reopen,
              openvdb::GridPtrVec& grids)
    {
        namespace io = openvdb::io;
        if (!readHeader(is) || !inputHasGridOffsets())
            return false;
        io::StreamMetadata::Ptr meta(new io::StreamMetadata);
        io::setStreamMetadataPtr(is, meta, /*transfer=*/false);
        io::setVersion(is, libraryVersion(), fileVersion());
        io::setDataCompression(is, compression());
        openvdb::MetaMap file_meta;
        file_meta.readMeta(is);
        const int32_t count = readGridCount(is);
        for (int32_t i = 0; i < count; ++i) {
            io::GridDescriptor gd;
            gd.read(is);
            openvdb::GridBase::Ptr grid = make_grid(gd);
            grid->setSaveFloatAsHalf(gd.saveFloatAsHalf());
            readGrid(grid, gd, is);
            gd.seekToEnd(is);
            grids.push_back(grid);
        }
        for (const openvdb::GridBase::Ptr& g : grids)
            if (auto* d = dynamic_cast<Deferred*>(g.get()))
                d->start(reopen());
        return true;
    }

private:
    static openvdb::GridBase::Ptr make_grid(const openvdb::io::GridDescriptor& gd)
    {
        const std::string& name = gd.gridName();
        const std::string& type = gd.gridType();
        if (name == "uv" || name == "u" || name == "v" || name == "zone") {
            if (type == openvdb::Vec3SGrid::gridType())
                return std::make_shared<DeferredValues<openvdb::Vec3SGrid>>();
            if (type == openvdb::FloatGrid::gridType())
                return std::make_shared<DeferredValues<openvdb::FloatGrid>>();
            if (type == openvdb::Int32Grid::gridType())
                return std::make_shared<DeferredValues<openvdb::Int32Grid>>();
        }
        if (!openvdb::GridBase::isRegistered(type)) /* io::Stream's message */
            OPENVDB_THROW(openvdb::TypeError, "can't read grid \"" << io_name(gd)
                                                                   << "\" from input stream because grid type " << type
                                                                   << " is unknown");
        return openvdb::GridBase::createGrid(type);
    }
    static std::string io_name(const openvdb::io::GridDescriptor& gd)
    {
        return openvdb::io::GridDescriptor::nameAsString(gd.uniqueName());
    }
};

/* 1 when a deferred grid's read stopped short */
bool deferred_short_read(const openvdb::GridPtrVec& grids)
{
    for (const openvdb::GridBase::Ptr& g : grids)
        if (auto* d = dynamic_cast<const Deferred*>(g.get()); d && d->short_read())
            return true;
    return false;
}

/* Peak memory (issue 13): OpenVDB's trees and the bricks made from them are not held whole
 * at once.  Each leaf is taken out of its tree (stealNode / stealNodes: a background tile
 * is left in its place) and deleted once its brick is filled, and the freed heap goes back
 * to the system every kTrimBytes (glibc keeps freed chunks inside the heap otherwise,
 * main.c's M_TOP_PAD more so), so the bricks reuse the pages the trees gave up. */
class LeafRelease {
public:
    template <class LeafT> void done(LeafT* leaf)
    {
        delete leaf;
        freed_ += sizeof(LeafT) + sizeof(typename LeafT::ValueType) * LeafT::SIZE;
        if (freed_ >= kTrimBytes)
            trim();
    }
    void trim()
    {
        vb__heap_give_back();
        freed_ = 0;
    }

private:
    static const size_t kTrimBytes = size_t(4) << 20;
    size_t freed_ = 0;
};

/* Reads (u, v) by value a brick at a time (SPEC §3.1: writers prune voxels equal to
 * the background, so presence never depends on uv's activity when a zone grid exists):
 * the uv leaf at the brick's origin if there is one (taken out of the tree and freed:
 * LeafRelease; each brick origin is visited once), else the one tile (or background)
 * value that covers the whole brick. */
class UvVec3 {
public:
    UvVec3(openvdb::Vec3SGrid& g, LeafRelease& release) : tree_(g.tree()), acc_(tree_), loader_(g), release_(release) {}
    void fill(vb_brick* b)
    {
        using LeafT = openvdb::Vec3STree::LeafNodeType;
        const Coord o(b->origin[0], b->origin[1], b->origin[2]);
        LeafT* leaf = tree_.root().template stealNode<LeafT>(o, tree_.background(), false);
        if (leaf) {       /* an empty texel keeps the brick's 0 */
            acc_.clear(); /* it may have cached the leaf */
            loader_.load(leaf);
            for_each_slot(leaf->buffer().data(), [b](int s, const openvdb::Vec3s& uv) {
                const bool present = b->zone[s] != 0;
                b->u[s] = present ? uv[0] : b->u[s];
                b->v[s] = present ? uv[1] : b->v[s];
            });
            release_.done(leaf);
            return;
        }
        const openvdb::Vec3s tile = acc_.getValue(o);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
            if (b->zone[s] == 0)
                continue;
            b->u[s] = tile[0];
            b->v[s] = tile[1];
        }
    }

private:
    openvdb::Vec3STree& tree_;
    openvdb::Vec3SGrid::ConstAccessor acc_;
    LeafLoader<openvdb::Vec3SGrid> loader_;
    LeafRelease& release_;
};

class UvPair {
public:
    UvPair(openvdb::FloatGrid& u, openvdb::FloatGrid& v, LeafRelease& release)
        : u_(u.tree()), v_(v.tree()), u_acc_(u_), v_acc_(v_), u_loader_(u), v_loader_(v), release_(release)
    {
    }
    void fill(vb_brick* b)
    {
        fill_one(b, u_, u_acc_, u_loader_, b->u);
        fill_one(b, v_, v_acc_, v_loader_, b->v);
    }

private:
    void fill_one(const vb_brick* b, openvdb::FloatTree& tree, openvdb::FloatGrid::ConstAccessor& acc,
                  LeafLoader<openvdb::FloatGrid>& loader, float* out)
    {
        using LeafT = openvdb::FloatTree::LeafNodeType;
        const Coord o(b->origin[0], b->origin[1], b->origin[2]);
        LeafT* leaf = tree.root().template stealNode<LeafT>(o, tree.background(), false);
        if (leaf) {
            acc.clear();
            loader.load(leaf);
            for_each_slot(leaf->buffer().data(), [b, out](int s, float f) { out[s] = b->zone[s] != 0 ? f : out[s]; });
            release_.done(leaf);
            return;
        }
        const float tile = acc.getValue(o);
        for (int s = 0; s < VB_BRICK_TEXELS; ++s)
            if (b->zone[s] != 0)
                out[s] = tile;
    }
    openvdb::FloatTree &u_, &v_;
    openvdb::FloatGrid::ConstAccessor u_acc_, v_acc_;
    LeafLoader<openvdb::FloatGrid> u_loader_, v_loader_;
    LeafRelease& release_;
};

struct ReadState {
    const char* name;
    vb_error* err;
    vb_volume* vol;
    uint64_t tiles_expanded;
    LeafRelease release;
};

/* Zone ids: Int32 as is; a float zone must hold an integral int32 (SPEC §3.1). */
inline bool zone_value(int32_t v, int32_t* out)
{
    *out = v;
    return true;
}
inline bool zone_value(float v, int32_t* out)
{
    if (!(std::isfinite(v) && std::floor(v) == v && v >= -2147483648.0f && v < 2147483648.0f))
        return false;
    *out = int32_t(v);
    return true;
}

/* A whole leaf of zone ids into slot order: 1 when every value is valid (zone_value), and
 * *any when one is not 0.  Branch-free per value (the float test: in int32 range, then
 * integral as float(int32(v)) == v, which is floor(v) == v there; NaN and Inf fail the
 * range), so the loops vectorize; a bad value is then found again in slot order. */
inline bool zone_leaf(const int32_t* values, int32_t* zones, bool* any)
{
    int32_t bits = 0;
    for_each_slot(values, [&](int s, int32_t v) {
        zones[s] = v;
        bits |= v;
    });
    *any = bits != 0;
    return true;
}
inline bool zone_leaf(const float* values, int32_t* zones, bool* any)
{
    int bad = 0;
    int32_t bits = 0;
    for_each_slot(values, [&](int s, float v) {
        const bool in_range = v >= -2147483648.0f && v < 2147483648.0f;
        const int32_t z = int32_t(in_range ? v : 0.0f);
        bad |= !(in_range && float(z) == v);
        zones[s] = z;
        bits |= z;
    });
    *any = bits != 0;
    return !bad;
}

vb_result bad_zone(ReadState& r, float v, const Coord& c, uint64_t tile_texels)
{
    if (tile_texels > 1)
        return vb_error_set(
            r.err, VB_E_INPUT,
            "%s: grid `zone`: zone value %.9g is not an integer at texel (%d,%d,%d) (a tile of %llu texels)", r.name,
            double(v), c.x(), c.y(), c.z(), (unsigned long long)tile_texels);
    return vb_error_set(r.err, VB_E_INPUT, "%s: grid `zone`: zone value %.9g is not an integer at texel (%d,%d,%d)",
                        r.name, double(v), c.x(), c.y(), c.z());
}

vb_brick* new_brick(ReadState& r, const Coord& origin)
{
    vb_brick* b = vb_volume_brick_at(r.vol, origin.x(), origin.y(), origin.z(), 1);
    if (!b)
        vb_error_set(r.err, VB_E_NOMEM, "%s: out of memory reading the grid", r.name);
    return b;
}

/* Expands a tile (aligned to 8 like every VDB tile) into bricks of one zone. */
template <class UvT> vb_result expand_tile(ReadState& r, const CoordBBox& box, int32_t zone, UvT& uv)
{
    for (int32_t z = box.min().z(); z <= box.max().z(); z += VB_BRICK_DIM)
        for (int32_t y = box.min().y(); y <= box.max().y(); y += VB_BRICK_DIM)
            for (int32_t x = box.min().x(); x <= box.max().x(); x += VB_BRICK_DIM) {
                vb_brick* b = new_brick(r, Coord(x, y, z));
                if (!b)
                    return VB_E_NOMEM;
                for (int s = 0; s < VB_BRICK_TEXELS; ++s)
                    b->zone[s] = zone;
                uv.fill(b);
                r.tiles_expanded += VB_BRICK_TEXELS;
            }
    return VB_OK;
}

vb_result tile_limit(ReadState& r, uint64_t texels)
{
    return vb_error_set(r.err, VB_E_LIMIT, "%s: tiles expand to %llu texels (limit 2^31)", r.name,
                        (unsigned long long)texels);
}

/* The bricks the grid will need (its leaves, and its tiles expanded at one brick per
 * 512 texels) against the memory budget, before any is allocated (SPEC §6 exit 5): a
 * small file can describe a huge tile. */
vb_result brick_budget(ReadState& r, uint64_t leaves, uint64_t tile_texels)
{
    uint64_t bricks = leaves + tile_texels / VB_BRICK_TEXELS;
    vb_result rc = vb_budget_check(bricks * uint64_t(sizeof(vb_brick)), r.name, "texel memory", r.err);
    /* one block for them all (fewer page faults, issue 13) */
    if (rc == VB_OK && !vb__volume_reserve(r.vol, size_t(bricks)))
        rc = vb_error_set(r.err, VB_E_NOMEM, "%s: out of memory reading the grid", r.name);
    return rc;
}

/* A value iterator that visits tiles (root and internal nodes) but no leaf voxels. */
template <class IterT, class TreeT> IterT tiles_only(IterT it, const TreeT& tree)
{
    it.setMaxDepth(tree.treeDepth() - 2);
    return it;
}

/* With a zone grid, presence is zone != 0 over every stored value: the voxels of
 * every leaf, active or not, and every tile (SPEC §3.1). */
template <class ZoneGridT, class UvT> vb_result read_with_zone(ReadState& r, ZoneGridT& zone, UvT& uv)
{
    using ValueT = typename ZoneGridT::ValueType;
    typename ZoneGridT::TreeType& tree = zone.tree();
    if (tree.background() != ValueT(0))
        return vb_error_set(r.err, VB_E_INPUT, "%s: grid `zone`: background %.9g is not 0 (zone 0 means empty)", r.name,
                            double(tree.background()));

    /* Tiles first, values only: validate and count before allocating anything. */
    uint64_t tile_texels = 0;
    for (auto it = tiles_only(tree.cbeginValueAll(), tree); it; ++it) {
        const CoordBBox box = it.getBoundingBox();
        int32_t z;
        if (!zone_value(*it, &z))
            return bad_zone(r, float(*it), box.min(), box.volume());
        if (z != 0)
            tile_texels += box.volume();
    }
    if (tile_texels > kMaxTileTexels)
        return tile_limit(r, tile_texels);
    if (vb_result rb = brick_budget(r, tree.leafCount(), tile_texels))
        return rb;

    /* the leaves out of the tree (background tiles in their place, which the tile pass
     * below skips), each freed once read (LeafRelease) */
    using LeafT = typename ZoneGridT::TreeType::LeafNodeType;
    LeafLoader<ZoneGridT> loader(zone);
    std::vector<LeafT*> leaves;
    leaves.reserve(tree.leafCount());
    tree.stealNodes(leaves);
    struct Owned { /* the leaves not yet freed, on every return */
        std::vector<LeafT*>& v;
        size_t next = 0;
        ~Owned()
        {
            for (size_t i = next; i < v.size(); ++i)
                delete v[i];
        }
    } owned{leaves};
    for (; owned.next < leaves.size(); ++owned.next) {
        const LeafT* leaf = leaves[owned.next];
        int32_t zones[VB_BRICK_TEXELS];
        bool any = false;
        loader.load(leaf);
        const ValueT* values = leaf->buffer().data();
        if (!values || !zone_leaf(values, zones, &any)) {
            for (int s = 0; s < VB_BRICK_TEXELS; ++s) { /* the first bad value, in slot order */
                const ValueT v = leaf->getValue(vdb_offset(s));
                if (!zone_value(v, &zones[s])) {
                    const Coord o = leaf->origin();
                    return bad_zone(r, float(v), o + Coord(s & 7, (s >> 3) & 7, s >> 6), 1);
                }
                any |= zones[s] != 0;
            }
        }
        if (any) { /* memory follows the texels present (SPEC §4) */
            vb_brick* b = new_brick(r, leaf->origin());
            if (!b)
                return VB_E_NOMEM;
            std::memcpy(b->zone, zones, sizeof(zones));
            uv.fill(b);
        }
        r.release.done(leaves[owned.next]);
        leaves[owned.next] = nullptr;
    }
    r.release.trim();

    for (auto it = tiles_only(tree.cbeginValueAll(), tree); it; ++it) {
        int32_t z = 0;
        if (!zone_value(*it, &z) || z == 0)
            continue;
        vb_result rc = expand_tile(r, it.getBoundingBox(), z, uv);
        if (rc != VB_OK)
            return rc;
    }
    return VB_OK;
}

/* Without a zone grid every active voxel or tile of uv is a texel of zone 1 (SPEC §3.1). */
template <class UvT> vb_result read_active(ReadState& r, const openvdb::MaskTree& mask, UvT& uv)
{
    uint64_t tile_texels = 0;
    for (auto it = tiles_only(mask.cbeginValueOn(), mask); it; ++it)
        tile_texels += it.getBoundingBox().volume();
    if (tile_texels > kMaxTileTexels)
        return tile_limit(r, tile_texels);
    if (vb_result rb = brick_budget(r, mask.leafCount(), tile_texels))
        return rb;

    for (auto leaf = mask.cbeginLeaf(); leaf; ++leaf) {
        if (leaf->isEmpty())
            continue;
        vb_brick* b = new_brick(r, leaf->origin());
        if (!b)
            return VB_E_NOMEM;
        const openvdb::util::NodeMask<3>& on = leaf->getValueMask();
        for (int z = 0; z < VB_BRICK_DIM; ++z)
            for (int y = 0; y < VB_BRICK_DIM; ++y)
                for (int x = 0; x < VB_BRICK_DIM; ++x)
                    b->zone[x + VB_BRICK_DIM * (y + VB_BRICK_DIM * z)] = on.isOn((x << 6) | (y << 3) | z) ? 1 : 0;
        uv.fill(b);
    }
    for (auto it = tiles_only(mask.cbeginValueOn(), mask); it; ++it) {
        vb_result rc = expand_tile(r, it.getBoundingBox(), 1, uv);
        if (rc != VB_OK)
            return rc;
    }
    return VB_OK;
}

/* The bricks from uv's values, with presence from the zone grid (either kind), or without
 * one from the uv grids' active topology (active_mask fills it). */
template <class UvT, class MaskFn>
vb_result read_present(ReadState& r, openvdb::Int32Grid* zone_i, openvdb::FloatGrid* zone_f, UvT& uv,
                       MaskFn active_mask)
{
    if (zone_i)
        return read_with_zone(r, *zone_i, uv);
    if (zone_f)
        return read_with_zone(r, *zone_f, uv);
    openvdb::MaskTree mask;
    active_mask(mask);
    return read_active(r, mask, uv);
}

/* "a (FloatGrid), b (Int32Grid)" for messages. */
std::string grid_list(const openvdb::GridPtrVec& grids)
{
    std::string s;
    for (const openvdb::GridBase::Ptr& g : grids) {
        if (!g)
            continue;
        if (!s.empty())
            s += ", ";
        s += g->getName().empty() ? std::string("(unnamed)") : g->getName();
        s += " (";
        s += type_label(*g);
        s += ")";
    }
    return s.empty() ? std::string("no grids") : s;
}

struct Found {
    openvdb::GridBase::Ptr grid;
    int count = 0;
};

vb_result read_grids(const openvdb::GridPtrVec& grids, const char* name, vb_volume** out, vb_vdb_info* info,
                     vb_error* err)
{
    Found uv, u, v, zone;
    for (const openvdb::GridBase::Ptr& g : grids) {
        if (!g)
            continue;
        const std::string& n = g->getName();
        Found* f = n == "uv" ? &uv : n == "u" ? &u : n == "v" ? &v : n == "zone" ? &zone : nullptr;
        if (f && f->count++ == 0)
            f->grid = g;
    }
    /* two grids of a name we use would make the choice arbitrary (u, v only count without uv) */
    const std::pair<const char*, const Found*> named[] = {{"uv", &uv}, {"zone", &zone}, {"u", &u}, {"v", &v}};
    for (size_t i = 0; i < (uv.grid ? 2u : 4u); ++i)
        if (named[i].second->count > 1)
            return vb_error_set(err, VB_E_INPUT, "%s: %d grids are named `%s`", name, named[i].second->count,
                                named[i].first);

    /* SPEC §3.1: uv is a Vec3SGrid `uv`, or FloatGrids `u` and `v`. */
    openvdb::Vec3SGrid::Ptr uv3;
    openvdb::FloatGrid::Ptr ug, vg;
    std::vector<std::pair<const char*, openvdb::GridBase::Ptr>> used;
    if (uv.grid) {
        uv3 = openvdb::gridPtrCast<openvdb::Vec3SGrid>(uv.grid);
        if (!uv3)
            return vb_error_set(err, VB_E_INPUT, "%s: grid `uv` is a %s, expected a Vec3SGrid", name,
                                type_label(*uv.grid));
        used.push_back({"uv", uv.grid});
    } else if (u.grid && v.grid) {
        ug = openvdb::gridPtrCast<openvdb::FloatGrid>(u.grid);
        vg = openvdb::gridPtrCast<openvdb::FloatGrid>(v.grid);
        if (!ug || !vg)
            return vb_error_set(err, VB_E_INPUT, "%s: grid `%s` is a %s, expected a FloatGrid", name, ug ? "v" : "u",
                                type_label(ug ? *v.grid : *u.grid));
        used.push_back({"u", u.grid});
        used.push_back({"v", v.grid});
    } else {
        return vb_error_set(err, VB_E_INPUT,
                            "%s: no uv grid (a Vec3SGrid `uv`, or FloatGrids `u` and `v`); the file has %s", name,
                            grid_list(grids).c_str());
    }
    openvdb::Int32Grid::Ptr zone_i;
    openvdb::FloatGrid::Ptr zone_f;
    if (zone.grid) {
        zone_i = openvdb::gridPtrCast<openvdb::Int32Grid>(zone.grid);
        zone_f = openvdb::gridPtrCast<openvdb::FloatGrid>(zone.grid);
        if (!zone_i && !zone_f)
            return vb_error_set(err, VB_E_INPUT, "%s: grid `zone` is a %s, expected an Int32Grid or a FloatGrid", name,
                                type_label(*zone.grid));
        used.push_back({"zone", zone.grid});
    }

    /* SPEC §3.1: one affine transform shared by every grid used. */
    vb_affine xform{};
    for (size_t i = 0; i < used.size(); ++i) {
        const openvdb::math::Transform& t = used[i].second->constTransform();
        if (!t.isLinear())
            return vb_error_set(err, VB_E_INPUT, "%s: grid `%s` has a non-affine transform (%s)", name, used[i].first,
                                t.mapType().c_str());
        const vb_affine a = affine_from_vdb(t.baseMap()->getAffineMap()->getMat4());
        if (i == 0)
            xform = a;
        else if (!affine_equal(xform, a))
            return vb_error_set(err, VB_E_INPUT, "%s: grids `%s` and `%s` have different transforms", name,
                                used[0].first, used[i].first);
    }
    vb_affine inv;
    if (!vb_affine_invert(&xform, &inv))
        return vb_error_set(err, VB_E_INPUT, "%s: grid `%s` has a singular or non-finite transform", name,
                            used[0].first);

    ReadState r{name, err, nullptr, 0, LeafRelease()};
    vb_result rc = vb_volume_create(&xform, &r.vol, err);
    if (rc != VB_OK)
        return rc;
    try { /* a deferred leaf's read may throw (DeferredValues; read_stream reports it) */
        if (uv3) {
            UvVec3 src(*uv3, r.release);
            rc = read_present(r, zone_i.get(), zone_f.get(), src,
                              [&](openvdb::MaskTree& mask) { mask.topologyUnion(uv3->tree()); });
        } else {
            UvPair src(*ug, *vg, r.release);
            rc = read_present(r, zone_i.get(), zone_f.get(), src, [&](openvdb::MaskTree& mask) {
                /* u and v are pruned independently: a texel is present if active in either */
                mask.topologyUnion(ug->tree());
                mask.topologyUnion(vg->tree());
            });
        }
    } catch (...) {
        vb_volume_free(r.vol);
        throw;
    }
    if (rc != VB_OK) {
        vb_volume_free(r.vol);
        return rc;
    }
    vb_volume_sort_bricks(r.vol); /* results must not depend on traversal order */
    if (info) {
        std::snprintf(info->uv_source, sizeof(info->uv_source), "%s", uv3 ? "uv" : "u+v");
        std::snprintf(info->zone_source, sizeof(info->zone_source), "%s",
                      zone_i   ? "Int32Grid"
                      : zone_f ? "FloatGrid"
                               : "none");
        info->tiles_expanded = r.tiles_expanded;
    }
    *out = r.vol;
    return VB_OK;
}

/* Walks the header, the file metadata and the grid table (not the trees) and checks
 * that every grid ends inside the file and has a tree of its own (no instance parent): a
 * truncated file is refused before OpenVDB parses it, which leaks the nodes it was reading
 * when a read throws.  Layout
 * (file format >= 222): magic (8), format, library major, minor (4 each), has-offsets
 * (1), UUID (36), metadata count + (name, type, sized value), grid count + per grid
 * (unique name, type, instance parent, grid/block/end offsets (8 each), then at the grid
 * offset its compression (4) and metadata, before the block offset). */
vb_result check_layout(std::istream& is, const char* name, vb_error* err)
{
    is.seekg(0, std::ios_base::end);
    const int64_t size = int64_t(is.tellg());
    is.seekg(0, std::ios_base::beg);
    int64_t pos = 0, limit = size; /* limit: where the part being walked must end */
    bool ok = true;
    auto take = [&](void* dst, int64_t n) {
        ok = ok && n >= 0 && n <= limit - pos;
        if (ok && dst)
            is.read(static_cast<char*>(dst), n);
        else if (ok)
            is.seekg(n, std::ios_base::cur);
        ok = ok && bool(is);
        pos += ok ? n : 0;
        return ok;
    };
    auto u32 = [&]() {
        uint32_t v = 0;
        take(&v, 4);
        return v;
    };
    auto skip_string = [&]() { return take(nullptr, int64_t(u32())); };

    char magic[8] = {0};
    const int64_t want = openvdb::OPENVDB_MAGIC; /* written as an int64 */
    if (!take(magic, 8) || std::memcmp(magic, &want, 8) != 0)
        return vb_error_set(err, VB_E_INPUT, "%s: not an OpenVDB file", name);
    const uint32_t format = u32();
    if (!ok || format < 222)
        return VB_OK; /* older layouts differ: leave them to OpenVDB */
    uint8_t has_offsets = 0;
    take(nullptr, 8);
    take(&has_offsets, 1);
    take(nullptr, 36);
    auto read_string = [&](std::string* out) {
        const int64_t n = int64_t(u32());
        if (!ok || n > limit - pos)
            return ok = false;
        out->resize(size_t(n));
        return take(n ? &(*out)[0] : nullptr, n);
    };
    /* OpenVDB reads a fixed-size metadata value as sizeof(T) whatever its stored byte count
     * says, and __delayedload by its own counts: a count that disagrees sends every read
     * after it astray (string lengths taken from the middle of a value) */
    static const std::pair<const char*, uint32_t> kFixedMeta[] = {
        {"bool", 1},   {"int32", 4},  {"int64", 8},  {"float", 4},  {"double", 8}, {"vec2i", 8},
        {"vec2s", 8},  {"vec2d", 16}, {"vec3i", 12}, {"vec3s", 12}, {"vec3d", 24}, {"vec4i", 16},
        {"vec4s", 16}, {"vec4d", 32}, {"mat4s", 64}, {"mat4d", 128}};
    auto skip_delayed_load =
        [&](uint32_t bytes) { /* leaf count, mask, compressed sizes */
                              const int64_t outer = limit, end = pos + bytes;
                              limit = end;
                              const uint32_t leaves = u32(), mask_bytes = u32();
                              /* one entry a leaf (OpenVDB resizes to it), and a leaf takes at least its 64-byte
         * value mask in the file */
                              ok = ok && int64_t(leaves) <= size / 64;
                              take(nullptr, mask_bytes ? int64_t(mask_bytes) : int64_t(leaves));
                              const uint32_t sizes_bytes = u32();
                              if (sizes_bytes != UINT32_MAX) /* UINT32_MAX: no compressed sizes */
                                  take(nullptr, sizes_bytes ? int64_t(sizes_bytes) : 8 * int64_t(leaves));
                              ok = ok && pos == end; /* as OpenVDB writes it (its readers differ on trailing bytes) */
                              limit = outer;
                              return ok;
        };
    auto skip_meta = [&]() { /* a MetaMap: count, then (name, type, byte count, value) entries */
                             const uint32_t count = u32();
                             std::string type;
                             for (uint32_t i = 0; ok && i < count; ++i) {
                                 if (!(skip_string() && read_string(&type)))
                                     break;
                                 const uint32_t bytes = u32();
                                 if (!ok || int64_t(bytes) > limit - pos)
                                     return ok = false;
                                 if (type == "__delayedload" && bytes) {
                                     skip_delayed_load(bytes);
                                     continue;
                                 }
                                 for (const auto& f : kFixedMeta)
                                     if (type == f.first && bytes != f.second)
                                         ok = false;
                                 take(nullptr, bytes);
                             }
                             return ok;
    };
    skip_meta();
    const uint32_t grid_count = u32();
    /* OpenVDB reserves grid_count descriptors before reading one; each takes bytes */
    if (ok && (grid_count > uint32_t(INT32_MAX) || int64_t(grid_count) > size - pos))
        ok = false;
    for (uint32_t i = 0; ok && i < grid_count; ++i) {
        const int64_t len = int64_t(u32());
        if (!ok || len > size - pos) {
            ok = false;
            break;
        }
        std::string grid(size_t(len), '\0'), parent;
        int64_t off[3] = {0, 0, 0};
        if (!(take(&grid[0], len) && skip_string() && read_string(&parent) && take(off, sizeof(off))))
            break;
        /* an instance (a grid sharing another's tree, io::File's default for shallow copies)
         * stores no tree of its own: its offsets would read as a truncated grid */
        if (!parent.empty())
            return vb_error_set(err, VB_E_INPUT,
                                "%s: grid `%s` is an instance of grid `%s` (the two share one tree), which volbake "
                                "does not read: write each grid with a tree of its own",
                                name, one_line(openvdb::io::GridDescriptor::nameAsString(grid).c_str()).c_str(),
                                one_line(openvdb::io::GridDescriptor::nameAsString(parent).c_str()).c_str());
        if (has_offsets && !(off[0] >= pos && off[1] >= off[0] && off[2] >= off[1] && off[2] <= size))
            return vb_error_set(err, VB_E_INPUT,
                                "%s: truncated or corrupt VDB file (grid `%s` ends at byte %lld of %lld)", name,
                                one_line(openvdb::io::GridDescriptor::nameAsString(grid).c_str()).c_str(),
                                (long long)off[2], (long long)size);
        /* right after its descriptor OpenVDB reads the grid's compression flags and metadata,
         * sizing each string by its stored length before reading it: they end before the
         * grid's block offset */
        limit = has_offsets ? off[1] : size;
        if (!(take(nullptr, 4) && skip_meta()))
            break;
        limit = size;
        if (!has_offsets)
            break; /* without offsets the next grid starts where this one's topology ends */
        is.seekg(off[2], std::ios_base::beg);
        pos = off[2];
    }
    if (!ok)
        return vb_error_set(err, VB_E_INPUT, "%s: truncated or corrupt VDB file (header, grid table or grid metadata)",
                            name);
    is.clear();
    is.seekg(0, std::ios_base::beg);
    return VB_OK;
}

/* reopen (may be empty): a new streambuf over the same bytes as is, so that the values of
 * the grids used are read a leaf at a time (DeferredArchive) */
vb_result read_stream(std::istream& is, const char* name, vb_volume** out, vb_vdb_info* info, vb_error* err,
                      const std::function<std::unique_ptr<std::streambuf>()>& reopen = nullptr)
{
    vb_result rc = check_layout(is, name, err);
    if (rc != VB_OK)
        return rc;
    is.clear();
    is.seekg(0, std::ios_base::beg);

    /* OpenVDB does not check its reads: past the end it would keep looping over garbage
     * counts (allocating a node per iteration).  A short read throws instead. */
    openvdb::GridPtrVec grids;
    try {
        is.exceptions(std::ios_base::failbit | std::ios_base::badbit | std::ios_base::eofbit);
        if (!reopen || !DeferredArchive().read(is, reopen, grids)) {
            grids.clear();
            is.clear();
            is.seekg(0, std::ios_base::beg);
            openvdb::io::Stream stream(is, /*delayLoad=*/false);
            if (openvdb::GridPtrVecPtr all = stream.getGrids())
                grids = *all;
            else
                return vb_error_set(err, VB_E_INPUT, "%s: corrupt VDB file (no grid table)", name);
        }
        return read_grids(grids, name, out, info, err);
    } catch (const std::exception&) {
        /* by the stream state, not the exception type: ios_base::failure has two ABIs */
        if (is.rdstate() != std::ios_base::goodbit || deferred_short_read(grids))
            return vb_error_set(err, VB_E_INPUT, "%s: truncated or corrupt VDB file (read past the end)", name);
        throw;
    }
}

/* A std::bad_alloc while reading a file of file_bytes (0: unknown).  OpenVDB sizes chunk
 * buffers by the lengths stored in the tree data (tests/fuzz/README.md, K2): a flipped bit
 * asks for terabytes.  No single allocation of a valid file's parse exceeds the file (a
 * compressed chunk) or a node's fixed tables (under 1 MB), so when max(4 x file, 64 MB)
 * can still be allocated, the one that failed asked for more than any valid file needs: a
 * corrupt size field, exit 3 (SPEC §6); otherwise memory is short, exit 5. */
vb_result read_bad_alloc(const char* name, uint64_t file_bytes, vb_error* err)
{
    static void* volatile probe; /* volatile: the compiler may not elide the allocation */
    const uint64_t want = std::max<uint64_t>(file_bytes > UINT64_MAX / 4 ? UINT64_MAX : 4 * file_bytes, 64u << 20);
    probe = want <= SIZE_MAX ? std::malloc(size_t(want)) : nullptr;
    const bool room = probe != nullptr;
    std::free(probe);
    probe = nullptr;
    if (room && file_bytes)
        return vb_error_set(err, VB_E_INPUT,
                            "%s: corrupt VDB file (a stored size asks for more memory than any valid file needs)",
                            name);
    return vb_error_set(err, VB_E_NOMEM, "%s: out of memory reading the grids", name);
}

/* vbvdb::guarded_read (io_vdb_common.h), with *out and *info cleared first */
template <class Fn>
vb_result guarded_read(const char* name, uint64_t file_bytes, vb_volume** out, vb_vdb_info* info, vb_error* err,
                       Fn&& fn)
{
    *out = nullptr;
    if (info)
        std::memset(info, 0, sizeof(*info));
    return vbvdb::guarded_read(name, file_bytes, err, fn);
}

/* ------------------------------------------------------------------ writing */

/* A block of leaf buffers' bytes (ParallelBuffersGrid), grown in place (vb_realloc: glibc
 * moves a large block with mremap, no copy), seekable. */
class GrowBuf : public std::streambuf {
public:
    GrowBuf() = default;
    GrowBuf(const GrowBuf&) = delete;
    GrowBuf& operator=(const GrowBuf&) = delete;
    ~GrowBuf() { vb_free(data_); }
    char* data() { return data_; }
    size_t size()
    {
        mark();
        return size_;
    }

protected:
    int_type overflow(int_type c) override
    {
        if (traits_type::eq_int_type(c, traits_type::eof()))
            return traits_type::not_eof(c);
        if (!grow(1))
            return traits_type::eof();
        *pptr() = traits_type::to_char_type(c);
        pbump(1);
        return c;
    }
    std::streamsize xsputn(const char* s, std::streamsize n) override
    {
        if (n <= 0)
            return 0;
        if (epptr() - pptr() < n && !grow(size_t(n)))
            return 0;
        std::memcpy(pptr(), s, size_t(n));
        advance(size_t(n));
        return n;
    }
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override
    {
        if (!(which & std::ios_base::out))
            return pos_type(off_type(-1));
        mark();
        const off_type base = dir == std::ios_base::beg   ? 0
                              : dir == std::ios_base::cur ? pptr() - pbase()
                                                          : off_type(size_);
        const off_type pos = base + off;
        if (pos < 0 || pos > off_type(size_))
            return pos_type(off_type(-1));
        setp(data_, data_ + cap_);
        advance(size_t(pos));
        return pos_type(pos);
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override
    {
        return seekoff(off_type(pos), std::ios_base::beg, which);
    }

private:
    void mark() { size_ = std::max(size_, size_t(pptr() - pbase())); } /* the bytes written so far */
    void advance(size_t n)
    {
        for (; n > size_t(INT_MAX); n -= size_t(INT_MAX)) /* pbump takes an int */
            pbump(INT_MAX);
        pbump(int(n));
    }
    bool grow(size_t more)
    {
        mark();
        const size_t pos = size_t(pptr() - pbase());
        size_t cap = cap_ ? cap_ : size_t(1) << 20;
        while (cap - pos < more)
            cap *= 2;
        char* p = static_cast<char*>(vb_realloc(data_, cap_, cap));
        if (!p)
            return false;
        data_ = p;
        cap_ = cap;
        setp(data_, data_ + cap_);
        advance(pos);
        return true;
    }
    char* data_ = nullptr;
    size_t cap_ = 0, size_ = 0;
};

/* The encoded file straight into the output's temporary (issue 13, peak memory: the whole
 * file was built in memory beside the trees it came from), through a buffer of kBytes, seekable
 * for the grid offsets Archive::write patches in.  The first failure is kept in err. */
class SinkBuf : public std::streambuf {
public:
    explicit SinkBuf(vb_file_sink* sink) : sink_(sink), buf_(kBytes) { setp(buf_.data(), buf_.data() + buf_.size()); }
    SinkBuf(const SinkBuf&) = delete;
    SinkBuf& operator=(const SinkBuf&) = delete;
    bool failed() const { return failed_; }
    const vb_error& error() const { return err_; }
    size_t size() const { return size_t(end_); } /* once flushed */

protected:
    int_type overflow(int_type c) override
    {
        if (!flush())
            return traits_type::eof();
        if (!traits_type::eq_int_type(c, traits_type::eof())) {
            *pptr() = traits_type::to_char_type(c);
            pbump(1);
        }
        return traits_type::not_eof(c);
    }
    int sync() override { return flush() ? 0 : -1; }
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override
    {
        if (!(which & std::ios_base::out) || !flush())
            return pos_type(off_type(-1));
        const off_type base = dir == std::ios_base::beg ? 0 : dir == std::ios_base::cur ? pos_ : end_;
        if (base + off < 0 || base + off > end_)
            return pos_type(off_type(-1));
        if (base + off != pos_ && std::fseek(sink_->f, long(base + off), SEEK_SET) != 0)
            return fail_errno();
        pos_ = base + off;
        return pos_type(pos_);
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override
    {
        return seekoff(off_type(pos), std::ios_base::beg, which);
    }

private:
    static const size_t kBytes = size_t(1) << 20;
    bool flush()
    {
        const size_t n = size_t(pptr() - pbase());
        if (failed_ || (n && !vb__file_sink_write(sink_, reinterpret_cast<const uint8_t*>(pbase()), n, &err_))) {
            failed_ = true;
            return false;
        }
        pos_ += off_type(n);
        end_ = std::max(end_, pos_);
        setp(buf_.data(), buf_.data() + buf_.size());
        return true;
    }
    pos_type fail_errno()
    {
        vb_error_set(&err_, VB_E_IO, "%s: cannot write: %s", sink_->path, std::strerror(errno));
        failed_ = true;
        return pos_type(off_type(-1));
    }
    vb_file_sink* sink_;
    std::vector<char> buf_;
    off_type pos_ = 0, end_ = 0; /* the file position of pbase(), and the file's size */
    bool failed_ = false;
    vb_error err_ = {VB_OK, {0}};
};

/* io::Archive::write with seekable = true: the file keeps its grid offsets (io::Stream
 * would write none).  false when the stream failed: the sink's error (SinkBuf) or, from a
 * GrowBuf, memory. */
class MemoryArchive : public openvdb::io::Archive {
public:
    MemoryArchive()
    {
        setCompression(openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK);
        setGridStatsMetadataEnabled(false); /* file_mem_bytes is an in-memory size */
        setInstancingEnabled(false);
    }
    bool encode(const openvdb::GridCPtrVec& grids, const openvdb::MetaMap& meta, std::streambuf& buf) const
    {
        std::ostream os(&buf);
        openvdb::io::Archive::write(os, grids, /*seekable=*/true, meta);
        return bool(os.flush());
    }
};

/* Header: magic (8), file version (4), library major/minor (4+4), has-offsets (1), then
 * the UUID as 36 characters. */
const size_t kUuidOffset = 21;
const size_t kUuidSize = 36;

/* SPEC §4: the random UUID becomes one derived from the other bytes, formatted
 * 8-4-4-4-12 lowercase hex with the RFC 9562 version 8 (custom) and variant bits.
 * uuid_clear sets the field to '0' (the bytes the hash reads), false when the header is
 * not the layout we know (refuse rather than corrupt); uuid_format formats the hash. */
bool uuid_clear(char* bytes, size_t size)
{
    if (size < kUuidOffset + kUuidSize)
        return false;
    char* u = bytes + kUuidOffset;
    for (size_t i = 0; i < kUuidSize; ++i) {
        const bool dash = i == 8 || i == 13 || i == 18 || i == 23;
        if (dash ? u[i] != '-' : !std::isxdigit((unsigned char)u[i]))
            return false;
    }
    std::memset(u, '0', kUuidSize);
    return true;
}

void uuid_format(const uint64_t h[2], char uuid[kUuidSize])
{
    char hex[33], text[kUuidSize + 1];
    std::snprintf(hex, sizeof(hex), "%016llx%016llx", (unsigned long long)h[0], (unsigned long long)h[1]);
    hex[12] = '8';
    hex[16] = "89ab"[(hex[16] >= 'a' ? hex[16] - 'a' + 10 : hex[16] - '0') & 3];
    std::snprintf(text, sizeof(text), "%.8s-%.4s-%.4s-%.4s-%.12s", hex, hex + 8, hex + 12, hex + 16, hex + 20);
    std::memcpy(uuid, text, kUuidSize);
}

/* Transform's constructor "simplifies" linear maps: a diagonal one's scale is recomputed
 * as applyMap(1,1,1) - translation (inexact with a large translation) and scales within
 * 1e-8 of each other are merged into a uniform one.  A map read from a stream is kept
 * as stored, so the AffineMap goes in that way and the file holds the exact matrix.
 * (Transform::copy() simplifies too: each grid gets its own transform from here.) */
openvdb::math::Transform::Ptr make_transform(const vb_affine& a)
{
    std::stringstream ss(std::ios_base::in | std::ios_base::out | std::ios_base::binary);
    openvdb::io::setCurrentVersion(ss);
    openvdb::writeString(ss, openvdb::math::AffineMap::mapType());
    affine_to_vdb(a).write(ss);
    openvdb::math::Transform::Ptr t = std::make_shared<openvdb::math::Transform>();
    t->read(ss);
    if (!ss)
        throw std::runtime_error("building the transform failed");
    return t;
}

void add_meta(openvdb::MetaMap& m, const vb_kv* kv, size_t count)
{
    for (size_t i = 0; i < count; ++i)
        if (kv[i].key && kv[i].key[0])
            m.insertMeta(kv[i].key, openvdb::StringMetadata(kv[i].value ? kv[i].value : ""));
}

/* The hash of the size bytes f holds (SPEC §4: its UUID field read as '0'), read back a piece
 * at a time: VB_E_IO on a read error, VB_E_INTERNAL when the header is not the layout we know. */
vb_result hash_written(const char* path, FILE* f, size_t size, uint64_t h[2], vb_error* err)
{
    std::vector<char> piece(size_t(1) << 20);
    vb__hash64_pair_start(0x76647575696431ull, 0x76647575696432ull, h);
    for (size_t at = 0; at < size;) {
        const ssize_t got = pread(fileno(f), piece.data(), std::min(piece.size(), size - at), off_t(at));
        if (got <= 0)
            return vb_error_set(err, VB_E_IO, "%s: cannot read back: %s", path,
                                got < 0 ? std::strerror(errno) : "the file is shorter than written");
        if (at == 0 && !uuid_clear(piece.data(), size_t(got)))
            return vb_error_set(err, VB_E_INTERNAL, "%s: unexpected OpenVDB header layout (no UUID at byte %zu)", path,
                                kUuidOffset);
        vb__hash64_pair_update(h, piece.data(), size_t(got));
        at += size_t(got);
    }
    vb__hash64_pair_finish(h);
    return VB_OK;
}

/* grids: given up once encoded (their trees freed before the file is read back) */
vb_result finish_write(const char* path, openvdb::GridCPtrVec&& grids, const vb_kv* meta, size_t meta_count,
                       vb_error* err)
{
    openvdb::MetaMap file_meta;
    add_meta(file_meta, meta, meta_count);
    vb_output* o;
    vb_result r = vb_output_open(path, &o, err);
    if (r != VB_OK)
        return r;
    FILE* f = vb_output_file(o);
    vb_file_sink sink = {f, path, 0};
    size_t size = 0;
    {
        SinkBuf buf(&sink);
        bool encoded;
        try {
            encoded = MemoryArchive().encode(grids, file_meta, buf);
        } catch (...) {
            vb_output_abort(o);
            throw;
        }
        if (!encoded) {
            vb_output_abort(o);
            if (!buf.failed())
                return vb_error_set(err, VB_E_NOMEM, "%s: out of memory building the grids", path);
            *err = buf.error();
            return err->code;
        }
        size = buf.size();
    }
    grids.clear();
    vb__heap_give_back(); /* the trees' pages, before the file is read back */
    /* SPEC §4: OpenVDB's random UUID becomes the hash of the other bytes; the UUID's 36 bytes
     * go in last, before the commit's fsync and rename */
    uint64_t h[2];
    if (std::fflush(f) != 0)
        r = vb_error_set(err, VB_E_IO, "%s: cannot write: %s", path, std::strerror(errno));
    else
        r = hash_written(path, f, size, h, err);
    if (r != VB_OK) {
        vb_output_abort(o);
        return r;
    }
    char uuid[kUuidSize];
    uuid_format(h, uuid);
    if (std::fseek(f, long(kUuidOffset), SEEK_SET) != 0 || std::fwrite(uuid, 1, kUuidSize, f) != kUuidSize) {
        vb_error_set(err, VB_E_IO, "%s: cannot write: %s", path, std::strerror(errno));
        vb_output_abort(o);
        return err->code;
    }
    return vb_output_commit(o, err);
}

template <class Fn> vb_result guarded_write(const char* path, vb_error* err, Fn&& fn)
{
    try {
        vdb_init();
        return fn();
    } catch (const std::bad_alloc&) {
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory building the grids", path);
    } catch (const std::exception& e) {
        return vb_error_set(err, VB_E_INTERNAL, "%s: OpenVDB: %s", path, one_line(e.what()).c_str());
    } catch (...) {
        return vb_error_set(err, VB_E_INTERNAL, "%s: unexpected exception writing the grids", path);
    }
}

/* Writers build each leaf whole (issue 13: no per-voxel setValueOn through the tree): a
 * leaf of the background value, all inactive, as touchLeaf makes it; its buffer and value
 * mask are filled, then add() puts it into the tree (tree null: no leaf). */
template <class TreeT> class Leaves {
public:
    using LeafT = typename TreeT::LeafNodeType;
    Leaves(TreeT* tree, const Coord& origin)
        : tree_(tree), leaf_(tree ? new LeafT(origin, tree->background(), false) : nullptr)
    {
    }
    Leaves(TreeT& tree, const Coord& origin) : Leaves(&tree, origin) {}
    void add()
    {
        if (leaf_) {
            tree_->addLeaf(leaf_.get()); /* the tree owns it from here */
            leaf_.release();
        }
    }
    Leaves(const Leaves&) = delete;
    Leaves& operator=(const Leaves&) = delete;
    typename TreeT::ValueType* values() { return leaf_ ? leaf_->buffer().data() : nullptr; }
    void on(openvdb::Index off) { leaf_->setActiveState(off, true); }

private:
    TreeT* tree_;
    std::unique_ptr<LeafT> leaf_;
};

/* fn(slot, VDB offset) over a brick, VDB order outermost (the leaf buffer is written in order) */
template <class Fn> inline void for_each_offset(Fn&& fn)
{
    for (int x = 0; x < VB_BRICK_DIM; ++x)
        for (int y = 0; y < VB_BRICK_DIM; ++y)
            for (int z = 0; z < VB_BRICK_DIM; ++z)
                fn(x + VB_BRICK_DIM * (y + VB_BRICK_DIM * z), openvdb::Index((x << 6) | (y << 3) | z));
}

/* The tangent writer's leaves, built a block of bricks at a time on the -j threads
 * (vb_vdb_tangent_options.threads; issue 13: the leaves were built on one thread while the
 * other waited).  Each brick's leaves depend on that brick only, and they go into the trees
 * in brick order after, so the file is the same for any thread count. */
struct BrickLeaves {
    std::unique_ptr<openvdb::Vec3STree::LeafNodeType> tangent, bitangent;
    std::unique_ptr<openvdb::FloatTree::LeafNodeType> handed;
    bool bad = false; /* a non-finite texel, the first in slot order at `at` */
    Coord at;
};

struct LeafBuild {
    const vb_volume* vol;
    const float* tangents;
    bool with_bitangent, consume;
    std::vector<BrickLeaves>* out;
    std::atomic<bool> no_memory{false};
};

/* Bricks a task: 64 (512 KB of tangents) keeps every -j thread busy to the end */
const size_t kLeafBlock = 64;

/* A brick's three leaves (none where it has no baked texel) */
void build_brick(const vb_brick* b, const float* tangents, bool with_bitangent, BrickLeaves& out)
{
    /* one pass checks (the first non-finite texel in slot order) and finds which leaves the
     * brick gets; the second fills them */
    bool any = false, any_bitangent = false;
    for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
        const float* t = vb_brick_tangent(tangents, b, s);
        if (!t || t[3] == 0.0f)
            continue; /* only baked texels are active (SPEC §5) */
        if (!(std::isfinite(t[0]) && std::isfinite(t[1]) && std::isfinite(t[2]) && std::isfinite(t[3]))) {
            out.bad = true;
            out.at = slot_coord(b, s);
            return;
        }
        any = true;
        const float* nrm = with_bitangent ? vb_brick_normal(b, s) : nullptr;
        any_bitangent |= nrm && !(nrm[0] == 0.0f && nrm[1] == 0.0f && nrm[2] == 0.0f);
    }
    if (!any)
        return;
    /* a leaf of the background value, all inactive, as touchLeaf makes it; its buffer and
     * value mask are filled here (issue 13: no per-voxel setValueOn through the tree) */
    const Coord o(b->origin[0], b->origin[1], b->origin[2]);
    out.tangent.reset(new openvdb::Vec3STree::LeafNodeType(o, openvdb::Vec3s(0.0f), false));
    out.handed.reset(new openvdb::FloatTree::LeafNodeType(o, 0.0f, false));
    if (any_bitangent)
        out.bitangent.reset(new openvdb::Vec3STree::LeafNodeType(o, openvdb::Vec3s(0.0f), false));
    openvdb::Vec3s* t_values = out.tangent->buffer().data();
    float* w_values = out.handed->buffer().data();
    openvdb::Vec3s* b_values = any_bitangent ? out.bitangent->buffer().data() : nullptr;
    for_each_offset([&](int s, openvdb::Index off) {
        const float* t = vb_brick_tangent(tangents, b, s);
        if (!t || t[3] == 0.0f)
            return;
        t_values[off] = openvdb::Vec3s(t[0], t[1], t[2]);
        w_values[off] = t[3];
        out.tangent->setActiveState(off, true);
        out.handed->setActiveState(off, true);
        if (!b_values)
            return;
        const float* nrm = vb_brick_normal(b, s);
        if (!nrm || (nrm[0] == 0.0f && nrm[1] == 0.0f && nrm[2] == 0.0f))
            return; /* no shading normal: no bitangent */
        /* the shader's b' = cross(n, t) * w (SPEC §1) */
        b_values[off] = openvdb::Vec3s(nrm[0], nrm[1], nrm[2]).cross(openvdb::Vec3s(t[0], t[1], t[2])) * t[3];
        out.bitangent->setActiveState(off, true);
    });
}

/* vb_vdb_tangent_options.consume: once a block's leaves are built, the whole pages of its
 * tangents and of its bricks go back to the system, so the trees take their room (issue 13:
 * the tangents, the bricks and the trees built from them were all held whole at the write).
 * Only pages wholly inside the block's own bytes: no other thread reads them.  A brick is
 * released only while no brick holds normals (bitangents read them): a `normal` pointer
 * lives in its brick, and a released brick would lose it. */
void release_block(const LeafBuild& lb, size_t lo, size_t hi)
{
    /* the block's tangents: from its first brick's to past its last's (vb_brick_tangent), read
     * from its own bricks (another block's may be released already) */
    const vb_brick* last = vb_volume_brick_const(lb.vol, hi - 1);
    const size_t from = vb_volume_brick_const(lb.vol, lo)->tangent_base;
    const size_t to = last->tangent_base + last->word_rank[7] + size_t(__builtin_popcountll(last->active[7]));
    vb__release_pages(const_cast<float*>(lb.tangents + 4 * from), 0, (to - from) * 4 * sizeof(float), 0);
    if (lb.with_bitangent || vb__volume_has_normals(lb.vol))
        return;
    for (size_t i = lo; i < hi;) { /* runs of bricks that lie one after the other in memory */
        const vb_brick* first = vb_volume_brick_const(lb.vol, i);
        size_t n = 1;
        while (i + n < hi && vb_volume_brick_const(lb.vol, i + n) == first + n)
            ++n;
        vb__release_pages(const_cast<vb_brick*>(first), 0, n * sizeof(vb_brick), 0);
        i += n;
    }
}

void build_block(void* ctx, size_t block, int /*thread*/)
{
    LeafBuild& lb = *static_cast<LeafBuild*>(ctx);
    const size_t n = vb_volume_brick_count(lb.vol);
    const size_t lo = block * kLeafBlock, hi = std::min(n, lo + kLeafBlock);
    try {
        for (size_t i = lo; i < hi; ++i)
            build_brick(vb_volume_brick_const(lb.vol, i), lb.tangents, lb.with_bitangent, (*lb.out)[i]);
    } catch (const std::bad_alloc&) { /* no exception crosses vb_parallel_for */
        lb.no_memory = true;
        return;
    }
    if (lb.consume)
        release_block(lb, lo, hi);
}

/* Issue 13: io::Archive writes a grid's leaf buffers one leaf after the other on one
 * thread, a zlib stream each: half the encode (the delayed-load sizes it computes before,
 * the other half, already run on TBB's threads).  This grid writes the same bytes on the
 * -j threads: each block of leaves into a buffer of its own through the leaf's own
 * LeafNode::writeBuffers (zlib: a pure function of the leaf), with the stream state that
 * reads (compression, background), then the blocks in Tree::writeBuffers's order (the
 * root table, each internal node's children in index order: the leaf iterator's order).
 * The first half cannot be fed from these buffers or skipped with the same bytes: OpenVDB
 * 10's Archive::writeGrid puts a fresh DelayedLoadMetadata on its own copy of the grid's
 * metadata and fills it (populateDelayedLoadMetadata: each leaf's mask code and
 * zipToStreamSize, read through the tree, not through the grid) before it writes that
 * metadata; the grid's only virtual call between is type(), which picks the grid type,
 * and a tree whose leafCount() said 0 would leave it empty (other bytes).  io::File's
 * write, the bench's floor, pays the same pass. */
template <class GridT> class ParallelBuffersGrid : public GridT {
public:
    using LeafT = typename GridT::TreeType::LeafNodeType;
    ParallelBuffersGrid(const typename GridT::ValueType& background, int threads) : GridT(background), threads_(threads)
    {
    }
    void writeBuffers(std::ostream& os) const override
    {
        if (this->hasMultiPassIO()) { /* not the trees volbake writes: as OpenVDB does */
            GridT::writeBuffers(os);
            return;
        }
        Blocks b;
        b.compression = openvdb::io::getDataCompression(os);
        b.background = openvdb::io::getGridBackgroundValuePtr(os);
        b.half = this->saveFloatAsHalf();
        for (auto it = this->tree().cbeginLeaf(); it; ++it)
            b.leaves.push_back(&*it);
        b.bufs.resize((b.leaves.size() + kLeavesABlock - 1) / kLeavesABlock);
        /* a wave of blocks at a time, each written in block order and given back once copied
         * (issue 13: the whole grid's compressed bytes were held at once beside the file) */
        const size_t wave = kBlocksAWave * size_t(threads_ > 1 ? threads_ : 1);
        for (b.first = 0; b.first < b.bufs.size(); b.first += wave) {
            const size_t n = std::min(wave, b.bufs.size() - b.first);
            for (size_t i = 0; i < n; ++i)
                b.bufs[b.first + i].reset(new GrowBuf());
            vb_parallel_for(n, threads_, write_block, &b);
            if (b.no_memory)
                throw std::bad_alloc();
            if (b.failed)
                throw std::runtime_error("writing the leaf buffers failed");
            for (size_t i = 0; i < n; ++i) {
                std::unique_ptr<GrowBuf>& buf = b.bufs[b.first + i];
                os.write(buf->data(), std::streamsize(buf->size()));
                buf.reset();
            }
            vb__heap_give_back();
        }
    }

private:
    /* leaves a task: 64 Vec3 leaves are ~400 KB of values, a few ms of zlib */
    static const size_t kLeavesABlock = 64;
    /* blocks a wave, a thread: 16 (~1.3 MB of compressed Vec3 leaves) keep the threads busy */
    static const size_t kBlocksAWave = 16;
    struct Blocks {
        uint32_t compression = 0;
        const void* background = nullptr;
        bool half = false;
        std::vector<const LeafT*> leaves;
        std::vector<std::unique_ptr<GrowBuf>> bufs;
        size_t first = 0; /* the wave's first block */
        std::atomic<bool> no_memory{false}, failed{false};
    };
    static void write_block(void* ctx, size_t block, int /*thread*/)
    {
        Blocks& b = *static_cast<Blocks*>(ctx);
        block += b.first;
        try { /* no exception crosses vb_parallel_for */
            std::ostream os(b.bufs[block].get());
            openvdb::io::setDataCompression(os, b.compression);
            openvdb::io::setGridBackgroundValuePtr(os, b.background);
            const size_t lo = block * kLeavesABlock, hi = std::min(b.leaves.size(), lo + kLeavesABlock);
            for (size_t i = lo; i < hi; ++i)
                b.leaves[i]->writeBuffers(os, b.half);
            if (!os)
                b.no_memory = true; /* GrowBuf fails only to grow */
        } catch (const std::bad_alloc&) {
            b.no_memory = true;
        } catch (...) {
            b.failed = true;
        }
    }
    int threads_;
};

vb_result check_transform(const char* path, const vb_volume* vol, vb_error* err)
{
    vb_affine inv;
    if (!vb_affine_invert(vb_volume_transform(vol), &inv))
        return vb_error_set(err, VB_E_USAGE, "%s: the volume's transform is singular or not finite", path);
    return VB_OK;
}

} // namespace

extern "C" {

vb_result vbm_vdb_read_veuv(const char* path, vb_volume** out, vb_vdb_info* info, vb_error* err)
{
    struct stat file_st;
    const uint64_t file_bytes = stat(path, &file_st) == 0 ? uint64_t(file_st.st_size) : 0;
    return guarded_read(path, file_bytes, out, info, err, [&]() -> vb_result {
        std::ifstream f;
        vb_result rc = vbvdb::open_regular(path, f, err);
        return rc == VB_OK ? read_stream(f, path, out, info, err) : rc;
    });
}

vb_result vbm_vdb_read_veuv_memory(const void* data, size_t size, const char* name, vb_volume** out, vb_vdb_info* info,
                                   vb_error* err)
{
    if (!name)
        name = "(memory)";
    return guarded_read(name, data ? size : 0, out, info, err, [&]() -> vb_result {
        MemoryBuf buf(data, data ? size : 0);
        std::istream is(&buf);
        return read_stream(is, name, out, info, err,
                           [data, size] { return std::make_unique<MemoryBuf>(data, data ? size : 0); });
    });
}

vb_result vbm_vdb_read_veuv_fd(int fd, size_t size, const char* name, vb_volume** out, vb_vdb_info* info, vb_error* err)
{
    return guarded_read(name, size, out, info, err, [&]() -> vb_result {
        FdBuf buf(fd, size);
        std::istream is(&buf);
        return read_stream(is, name, out, info, err, [fd, size] { return std::make_unique<FdBuf>(fd, size); });
    });
}

vb_result vbm_vdb_write_veuv(const char* path, const vb_volume* vol, const vb_kv* meta, size_t meta_count,
                             vb_error* err)
{
    return guarded_write(path, err, [&]() -> vb_result {
        vb_result rc = check_transform(path, vol, err);
        if (rc != VB_OK)
            return rc;
        openvdb::Vec3SGrid::Ptr uv = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
        openvdb::Int32Grid::Ptr zone = openvdb::Int32Grid::create(0);
        uv->setName("uv");
        zone->setName("zone");
        uv->setTransform(make_transform(*vb_volume_transform(vol)));
        zone->setTransform(make_transform(*vb_volume_transform(vol)));
        for (size_t i = 0, n = vb_volume_brick_count(vol); i < n; ++i) {
            const vb_brick* b = vb_volume_brick_const(vol, i);
            const Coord o(b->origin[0], b->origin[1], b->origin[2]);
            int32_t any = 0;
            for (int s = 0; s < VB_BRICK_TEXELS; ++s)
                any |= b->zone[s];
            if (!any)
                continue; /* only bricks with present texels get leaves */
            Leaves<openvdb::Vec3STree> uv_leaf(uv->tree(), o);
            Leaves<openvdb::Int32Tree> zone_leaf(zone->tree(), o);
            openvdb::Vec3s* uv_values = uv_leaf.values();
            int32_t* zone_values = zone_leaf.values();
            for_each_offset([&](int s, openvdb::Index off) {
                if (b->zone[s] == 0)
                    return;
                uv_values[off] = openvdb::Vec3s(b->u[s], b->v[s], 0.0f);
                zone_values[off] = b->zone[s];
                uv_leaf.on(off);
                zone_leaf.on(off);
            });
            uv_leaf.add();
            zone_leaf.add();
        }
        return finish_write(path, openvdb::GridCPtrVec{std::move(uv), std::move(zone)}, meta, meta_count, err);
    });
}

vb_result vbm_vdb_write_tangents(const char* path, const vb_volume* vol, const float* tangents,
                                 const vb_vdb_tangent_options* opt, const vb_kv* meta, size_t meta_count, vb_error* err)
{
    if (!tangents)
        return vb_error_set(err, VB_E_USAGE, "%s: no tangents to write", path);
    const bool with_bitangent = opt && opt->bitangent;
    return guarded_write(path, err, [&]() -> vb_result {
        vb_result rc = check_transform(path, vol, err);
        if (rc != VB_OK)
            return rc;
        const vb_affine& xform = *vb_volume_transform(vol);
        const int threads = opt ? opt->threads : 0;
        openvdb::Vec3SGrid::Ptr tangent =
            std::make_shared<ParallelBuffersGrid<openvdb::Vec3SGrid>>(openvdb::Vec3s(0.0f), threads);
        openvdb::FloatGrid::Ptr handed = std::make_shared<ParallelBuffersGrid<openvdb::FloatGrid>>(0.0f, threads);
        openvdb::Vec3SGrid::Ptr bitangent;
        tangent->setName("tangent");
        handed->setName("handedness");
        tangent->setVectorType(openvdb::VEC_COVARIANT_NORMALIZE); /* SPEC §5 */
        tangent->setTransform(make_transform(xform));
        handed->setTransform(make_transform(xform));
        if (with_bitangent) {
            bitangent = std::make_shared<ParallelBuffersGrid<openvdb::Vec3SGrid>>(openvdb::Vec3s(0.0f), threads);
            bitangent->setName("bitangent");
            bitangent->setVectorType(openvdb::VEC_COVARIANT_NORMALIZE); /* a direction, like tangent */
            bitangent->setTransform(make_transform(xform));
        }
        std::vector<BrickLeaves> leaves(vb_volume_brick_count(vol));
        LeafBuild lb;
        lb.vol = vol;
        lb.tangents = tangents;
        lb.with_bitangent = with_bitangent;
        lb.consume = opt && opt->consume;
        lb.out = &leaves;
        vb_parallel_for((leaves.size() + kLeafBlock - 1) / kLeafBlock, threads, build_block, &lb);
        if (lb.no_memory)
            throw std::bad_alloc();
        for (BrickLeaves& l : leaves) { /* brick order: the first bad texel is the one reported */
            if (l.bad)
                return vb_error_set(err, VB_E_INTERNAL, "%s: non-finite tangent at texel (%d,%d,%d)", path, l.at.x(),
                                    l.at.y(), l.at.z());
            if (!l.tangent)
                continue;
            tangent->tree().addLeaf(l.tangent.release()); /* the trees own them from here */
            handed->tree().addLeaf(l.handed.release());
            if (l.bitangent)
                bitangent->tree().addLeaf(l.bitangent.release());
        }
        leaves = std::vector<BrickLeaves>();
        openvdb::GridCPtrVec grids{std::move(tangent), std::move(handed)};
        if (bitangent)
            grids.push_back(std::move(bitangent));
        return finish_write(path, std::move(grids), meta, meta_count, err);
    });
}

/* openvdb::initialize ahead of a read (io_vdb_isolate.c: the prestarted helper); a failure
 * is met again, and reported, by the read */
void vbm_vdb_preload(void)
{
    try {
        vdb_init();
    } catch (...) {
    }
}

/* The module's one exported symbol (io_module.h). */
const vb_vdb_module* vb_vdb_module_table(void)
{
    static const vb_vdb_module table = {
        {VB_MODULE_ABI, VB_MODULE_LAYOUT, VB_VERSION_STRING, vbm_guard_uncaught},
        vbm_vdb_read_veuv,
        vbm_vdb_read_veuv_memory,
        vbm_vdb_write_veuv,
        vbm_vdb_write_tangents,
        vbm_vdb_read_tangents,
        vbm_vdb_describe,
        vbm_vdb_mesh_band,
        vbm_vdb_bench_gradient,
        vbm_vdb_bench_read_write,
        vbm_vdb_preload,
        vbm_vdb_read_whole,
        vbm_vdb_read_veuv_fd,
    };
    return &table;
}

} /* extern "C" */

/* The pieces io_vdb_tangents.cpp shares (io_vdb_common.h). */
namespace vbvdb {
void init() { vdb_init(); }
std::string one_line(const char* s) { return ::one_line(s); }
vb_affine affine_from_vdb(const openvdb::math::Mat4d& m) { return ::affine_from_vdb(m); }
bool affine_equal(const vb_affine& x, const vb_affine& y) { return ::affine_equal(x, y); }
const char* type_label(const openvdb::GridBase& g) { return ::type_label(g); }
std::string grid_list(const openvdb::GridPtrVec& grids) { return ::grid_list(grids); }
vb_result check_layout(std::istream& is, const char* name, vb_error* err) { return ::check_layout(is, name, err); }
vb_result read_grids(const openvdb::GridPtrVec& grids, const char* name, vb_volume** out, vb_vdb_info* info,
                     vb_error* err)
{
    return ::read_grids(grids, name, out, info, err);
}
vb_result read_bad_alloc(const char* name, uint64_t file_bytes, vb_error* err)
{
    return ::read_bad_alloc(name, file_bytes, err);
}

vb_result open_regular(const char* path, std::ifstream& is, vb_error* err)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return vb_error_set(err, VB_E_IO, "%s: cannot open: %s", path, std::strerror(errno));
    if (S_ISDIR(st.st_mode))
        return vb_error_set(err, VB_E_IO, "%s: cannot open: is a directory", path);
    if (!S_ISREG(st.st_mode)) /* a FIFO would block the ifstream forever (issue 10) */
        return vb_error_set(err, VB_E_IO, "%s: not a regular file", path);
    is.open(path, std::ios_base::in | std::ios_base::binary);
    if (!is)
        return vb_error_set(err, VB_E_IO, "%s: cannot open: %s", path, std::strerror(errno));
    return VB_OK;
}
} // namespace vbvdb
