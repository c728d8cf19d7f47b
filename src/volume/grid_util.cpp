// Grids and volumes as the volume readers make them (see grid_util.h).

#include "grid_util.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "../core/large_arrays.h"
#include "typed_samples.h"

namespace smurf::detail {
namespace fs = std::filesystem;

// The data size in bytes of a grid of a voxel type, refusing overflow.
std::size_t dataBytes(const fs::path& path, const Grid& g, VoxelType t) {
  g.validate("'" + path.string() + "' sizes");
  return g.sampleCount() * voxelBytes(t);
}

std::shared_ptr<SampledScalVolData> makeVolume(const fs::path& path, const Grid& grid, SampleVector samples) {
  if (const auto* f = std::get_if<std::vector<float>>(&samples)) {
    const std::size_t bad = firstNonFinite(f->data(), f->size());
    if (bad < f->size()) fail(path, "data", "sample " + std::to_string(bad) + " is not finite");
  }
  return std::make_shared<SampledScalVolData>(grid, std::move(samples), path.filename().string());
}

namespace {

// A vector of `count` samples of the type a volume stores voxel type t in, filled by
// fill(std::vector<T>& v), which appends them.
template <class Fill>
SampleVector storedVector(std::size_t count, VoxelType t, Fill fill) {
  return withStoredType(t, [&](auto type) {
    std::vector<typename decltype(type)::type> v;
    reserveLarge(v, count);
    fill(v);
    return SampleVector(std::move(v));
  });
}

}  // namespace

SampleVector narrowedIntegers(std::vector<float> samples) {
  // The range picks the type (0 included, which can only widen it); narrowedTo checks that
  // every sample is a whole number in it (NaN is not, and min and max pass over it).
  float lo = 0.0f, hi = 0.0f;
  for (float x : samples) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  VoxelType t = VoxelType::Float32;
  if (lo >= 0.0f && hi <= 255.0f) t = VoxelType::UInt8;
  else if (lo >= -128.0f && hi <= 127.0f) t = VoxelType::Int8;
  else if (lo >= 0.0f && hi <= 65535.0f) t = VoxelType::UInt16;
  else if (lo >= -32768.0f && hi <= 32767.0f) t = VoxelType::Int16;
  return narrowedTo(std::move(samples), t);
}

SampleVector narrowedTo(std::vector<float> samples, VoxelType t) {
  if (t == VoxelType::Float32 || !storedAsIs(t)) return samples;
  return withStoredType(t, [&](auto type) -> SampleVector {
    using T = typename decltype(type)::type;
    const bool exact = std::all_of(samples.begin(), samples.end(), [](float x) {
      return x >= float(std::numeric_limits<T>::min()) && x <= float(std::numeric_limits<T>::max()) && std::floor(x) == x;
    });
    if (!exact) return std::move(samples);
    std::vector<T> out;
    reserveLarge(out, samples.size());
    out.assign(samples.begin(), samples.end());
    return out;
  });
}

SampleVector storedSamples(const unsigned char* p, std::size_t count, VoxelType t, Endian e) {
  return storedVector(count, t, [&](auto& out) { appendConverted(p, count, t, e, out); });
}

SampleVector readStoredSamples(const fs::path& path, std::uintmax_t offset, std::size_t count, VoxelType t, Endian e) {
  return storedVector(count, t, [&](auto& out) { readInto(path, offset, count, t, e, out); });
}

void setAxisSteps(Grid& grid, const Vec3 (&steps)[3], const fs::path& path, const std::string& field) {
  bool axes = true;
  for (int a = 0; a < 3; ++a) {
    grid.spacing[a] = glm::length(steps[a]);
    if (!(grid.spacing[a] > 0.0) || !std::isfinite(grid.spacing[a])) {
      fail(path, field, "axis " + std::to_string(a) + (grid.spacing[a] == 0.0 ? " has a zero step" : " has a step that is not finite"));
    }
    grid.direction[a] = steps[a] / grid.spacing[a];
    for (int b = 0; b < 3; ++b) axes = axes && (a == b ? steps[a][b] > 0.0 : steps[a][b] == 0.0);
  }
  if (axes) grid.direction = glm::dmat3(1.0);
}

Grid withUnitDirections(const Grid& grid) {
  Grid g = grid;
  if (g.axisAligned()) return g;
  for (int a = 0; a < 3; ++a) {
    const double length = glm::length(grid.direction[a]);
    g.spacing[a] = grid.spacing[a] * length;
    g.direction[a] = grid.direction[a] / length;
  }
  return g;
}

}  // namespace smurf::detail
