// Rendering and line art in the Python module: pictures come back as (height, width, 3)
// float32 arrays (linear RGB in [0, 1], row 0 at the top), strokes as a LineArt object.

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstring>
#include <memory>
#include <optional>
#include <tuple>

#include "bindings.h"

namespace smurf::python {

namespace {

// The camera of a picture: eye and target when given, else the surface framed from `view`.
Camera makeCamera(const Smurf& surface, std::pair<int, int> size, py::handle view, py::handle up, double fov,
                  py::handle eye, py::handle target) {
  const auto [w, h] = size;
  if (w < 1 || h < 1 || w > 16384 || h > 16384) {
    throw py::value_error("size: expected (width, height) from 1 to 16384, got (" + std::to_string(w) + ", " +
                          std::to_string(h) + ")");
  }
  const Vec3 u = vec3(up, "up");
  if (!eye.is_none()) {
    const Vec3 t = target.is_none() ? surface.bounds().center() : vec3(target, "target");
    return Camera(vec3(eye, "eye"), t, u, fov, w, h);
  }
  return Camera::framing(surface.bounds(), vec3(view, "view"), u, fov, w, h);
}

py::array_t<float> pixels(const Image& image) {
  py::array_t<float> a({py::ssize_t(image.height()), py::ssize_t(image.width()), py::ssize_t(3)});
  std::memcpy(a.mutable_data(), image.data().data(), image.data().size() * sizeof(float));
  return a;
}

Image fromPixels(py::handle value) {
  auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!a || a.ndim() != 3 || a.shape(2) != 3) throw py::value_error("image: expected a (height, width, 3) array");
  Image image(int(a.shape(1)), int(a.shape(0)));
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const float* p = a.data() + (std::size_t(y) * image.width() + x) * 3;
      image.set(x, y, Vec3(p[0], p[1], p[2]));
    }
  }
  return image;
}

// Strokes with the picture size they were drawn for.
struct LineArt {
  std::vector<Stroke> strokes;
  int width = 0, height = 0;
  // What the strokes were drawn from, for tone_error (empty for strokes made otherwise).
  std::shared_ptr<const Smurf> surface;
  std::optional<Camera> camera;
  LineArtOptions options;
};

const char* kindName(StrokeKind k) {
  switch (k) {
    case StrokeKind::Hatching: return "hatching";
    case StrokeKind::Silhouette: return "silhouette";
    case StrokeKind::Boundary: return "boundary";
    case StrokeKind::Suggestive: return "suggestive";
  }
  return "?";
}

const char* kCameraDoc = R"doc(
size: (width, height) in pixels. The camera looks along `view` at the whole surface (its
bounds framed), with `up` upwards and a vertical field of view of `fov` degrees; give `eye`
(and optionally `target`, default the bounds' centre) to place it yourself.)doc";

}  // namespace

void bindDrawing(py::module_& m) {
  m.def("render", [](const Smurf& surface, const std::string& mode, std::pair<int, int> size, py::handle view,
                     py::handle up, double fov, py::handle eye, py::handle target, const std::string& curvature,
                     double limit, bool legend) {
    const Camera camera = makeCamera(surface, size, view, up, fov, eye, target);
    RenderOptions o;
    o.mode = parseRenderMode(mode);
    o.measure = parseCurvatureMeasure(curvature);
    o.curvatureLimit = limit;
    o.legend = legend;
    std::optional<Image> image;
    {
      py::gil_scoped_release release;
      image.emplace(render(surface, camera, o));
    }
    return pixels(*image);
  }, py::arg("surface"), py::arg("mode") = "shaded", py::arg("size") = std::pair<int, int>(512, 512),
     py::arg("view") = py::make_tuple(0.0, 0.0, -1.0), py::arg("up") = py::make_tuple(0.0, 1.0, 0.0),
     py::arg("fov") = 30.0, py::arg("eye") = py::none(), py::arg("target") = py::none(),
     py::arg("curvature") = "mean", py::arg("limit") = 0.0, py::arg("legend") = true,
     (std::string(R"doc(Ray casts a picture of the surface: an (height, width, 3) float32 array.

mode: "shaded", "contour" (the SMURF paper's Fig. 9), "curvature" (mean or Gaussian
curvature, `curvature`, on a diverging scale clipped at `limit`, 0: automatic; with a
legend), "transparent" (every layer).)doc") + kCameraDoc).c_str());

  m.def("write_image", [](py::handle image, const std::filesystem::path& path) { writeImage(fromPixels(image), path); },
        py::arg("image"), py::arg("path"),
        "Writes an (height, width, 3) array in [0, 1] as an image file (PNG, EXR, ... by extension).");

  py::class_<LineArt>(m, "LineArt", R"doc(
Pen-and-ink strokes of a surface, in pixels of the picture they were drawn for (y down).)doc")
      .def("__len__", [](const LineArt& a) { return a.strokes.size(); }, "The number of strokes.")
      .def_readonly("width", &LineArt::width, "The picture's width in pixels.")
      .def_readonly("height", &LineArt::height, "The picture's height in pixels.")
      .def_property_readonly("kinds", [](const LineArt& a) {
        std::vector<std::string> k;
        for (const Stroke& s : a.strokes) k.emplace_back(kindName(s.kind));
        return k;
      }, "Each stroke's kind: hatching, silhouette or boundary.")
      .def("points", [](const LineArt& a, std::size_t i) {
        if (i >= a.strokes.size()) throw py::index_error("stroke " + std::to_string(i) + " of " + std::to_string(a.strokes.size()));
        const auto& p = a.strokes[i].points;
        py::array_t<double> out({py::ssize_t(p.size()), py::ssize_t(2)});
        for (std::size_t k = 0; k < p.size(); ++k) {
          out.mutable_data()[2 * k] = p[k].first;
          out.mutable_data()[2 * k + 1] = p[k].second;
        }
        return out;
      }, py::arg("i"), "Stroke i's points, a (K, 2) array of pixel coordinates.")
      .def("write_svg", [](const LineArt& a, const std::filesystem::path& path, double mmPerPixel, double width) {
        writeSvg(a.strokes, a.width, a.height, path, mmPerPixel, width);
      }, py::arg("path"), py::arg("mm_per_pixel") = 0.25, py::arg("stroke_width") = 0.25,
      "Writes the strokes as a plotter-ready SVG (stroke width in millimetres).")
      .def("tone_error", [](const LineArt& a) {
        if (!a.surface || !a.camera) throw InvalidArgument("LineArt.tone_error: these strokes were not drawn by line_art");
        ToneError e;
        {
          py::gil_scoped_release release;
          e = toneError(*a.surface, *a.camera, a.strokes, a.options);
        }
        py::dict d;
        d["mean_absolute"] = e.meanAbsolute;
        d["bias"] = e.bias;
        d["tiles"] = e.tiles;
        return d;
      }, "How closely the ink follows the tone it was drawn for (smurf::toneError): a dict of the mean\n"
         "absolute error and the bias of the ink of every 16 x 16 pixel tile on the surface against its\n"
         "target, and the number of tiles.")
      .def("write_polylines", [](const LineArt& a, const std::filesystem::path& path) {
        writePolyData(strokePolyData(a.strokes), path);
      }, py::arg("path"),
      "Writes the strokes as 3D polylines on the surface (.vtp or .ply) with the point arrays kind,\n"
      "width, image (pixel x, y) and stroke.")
      .def("rasterize", [](const LineArt& a, double widthPixels) {
        return pixels(rasterize(a.strokes, a.width, a.height, widthPixels));
      }, py::arg("stroke_width") = 1.0, "The strokes drawn on white: an (height, width, 3) float32 array.");

  m.def("line_art", [](const Smurf& surface, std::pair<int, int> size, py::handle view, py::handle up, double fov,
                       py::handle eye, py::handle target, std::size_t strokes, std::uint64_t seed, bool tone, bool toneMatching,
                       py::handle light, bool crossHatching, bool silhouettes, bool boundaries, double fieldScale,
                       double maxTurning, bool suggestive, bool smoothSilhouettes, double minAnisotropy,
                       std::pair<double, double> spacing, std::pair<double, double> toneCurve,
                       const std::string& toneDirection, int drawSmoothing, double minLoop) {
    LineArt art;
    const Camera camera = makeCamera(surface, size, view, up, fov, eye, target);
    LineArtOptions o;
    o.seeds.count = strokes;
    o.seeds.randomSeed = seed;
    if (tone && toneMatching) throw InvalidArgument("line_art: tone and tone_matching: give one of them");
    o.tone.placement = tone           ? HatchPlacement::EvenTone
                       : toneMatching ? HatchPlacement::ToneMatching
                                      : HatchPlacement::LengthRule;
    if (!light.is_none()) o.tone.light = vec3(light, "light");
    o.hatching.crossHatching = crossHatching;
    o.hatching.fieldScale = fieldScale;
    o.hatching.maxTurning = maxTurning;
    o.hatching.minAnisotropy = minAnisotropy;
    o.hatching.drawSmoothing = drawSmoothing;
    o.outlines.silhouettes = silhouettes;
    o.outlines.boundaries = boundaries;
    o.outlines.suggestive = suggestive;
    o.outlines.smoothSilhouettes = smoothSilhouettes;
    o.outlines.minLoopLength = minLoop;
    std::tie(o.tone.even.minSpacing, o.tone.even.maxSpacing) = spacing;
    std::tie(o.tone.even.white, o.tone.even.ceiling) = toneCurve;
    if (toneDirection != "min" && toneDirection != "max") {
      throw InvalidArgument("line_art: tone_direction must be \"min\" or \"max\", got \"" + toneDirection + "\"");
    }
    o.tone.even.family = toneDirection == "max" ? LineFamily::Max : LineFamily::Min;
    {
      py::gil_scoped_release release;
      art.strokes = lineArt(surface, camera, o);
    }
    art.width = camera.width();
    art.height = camera.height();
    art.surface = surface.shared_from_this();
    art.camera = camera;
    art.options = o;
    return art;
  }, py::arg("surface"), py::arg("size") = std::pair<int, int>(800, 800),
     py::arg("view") = py::make_tuple(0.0, 0.0, -1.0), py::arg("up") = py::make_tuple(0.0, 1.0, 0.0),
     py::arg("fov") = 30.0, py::arg("eye") = py::none(), py::arg("target") = py::none(), py::arg("strokes") = 6000,
     py::arg("seed") = 1, py::arg("tone") = false, py::arg("tone_matching") = false, py::arg("light") = py::none(), py::arg("cross_hatching") = true,
     py::arg("silhouettes") = true, py::arg("boundaries") = true,
     py::arg("field_scale") = HatchingOptions{}.fieldScale, py::arg("max_turning") = HatchingOptions{}.maxTurning,
     py::arg("suggestive") = false, py::arg("smooth_silhouettes") = true, py::arg("min_anisotropy") = 0.0,
     py::arg("spacing") = std::pair(EvenToneOptions{}.minSpacing, EvenToneOptions{}.maxSpacing),
     py::arg("tone_curve") = std::pair(EvenToneOptions{}.white, EvenToneOptions{}.ceiling),
     py::arg("tone_direction") = "min", py::arg("draw_smoothing") = HatchingOptions{}.drawSmoothing,
     py::arg("min_loop") = OutlineOptions{}.minLoopLength,
     (std::string(R"doc(Line art of any surface: hatching along lines of curvature, silhouettes and boundaries,
hidden parts removed (Rossl & Kobbelt 2000). Returns a LineArt.

strokes: hatching strokes asked for; seed: their random placement; tone: tone-driven hatching
(long strokes evenly spaced in the picture, closer where darker, cross-hatched where one layer
cannot reach the shading, none in the highlights) instead of the paper's length rule;
tone_matching: the paper's strokes cut where the ink already matches the shading; light:
direction towards the light (default a headlight); field_scale: the pixels at which the
curvature field strokes follow is smoothed (meshes, iso-surfaces of sampled volumes; < 0:
twice the stroke spacing, with tone 24; 0: the estimator's own field);
max_turning: degrees a stroke half may turn before it ends; suggestive: suggestive contours
too (DeCarlo et al. 2003), strokes of kind "suggestive"; smooth_silhouettes: meshes,
silhouettes as the smooth zero set of the interpolated n . v (False: along mesh edges);
min_anisotropy: strokes end where |k1 - k2| < min_anisotropy (|k1| + |k2|); min_loop: outlines
that close on themselves and are shorter than this many pixels are left out (specks of noise; 0:
none); draw_smoothing:
meshes with tone, passes of Taubin's smoothing of the copy the strokes are traced and drawn on
(hidden parts found on the mesh; 0: none; -1: from the view, none for coarse meshes); spacing: with
tone, the closest and the widest spacing of one layer's strokes in pixels; tone_curve: with
tone, (white, ceiling): paper white up to darkness white, the ink rising to ceiling at 1;
tone_direction: with tone, the principal direction the strokes follow, "min" (along the form)
or "max" (across it); the crossing layer takes the other.)doc") + kCameraDoc).c_str());
}

}  // namespace smurf::python
