#pragma once
/// @file
/// Meshes made in code whose exact normals and curvatures are known: the test and benchmark
/// surfaces of the mesh curvature estimators, for users testing their own algorithms too.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "smurf/core/curvature.h"
#include "smurf/mesh/mesh_io.h"

namespace smurf {

/// A triangulated surface with its exact differential geometry at every vertex (vertices lie
/// exactly on the surface; faces are counter-clockwise seen from outside / above).
struct ReferenceMesh {
  std::string name;                  ///< e.g. "torus 64x32 jitter 0.3"
  TriangleMesh mesh;
  std::vector<Vec3> normal;          ///< exact unit outward normals
  std::vector<Curvature> curvature;  ///< exact principal curvatures and directions
  double maxAbsCurvature = 0.0;      ///< max over the vertices of max(|k1|, |k2|)
};

/// One step of midpoint subdivision: every triangle into four, each edge's midpoint shared by
/// its two faces (the winding is kept). `project` moves the new midpoints (e.g. onto a
/// sphere); empty keeps them on the flat faces.
TriangleMesh subdivide(const TriangleMesh& mesh, const std::function<Vec3(const Vec3&)>& project = {});

/// Reference surfaces. `jitter` moves every vertex tangentially by up to that fraction of the
/// mesh's spacing, in a random direction, and puts it back onto the surface (irregular
/// meshes: 0.3 is what the benchmarks use); `seed` makes it repeatable on every platform.
namespace reference {

/// The icosahedron subdivided `level` times, projected onto the sphere of radius `radius`
/// (12 vertices of valence 5, all others valence 6).
ReferenceMesh icosphere(int level, double radius = 1.0, double jitter = 0.0, std::uint64_t seed = 1);
/// The icosphere of `level` mapped onto the ellipsoid with semi-axes `radii`.
ReferenceMesh ellipsoid(int level, const Vec3& radii = Vec3(1, 2, 3), double jitter = 0.0,
                        std::uint64_t seed = 1);
/// The torus with radii R > r around the z axis on an nu x nv grid of its angles.
ReferenceMesh torus(int nu, int nv, double R = 2.0, double r = 1.0, double jitter = 0.0,
                    std::uint64_t seed = 1);
/// The saddle z = (x^2 - y^2) / 2 over [-halfWidth, halfWidth]^2 on an n x n grid (an open
/// surface: its boundary vertices are flagged by the estimators).
ReferenceMesh saddle(int n, double halfWidth = 1.0, double jitter = 0.0, std::uint64_t seed = 1);

}  // namespace reference
}  // namespace smurf
