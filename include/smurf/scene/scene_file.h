#pragma once
/// @file
/// JSON scene files: surfaces of every type, their materials, camera, lights, render mode.
///
/// ```json
/// {
///   "surfaces": [
///     {"id": "lobster", "type": "volume", "file": "lobster.raw",
///      "raw": "301x324x56:uint8:little:1,1,1.4", "iso": [50, 90], "kernel": "trilinear",
///      "material": {"color": [0.9, 0.8, 0.7], "opacity": 0.6, "modulation": "maxabs",
///                   "curvatureScale": 0.2}},
///     {"id": "clip", "type": "analytic", "name": "sphere", "center": [150, 160, 40],
///      "radius": 60, "material": {"color": [0.3, 0.5, 0.9], "opacity": 0.25}}
///   ],
///   "camera": {"view": [0, 0, 1], "up": [0, -1, 0], "fov": 30, "size": [640, 480]},
///   "lights": [{"direction": [-1, -1, -1], "intensity": 0.8}],
///   "render": {"mode": "transparent", "background": [1, 1, 1]}
/// }
/// ```
///
/// Surface types: "volume" (file .nrrd/.nhdr/.nii/.nii.gz/.hdr/.mha/.mhd/.vtk/.vti, a DICOM
/// series' folder, an OpenVDB .vdb grid (kept sparse; "grid" names one of a file of several),
/// or a raw file with "raw"; "frame" picks a volume of a NIfTI time series; "iso" one value
/// or a list of stacked iso-values sharing the volume; "kernel"; "orientation" "density" or
/// "level-set" for distance fields, by default level-set for an OpenVDB level set and density
/// otherwise),
/// "analytic" (a ready-made AnaSmurf by "name" with its parameters: sphere center/radius,
/// ellipsoid axes, torus R/r, cylinder radius/halfLength, plane and saddle halfSize,
/// tanglecube, parametric-sphere center/radius, parametric-torus R/r, enneper extent), "mesh"
/// (file .ply/.obj/.off/.stl, "weighting" angle or area for the vertex normals, "robust"
/// false for Embree's faster default traversal (PolyOptions::robust), "bvh" low or medium for
/// Embree's BVH builder (PolyOptions::bvhQuality, default medium), placed by "scale" and
/// "translate"), "stream" (a built-in "flow" or a VTK vectors "field" file
/// .vtk/.vti/.vts, a "seed" polyline, the integration "time", optional "seeds", "timeStep" and
/// "refine"; docs/scenes.md). The camera either gives "eye" and "target" or a "view" direction
/// from which it frames the whole scene. Relative file names are relative to the scene file.
///
/// Errors (unknown keys, wrong types, missing files, bad values) are FileErrors naming the
/// scene file and the JSON path of the problem, e.g. `scene.json: surfaces[1].iso: expected a
/// number or an array of numbers`.

#include <filesystem>
#include <memory>
#include <optional>

#include "smurf/render/camera.h"
#include "smurf/render/renderer.h"
#include "smurf/core/smurf_set.h"

namespace smurf {

/// What a scene file describes: the surfaces (member i has material i), the camera, and the
/// render options (mode, materials, lights, background).
struct Scene {
  std::shared_ptr<SmurfSet> surfaces;
  std::optional<Camera> camera;  ///< always set by loadScene
  RenderOptions options;
};

/// Reads a scene file. Throws FileError as described above.
Scene loadScene(const std::filesystem::path& file);

}  // namespace smurf
