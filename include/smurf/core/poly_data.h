#pragma once
/// @file
/// Points, triangles and polylines with named per-point arrays, as visualization tools take
/// them: VTK XML PolyData (.vtp, which ParaView opens with every array) and PLY (MeshLab,
/// Blender, CloudCompare; arrays as vertex properties). What smurf exports: meshes with their
/// curvature, stream surfaces, curvature lines and strokes (mesh_export.h, line_art.h).

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "smurf/core/vec.h"

namespace smurf {

/// How the VTK XML writers store arrays: ASCII text, base64 inside the XML, or raw bytes in
/// the appended section (the smallest and fastest; what ParaView writes by default).
enum class VtkXmlFormat { Ascii, Binary, Appended };

/// A named array of `components` numbers per point (points.size() * components values).
struct PointArray {
  std::string name;
  int components = 1;
  std::vector<double> values;
};

struct PolyData {
  std::vector<Vec3> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::vector<std::uint32_t>> lines;  ///< polylines through point indices (>= 2 each)
  std::vector<PointArray> pointData;

  /// Adds an array; InvalidArgument when its size is not points.size() * components, the
  /// name is empty, not a plain identifier ([A-Za-z0-9_]) or taken.
  void addArray(std::string name, int components, std::vector<double> values);
  /// The array named `name`, or null.
  const PointArray* array(const std::string& name) const;
  /// InvalidArgument naming the first problem: an index out of range, a line of fewer than
  /// two points, a non-finite point, an array of the wrong size.
  void validate(const std::string& what) const;
};

/// Writes VTK XML PolyData (Points as float64, Polys, Lines, every array as a float64 point
/// array), atomically.
void writeVtp(const PolyData& data, const std::filesystem::path& path, VtkXmlFormat format = VtkXmlFormat::Appended,
              bool compress = true);
/// Reads VTK XML PolyData: points, triangles (polygons fan-split), lines and every point array
/// of a numeric type (as double); one piece or several (their points concatenated); vertices
/// and triangle strips are FileErrors. What writeVtp writes reads back exactly.
PolyData readVtp(const std::filesystem::path& path);
/// Writes PLY (binary little endian, or ASCII): vertices with x, y, z and one double property
/// per array component (name, or name_x/_y/_z for three components, name_0 ... otherwise),
/// triangles as faces, each line segment as an edge (vertex1, vertex2); atomically.
void writePly(const PolyData& data, const std::filesystem::path& path, bool binary = true);
/// By extension: .vtp or .ply (binary).
void writePolyData(const PolyData& data, const std::filesystem::path& path);

}  // namespace smurf
