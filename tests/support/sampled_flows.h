#pragma once
// Sampled vector fields the stream tests share.

#include <cmath>
#include <memory>
#include <vector>

#include "smurf/smurf.h"

namespace smurf::testing {

// The "curl" field (-y + 0.1 x z, x, 0.2 + 0.05 y^2) on 33^3 samples over [-2, 2]^3 (spacing
// 0.125): trilinear, so its Jacobian jumps across the cells' faces (the y^2 and x z terms).
inline std::shared_ptr<SampledVectVolData> curlField() {
  Grid grid;
  grid.size = {33, 33, 33};
  grid.spacing = Vec3(4.0 / 32);
  grid.origin = Vec3(-2.0);
  std::vector<float> samples;
  for (int k = 0; k < 33; ++k)
    for (int j = 0; j < 33; ++j)
      for (int i = 0; i < 33; ++i) {
        const Vec3 p = grid.toWorld(Vec3(i, j, k));
        const Vec3 v(-p.y + 0.1 * p.x * p.z, p.x, 0.2 + 0.05 * p.y * p.y);
        samples.insert(samples.end(), {float(v.x), float(v.y), float(v.z)});
      }
  return std::make_shared<SampledVectVolData>(grid, std::move(samples), "curl");
}

// The same field sampled at the nodes of a curvilinear grid: the 33^3 points above moved by
// up to 0.05 (smoothly, so every cell stays a proper hexahedron with curved faces).
inline std::shared_ptr<SampledVectVolData> curvedCurlField() {
  std::vector<Vec3> nodes;
  std::vector<float> samples;
  for (int k = 0; k < 33; ++k)
    for (int j = 0; j < 33; ++j)
      for (int i = 0; i < 33; ++i) {
        const Vec3 q = Vec3(-2.0) + Vec3(i, j, k) * (4.0 / 32);
        const Vec3 p = q + 0.05 * Vec3(std::sin(1.3 * q.y + 0.2), std::sin(1.1 * q.z), std::sin(0.9 * q.x));
        const Vec3 v(-p.y + 0.1 * p.x * p.z, p.x, 0.2 + 0.05 * p.y * p.y);
        nodes.push_back(p);
        samples.insert(samples.end(), {float(v.x), float(v.y), float(v.z)});
      }
  return std::make_shared<SampledVectVolData>(std::array<int, 3>{33, 33, 33}, std::move(nodes), std::move(samples),
                                              "curved curl");
}

}  // namespace smurf::testing
