#pragma once
/// @file
/// Ray-casting renderers that work on any Smurf through its public interface.

#include <functional>
#include <string>
#include <vector>

#include "smurf/core/smurf.h"
#include "smurf/render/camera.h"
#include "smurf/render/image.h"
#include "smurf/render/parallel.h"

namespace smurf {

/// What a rendered pixel shows.
enum class RenderMode {
  Contour,    ///< SMURF paper Fig. 9: 1 - (-dir . n) where -dir . n < contourThreshold, else 0
  Shaded,     ///< diffuse headlight shading of the first hit, both sides lit
  Curvature,  ///< Gaussian or mean curvature of the first hit on a diverging colour scale
  /// Every hit of the full hit list, composited front to back with the materials' colours
  /// and opacities (Hit::member picks the material: a SmurfSet's members in order).
  Transparent,
};

/// How a material's opacity follows the surface's curvature in Transparent mode (after
/// Interrante's and Kindlmann's use of curvature to show shape through transparent layers).
enum class OpacityModulation {
  None,        ///< constant opacity
  MaxAbsCurvature,  ///< opacity * min(1, max(|k1|, |k2|) / curvatureScale)
  ShapeIndex,  ///< opacity * |S|, S = (2/pi) atan((k1 + k2) / (k1 - k2)): opaque on caps
               ///< and cups, clear on saddles
};

/// Colour and opacity of one surface (or one member of a SmurfSet) in Transparent mode.
struct Material {
  Vec3 color{0.85, 0.8, 0.7};
  double opacity = 0.5;  ///< in [0, 1]
  OpacityModulation modulation = OpacityModulation::None;
  double curvatureScale = 1.0;  ///< 1 / world length, for MaxAbsCurvature
};

/// Which curvature the Curvature mode shows.
enum class CurvatureMeasure { Gaussian, Mean };

/// A directional light (world space, pointing from the light into the scene).
struct Light {
  Vec3 direction{0.0, 0.0, -1.0};
  double intensity = 1.0;
};

struct RenderOptions {
  RenderMode mode = RenderMode::Shaded;
  CurvatureMeasure measure = CurvatureMeasure::Mean;
  /// Contour mode: pixels whose |dir . n| is below this are drawn (the paper uses 0.6).
  double contourThreshold = 0.6;
  /// Curvature mode: the value shown as full colour; 0 picks the 98th percentile of |value|
  /// over the image, so that a few extreme pixels do not wash out the rest.
  double curvatureLimit = 0.0;
  /// Curvature mode: draw the colour bar with its labels.
  bool legend = true;
  Vec3 background{1.0, 1.0, 1.0};
  Vec3 surfaceColor{0.85, 0.8, 0.7};
  /// Shaded and contour modes: the surface's colour at a point, instead of surfaceColor
  /// (contour mode then draws its ink over this colour instead of the background); e.g. a
  /// stream surface coloured by time. Called from the worker threads: must be thread-safe.
  std::function<Vec3(const SmurfPoint&)> colorOf;
  /// Shaded and transparent modes: directional lights, two-sided diffuse; empty means a
  /// headlight (a light at the eye).
  std::vector<Light> lights;
  /// Transparent mode: one material per member (index = Hit::member); missing entries use
  /// the last one (or the default Material when empty).
  std::vector<Material> materials;
  ParallelOptions parallel{};
};

/// Parses "contour", "shaded", "curvature", "transparent" (for tools and scene files); throws
/// InvalidArgument listing the accepted names.
RenderMode parseRenderMode(const std::string& name);
/// Parses "gaussian" or "mean".
CurvatureMeasure parseCurvatureMeasure(const std::string& name);

/// Renders `surface` as seen by `camera`. One primary ray per pixel; each pixel asks only
/// for what its mode needs (contour and shaded modes never compute curvature).
Image render(const Smurf& surface, const Camera& camera, const RenderOptions& options = {});

}  // namespace smurf
