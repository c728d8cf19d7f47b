// readDicomSeries and dicomSupported (readers.h): the series is read by the GDCM side
// (dicom_gdcm.cpp): in the shared build the module libsmurf_dicom.so next to this library,
// loaded on the first series read, in a static build linked in. Without GDCM at build time,
// readDicomSeries says how to get it.

#include <string>

#include "../core/module_loader.h"
#include "../core/reader_util.h"
#include "dicom_series.h"
#include "grid_util.h"
#include "smurf/core/error.h"
#include "smurf/volume/readers.h"

namespace smurf {
namespace fs = std::filesystem;

bool dicomSupported() {
#ifdef SMURF_HAVE_GDCM
  return true;
#else
  return false;
#endif
}

std::shared_ptr<SampledScalVolData> readDicomSeries(const fs::path& directory) {
#ifdef SMURF_HAVE_GDCM
#ifdef SMURF_DICOM_MODULE
  static const detail::ModuleEntries module = detail::loadModuleBeside(
      reinterpret_cast<const void*>(&dicomSupported), SMURF_DICOM_MODULE, "the DICOM module", {"smurf_dicom_read"});
  if (!module.loaded()) detail::fail(directory, "", module.error);
  const auto read = reinterpret_cast<decltype(&smurf_dicom_read)>(module.entry[0]);
#else
  const auto read = &smurf_dicom_read;
#endif
  detail::DicomStack stack;
  read(directory, stack);
  Grid grid;
  grid.size = stack.size;
  detail::setAxisSteps(grid, stack.steps, directory, "ImageOrientationPatient/PixelSpacing/ImagePositionPatient");
  grid.origin = stack.origin;
  try {
    grid.validate("DICOM series");
  } catch (const InvalidArgument& e) {
    detail::fail(directory, "", e.what());
  }
  // Integer pixels rescaled by whole numbers (CT's intercept -1024) are kept as integers.
  return detail::makeVolume(directory, grid,
                            stack.integers ? detail::narrowedIntegers(std::move(stack.samples)) : SampleVector(std::move(stack.samples)));
#else
  detail::fail(directory, "", "smurf was built without GDCM, so it cannot read DICOM series (Debian: apt-get install "
                              "libgdcm-dev, then configure and build smurf again)");
#endif
}

}  // namespace smurf
