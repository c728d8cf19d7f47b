#pragma once
// Between readDicomSeries (dicom.cpp, in libsmurf_volume) and its GDCM side (dicom_gdcm.cpp,
// the module libsmurf_dicom.so in the shared build, linked in otherwise) (internal).

#include <array>
#include <filesystem>
#include <vector>

#include "smurf/core/vec.h"

namespace smurf::detail {

// A folder's slices in order, as one stack: sizes (columns, rows, slices), the world step of
// each index axis, the first slice's position, the voxels (x fastest) and whether every slice
// held integer pixels (rescaled or not).
struct DicomStack {
  std::array<int, 3> size{};
  Vec3 steps[3] = {Vec3(0.0), Vec3(0.0), Vec3(0.0)};
  Vec3 origin{0.0};
  std::vector<float> samples;
  bool integers = false;
};

}  // namespace smurf::detail

extern "C" {
// The DICOM series of `directory` (every file checked, decoded by GDCM in a child process; a
// FileError naming the file and the field otherwise).
void smurf_dicom_read(const std::filesystem::path& directory, smurf::detail::DicomStack& out);
}
