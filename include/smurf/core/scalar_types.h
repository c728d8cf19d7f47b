#pragma once
/// @file
/// The numeric types binary files store, and their byte orders.

#include <cstddef>
#include <string>

namespace smurf {

enum class VoxelType { UInt8, Int8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };
enum class Endian { Little, Big };

/// Bytes per voxel of a type.
std::size_t voxelBytes(VoxelType t);
/// "uint8", "int16", "uint16", "float32", ... (also NRRD's and VTK's spellings: "uchar",
/// "unsigned short", "float", "double", ...); throws InvalidArgument.
VoxelType parseVoxelType(const std::string& name);
/// "uint8", "int8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "float32" or
/// "float64".
const char* voxelTypeName(VoxelType t);

}  // namespace smurf
