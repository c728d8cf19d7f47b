#pragma once
/// @file
/// Triangle mesh files: OBJ, PLY (ASCII, binary little and big endian, any extra vertex
/// properties), OFF, STL (ASCII and binary), read into validated triangles.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "smurf/core/vec.h"

namespace smurf {

/// Vertices and triangles, counter-clockwise seen from outside (smurf's outward normals).
struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

/// What the reader found and repaired. Unusable input (a non-finite coordinate, an index out
/// of range, a face with fewer than 3 vertices, a truncated or malformed file) is a
/// FileError naming the file and the first bad element instead.
struct MeshReport {
  std::size_t vertices = 0;               ///< in the file
  std::size_t faces = 0;                  ///< polygons in the file
  std::size_t polygonsTriangulated = 0;   ///< faces with more than 3 vertices (fan split)
  std::size_t degenerateFaces = 0;        ///< zero area or a repeated vertex: removed
  std::size_t duplicateFaces = 0;         ///< same vertex set as an earlier face: removed
  std::size_t nonManifoldEdges = 0;       ///< edges shared by more than two triangles: kept
  std::size_t nonManifoldVertices = 0;    ///< vertices whose faces form several fans: kept
  std::size_t isolatedVertices = 0;       ///< used by no triangle: kept, unused
  std::size_t boundaryLoops = 0;          ///< closed chains of boundary edges (holes)
  std::size_t weldedVertices = 0;         ///< STL: corners merged into shared vertices
  bool orientationFlipped = false;        ///< faces reversed to point out (PolySmurf)
  /// One line per non-zero count, e.g. "2 degenerate faces removed".
  std::string summary() const;
};

/// Reads a mesh by its extension (.obj, .ply, .off, .stl, .vtp: VTK XML PolyData's polygons),
/// triangulates polygons, removes degenerate and duplicate faces and counts the other defects
/// into `report`.
TriangleMesh readMesh(const std::filesystem::path& path, MeshReport& report);

/// Validates and repairs triangles made in code the same way (name is used in messages).
TriangleMesh validateMesh(std::vector<Vec3> positions,
                          const std::vector<std::vector<std::uint32_t>>& polygons,
                          const std::string& name, MeshReport& report);
/// The same for triangles (no polygon to triangulate).
TriangleMesh validateMesh(std::vector<Vec3> positions, const std::vector<std::array<std::uint32_t, 3>>& triangles,
                          const std::string& name, MeshReport& report);

}  // namespace smurf
