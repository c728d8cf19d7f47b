// The OpenVDB side of SparseScalVolData (vdb_tree.h): its Impl on an OpenVDB tree, and the
// reading and writing of .vdb files. The one file that sees OpenVDB's headers; in the shared
// build it is the module libsmurf_vdb.so, loaded by vdb.cpp on the first .vdb file.

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tree/ValueAccessor.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include <glm/matrix.hpp>

#include "../core/atomic_write.h"
#include "../core/reader_util.h"
#include "smurf/core/error.h"
#include "vdb_tree.h"

namespace smurf {
namespace fs = std::filesystem;

namespace {

using FloatTree = openvdb::FloatTree;
using Accessor = openvdb::tree::ValueAccessor<const FloatTree, false>;  // not registered: the tree never changes
using LeafNode = FloatTree::LeafNodeType;
constexpr int kB = SparseScalVolData::kBlock;
static_assert(LeafNode::DIM == kB, "a block is a leaf node");
using detail::kMaxVoxel;

// Block coordinates packed into a key: 21 bits per axis about an offset, so blocks within
// +-2^20 (voxels within +-2^23, which readVdb checks with a margin).
constexpr int kKeyOffset = 1 << 20;
std::uint64_t blockKey(int x, int y, int z) {
  return std::uint64_t(x + kKeyOffset) << 42 | std::uint64_t(y + kKeyOffset) << 21 | std::uint64_t(z + kKeyOffset);
}

bool beyond(const openvdb::CoordBBox& box) {
  const openvdb::Coord &lo = box.min(), &hi = box.max();
  return std::min({lo.x(), lo.y(), lo.z()}) < -kMaxVoxel || std::max({hi.x(), hi.y(), hi.z()}) > kMaxVoxel;
}

// SparseScalVolData's grid: an OpenVDB float tree, read through one accessor per thread.
class OpenVdbTree final : public SparseScalVolData::Impl {
 public:
  openvdb::FloatGrid::ConstPtr grid;
  // The smallest and largest of each leaf node's values, by block key.
  std::unordered_map<std::uint64_t, std::pair<float, float>> leafRanges;

  std::size_t leafCount() const override { return std::size_t(grid->tree().leafCount()); }
  std::size_t activeVoxelCount() const override { return std::size_t(grid->tree().activeVoxelCount()); }
  std::size_t memoryBytes() const override { return std::size_t(grid->tree().memUsage()); }

  float voxel(int i, int j, int k, std::uint64_t id) const override {
    return accessor(id).getValue(openvdb::Coord(i, j, k));
  }

  void cellCorners(const int (&c)[3], float (&out)[8], std::uint64_t id) const override {
    Accessor& acc = accessor(id);
    const int lx = c[0] & (kB - 1), ly = c[1] & (kB - 1), lz = c[2] & (kB - 1);
    if (lx < kB - 1 && ly < kB - 1 && lz < kB - 1) {  // all eight in one leaf: read its buffer
      if (const LeafNode* leaf = acc.probeConstLeaf(openvdb::Coord(c[0], c[1], c[2]))) {
        const float* v = leaf->buffer().data();
        const int o = lx * kB * kB + ly * kB + lz;  // OpenVDB's leaf order: z fastest
        const int dx = kB * kB, dy = kB;
        out[0] = v[o], out[1] = v[o + dx], out[2] = v[o + dy], out[3] = v[o + dx + dy];
        out[4] = v[o + 1], out[5] = v[o + dx + 1], out[6] = v[o + dy + 1], out[7] = v[o + dx + dy + 1];
        return;
      }
    }
    for (int q = 0; q < 8; ++q) out[q] = acc.getValue(openvdb::Coord(c[0] + (q & 1), c[1] + (q >> 1 & 1), c[2] + (q >> 2)));
  }

  void gather(const int (&base)[3], int radius, double (&c)[64], std::uint64_t id) const override {
    Accessor& acc = accessor(id);
    const int lo = 2 - radius, hi = 2 + radius;
    for (int kk = lo; kk < hi; ++kk) {
      for (int jj = lo; jj < hi; ++jj) {
        for (int ii = lo; ii < hi; ++ii) {
          c[16 * kk + 4 * jj + ii] = acc.getValue(openvdb::Coord(base[0] + ii - 1, base[1] + jj - 1, base[2] + kk - 1));
        }
      }
    }
  }

  std::vector<SparseScalVolData::BlockRange> blockRanges(int below) const override;

 private:
  // This thread's accessor of the volume with identity `id` (made anew when the thread turns
  // to another volume; identities are never reused, so a stale one is never used).
  Accessor& accessor(std::uint64_t id) const {
    struct Slot {
      std::uint64_t id = 0;
      std::optional<Accessor> accessor;
    };
    thread_local Slot slot;
    if (slot.id != id) {
      slot.accessor.emplace(grid->tree());
      slot.id = id;
    }
    return *slot.accessor;
  }
};

}  // namespace

std::vector<SparseScalVolData::BlockRange> OpenVdbTree::blockRanges(int below) const {
  Accessor acc(grid->tree());
  // A block's own values: a leaf's range, else the one value of the tile or background there.
  auto own = [&](int x, int y, int z) -> std::pair<float, float> {
    const auto leaf = leafRanges.find(blockKey(x, y, z));
    if (leaf != leafRanges.end()) return leaf->second;
    const float v = acc.getValue(openvdb::Coord(x * kB, y * kB, z * kB));
    return {v, v};
  };
  std::unordered_set<std::uint64_t> seen;
  std::vector<SparseScalVolData::BlockRange> table;
  auto consider = [&](int x, int y, int z) {
    if (!seen.insert(blockKey(x, y, z)).second) return;
    float mn = std::numeric_limits<float>::infinity(), mx = -mn;
    for (int k = z - below; k <= z + 1; ++k) {
      for (int j = y - below; j <= y + 1; ++j) {
        for (int i = x - below; i <= x + 1; ++i) {
          const auto [lo, hi] = own(i, j, k);
          mn = std::min(mn, lo);
          mx = std::max(mx, hi);
        }
      }
    }
    table.push_back({{x, y, z}, mn, mx});
  };
  // Blocks whose cells read a leaf: those from the leaf's block - 1 to + below.
  for (const auto& [key, range] : leafRanges) {
    const int b[3] = {int(key >> 42) - kKeyOffset, int(key >> 21 & 0x1fffff) - kKeyOffset, int(key & 0x1fffff) - kKeyOffset};
    for (int z = b[2] - 1; z <= b[2] + below; ++z) {
      for (int y = b[1] - 1; y <= b[1] + below; ++y) {
        for (int x = b[0] - 1; x <= b[0] + below; ++x) consider(x, y, z);
      }
    }
  }
  // Blocks whose cells read a tile and something else: the shell of blocks about each tile's
  // boundary (a tile at the background value is the same as the background around it).
  FloatTree::ValueAllCIter tile = grid->tree().cbeginValueAll();
  tile.setMaxDepth(FloatTree::ValueAllCIter::LEAF_DEPTH - 1);
  for (; tile; ++tile) {
    if (*tile == background) continue;
    const openvdb::CoordBBox box = tile.getBoundingBox();
    const int t0[3] = {box.min().x() >> 3, box.min().y() >> 3, box.min().z() >> 3};
    const int t1[3] = {box.max().x() >> 3, box.max().y() >> 3, box.max().z() >> 3};
    // Block b reads blocks [b - below, b + 1]: it is in the shell when that range meets the
    // tile's blocks [t0, t1] without lying inside them.
    auto interior = [&](int a, int b) { return b - below >= t0[a] && b + 1 <= t1[a]; };
    for (int z = t0[2] - 1; z <= t1[2] + below; ++z) {
      for (int y = t0[1] - 1; y <= t1[1] + below; ++y) {
        const bool inner = interior(2, z) && interior(1, y);
        for (int x = t0[0] - 1; x <= t1[0] + below; ++x) {
          if (inner && interior(0, x)) x = t1[0] - 1;  // jump to the last interior block (the loop's ++ leaves it)
          else consider(x, y, z);
        }
      }
    }
  }
  return table;
}

namespace {

// The file's layout checked before OpenVDB reads it, as far as lengths and offsets go: OpenVDB
// reads a file cut short inside a grid's uncompressed values without a word (the missing
// values are then whatever the stream left), and allocates whatever a metadata string's length
// says (4 GiB for a lying one: found by fuzzing). The layout (OpenVDB's io::Archive): magic,
// format version, library version, a flag for grid offsets, the UUID as 36 characters, the
// file's metadata (a count, then name, type name, size and value of each), the grid count, then
// each grid's descriptor (name, type name, instance parent's name, then the positions of its
// start, its data blocks and its end), and at its start the grid's compression flags and its
// own metadata. Every length must fit in what holds it (the file, the grid).
void checkLayout(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(0, std::ios::end);
  const std::int64_t size = std::int64_t(in.tellg());
  in.seekg(0);
  std::int64_t at = 0, limit = size;
  std::string where = "header";
  auto fits = [&](std::int64_t n) {
    if (n >= 0 && at + n <= limit) return;
    detail::fail(path, where, std::to_string(n) + " bytes at byte " + std::to_string(at) + " run past the end of the " +
                                  (limit == size ? "file (truncated, or a length that lies)" : "grid's data"));
  };
  auto read = [&](void* to, std::int64_t n) {
    fits(n);
    in.read(static_cast<char*>(to), std::streamsize(n));
    at += n;
  };
  auto skip = [&](std::int64_t n) {
    fits(n);
    at += n;
    in.seekg(at);
  };
  auto u32 = [&] {
    std::uint32_t v = 0;
    read(&v, 4);
    return v;
  };
  auto metadata = [&] {  // a MetaMap: a count, then each entry's name, type name and value
    const std::uint32_t entries = u32();
    for (std::uint32_t e = 0; e < entries; ++e) {
      for (int part = 0; part < 3; ++part) skip(u32());
    }
  };
  std::int64_t magic = 0;
  if (size < 8) return;  // OpenVDB says what it is not
  read(&magic, 8);
  if (magic != 0x56444220) return;  // "VDB ": OpenVDB says what it is not
  const std::uint32_t version = u32();
  if (version < openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION) {
    detail::fail(path, "header", "format version " + std::to_string(version) + "; smurf reads OpenVDB files of version " +
                                     std::to_string(openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION) + " and later");
  }
  skip(8);  // library version
  char offsets = 0;
  read(&offsets, 1);
  if (!offsets) detail::fail(path, "header", "written without grid offsets (to a stream); smurf reads .vdb files with them");
  skip(36);  // the UUID
  where = "metadata";
  metadata();
  where = "grid descriptors";
  const std::uint32_t grids = u32();
  for (std::uint32_t g = 0; g < grids; ++g) {
    where = "grid descriptors";
    limit = size;
    const std::uint32_t length = u32();
    std::string name(std::size_t(std::min<std::int64_t>(length, std::max<std::int64_t>(0, size - at))), '\0');
    read(name.data(), length);
    for (char& c : name) c = c == '\x1e' ? '#' : c;  // OpenVDB's suffix separator of repeated names
    skip(u32());  // type name
    skip(u32());  // instance parent's name
    std::int64_t pos[3];
    read(pos, sizeof pos);
    where = "grid '" + name + "'";
    if (!(pos[0] == at && pos[0] <= pos[1] && pos[1] <= pos[2])) {
      detail::fail(path, where, "its descriptor's offsets (" + std::to_string(pos[0]) + ", " + std::to_string(pos[1]) + ", " +
                                    std::to_string(pos[2]) + ") are not in order after it");
    }
    if (pos[2] > size) {
      detail::fail(path, where, "its data ends at byte " + std::to_string(pos[2]) + ", beyond the file's " + std::to_string(size) +
                                    " (truncated)");
    }
    limit = pos[2];
    skip(4);  // compression flags
    metadata();
    at = pos[2];
    in.seekg(at);
  }
}

struct OpenVdbOnce {
  OpenVdbOnce() { openvdb::initialize(); }
};
void initializeOpenVdb() { static OpenVdbOnce once; }

// The grid named `wanted` (empty: the file's only scalar grid) of an open file, as a float grid.
openvdb::FloatGrid::Ptr scalarGrid(openvdb::io::File& file, const fs::path& path, const std::string& wanted) {
  const openvdb::GridPtrVecPtr grids = file.readAllGridMetadata();  // in OpenVDB's order: by name
  auto scalar = [](const openvdb::GridBase& g) { return g.isType<openvdb::FloatGrid>() || g.isType<openvdb::DoubleGrid>(); };
  std::string list;
  int scalars = 0;
  for (const auto& g : *grids) {
    list += (list.empty() ? "" : ", ") + ("'" + g->getName() + "' (" + g->valueType() + ")");
    scalars += scalar(*g);
  }
  if (grids->empty()) detail::fail(path, "", "the file holds no grids");
  if (wanted.empty() && scalars > 1) {
    detail::fail(path, "grid", "the file holds " + std::to_string(scalars) + " scalar grids among " + list + "; name the one to read");
  }
  for (const auto& g : *grids) {
    if (!wanted.empty() && g->getName() != wanted) continue;
    if (!scalar(*g)) {
      if (wanted.empty()) continue;
      detail::fail(path, "grid '" + wanted + "'", "holds " + g->valueType() + " values; smurf reads float and double grids");
    }
    const openvdb::GridBase::Ptr base = file.readGrid(g->getName());
    if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(base)) return f;
    const auto d = openvdb::gridPtrCast<openvdb::DoubleGrid>(base);
    // Values to float, as every sampled volume stores them (the tree's shape kept).
    auto f = openvdb::FloatGrid::create(float(d->background()));
    f->setTree(std::make_shared<FloatTree>(d->tree()));
    f->setTransform(d->transform().copy());
    f->setName(d->getName());
    f->setGridClass(d->getGridClass());
    return f;
  }
  if (!wanted.empty()) detail::fail(path, "grid '" + wanted + "'", "not in the file, which holds " + list);
  detail::fail(path, "", "no float or double grid among " + list);
}

}  // namespace

SparseScalVolData::Impl* smurf_vdb_read(const fs::path& path, const std::string& gridName) {
  initializeOpenVdb();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) detail::fail(path, "", fs::exists(path, ec) ? "not a regular file" : "cannot open for reading");
  checkLayout(path);
  auto impl = std::make_unique<OpenVdbTree>();
  openvdb::CoordBBox nodes;  // the voxels of the leaves and of the tiles not at the background value
  openvdb::FloatGrid::Ptr grid;
  try {
    openvdb::io::File file(path.string());
    file.open(false);  // no delayed loading: the tree is read whole, now
    grid = scalarGrid(file, path, gridName);
    file.close();
  } catch (const FileError&) {
    throw;
  } catch (const std::exception& e) {  // openvdb::Exception, bad_alloc, ...
    detail::fail(path, "", std::string("OpenVDB cannot read it: ") + e.what());
  }
  const std::string field = "grid '" + grid->getName() + "'";
  if (!grid->transform().isLinear()) {
    detail::fail(path, field + " transform", "'" + grid->transform().mapType() + "' is not a linear map (a frustum?); smurf reads linear transforms");
  }
  const openvdb::math::Mat4d m = grid->transform().baseMap()->getAffineMap()->getMat4();
  glm::dmat3 axes(1.0);
  for (int a = 0; a < 3; ++a) axes[a] = Vec3(m(a, 0), m(a, 1), m(a, 2));
  const double det = glm::determinant(axes);
  if (!std::isfinite(det) || det == 0.0 || !std::isfinite(m(3, 0)) || !std::isfinite(m(3, 1)) || !std::isfinite(m(3, 2))) {
    detail::fail(path, field + " transform", "not finite and invertible");
  }
  const FloatTree& tree = grid->tree();
  impl->background = tree.background();
  if (!std::isfinite(impl->background)) detail::fail(path, field + " background", "is not finite");
  // Every value finite; the leaves' ranges and the nodes' box on the way.
  for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf) {
    const float* v = leaf->buffer().data();
    float mn = v[0], mx = v[0];
    for (openvdb::Index i = 0; i < LeafNode::SIZE; ++i) {
      if (!std::isfinite(v[i])) {
        const openvdb::Coord c = leaf->offsetToGlobalCoord(i);
        detail::fail(path, field, "the value at voxel (" + std::to_string(c.x()) + ", " + std::to_string(c.y()) + ", " +
                                      std::to_string(c.z()) + ") is not finite");
      }
      mn = std::min(mn, v[i]);
      mx = std::max(mx, v[i]);
    }
    const openvdb::Coord o = leaf->origin();
    nodes.expand(leaf->getNodeBoundingBox());
    impl->leafRanges.emplace(blockKey(o.x() >> 3, o.y() >> 3, o.z() >> 3), std::make_pair(mn, mx));
    if (beyond(nodes)) {
      detail::fail(path, field, "a leaf node at (" + std::to_string(o.x()) + ", " + std::to_string(o.y()) + ", " +
                                    std::to_string(o.z()) + ") lies beyond the +-" + std::to_string(kMaxVoxel) +
                                    " voxels smurf indexes");
    }
  }
  FloatTree::ValueAllCIter tile = tree.cbeginValueAll();
  tile.setMaxDepth(FloatTree::ValueAllCIter::LEAF_DEPTH - 1);
  for (; tile; ++tile) {
    if (!std::isfinite(*tile)) detail::fail(path, field, "a tile's value is not finite");
    if (*tile == impl->background) continue;
    const openvdb::CoordBBox box = tile.getBoundingBox();
    nodes.expand(box);
    if (beyond(box)) {
      detail::fail(path, field, "a tile reaches beyond the +-" + std::to_string(kMaxVoxel) + " voxels smurf indexes");
    }
  }
  impl->gridName = grid->getName();
  impl->levelSet = grid->getGridClass() == openvdb::GRID_LEVEL_SET;
  impl->axes = axes;
  impl->origin = Vec3(m(3, 0), m(3, 1), m(3, 2));
  impl->empty = nodes.empty();
  if (!impl->empty) {
    impl->nodesLo = {nodes.min().x(), nodes.min().y(), nodes.min().z()};
    impl->nodesHi = {nodes.max().x(), nodes.max().y(), nodes.max().z()};
  }
  impl->grid = grid;
  return impl.release();
}

void smurf_vdb_write(const Grid& g, const float* samples, const fs::path& path, const VdbWriteOptions& options) {
  initializeOpenVdb();
  const float background = options.background.value_or(samples[0]);
  if (!std::isfinite(background)) throw InvalidArgument("writeVdb: the background must be finite");
  auto grid = openvdb::FloatGrid::create(background);
  {
    openvdb::tree::ValueAccessor<FloatTree> acc(grid->tree());
    for (int k = 0; k < g.size[2]; ++k) {
      for (int j = 0; j < g.size[1]; ++j) {
        for (int i = 0; i < g.size[0]; ++i) {
          const float v = samples[g.index(i, j, k)];
          if (v != background) acc.setValue(openvdb::Coord(i, j, k), v);
        }
      }
    }
  }
  openvdb::tools::prune(grid->tree());  // leaves of one value become tiles (exactly: no tolerance)
  openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
  const glm::dmat3 axes = g.direction * glm::dmat3(g.spacing.x, 0, 0, 0, g.spacing.y, 0, 0, 0, g.spacing.z);
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) m(a, b) = axes[a][b];
    m(3, a) = g.origin[a];
  }
  grid->setTransform(openvdb::math::Transform::createLinearTransform(m));
  grid->setName(options.gridName);
  grid->setGridClass(options.levelSet ? openvdb::GRID_LEVEL_SET : openvdb::GRID_UNKNOWN);
  detail::writeAtomically(path, "writing OpenVDB grid '" + path.string() + "'", [&](const fs::path& tmp, std::string& error) {
    try {
      openvdb::io::File file(tmp.string());
      file.write({grid});
      file.close();
      return true;
    } catch (const std::exception& e) {
      error = e.what();
      return false;
    }
  });
}

}  // namespace smurf
