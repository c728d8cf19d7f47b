// SampleView: stored samples of any type, read as floats.

#include "smurf/volume/samples.h"

#include <algorithm>
#include <string>

#include "smurf/core/error.h"
#include "typed_samples.h"

namespace smurf {

SampleView::SampleView(VoxelType type, const void* data, std::size_t count) : type_(type), data_(data), count_(count) {
  if (!detail::storedAsIs(type)) {
    throw InvalidArgument(std::string("SampleView: volumes do not store ") + voxelTypeName(type) +
                          " samples (float32, uint8, int8, uint16 or int16)");
  }
}

float SampleView::operator[](std::size_t i) const {
  return detail::withSamples(*this, [i](const auto* s) { return float(s[i]); });
}

void SampleView::copyTo(std::size_t first, std::size_t count, float* out) const {
  detail::withSamples(*this, [&](const auto* s) { std::copy(s + first, s + first + count, out); });
}

std::vector<float> SampleView::toFloats() const {
  std::vector<float> out(count_);
  copyTo(0, count_, out.data());
  return out;
}

void SampleView::expect(VoxelType t) const {
  if (t != type_) {
    throw InvalidArgument(std::string("SampleView::as: the samples are ") + voxelTypeName(type_) + ", not " +
                          voxelTypeName(t));
  }
}

bool operator==(const SampleView& a, const SampleView& b) {
  if (a.size() != b.size()) return false;
  return detail::withSamples(a, [&](const auto* x) {
    return detail::withSamples(b, [&](const auto* y) { return std::equal(x, x + a.size(), y, [](auto p, auto q) { return float(p) == float(q); }); });
  });
}

bool operator==(const SampleView& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return false;
  return detail::withSamples(a, [&](const auto* x) { return std::equal(x, x + a.size(), b.begin(), [](auto p, float q) { return float(p) == q; }); });
}

}  // namespace smurf
