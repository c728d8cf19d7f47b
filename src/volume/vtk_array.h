#pragma once
// The VTK legacy reader shared by the scalar and vector volumes (internal).

#include <filesystem>
#include <string>
#include <vector>

#include "smurf/core/scalar_types.h"
#include "smurf/volume/grid.h"

namespace smurf::detail {

struct VtkArray {
  Grid grid;                  // STRUCTURED_POINTS: dimensions, spacing, origin
  std::vector<float> values;  // point data, x fastest, 1 or 3 components per point
  std::string name;           // the array's name in the file
  std::vector<float> nodes;   // STRUCTURED_GRID (VECTORS only): 3 coordinates per point
  VoxelType type = VoxelType::Float32;  // the array's type in the file
};

// A POINT_DATA array of a VTK legacy STRUCTURED_POINTS file (or, for VECTORS, a
// STRUCTURED_GRID one with its POINTS) (ASCII or BINARY): `kind` is
// "SCALARS" or "VECTORS", `field` the array's name or empty for the first of that kind.
// FileError naming the file, the field and the problem otherwise (before allocating for a
// header that claims more data than the file holds). Values are returned as read, NaN too.
VtkArray readVtkArray(const std::filesystem::path& path, const std::string& kind, const std::string& field);

}  // namespace smurf::detail
