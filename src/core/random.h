#pragma once
// A small random number generator (internal): splitmix64, which gives the same numbers on
// every platform (the std distributions are not specified), for repeatable jitter and seeds.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace smurf::detail {

class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  /// Uniform in [0, 1).
  double uniform() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return double((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};

// About `count` points of the unit square, one per cell of a jittered n x n grid
// (n = round(sqrt(count)), at least 1), cell (i, j) at index i n + j.
inline std::vector<std::pair<double, double>> jitteredGrid(std::size_t count, std::uint64_t seed) {
  const auto n = std::size_t(std::max(1.0, std::round(std::sqrt(double(count)))));
  SplitMix64 rng(seed);
  std::vector<std::pair<double, double>> out;
  out.reserve(n * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      const double a = (double(i) + rng.uniform()) / double(n);
      out.emplace_back(a, (double(j) + rng.uniform()) / double(n));
    }
  }
  return out;
}

}  // namespace smurf::detail
