#pragma once
/// @file
/// The samples of a volume in the type they came in: SampleVector (what SampledScalVolData
/// takes) and SampleView (what it gives back).

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <span>
#include <type_traits>
#include <variant>
#include <vector>

#include "smurf/core/scalar_types.h"

namespace smurf {

/// The sample types a SampledScalVolData stores as they are: 8- and 16-bit integers (CT and
/// microscopy data, a quarter or half of float's memory) and float32. Every one of them is
/// exact in float, so reconstruction gives the same values bit for bit whichever is stored.
using SampleVector = std::variant<std::vector<float>, std::vector<std::uint8_t>, std::vector<std::int8_t>,
                                  std::vector<std::uint16_t>, std::vector<std::int16_t>>;

/// The VoxelType of a C++ sample type (float, std::uint8_t, std::int8_t, std::uint16_t,
/// std::int16_t).
template <class T>
constexpr VoxelType voxelTypeOf() {
  if constexpr (std::is_same_v<T, float>) return VoxelType::Float32;
  else if constexpr (std::is_same_v<T, std::uint8_t>) return VoxelType::UInt8;
  else if constexpr (std::is_same_v<T, std::int8_t>) return VoxelType::Int8;
  else if constexpr (std::is_same_v<T, std::uint16_t>) return VoxelType::UInt16;
  else if constexpr (std::is_same_v<T, std::int16_t>) return VoxelType::Int16;
  else static_assert(sizeof(T) == 0, "volumes store float, (u)int8 or (u)int16 samples");
}

/// A read-only view of stored samples: their type, their count, and each one as a float
/// (exact for every stored type). Valid as long as the volume it came from. Equality compares
/// the values, not the types: a uint8 volume equals the float volume of the same numbers.
class SampleView {
 public:
  SampleView() = default;
  SampleView(VoxelType type, const void* data, std::size_t count);

  VoxelType type() const { return type_; }
  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  /// Bytes the samples take (size() times the type's size).
  std::size_t bytes() const { return count_ * voxelBytes(type_); }
  const void* data() const { return data_; }
  /// Sample i as a float (no bounds check).
  float operator[](std::size_t i) const;
  /// The samples as their own type. Throws InvalidArgument when T is not the stored type,
  /// naming both.
  template <class T>
  std::span<const T> as() const {
    expect(voxelTypeOf<T>());
    return {static_cast<const T*>(data_), count_};
  }
  /// Samples [first, first + count) as floats into `out`.
  void copyTo(std::size_t first, std::size_t count, float* out) const;
  /// All samples as floats (a copy).
  std::vector<float> toFloats() const;

  /// Iterates the samples as floats.
  class const_iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = float;
    using difference_type = std::ptrdiff_t;
    using pointer = void;
    using reference = float;
    const_iterator() = default;
    const_iterator(const SampleView* v, std::size_t i) : v_(v), i_(i) {}
    float operator*() const { return (*v_)[i_]; }
    const_iterator& operator++() { ++i_; return *this; }
    const_iterator operator++(int) { const_iterator c = *this; ++i_; return c; }
    bool operator==(const const_iterator& o) const { return i_ == o.i_; }

   private:
    const SampleView* v_ = nullptr;
    std::size_t i_ = 0;
  };
  using iterator = const_iterator;
  const_iterator begin() const { return {this, 0}; }
  const_iterator end() const { return {this, count_}; }

  friend bool operator==(const SampleView& a, const SampleView& b);
  friend bool operator==(const SampleView& a, const std::vector<float>& b);

 private:
  void expect(VoxelType t) const;
  VoxelType type_ = VoxelType::Float32;
  const void* data_ = nullptr;
  std::size_t count_ = 0;
};

}  // namespace smurf
