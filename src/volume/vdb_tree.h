#pragma once
// The OpenVDB side of SparseScalVolData (internal). SparseScalVolData (vdb.cpp) reads its grid
// through SparseScalVolData::Impl, which vdb_openvdb.cpp implements on an OpenVDB tree: the one
// file that sees OpenVDB. In the shared build that file is the module libsmurf_vdb.so, loaded
// on the first .vdb file read or written, so that a program linked with smurf does not load
// OpenVDB (half of the smurf tool's start-up time: docs/benchmarks.md, "Two threads"); a static
// build links it in.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "smurf/volume/readers.h"
#include "smurf/volume/scal_vol_data.h"

namespace smurf {

namespace detail {
// Voxels within +-kMaxVoxel on every axis are indexed (readVdb refuses a tree beyond them):
// block keys pack 21 bits per axis, and a kernel's taps stay within int.
constexpr int kMaxVoxel = (1 << 23) - 64;
}  // namespace detail

struct SparseScalVolData::Impl {
  virtual ~Impl() = default;

  std::string gridName;
  bool levelSet = false;   // of grid class level set
  float background = 0.0f;
  Vec3 origin{0.0};        // world = origin + axes * index
  glm::dmat3 axes{1.0};
  // The voxels of the leaves and of the tiles not at the background value (none: empty).
  bool empty = true;
  std::array<int, 3> nodesLo{0, 0, 0}, nodesHi{0, 0, 0};

  virtual std::size_t leafCount() const = 0;
  virtual std::size_t activeVoxelCount() const = 0;
  virtual std::size_t memoryBytes() const = 0;
  // The tree's values, read through this thread's accessor of the volume whose identity is
  // `id` (SparseScalVolData's, never reused).
  virtual float voxel(int i, int j, int k, std::uint64_t id) const = 0;
  // The 8 values of the cell whose lower corner is voxel c, x fastest.
  virtual void cellCorners(const int (&c)[3], float (&out)[8], std::uint64_t id) const = 0;
  // The taps of a kernel of `radius` (1 or 2) about the cell whose lower corner is `base`:
  // tap (i, j, k), each from 2 - radius to 1 + radius, is voxel base + (i, j, k) - 1, at
  // c[16 k + 4 j + i] (the other entries are left alone).
  virtual void gather(const int (&base)[3], int radius, double (&c)[64], std::uint64_t id) const = 0;
  // SparseScalVolData::blockRanges for a kernel whose cells read `below` voxels below them.
  virtual std::vector<BlockRange> blockRanges(int below) const = 0;
};

// The OpenVDB side's entry points (vdb_openvdb.cpp): readVdb's and writeVdb's work. The read
// returns a new Impl (the caller owns it); the write takes a grid's samples (x fastest; the
// background defaults to the first). Both throw smurf's errors. They use nothing of
// libsmurf_volume's own code (only smurf_core's), so that the module links smurf_core alone
// and libsmurf_volume can depend on it being built.
extern "C" {
SparseScalVolData::Impl* smurf_vdb_read(const std::filesystem::path& path, const std::string& grid);
void smurf_vdb_write(const Grid& grid, const float* samples, const std::filesystem::path& path, const VdbWriteOptions& options);
}

}  // namespace smurf
