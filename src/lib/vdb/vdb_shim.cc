// vdb_shim.cc -- the only C++ in caustab: a FloatGrid filled slice by slice
// (tools::copyFromDense of a leaf's depth of planes at a time, so the dense
// table is never held) and written in OpenVDB's format with Blosc, its
// leaves compressed once each and in parallel (Writer, below). Exceptions
// stop at this boundary.
// Built as its own shared module (libcaustab-vdb.so) that exports one
// symbol, the function table ct_vdb_module_v1; vdb_module.c loads it the
// first time a .vdb is read or written, so nothing of OpenVDB, TBB or the
// C++ runtime is loaded by a run that does not touch a .vdb.
#include "vdb_shim.h"

#include <openvdb/openvdb.h>
#include <openvdb/io/Archive.h>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/tools/Dense.h>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <memory>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <exception>
#include <mutex>
#include <sstream>
#include <vector>

// Slices are gathered a leaf deep (8 planes) before they go into the tree:
// copyFromDense of one plane at a time rewrote every 8^3 leaf 8 times
// (measured: 60% of a 512^2 x 64 .vdb build was in that copy).
constexpr size_t kLeafDepth = 8;

// A float grid and its planes [z][y][x] not yet in the tree.
struct Layer {
    openvdb::FloatGrid::Ptr grid;
    std::vector<float> pending;
};

struct ct_vdb {
    openvdb::FloatGrid::Ptr grid;   // the density: layers[0].grid
    openvdb::Vec3SGrid::Ptr color;  // or null
    std::vector<Layer> layers;      // the density, then the bands
    size_t nx = 0, ny = 0, nz = 0;
    std::vector<float> pending_rgb;  // rgb planes [z][y][x][3] not yet in the tree
    size_t pending_first = 0, pending_count = 0;
    float tolerance = 0;  // voxels within it of the background stay inactive
    bool z_up = false;    // index k holds depth nz - 1 - k (a z-up world without a reflection)
    std::unique_ptr<tbb::task_arena> arena;  // the job's threads for OpenVDB's own parallel work
};

namespace {

int fail(char *err, size_t errlen, const char *what)
{
    if (err && errlen) std::snprintf(err, errlen, "%s", what);
    return -1;
}

template <class F> int guarded(char *err, size_t errlen, F &&body)
{
    try {
        body();
        return 0;
    } catch (const std::exception &e) {
        return fail(err, errlen, e.what());
    } catch (...) {
        return fail(err, errlen, "unknown OpenVDB exception");
    }
}

}  // namespace

static int shim_create(ct_vdb **out, size_t nx, size_t ny, size_t nz, double dx, double dz,
                             double z0, int color, double tolerance, int z_up, int threads, char *err, size_t errlen)
{
    *out = nullptr;
    return guarded(err, errlen, [&] {
        static std::once_flag once;
        std::call_once(once, [] { openvdb::initialize(); });
        std::unique_ptr<ct_vdb> v(new ct_vdb);  // freed if anything below throws
        v->grid = openvdb::FloatGrid::create(0.0f);
        v->nx = nx, v->ny = ny, v->nz = nz;
        v->tolerance = (float)tolerance;
        v->arena = std::make_unique<tbb::task_arena>(threads > 0 ? threads : int(tbb::task_arena::automatic));
        // z up: depth d lies at world z = -d. The depth planes are stored the
        // other way round (index k holds depth nz - 1 - k) so that the
        // voxel size stays positive: a grid with a reflection in its
        // transform renders empty in Blender's Cycles (measured).
        v->z_up = z_up != 0;
        double tz = z_up ? -(z0 + (double)(nz - 1) * dz) : z0;
        openvdb::math::Mat4d m(dx, 0.0, 0.0, 0.0, 0.0, dx, 0.0, 0.0, 0.0, 0.0, dz, 0.0, 0.0, 0.0, tz, 1.0);
        auto xform = openvdb::math::Transform::createLinearTransform(m);
        v->grid->setTransform(xform);
        v->grid->setName("density");
        v->grid->setGridClass(openvdb::GRID_FOG_VOLUME);
        v->layers.push_back(Layer{v->grid, {}});
        if (color) {
            v->color = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
            v->color->setTransform(xform->copy());
            v->color->setName("Cd");
            v->color->setVectorType(openvdb::VEC_INVARIANT);  // a colour: no transform of its own
        }
        *out = v.release();
    });
}

// The pending planes into the trees (values within the tolerance of the
// background 0 stay inactive, as copyFromDense makes them).
static void flush_pending(ct_vdb *v)
{
    if (!v->pending_count) return;
    size_t first = v->pending_first, last = v->pending_first + v->pending_count - 1;
    if (v->z_up) {  // depths first .. last are indices nz - 1 - last .. nz - 1 - first, planes reversed
        size_t plane = v->nx * v->ny;
        for (size_t a = 0, b = v->pending_count - 1; a < b; a++, b--) {
            for (auto &layer : v->layers)
                std::swap_ranges(layer.pending.begin() + a * plane, layer.pending.begin() + (a + 1) * plane,
                                 layer.pending.begin() + b * plane);
            if (v->color)
                std::swap_ranges(v->pending_rgb.begin() + 3 * a * plane, v->pending_rgb.begin() + 3 * (a + 1) * plane,
                                 v->pending_rgb.begin() + 3 * b * plane);
        }
        size_t f = v->nz - 1 - last;
        last = v->nz - 1 - first, first = f;
    }
    openvdb::CoordBBox box(openvdb::Coord(0, 0, (int)first), openvdb::Coord((int)v->nx - 1, (int)v->ny - 1, (int)last));
    // LayoutXYZ: x varies fastest, then y, then z, as the planes are stored
    for (auto &layer : v->layers) {
        openvdb::tools::Dense<const float, openvdb::tools::LayoutXYZ> dense(box, layer.pending.data());
        v->arena->execute([&] { openvdb::tools::copyFromDense(dense, *layer.grid, v->tolerance); });
    }
    if (v->color) {  // three floats per voxel are one Vec3s
        openvdb::tools::Dense<const openvdb::Vec3s, openvdb::tools::LayoutXYZ> cd(
            box, reinterpret_cast<const openvdb::Vec3s *>(v->pending_rgb.data()));
        v->arena->execute([&] { openvdb::tools::copyFromDense(cd, *v->color, openvdb::Vec3s(v->tolerance)); });
    }
    v->pending_count = 0;
}

static int shim_add_band(ct_vdb *v, const char *name, char *err, size_t errlen)
{
    return guarded(err, errlen, [&] {
        for (const auto &layer : v->layers)
            if (layer.grid->getName() == name || !std::strcmp(name, "Cd")) throw std::runtime_error(std::string("a second grid named ") + name);
        if (v->pending_count || !v->grid->tree().empty()) throw std::runtime_error("a band added after a slice");
        auto band = openvdb::FloatGrid::create(0.0f);
        band->setTransform(v->grid->transform().copy());
        band->setName(name);
        band->setGridClass(openvdb::GRID_FOG_VOLUME);
        v->layers.push_back(Layer{band, {}});
    });
}

static int shim_add_slice(ct_vdb *v, size_t k, const float *slice, const float *rgb, const float *bands, char *err,
                                size_t errlen)
{
    return guarded(err, errlen, [&] {
        size_t plane = v->nx * v->ny, band_count = v->layers.size() - 1;
        if (v->pending_count && k != v->pending_first + v->pending_count) flush_pending(v);  // out of order: no gap
        if (!v->pending_count) v->pending_first = k;
        size_t z = v->pending_count++;
        for (auto &layer : v->layers)
            if (layer.pending.size() < kLeafDepth * plane) layer.pending.resize(kLeafDepth * plane);
        std::copy(slice, slice + plane, v->layers[0].pending.begin() + z * plane);
        for (size_t b = 0; bands && b < band_count; b++) {  // [y][x][band] to a plane a band
            float *to = v->layers[b + 1].pending.data() + z * plane;
            for (size_t i = 0; i < plane; i++) to[i] = bands[i * band_count + b];
        }
        if (v->color && rgb) {
            if (v->pending_rgb.size() < kLeafDepth * plane * 3) v->pending_rgb.resize(kLeafDepth * plane * 3);
            std::copy(rgb, rgb + 3 * plane, v->pending_rgb.begin() + z * plane * 3);
        }
        // a leaf's planes are complete: k + 1 at a multiple of 8, or the last
        if ((k + 1) % kLeafDepth == 0 || k + 1 == v->nz || v->pending_count == kLeafDepth) flush_pending(v);
    });
}

// Metadata goes on every grid of the file, so each says what it is.
template <class M, class T> void meta(ct_vdb *v, const char *name, T value)
{
    for (auto &layer : v->layers) layer.grid->insertMeta(name, M(value));
    if (v->color) v->color->insertMeta(name, M(value));
}

static int shim_meta_double(ct_vdb *v, const char *name, double value, char *err, size_t errlen)
{
    return guarded(err, errlen, [&] { meta<openvdb::DoubleMetadata>(v, name, value); });
}

static int shim_meta_int(ct_vdb *v, const char *name, long value, char *err, size_t errlen)
{
    return guarded(err, errlen, [&] { meta<openvdb::Int64Metadata>(v, name, (openvdb::Int64)value); });
}

static int shim_meta_string(ct_vdb *v, const char *name, const char *value, char *err, size_t errlen)
{
    return guarded(err, errlen, [&] { meta<openvdb::StringMetadata>(v, name, std::string(value)); });
}

// The grids in OpenVDB's stream format (what io::Stream writes: the
// header, the grids' descriptors, metadata with the file statistics,
// transform, topology, Blosc-compressed leaves), but without the
// "file_delayed_load" metadata: to fill it, OpenVDB 10's Archive::writeGrid
// compresses every leaf once more only to learn its size (measured: a
// 512^2 x 64 .vdb build 7% faster without). Readers treat that metadata
// as optional (io::File, pyopenvdb, vdb_print and Blender read the result).
// The grids' names are unique here ("density", "Cd", the bands': add_band
// checks), so none is renamed as Archive would.
class Writer : public openvdb::io::Archive
{
public:
    void write(std::ostream &os, const openvdb::GridCPtrVec &grids) const
    {
        namespace io = openvdb::io;
        io::StreamMetadata::Ptr file_meta(new io::StreamMetadata);
        io::setStreamMetadataPtr(os, file_meta, /*transfer=*/false);
        io::setDataCompression(os, compression());
        io::setWriteGridStatsMetadata(os, true);
        writeHeader(os, /*seekable=*/false);
        openvdb::MetaMap().writeMeta(os);
        int32_t count = (int32_t)grids.size();
        os.write(reinterpret_cast<const char *>(&count), sizeof count);
        for (const auto &grid : grids) {
            write_grid(os, *grid, file_meta);
            io::setDataCompression(os, compression());  // mask compression is set per grid
        }
        io::clearStreamMetadataPtr(os);
    }

private:
    void write_grid(std::ostream &os, const openvdb::GridBase &grid, openvdb::io::StreamMetadata::Ptr &file_meta) const
    {
        namespace io = openvdb::io;
        io::StreamMetadata::Ptr meta(new io::StreamMetadata(*file_meta));  // per grid, as OpenVDB does
        meta->setHalfFloat(grid.saveFloatAsHalf());
        meta->gridMetadata() = static_cast<const openvdb::MetaMap &>(grid);
        io::setStreamMetadataPtr(os, meta, /*transfer=*/false);
        io::GridDescriptor gd(grid.getName(), grid.type(), grid.saveFloatAsHalf());
        gd.writeHeader(os);
        gd.writeStreamPos(os);  // offsets are 0 in a stream that does not seek
        setGridCompression(os, grid);
        // the file statistics (bounding box, voxel count, memory) on a
        // shallow copy that shares the tree, as Archive::writeGrid does
        auto stats = openvdb::ConstPtrCast<openvdb::GridBase>(grid.copyGrid());
        stats->addStatsMetadata();
        stats->insertMeta(openvdb::GridBase::META_FILE_COMPRESSION,
                          openvdb::StringMetadata(io::compressionToString(io::getDataCompression(os))));
        stats->writeMeta(os);
        grid.writeTransform(os);
        grid.writeTopology(os);
        if (auto *g = dynamic_cast<const openvdb::FloatGrid *>(&grid)) write_leaves(os, *g);
        else if (auto *c = dynamic_cast<const openvdb::Vec3SGrid *>(&grid)) write_leaves(os, *c);
        else grid.writeBuffers(os);
        io::setStreamMetadataPtr(os, file_meta, /*transfer=*/false);
    }

    // What Grid::writeBuffers writes -- every leaf's value mask and
    // compressed values, in the tree's order (root table, then each
    // internal node's children) -- with the leaves compressed on TBB's
    // threads a batch at a time: Blosc on one thread was the serial tail
    // of a run (~0.25 s of a 512^2 x 64 build). Each batch's leaves go
    // into a string stream that carries the file stream's state (iword and
    // pword: compression, background, metadata), so the bytes are the
    // serial writer's.
    template <class GridT> static void write_leaves(std::ostream &os, const GridT &grid)
    {
        using LeafT = typename GridT::TreeType::LeafNodeType;
        std::vector<const LeafT *> leaves;
        leaves.reserve(grid.tree().leafCount());
        for (auto it = grid.tree().cbeginLeaf(); it; ++it) leaves.push_back(it.getLeaf());
        constexpr size_t kBatch = 2048, kParts = 16;  // 4 MiB of floats a batch, 16 parts to share
        const bool half = grid.saveFloatAsHalf();
        std::vector<std::string> parts(kParts);
        for (size_t first = 0; first < leaves.size(); first += kBatch) {
            size_t count = std::min(kBatch, leaves.size() - first);
            tbb::parallel_for(size_t(0), kParts, [&](size_t p) {
                std::ostringstream part;
                part.copyfmt(os);  // with its exception mask: a part that fails (memory) throws
                for (size_t i = first + count * p / kParts; i < first + count * (p + 1) / kParts; i++)
                    leaves[i]->writeBuffers(part, half);
                parts[p] = part.str();
            });
            for (const auto &part : parts) os.write(part.data(), (std::streamsize)part.size());
        }
    }
};

// io::File writes through an ofstream whose failures it never checks: on
// a full disk it returned success with a truncated file. So the grids go
// into an ofstream of ours that throws on any failure.
static int shim_write(ct_vdb *v, const char *path, char *err, size_t errlen)
{
    return guarded(err, errlen, [&] {
        flush_pending(v);
        std::ofstream os;
        os.exceptions(std::ios::failbit | std::ios::badbit);
        errno = 0;
        try {
            os.open(path, std::ios::out | std::ios::binary | std::ios::trunc);
            Writer writer;
            writer.setCompression(openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
            openvdb::GridCPtrVec grids;
            for (const auto &layer : v->layers) grids.push_back(layer.grid);
            if (v->color) grids.push_back(v->color);
            v->arena->execute([&] { writer.write(os, grids); });  // its leaves compressed in the arena
            os.close();
        } catch (const std::ios_base::failure &) {  // "basic_ios::clear" hides the reason
            throw std::runtime_error(std::string("write failed: ") + std::strerror(errno ? errno : EIO));
        }
    });
}

static int shim_read_info(const char *path, size_t dims[3], double voxel[3], double stats[3],
                                char **meta, char *err, size_t errlen)
{
    *meta = nullptr;
    return guarded(err, errlen, [&] {
        static std::once_flag once;
        std::call_once(once, [] { openvdb::initialize(); });
        openvdb::io::File file(path);
        file.open();
        openvdb::GridPtrVecPtr grids = file.getGrids();
        file.close();
        openvdb::FloatGrid::Ptr grid;
        for (auto &g : *grids)
            if ((grid = openvdb::gridPtrCast<openvdb::FloatGrid>(g))) break;
        if (!grid) throw std::runtime_error("no float grid in the file");
        openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
        openvdb::Coord d = box.dim();
        for (int i = 0; i < 3; i++) dims[i] = (size_t)d[i], voxel[i] = grid->voxelSize()[i];
        double lo = 0, hi = 0, sum = 0;
        size_t count = 0;
        for (auto it = grid->cbeginValueOn(); it; ++it) {
            double v = *it;
            lo = count ? std::min(lo, v) : v;
            hi = count ? std::max(hi, v) : v;
            sum += v * (double)it.getVoxelCount();
            count += it.getVoxelCount();
        }
        stats[0] = lo, stats[1] = hi, stats[2] = count ? sum / (double)count : 0;
        std::string text = "grid: " + grid->getName() + "\nclass: " + openvdb::GridBase::gridClassToString(grid->getGridClass()) + "\n";
        for (auto it = grid->beginMeta(); it != grid->endMeta(); ++it)
            if (it->first != openvdb::GridBase::META_GRID_CLASS && it->first != openvdb::GridBase::META_GRID_NAME)
                text += it->first + ": " + it->second->str() + "\n";
        *meta = static_cast<char *>(std::malloc(text.size() + 1));
        if (!*meta) throw std::bad_alloc();
        std::memcpy(*meta, text.c_str(), text.size() + 1);
    });
}

// The trees are freed in the arena too: OpenVDB deallocates their nodes
// with a parallel_for. Nothing may throw out of here (a C caller).
static void shim_destroy(ct_vdb *v)
{
    if (!v) return;
    try {
        if (v->arena)
            v->arena->execute([&] {
                v->grid.reset();
                v->layers.clear();
                v->color.reset();
            });
    } catch (...) {
    }
    delete v;
}

extern "C" const struct ct_vdb_module ct_vdb_module_v1 = {
    CT_VDB_MODULE_ABI, shim_create, shim_add_band, shim_add_slice, shim_meta_double, shim_meta_int, shim_meta_string,
    shim_write, shim_read_info, shim_destroy,
};
