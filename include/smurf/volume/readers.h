#pragma once
/// @file
/// Readers and writers of volume data: scalar volumes (NRRD, plain raw, VTK legacy
/// STRUCTURED_POINTS) and vector fields (VTK legacy STRUCTURED_POINTS / STRUCTURED_GRID,
/// PLOT3D). They make the data types of scal_vol_data.h and vect_vol_data.h, which know
/// nothing of files.
///
/// Every reader checks the header against the file before it allocates: a size product
/// that overflows, a file shorter or longer than the header says, an unknown type or
/// encoding are FileErrors naming the file, the field and the problem.

#include <filesystem>
#include <memory>
#include <string>

#include "smurf/volume/scal_vol_data.h"
#include "smurf/volume/vect_vol_data.h"

namespace smurf {

enum class VoxelType { UInt8, Int8, Int16, UInt16, Int32, UInt32, Float32, Float64 };
enum class Endian { Little, Big };

/// Bytes per voxel of a type.
std::size_t voxelBytes(VoxelType t);
/// "uint8", "int16", "uint16", "float32", ... (also NRRD's and VTK's spellings: "uchar",
/// "unsigned short", "float", "double", ...); throws InvalidArgument.
VoxelType parseVoxelType(const std::string& name);

/// The layout of a headerless raw file.
struct RawFormat {
  Grid grid;
  VoxelType type = VoxelType::UInt8;
  Endian endian = Endian::Little;
  std::size_t headerBytes = 0;  ///< bytes to skip before the data
};

/// Parses the command-line form "SXxSYxSZ:TYPE[:ENDIAN][:DX,DY,DZ]", e.g.
/// "301x324x56:uint8:little:1,1,1.4"; throws InvalidArgument naming the part that is wrong.
RawFormat parseRawFormat(const std::string& spec);

/// A raw file with the given layout; its size must be exactly headerBytes + the data.
std::shared_ptr<SampledScalVolData> readRaw(const std::filesystem::path& path, const RawFormat& format);

/// A NRRD file (attached or detached header; encodings raw and gzip; fields dimension,
/// type, sizes, endian, encoding, spacings or space directions (axis-aligned), space origin,
/// byte skip, data file / datafile).
std::shared_ptr<SampledScalVolData> readNrrd(const std::filesystem::path& path);

/// A VTK legacy file with DATASET STRUCTURED_POINTS and POINT_DATA SCALARS (ASCII or
/// BINARY). `field` picks a SCALARS array by name; empty takes the first.
std::shared_ptr<SampledScalVolData> readVtkScalars(const std::filesystem::path& path,
                                            const std::string& field = "");

/// By extension: .nrrd / .nhdr, .vtk; raw files need readRaw.
std::shared_ptr<SampledScalVolData> readVolume(const std::filesystem::path& path);

/// Writes a NRRD file (attached header, raw encoding, float32, little endian), atomically
/// (temporary name, then rename). For tests, tools and round trips.
void writeNrrd(const SampledScalVolData& volume, const std::filesystem::path& path);

/// The VECTORS array `field` (empty: the first) of a VTK legacy STRUCTURED_POINTS or
/// STRUCTURED_GRID (curvilinear) file, ASCII or BINARY. FileError naming the file, the field
/// and the problem otherwise.
std::shared_ptr<SampledVectVolData> readVtkVectors(const std::filesystem::path& path,
                                                   const std::string& field = "");
/// A PLOT3D whole-grid pair: `xyz` holds ni nj nk (int32) then x, y, z of every point
/// (float32), `q` holds ni nj nk, the four floats mach, alpha, reynolds, time, then density,
/// x/y/z momentum and energy of every point; single block, 3D, no iblank, no Fortran record
/// markers, either byte order (detected from the dimensions); up to 4 KiB of zero padding
/// after the data is accepted. The velocity is momentum / density. FileError naming the file
/// and the field otherwise (sizes are checked against the files before anything is
/// allocated).
std::shared_ptr<SampledVectVolData> readPlot3d(const std::filesystem::path& xyz, const std::filesystem::path& q);
/// Writes vector data on a regular grid as a BINARY VTK legacy STRUCTURED_POINTS file with
/// one VECTORS array named "velocity" (whole or not at all); InvalidArgument for a
/// curvilinear grid.
void writeVtkVectors(const SampledVectVolData& field, const std::filesystem::path& path);

}  // namespace smurf
