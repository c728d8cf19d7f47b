#pragma once
// Stored samples as their own C++ type (internal): withSamples(view, f) calls f with a typed
// pointer, so that a loop over the samples is compiled once per stored type.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "smurf/volume/grid.h"
#include "smurf/volume/samples.h"

namespace smurf::detail {

template <class F>
decltype(auto) withSamples(const SampleView& v, F&& f) {
  switch (v.type()) {
    case VoxelType::UInt8: return f(static_cast<const std::uint8_t*>(v.data()));
    case VoxelType::Int8: return f(static_cast<const std::int8_t*>(v.data()));
    case VoxelType::UInt16: return f(static_cast<const std::uint16_t*>(v.data()));
    case VoxelType::Int16: return f(static_cast<const std::int16_t*>(v.data()));
    default: return f(static_cast<const float*>(v.data()));  // SampleView holds no other type
  }
}

// f(std::type_identity<T>{}) for the type T a volume stores samples of voxel type t in:
// itself for the 8- and 16-bit integers and float32, float for the wider types.
template <class F>
decltype(auto) withStoredType(VoxelType t, F&& f) {
  switch (t) {
    case VoxelType::UInt8: return f(std::type_identity<std::uint8_t>{});
    case VoxelType::Int8: return f(std::type_identity<std::int8_t>{});
    case VoxelType::UInt16: return f(std::type_identity<std::uint16_t>{});
    case VoxelType::Int16: return f(std::type_identity<std::int16_t>{});
    default: return f(std::type_identity<float>{});
  }
}

// The 8 samples at the corners of cell `cell` (its lower corner's index) of samples on grid g,
// [k][j][i] with x fastest, as Out.
template <class Out>
inline void cellCorners(const SampleView& v, const Grid& g, const int (&cell)[3], Out (&c)[8]) {
  const std::size_t sy = std::size_t(g.size[0]), sz = sy * std::size_t(g.size[1]);
  const std::size_t first = g.index(cell[0], cell[1], cell[2]);
  withSamples(v, [&](const auto* samples) {
    const auto* s = samples + first;
    const Out all[8] = {Out(s[0]), Out(s[1]), Out(s[sy]), Out(s[sy + 1]), Out(s[sz]), Out(s[sz + 1]), Out(s[sz + sy]), Out(s[sz + sy + 1])};
    std::copy(all, all + 8, c);
  });
}

// True for the voxel types a volume stores as they are.
inline bool storedAsIs(VoxelType t) {
  return t == VoxelType::UInt8 || t == VoxelType::Int8 || t == VoxelType::UInt16 || t == VoxelType::Int16 ||
         t == VoxelType::Float32;
}

}  // namespace smurf::detail
