#pragma once
// Grids and volumes as the volume readers make them (internal).

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "../core/reader_util.h"
#include "smurf/volume/readers.h"

namespace smurf::detail {

// The data size in bytes of a grid of a voxel type (the grid validated, so no overflow).
std::size_t dataBytes(const std::filesystem::path& path, const Grid& g, VoxelType t);
// The volume of these samples, named by the file; a non-finite sample is a FileError.
std::shared_ptr<SampledScalVolData> makeVolume(const std::filesystem::path& path, const Grid& grid,
                                               SampleVector samples);
// `count` voxels of type t and byte order e, as a volume stores them: in their own type for
// the 8- and 16-bit integers and float32, as float for the wider types. From memory at p, or
// from a file at `offset` (read a few MiB at a time, after checking the file holds them).
SampleVector storedSamples(const unsigned char* p, std::size_t count, VoxelType t, Endian e);
// Integer samples that came as float (integer voxels rescaled by whole numbers, as DICOM
// stores CT) in the narrowest of uint8, int8, uint16 and int16 that holds every one of them;
// as they are when one is not a whole number in [-32768, 65535] or no such type holds them all.
SampleVector narrowedIntegers(std::vector<float> samples);
// Samples that came as float from voxels of type t, in t when a volume stores t as it is and
// every sample is a whole number in its range (as they are otherwise).
SampleVector narrowedTo(std::vector<float> samples, VoxelType t);
SampleVector readStoredSamples(const std::filesystem::path& path, std::uintmax_t offset, std::size_t count,
                               VoxelType t, Endian e);
// Sets the grid's spacing and direction from the world steps of the index axes (the columns
// of an index-to-world matrix): a zero or non-finite step is a FileError naming `field`.
// Steps along the positive world axes give exactly the axis-aligned grid (no rounding).
void setAxisSteps(Grid& grid, const Vec3 (&steps)[3], const std::filesystem::path& path, const std::string& field);

// The same index-to-world map with unit direction columns, their lengths moved into the
// spacing (what the formats that store directions and spacings apart write).
Grid withUnitDirections(const Grid& grid);

}  // namespace smurf::detail
