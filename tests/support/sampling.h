#pragma once
// Samples a function of world position onto a grid (for tests).

#include <functional>
#include <memory>

#include "smurf/volume/scal_vol_data.h"

namespace smurf::testing {

inline std::shared_ptr<SampledScalVolData> sampled(const Grid& g, const std::function<double(const Vec3&)>& f) {
  std::vector<float> s(g.sampleCount());
  for (int k = 0; k < g.size[2]; ++k) {
    for (int j = 0; j < g.size[1]; ++j) {
      for (int i = 0; i < g.size[0]; ++i) s[g.index(i, j, k)] = float(f(g.toWorld(Vec3(i, j, k))));
    }
  }
  return std::make_shared<SampledScalVolData>(g, std::move(s), "test");
}

}  // namespace smurf::testing
