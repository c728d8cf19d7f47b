// The `smurf` command-line tool.

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <new>
#include <sstream>
#include <tuple>

#include "smurf/smurf.h"

namespace {

using smurf::Vec3;

// A mistake in the command line (an option's value, a missing or contradictory option): exit
// code 2, as for CLI11's own parse errors. Every other error (a file, the library's work) exits
// with 1.
struct UsageError : smurf::InvalidArgument {
  using smurf::InvalidArgument::InvalidArgument;
};

// A library lookup of an option's value (a name, a layout): its InvalidArgument is the command
// line's mistake.
template <class Lookup>
auto fromOption(const Lookup& lookup) -> decltype(lookup()) {
  try {
    return lookup();
  } catch (const UsageError&) {
    throw;
  } catch (const smurf::InvalidArgument& e) {
    throw UsageError(e.what());
  }
}

// "x,y,z" -> Vec3, for CLI11 options.
Vec3 parseVec3(const std::string& text, const std::string& option) {
  std::istringstream s(text);
  Vec3 v;
  char c1 = 0, c2 = 0;
  if (!(s >> v.x >> c1 >> v.y >> c2 >> v.z) || c1 != ',' || c2 != ',' || !s.eof() ||
      !smurf::isFinite(v)) {
    throw UsageError(option + ": expected three finite numbers 'x,y,z', got '" + text + "'");
  }
  return v;
}

// "a,b" -> (a, b), both finite.
std::pair<double, double> parsePair(const std::string& text, const std::string& option) {
  std::istringstream s(text);
  double a = 0.0, b = 0.0;
  char c = 0;
  if (!(s >> a >> c >> b) || c != ',' || !s.eof() || !std::isfinite(a) || !std::isfinite(b)) {
    throw UsageError(option + ": expected two finite numbers 'a,b', got '" + text + "'");
  }
  return {a, b};
}

// "WxH" -> (W, H).
std::pair<int, int> parseSize(const std::string& text) {
  std::istringstream s(text);
  int w = 0, h = 0;
  char x = 0;
  if (!(s >> w >> x >> h) || x != 'x' || !s.eof() || w < 1 || h < 1 || w > 16384 || h > 16384) {
    throw UsageError("--size: expected WIDTHxHEIGHT between 1x1 and 16384x16384, got '" + text + "'");
  }
  return {w, h};
}

// The surface a subcommand works on: a built-in analytic surface, a volume's iso-surface, a
// mesh or a stream surface (render and lineart share these options).
struct SurfaceArgs {
  std::string surface = "torus";
  std::string volume, raw, grid, kernel = "trilinear", orientation, mesh;
  int frame = -1;
  std::string stream, seed;
  double time = 1.0;
  int seeds = 32;
  bool noRefine = false;
  double iso = std::numeric_limits<double>::quiet_NaN();
  bool surfaceGiven = false;
};

struct RenderArgs {
  SurfaceArgs in;
  std::string mode = "shaded";
  std::string measure = "mean";
  std::string size = "800x600";
  std::string view = "-1,-1.3,-0.9";
  std::string up = "0,0,1";
  std::string eye, target;
  double fov = 30.0;
  double limit = 0.0;
  int threads = 0;
  bool noProgress = false;
  bool noLegend = false;
  bool timing = false;
  std::string output;
  std::string scene;
};

// "x,y,z:x,y,z[:...]" -> the points of a seed polyline.
std::vector<Vec3> parseSeed(const std::string& text, const std::string& option) {
  std::vector<Vec3> points;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(':', start), text.size());
    points.push_back(parseVec3(text.substr(start, end - start), option));
    start = end + 1;
  }
  if (points.size() < 2) throw UsageError(option + ": expected at least two points 'x,y,z:x,y,z', got '" + text + "'");
  return points;
}

// Adds the SurfaceArgs options to `cmd`; `seedCurve` names the stream surface's seed curve
// option ("--seed" for render; lineart's --seed is its random seed).
CLI::Option* addSurfaceOptions(CLI::App* cmd, SurfaceArgs& a, const std::string& seedCurve) {
  auto* surface = cmd->add_option("-s,--surface", a.surface, "Built-in analytic surface (see 'smurf surfaces')")
                      ->capture_default_str();
  cmd->add_option("--volume", a.volume,
                  "The iso-surface of a volume instead: a .nrrd/.nhdr, .nii/.nii.gz/.hdr, .mha/.mhd, .vtk or .vti file, a DICOM\n"
                  "series' folder, an OpenVDB grid (.vdb, kept sparse) or a raw file with --raw");
  cmd->add_option("--grid", a.grid, "The grid of a .vdb --volume that holds several scalar grids, by name");
  cmd->add_option("--frame", a.frame, "The volume of a NIfTI time series --volume, from 0")->check(CLI::Range(0, 1 << 20));
  cmd->add_option("--mesh", a.mesh, "A triangle mesh instead: .ply, .obj, .off, .stl or .vtp");
  cmd->add_option("--stream", a.stream,
                  "Stream surface of a flow: a VTK vectors file (.vtk, .vti, .vts) or a built-in flow (abc, lorenz,\n"
                  "saddle, screw), with " + seedCurve + ", --time and --seeds");
  cmd->add_option(seedCurve, a.seed, "Seed polyline of --stream: x,y,z:x,y,z[:x,y,z...]");
  cmd->add_option("--time", a.time, "Integration time of --stream")->capture_default_str();
  cmd->add_option("--seeds", a.seeds, "Streamlines started on the seed curve of --stream (2 to 100000, as in scene files)")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  cmd->add_flag("--no-refine", a.noRefine, "--stream: use the pre-integrated mesh's hits (faster)");
  cmd->add_option("--raw", a.raw,
                  "Layout of a raw --volume: SXxSYxSZ:TYPE[:little|big][:DX,DY,DZ], e.g. "
                  "301x324x56:uint8:little:1,1,1.4");
  cmd->add_option("--iso", a.iso, "Iso-value of the --volume surface (inside is above it)");
  cmd->add_option("--kernel", a.kernel, "Reconstruction of the --volume")
      ->check(CLI::IsMember({"trilinear", "catmull-rom", "bspline", "bspline-interp"}))
      ->capture_default_str();
  cmd->add_option("--orientation", a.orientation,
                  "Which side of the --volume's iso-surface is inside: density (above the iso-value) "
                  "or level-set (below it: signed distance fields, level sets); default: level-set for an\n"
                  "OpenVDB level set, else density")
      ->check(CLI::IsMember({"density", "level-set"}));
  return surface;
}

// An output file's path, checked before any work is done for it: not a folder, in a folder
// that exists (the writers themselves refuse these too, but only after the work).
void checkOutputFile(const std::string& path, const std::string& option) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw smurf::FileError("'" + path + "' (" + option + "): is a directory, not a file");
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    throw smurf::FileError("'" + path + "' (" + option + "): the folder '" + parent.string() + "' does not exist");
  }
}

// -j / --threads: 0 (all cores), else the cap on every parallel loop of the command (the
// library's and Embree's builds alike, through setMaxThreads), so that -j 1 is one thread.
void useThreads(int threads) {
  if (threads < 0 || threads > 4096) {
    throw UsageError("--threads: expected 0 (all cores) to 4096, got " + std::to_string(threads));
  }
  smurf::setMaxThreads(threads);
}

// --timing: the seconds of a command's phases, printed on stderr as one line
// "seconds: surface 0.12, render 0.34, output 0.05" (bench/thread_scaling_bench reads it).
class PhaseTimer {
 public:
  explicit PhaseTimer(bool on) : on_(on) {}
  // Ends the phase running since the last mark (or since the timer was made) as `name`.
  void mark(const char* name) {
    const auto now = std::chrono::steady_clock::now();
    line_ += (line_.empty() ? "seconds: " : ", ") + std::string(name) + " " +
             std::to_string(std::chrono::duration<double>(now - last_).count());
    last_ = now;
  }
  // Prints the line (once the command has succeeded).
  void print() const {
    if (on_) std::cerr << line_ << '\n';
  }

 private:
  bool on_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  std::string line_;
};

std::shared_ptr<smurf::Smurf> makeSurface(const SurfaceArgs& a, const std::string& seedCurve) {
  const int inputs = !a.mesh.empty() + !a.volume.empty() + !a.stream.empty();
  if (inputs > 1) throw UsageError("give one of --mesh, --volume and --stream");
  if (!a.stream.empty()) {
    if (a.seed.empty()) throw UsageError("--stream needs " + seedCurve + " x,y,z:x,y,z");
    const std::vector<Vec3> seed = parseSeed(a.seed, seedCurve);  // before the field is read
    const bool file = a.stream.find('.') != std::string::npos || a.stream.find('/') != std::string::npos;
    std::shared_ptr<const smurf::VectVolData> field;
    if (file) field = smurf::readVectorField(a.stream);
    else field = fromOption([&] { return smurf::VectVolData::builtin(a.stream); });
    smurf::StreamSmurfOptions o;
    o.surface.maxTime = a.time;
    o.surface.seeds = a.seeds;
    o.refineHits = !a.noRefine;
    return smurf::StreamSmurf::create(field, smurf::SeedCurve::polyline(seed), o);
  }
  if (!a.mesh.empty()) return smurf::PolySmurf::load(a.mesh);
  if (a.volume.empty()) return fromOption([&] { return smurf::AnaSmurf::builtin(a.surface); });
  if (std::isnan(a.iso)) throw UsageError("--volume needs --iso VALUE");
  if (!a.raw.empty() && (!a.grid.empty() || a.frame >= 0)) throw UsageError("--grid and --frame do not apply to a --raw volume");
  std::shared_ptr<const smurf::ScalVolData> volume;
  if (!a.raw.empty()) volume = smurf::readRaw(a.volume, fromOption([&] { return smurf::parseRawFormat(a.raw); }));
  else volume = smurf::readScalarField(a.volume, smurf::VolumeSelection{a.grid, a.frame});
  smurf::IsoOptions options;
  options.kernel = fromOption([&] { return smurf::parseKernel(a.kernel); });
  options.orientation = a.orientation.empty() ? smurf::naturalOrientation(*volume)
                                              : fromOption([&] { return smurf::parseIsoOrientation(a.orientation); });
  return smurf::IsoSmurf::create(volume, a.iso, options);
}

int runScene(const RenderArgs& a) {
  if (a.in.surfaceGiven || !a.in.volume.empty() || !a.in.mesh.empty() || !a.in.stream.empty()) {
    throw UsageError("give either a scene file or --surface / --volume, not both");
  }
  useThreads(a.threads);
  checkOutputFile(a.output, "--output");
  PhaseTimer timer(a.timing);
  smurf::Scene scene = smurf::loadScene(a.scene);
  scene.options.parallel.threads = a.threads;
  scene.options.parallel.progress = !a.noProgress;
  scene.options.parallel.label = "smurf render";
  scene.options.legend = !a.noLegend;
  timer.mark("surface");
  const smurf::Image image = smurf::render(*scene.surfaces, *scene.camera, scene.options);
  timer.mark("render");
  smurf::writeImage(image, a.output);
  timer.mark("output");
  timer.print();
  return 0;
}

int runRender(const RenderArgs& a) {
  if (!a.scene.empty()) return runScene(a);
  // The command line first, then the work.
  const auto [w, h] = parseSize(a.size);
  const Vec3 up = parseVec3(a.up, "--up");
  const bool placed = !a.eye.empty() || !a.target.empty();
  if (placed && (a.eye.empty() || a.target.empty())) {
    throw UsageError("--eye and --target go together (or use --view to frame the surface)");
  }
  const Vec3 view = placed ? Vec3(0.0) : parseVec3(a.view, "--view");
  useThreads(a.threads);
  checkOutputFile(a.output, "--output");
  PhaseTimer timer(a.timing);
  auto surface = makeSurface(a.in, "--seed");
  std::optional<smurf::Camera> camera;
  if (placed) {
    camera.emplace(parseVec3(a.eye, "--eye"), parseVec3(a.target, "--target"), up, a.fov, w, h);
  } else {
    camera = smurf::Camera::framing(surface->bounds(), view, up, a.fov, w, h);
  }
  smurf::RenderOptions options;
  options.mode = smurf::parseRenderMode(a.mode);
  options.measure = smurf::parseCurvatureMeasure(a.measure);
  options.curvatureLimit = a.limit;
  options.legend = !a.noLegend;
  options.parallel.threads = a.threads;
  options.parallel.progress = !a.noProgress;
  options.parallel.label = "smurf render";
  if (!a.in.stream.empty()) {
    // A stream surface is coloured by its integration time (dark blue at the seed curve).
    options.colorOf = [s = surface.get(), T = a.in.time](const smurf::SmurfPoint& p) {
      return 0.35 + 0.65 * smurf::sequentialColor((*s->parametersOf(p))[1] / T);
    };
  }
  timer.mark("surface");
  const smurf::Image image = smurf::render(*surface, *camera, options);
  timer.mark("render");
  smurf::writeImage(image, a.output);
  timer.mark("output");
  timer.print();
  return 0;
}

// A file name's extension in lower case (".stl").
std::string lowercaseExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  return ext;
}

struct CurvatureArgs {
  std::string mesh, method = "jet", output;
  bool timing = false, keepWinding = false, areaWeights = false;
  int threads = 0;
};

// `smurf curvature`: per-vertex curvature of a mesh file to CSV, VTK XML PolyData or PLY.
int runCurvature(const CurvatureArgs& a) {
  const smurf::CurvatureMethod method = fromOption([&] { return smurf::parseCurvatureMethod(a.method); });
  useThreads(a.threads);
  checkOutputFile(a.output, "--output");
  PhaseTimer timer(a.timing);
  smurf::MeshReport report;
  smurf::TriangleMesh mesh = smurf::readMesh(a.mesh, report);
  if (mesh.triangles.empty()) throw smurf::FileError("'" + a.mesh + "': no usable triangles");
  timer.mark("mesh");
  if (!a.keepWinding) report.orientationFlipped = smurf::orientOutward(mesh);
  // The topology first: the normals take each vertex's faces from it (on several threads they
  // would otherwise list them again).
  const smurf::MeshTopology topology(mesh);
  const auto normals = smurf::vertexNormals(mesh, topology, a.areaWeights ? smurf::NormalWeighting::Area
                                                                          : smurf::NormalWeighting::Angle);
  const smurf::MeshCurvature curvature = smurf::estimateCurvature(mesh, topology, normals, method);
  timer.mark("curvature");
  const std::string ext = lowercaseExtension(a.output);
  if (ext == ".vtp" || ext == ".ply") smurf::writePolyData(smurf::curvaturePolyData(mesh, curvature), a.output);
  else smurf::writeCurvatureCsv(curvature, a.output);
  timer.mark("output");
  std::istringstream notes(report.summary());
  for (std::string line; std::getline(notes, line);) {
    if (!line.empty()) std::cerr << "smurf: note: " << a.mesh << ": " << line << '\n';
  }
  const auto undefined = std::count(curvature.defined.begin(), curvature.defined.end(), false);
  if (undefined > 0) {
    std::cerr << "smurf: warning: " << undefined << " isolated vertices have no curvature (written as nan)\n";
  }
  timer.print();
  return 0;
}

// The output of an export: .vtp or .ply, checked before the work that fills it.
void checkPolyDataOutput(const std::string& path, const std::string& option) {
  const std::string ext = lowercaseExtension(path);
  if (ext != ".vtp" && ext != ".ply") {
    throw UsageError(option + ": '" + path + "' is not a .vtp (VTK XML PolyData) or .ply file");
  }
}

struct ExportArgs {
  SurfaceArgs in;
  std::string meshFile, output;
  int threads = 0;
};

// `smurf export`: a stream surface or a mesh with its curvature (and a stream surface's s, t)
// as VTK XML PolyData or PLY.
int runExport(const ExportArgs& a) {
  SurfaceArgs in = a.in;
  if (!a.meshFile.empty()) {
    if (!in.mesh.empty()) throw UsageError("give the mesh file once (as the argument or --mesh)");
    in.mesh = a.meshFile;
  }
  if (!in.volume.empty() || in.surfaceGiven || (in.mesh.empty() == in.stream.empty())) {
    throw UsageError("give one surface that has a mesh: a mesh file or --stream FLOW "
                     "(iso-surfaces and analytic surfaces are not meshed)");
  }
  checkPolyDataOutput(a.output, "--output");
  checkOutputFile(a.output, "--output");
  useThreads(a.threads);
  const smurf::PolyData data = smurf::surfacePolyData(*makeSurface(in, "--seed"));
  smurf::writePolyData(data, a.output);
  std::cerr << "smurf export: " << data.points.size() << " points, " << data.triangles.size() << " triangles, arrays";
  for (const auto& arr : data.pointData) std::cerr << ' ' << arr.name;
  std::cerr << '\n';
  return 0;
}

// Line art's pixels on paper: the SVG's millimetres per pixel.
constexpr double kMillimetresPerPixel = 0.25;

struct LineArtArgs {
  SurfaceArgs in;
  std::string meshFile, output, size = "800x800", view = "auto", up = "auto", light;
  std::size_t strokes = 6000;
  std::uint64_t seed = 1;
  double width = 0.25, silhouetteWeight = 0.3, fov = 30.0, separation = 0.0;
  double curvatureDensity = 0.0, distanceFalloff = 0.0, taper = 1.0;
  double fieldScale = smurf::HatchingOptions{}.fieldScale, maxTurning = smurf::HatchingOptions{}.maxTurning;
  double minLength = 0.5;  // millimetres
  double minLoop = smurf::OutlineOptions{}.minLoopLength * kMillimetresPerPixel;  // millimetres
  double minAnisotropy = 0.0;
  int drawSmoothing = -1;
  std::string exportFile;  // strokes as polylines (.vtp / .ply)
  bool timing = false, toneError = false;
  bool noCross = false, noProgress = false, tone = false, toneMatching = false, suggestive = false, edgeSilhouettes = false;
  std::string seeding = "view", visibility = "raycast";
  std::string spacing = "3,24", toneCurve = "0.15,0.5";  // --tone's spacing (pixels) and tone curve
  std::string toneDirection = "min";                       // --tone's first layer: min or max
  int threads = 0;
};

// `smurf lineart`: pen-and-ink strokes along lines of curvature, to SVG or an image.
int runLineArt(const LineArtArgs& a) {
  PhaseTimer timer(a.timing);
  SurfaceArgs in = a.in;
  if (!a.meshFile.empty()) {
    if (!in.mesh.empty()) throw UsageError("give the mesh file once (as the argument or --mesh)");
    in.mesh = a.meshFile;
  }
  const int inputs = !in.mesh.empty() + !in.volume.empty() + !in.stream.empty() + in.surfaceGiven;
  if (inputs != 1) {
    throw UsageError("give one surface: a mesh file, --surface NAME, --volume FILE --iso V or --stream FLOW");
  }
  if (!a.exportFile.empty()) {
    checkPolyDataOutput(a.exportFile, "--export");
    checkOutputFile(a.exportFile, "--export");
  }
  checkOutputFile(a.output, "--output");
  // The command line first, then the work.
  const auto [w, h] = parseSize(a.size);
  const std::optional<Vec3> givenView = a.view == "auto" ? std::nullopt : std::optional(parseVec3(a.view, "--view"));
  const std::optional<Vec3> givenUp = a.up == "auto" ? std::nullopt : std::optional(parseVec3(a.up, "--up"));
  useThreads(a.threads);
  if (!(a.width > 0.0)) throw UsageError("--width: must be positive (millimetres)");
  if (!(a.separation >= 0.0)) throw UsageError("--separation: must be >= 0 (a fraction of the mesh's size)");
  const std::optional<Vec3> light = a.light.empty() ? std::nullopt : std::optional(parseVec3(a.light, "--light"));
  smurf::LineArtOptions o;
  o.seeds.count = a.strokes;
  o.seeds.randomSeed = a.seed;
  o.tone.silhouetteWeight = a.silhouetteWeight;
  o.hatching.crossHatching = !a.noCross;
  o.threads = a.threads;
  o.outlines.threads = a.threads;
  o.progress = !a.noProgress;
  if (a.tone && a.toneMatching) throw UsageError("--tone and --tone-matching: give one of them");
  if (a.tone && a.seeding == "surface") throw UsageError("--seeding surface: --tone places its own strokes in the picture");
  o.tone.placement = a.tone           ? smurf::HatchPlacement::EvenTone
                     : a.toneMatching ? smurf::HatchPlacement::ToneMatching
                                      : smurf::HatchPlacement::LengthRule;
  o.seeds.curvatureThreshold = a.curvatureDensity;
  o.seeds.distanceFalloff = a.distanceFalloff;
  o.pen.taper = a.taper;
  o.hatching.fieldScale = a.fieldScale;
  o.hatching.maxTurning = a.maxTurning;
  o.hatching.minAnisotropy = a.minAnisotropy;
  o.hatching.drawSmoothing = a.drawSmoothing;
  o.outlines.suggestive = a.suggestive;
  o.outlines.smoothSilhouettes = !a.edgeSilhouettes;
  o.outlines.minLoopLength = a.minLoop / kMillimetresPerPixel;
  o.visibility = a.visibility == "zbuffer" ? smurf::StrokeVisibility::DepthBuffer : smurf::StrokeVisibility::RayCast;
  o.pen.widthPixels = a.width / kMillimetresPerPixel;
  if (light) o.tone.light = *light;
  std::tie(o.tone.even.minSpacing, o.tone.even.maxSpacing) = parsePair(a.spacing, "--spacing");
  std::tie(o.tone.even.white, o.tone.even.ceiling) = parsePair(a.toneCurve, "--tone-curve");
  o.tone.even.family = a.toneDirection == "max" ? smurf::LineFamily::Max : smurf::LineFamily::Min;
  fromOption([&] { smurf::checkLineArtOptions(o); });  // before any file is read
  const std::shared_ptr<smurf::Smurf> made = makeSurface(in, "--seed-curve");
  const smurf::Smurf& surface = *made;
  // The side of the model, a little from above. A mesh stands along y or z where it stands on
  // its lowest points (smurf::standingUp); otherwise mesh files (scans, OBJ, PLY, OFF, VTP)
  // are taken as y-up, and STL (CAD, 3D printing), volumes (z the slice axis), stream and
  // built-in surfaces as z-up.
  const smurf::PolySmurf* mesh = surface.asMesh();
  const std::optional<Vec3> standing = mesh ? smurf::standingUp(mesh->mesh()) : std::nullopt;
  const bool yUp = standing ? standing->y > 0.0 : !in.mesh.empty() && lowercaseExtension(in.mesh) != ".stl";
  // It looks across the longer of the two horizontal sides (an animal from its flank).
  const Vec3 extent = surface.bounds().hi - surface.bounds().lo;
  const bool acrossX = extent.x < (yUp ? extent.z : extent.y) / 1.2;
  const Vec3 view = givenView ? *givenView
                    : yUp     ? (acrossX ? Vec3(-1.0, -0.45, 0.35) : Vec3(0.35, -0.45, -1.0))
                              : (acrossX ? Vec3(1.0, 0.35, -0.45) : Vec3(0.35, 1.0, -0.45));
  Vec3 up = givenUp ? *givenUp : yUp ? Vec3(0.0, 1.0, 0.0) : Vec3(0.0, 0.0, 1.0);
  if (!givenUp && std::fabs(glm::dot(glm::normalize(view), up)) > 0.99) {
    up = yUp ? Vec3(0.0, 0.0, -1.0) : Vec3(0.0, 1.0, 0.0);  // a view straight down the usual up axis
  }
  const auto camera = smurf::Camera::framing(surface.bounds(), view, up, a.fov, w, h);
  o.seeds.separation = a.separation * surface.bounds().diagonal();
  std::vector<smurf::Stroke> strokes;
  timer.mark("surface");
  if (a.seeding == "surface" && !surface.asMesh()) {
    // Seeds from the surface's own parameterisation: a jittered (s, t) grid of a stream
    // surface, or (u, v) grid of a parametric surface (a mesh seeds on its faces anyway).
    if (!surface.hasParameterisation()) {
      throw UsageError("--seeding surface: needs --stream or a parametric --surface (or a mesh); "
                       "other surfaces seed in the view");
    }
    strokes = smurf::lineArt(surface, camera, surface.parameterGrid(a.strokes, a.seed), o);
  } else {
    strokes = smurf::lineArt(surface, camera, o);
  }
  timer.mark("strokes");
  std::string ext = std::filesystem::path(a.output).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".svg") {
    smurf::writeSvg(strokes, w, h, a.output, kMillimetresPerPixel, a.width, 0.05, a.minLength);
  } else {
    smurf::writeImage(smurf::rasterize(strokes, w, h, a.width / kMillimetresPerPixel), a.output);
  }
  if (!a.exportFile.empty()) smurf::writePolyData(smurf::strokePolyData(strokes), a.exportFile);
  timer.mark("output");
  std::cerr << "smurf lineart: " << strokes.size() << " strokes\n";
  if (a.toneError) {
    const smurf::ToneError e = smurf::toneError(surface, camera, strokes, o);
    timer.mark("tone error");
    std::cerr << "smurf lineart: tone error " << std::fixed << std::setprecision(3) << e.meanAbsolute << ", bias "
              << std::showpos << e.bias << std::noshowpos << " (" << e.tiles
              << " tiles of 16 x 16 px on the surface)\n" << std::defaultfloat;
  }
  timer.print();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "smurf: ray casting, normals and curvature for any surface.\n"
      "Renders the built-in analytic surfaces; see 'smurf render --help' and 'smurf surfaces'."};
  app.require_subcommand(1);

  auto* list = app.add_subcommand("surfaces", "List the built-in surfaces that 'render' accepts");

  RenderArgs a;
  auto* render = app.add_subcommand(
      "render",
      "Render a surface to an image (PNG, EXR, TIFF, JPEG: chosen by the output's extension).\n"
      "Examples: smurf render --surface tanglecube --mode curvature -o tangle.png\n"
      "          smurf render docs/scenes/lobster.json -o lobster.png");
  render->add_option("scene", a.scene,
                     "A JSON scene file (surfaces of every type, materials, camera, lights, mode; "
                     "see docs/scenes.md). Without it, one surface given by --surface or --volume");
  auto* surfaceOption = addSurfaceOptions(render, a.in, "--seed");
  render->add_option("-m,--mode", a.mode,
                     "contour: the SMURF paper's Fig. 9 silhouette lines; shaded: diffuse "
                     "headlight; curvature: Gaussian or mean curvature colours; transparent: every hit "
                     "composited front to back")
      ->check(CLI::IsMember({"contour", "shaded", "curvature", "transparent"}))
      ->capture_default_str();
  render->add_option("-k,--curvature", a.measure, "Curvature shown in curvature mode")
      ->check(CLI::IsMember({"mean", "gaussian"}))
      ->capture_default_str();
  render->add_option("--limit", a.limit,
                     "Curvature value shown at full colour (0: the 98th percentile in view)")
      ->capture_default_str();
  render->add_option("--size", a.size, "Image size WIDTHxHEIGHT in pixels")->capture_default_str();
  render->add_option("--view", a.view,
                     "Direction the camera looks along, x,y,z; the camera frames the whole surface")
      ->capture_default_str();
  render->add_option("--eye", a.eye, "Camera position x,y,z (with --target, instead of --view)");
  render->add_option("--target", a.target, "Point the camera looks at, x,y,z");
  render->add_option("--up", a.up, "Upward direction of the image, x,y,z")->capture_default_str();
  render->add_option("--fov", a.fov, "Vertical field of view in degrees")->capture_default_str();
  render->add_option("-j,--threads", a.threads, "Worker threads (0: all cores)")->capture_default_str();
  render->add_flag("--no-progress", a.noProgress, "Do not show the progress bar");
  render->add_flag("--no-legend", a.noLegend, "Curvature mode: leave out the colour bar");
  render->add_flag("--timing", a.timing, "Print the seconds spent making the surface, rendering and writing the image");
  render->add_option("-o,--output", a.output, "Output image file")->required();

  CurvatureArgs c;
  auto* curv = app.add_subcommand(
      "curvature",
      "Per-vertex principal curvatures and directions of a mesh (OBJ, PLY, OFF, STL, VTP) to CSV:\n"
      "one row per vertex in file order, header k1,k2,d1x,d1y,d1z,d2x,d2y,d2z,boundary; or, for\n"
      "-o *.vtp / *.ply, the mesh with the point arrays Normals, k1, k2, mean, gaussian, d1, d2,\n"
      "defined and boundary (ParaView, MeshLab).\n"
      "Signs: an outward-wound sphere of radius r has k1 = k2 = 1/r (meshes wound the other\n"
      "way round are turned outward first unless --keep-winding).");
  curv->add_option("mesh", c.mesh, "Mesh file")->required();
  curv->add_option("--method", c.method,
                   "Estimator: jet (degree-4 fit on the 3-ring, the most accurate), rk\n"
                   "(Rossl-Kobbelt, one ring, fast) or rusinkiewicz (per-face, fastest)")
      ->capture_default_str();
  curv->add_flag("--timing", c.timing,
                 "Print the seconds spent reading the mesh, estimating the curvature (normals, adjacency and the "
                 "estimator) and writing the output");
  curv->add_option("-j,--threads", c.threads, "Worker threads (0: all cores)")->capture_default_str();
  curv->add_flag("--keep-winding", c.keepWinding, "Do not turn inward-wound meshes outward");
  curv->add_flag("--area-weights", c.areaWeights, "Area-weighted vertex normals (default: angle)");
  curv->add_option("-o,--output", c.output, "Output file: .csv, .vtp or .ply")->required();
  ExportArgs ex;
  auto* exp = app.add_subcommand(
      "export",
      "Write a mesh or a stream surface with its per-vertex curvature (Normals, k1, k2, mean, gaussian,\n"
      "d1, d2, defined, boundary; a stream surface also s and t) as VTK XML PolyData (.vtp, ParaView)\n"
      "or PLY (.ply, MeshLab), chosen by the output's extension.\n"
      "Examples: smurf export bunny.ply -o bunny.vtp\n"
      "          smurf export --stream screw --seed 0.2,0,0:1.5,0,0 --time 3 -o helicoid.vtp");
  exp->add_option("mesh", ex.meshFile, "Mesh file (OBJ, PLY, OFF, STL, VTP); or --mesh / --stream");
  auto* expSurfaceOption = addSurfaceOptions(exp, ex.in, "--seed");
  exp->add_option("-o,--output", ex.output, "Output file: .vtp or .ply")->required();
  exp->add_option("-j,--threads", ex.threads, "Worker threads (0: all cores)")->capture_default_str();

  LineArtArgs la;
  auto* art = app.add_subcommand(
      "lineart",
      "Pen-and-ink line art (Rossl & Kobbelt) of a mesh, a built-in surface, a volume's iso-surface\n"
      "or a stream surface: hatching along lines of curvature whose length follows the shading,\n"
      "silhouettes and boundaries, hidden parts removed; to SVG (millimetres, one group per stroke\n"
      "kind) or, for other extensions, an image.\n"
      "Examples: smurf lineart bunny.ply -o bunny.svg\n"
      "          smurf lineart --volume lobster.raw --raw 301x324x56:uint8:little:1,1,1.4 --iso 50 -o l.png");
  art->add_option("mesh", la.meshFile, "Mesh file (OBJ, PLY, OFF, STL, VTP); or one of the surface options below");
  auto* artSurfaceOption = addSurfaceOptions(art, la.in, "--seed-curve");
  art->add_option("-o,--output", la.output, "Output: .svg, or an image file (.png, .exr, ...)")->required();
  art->add_option("--strokes", la.strokes, "Hatching strokes asked for (seed points, 1 to 5000000)")
      ->check(CLI::Range(1, 5000000))
      ->capture_default_str();
  art->add_option("--seed", la.seed, "Random seed of the stroke placement")->capture_default_str();
  art->add_option("--light", la.light, "Direction towards the light x,y,z (default: a headlight)");
  art->add_option("--view", la.view,
                  "View direction x,y,z; auto: the model's side from a little above, for a y-up model\n"
                  "0.35,-0.45,-1, for a z-up one 0.35,1,-0.45; a model over 1.2 times longer along z (y-up)\n"
                  "or y (z-up) than along x is seen along x instead: -1,-0.45,0.35 or 1,0.35,-0.45 (an\n"
                  "animal from its flank). A mesh is y- or z-up when it stands on its lowest points along\n"
                  "that axis (its centroid over their hull); else mesh files other than STL are y-up, and\n"
                  "STL, volumes, stream and built-in surfaces z-up")
      ->capture_default_str();
  art->add_option("--up", la.up,
                  "Upward direction of the picture x,y,z; auto: y or z as for --view (for a view along that\n"
                  "axis, the other one)")
      ->capture_default_str();
  art->add_option("--fov", la.fov, "Vertical field of view in degrees")->capture_default_str();
  art->add_option("--size", la.size, "Picture size WIDTHxHEIGHT in pixels (0.25 mm each in SVG)")->capture_default_str();
  art->add_option("--width", la.width, "Hatching stroke width in millimetres")->capture_default_str();
  art->add_option("--silhouette-weight", la.silhouetteWeight,
                  "Weight of the silhouette term against the lighting in the stroke length, in [0, 1]")
      ->capture_default_str();
  art->add_flag("--no-cross-hatching", la.noCross,
                "Only the first layer of strokes: along the maximum curvature direction (with --tone:\n"
                "along --tone-direction)");
  art->add_flag("--tone", la.tone,
                "Tone-driven hatching: long strokes evenly spaced in the picture, closer where the shading\n"
                "is darker (cross-hatched where one layer cannot reach it), none in the highlights\n"
                "(instead of the paper's length rule)");
  art->add_option("--spacing", la.spacing,
                  "--tone: the closest and the widest spacing of strokes of one layer, MIN,MAX pixels")
      ->capture_default_str();
  art->add_option("--tone-direction", la.toneDirection,
                  "--tone: the principal direction the strokes follow, the crossing layer the other: min\n"
                  "(along the form: limbs, folds, drapery; the straighter lines) or max (across it, the\n"
                  "paper's cross-contour lines)")
      ->check(CLI::IsMember({"min", "max"}))
      ->capture_default_str();
  art->add_option("--tone-curve", la.toneCurve,
                  "--tone: WHITE,CEILING: paper white up to darkness WHITE, then the ink rising to CEILING\n"
                  "at darkness 1")
      ->capture_default_str();
  art->add_flag("--tone-matching", la.toneMatching,
                "Tone matching: the paper's strokes, cut where the ink already matches the shading");
  art->add_option("--taper", la.taper,
                  "Hatching strokes taper to this fraction of their width at both ends (pictures only; 1: even)")
      ->capture_default_str();
  art->add_option("--visibility", la.visibility,
                  "Hidden-part removal: raycast (a ray to every stroke point) or zbuffer (the paper's\n"
                  "depth buffer: one ray per pixel, then stroke points against it)")
      ->check(CLI::IsMember({"raycast", "zbuffer"}))
      ->capture_default_str();
  art->add_option("--seeding", la.seeding,
                  "Where hatching starts: view (a jittered grid of primary rays; meshes always seed by area\n"
                  "on the surface) or surface (a stream surface's (s, t) or a parametric surface's (u, v))")
      ->check(CLI::IsMember({"view", "surface"}))
      ->capture_default_str();
  art->add_option("--curvature-density", la.curvatureDensity,
                  "Meshes: three times the strokes where |k| times the bounding-box diagonal exceeds this\n"
                  "(the paper's curvature-thresholded density; 0: off)")
      ->capture_default_str();
  art->add_option("--distance-falloff", la.distanceFalloff,
                  "Meshes: thin strokes with distance, kept with probability (d0/d)^(2 F); 1 keeps their\n"
                  "density on the picture even (0: even on the surface)")
      ->capture_default_str();
  art->add_option("-j,--threads", la.threads, "Worker threads (0: all cores)")->capture_default_str();
  art->add_flag("--no-progress", la.noProgress, "Do not show the progress bar");
  art->add_option("--separation", la.separation,
                  "Evenly spaced strokes this far apart, as a fraction of the mesh's bounding-box\n"
                  "diagonal (0: the paper's random placement)")
      ->capture_default_str();
  art->add_option("--field-scale", la.fieldScale,
                  "Meshes: strokes follow the curvature field smoothed at this many pixels (a scan's\n"
                  "noise left out); -1: twice the spacing of the strokes, 2 sqrt(pixels / strokes);\n"
                  "0: the curvature estimator's own field")
      ->check(CLI::Range(-1.0, 1000.0))
      ->capture_default_str();
  art->add_option("--min-length", la.minLength,
                  "SVG: polylines shorter than this many millimetres are left out (a plotter draws them as blots)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  art->add_option("--min-loop", la.minLoop,
                  "Outlines that close on themselves and are shorter than this many millimetres are left out\n"
                  "(the rims of specks and pores of a scan's or a CT's noise; 0: none)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  art->add_flag("--timing", la.timing, "Print the seconds spent making the surface, the strokes and the output");
  art->add_flag("--tone-error", la.toneError,
                "Also print how closely the ink follows the tone: the mean absolute error and the bias of\n"
                "the ink of every 16 x 16 pixel tile on the surface against the tone it was drawn for\n"
                "(the strokes rasterised with the pen's width; one more ray per pixel)");
  art->add_flag("--suggestive", la.suggestive,
                "Also draw suggestive contours (DeCarlo et al. 2003: where the curvature towards the viewer\n"
                "is zero and grows towards the viewer); on meshes from the field the strokes follow");
  art->add_flag("--edge-silhouettes", la.edgeSilhouettes,
                "Meshes: silhouettes along the mesh edges where front and back faces meet, instead of the\n"
                "smooth curve where the interpolated normal meets the view at a right angle");
  art->add_option("--export", la.exportFile,
                  "Also write the strokes as 3D polylines on the surface (.vtp or .ply) with the point arrays\n"
                  "kind, width, image (pixel x, y) and stroke");
  art->add_option("--draw-smoothing", la.drawSmoothing,
                  "Meshes, --tone: passes of Taubin's smoothing of the copy of the mesh the strokes are drawn\n"
                  "on (traced on the mesh, hidden parts found on it; 0: drawn where traced; -1: from the view,\n"
                  "as many as smooth about 8 pixels of the picture, none for coarse meshes)")
      ->check(CLI::Range(-1, 100))
      ->capture_default_str();
  art->add_option("--min-anisotropy", la.minAnisotropy,
                  "Strokes end where the curvature is nearly the same in every direction, |k1 - k2| below\n"
                  "this fraction of |k1| + |k2| (round parts, flat noise; 0: only at umbilics)")
      ->check(CLI::Range(0.0, 0.99))
      ->capture_default_str();
  art->add_option("--max-turning", la.maxTurning,
                  "Each half of a hatching stroke ends before it turns by more than this many degrees\n"
                  "(curls and loops are cut; 1e9: no limit)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help is no error
  }
  try {
    if (list->parsed()) {
      for (const auto& name : smurf::AnaSmurf::builtinNames()) std::cout << name << '\n';
      return 0;
    }
    a.in.surfaceGiven = surfaceOption->count() > 0;
    la.in.surfaceGiven = artSurfaceOption->count() > 0;
    ex.in.surfaceGiven = expSurfaceOption->count() > 0;
    if (render->parsed()) return runRender(a);
    if (curv->parsed()) return runCurvature(c);
    if (art->parsed()) return runLineArt(la);
    if (exp->parsed()) return runExport(ex);
  } catch (const UsageError& e) {
    std::cerr << "smurf: error: " << e.what() << '\n';
    return 2;
  } catch (const smurf::Error& e) {
    std::cerr << "smurf: error: " << e.what() << '\n';
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "smurf: error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {  // never a signal: anything else is reported, too
    std::cerr << "smurf: error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
