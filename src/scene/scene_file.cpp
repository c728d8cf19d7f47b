#include "smurf/scene/scene_file.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>

#include "smurf/analytic/ana_smurf.h"
#include "smurf/core/error.h"
#include "smurf/iso/iso_smurf.h"
#include "smurf/mesh/poly_smurf.h"
#include "smurf/stream/stream_smurf.h"
#include "smurf/volume/readers.h"
#include "smurf/volume/vect_vol_data.h"

namespace smurf {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// Reads JSON values with the path of each one, for messages.
class Reader {
 public:
  explicit Reader(fs::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& problem) const {
    throw FileError("'" + file_.string() + "': " + path + ": " + problem);
  }
  void onlyKeys(const json& j, const std::string& path, std::set<std::string> allowed) const {
    if (!j.is_object()) fail(path, "expected an object");
    for (const auto& [key, value] : j.items()) {
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(join(path, key), "unknown key (known: " + list + ")");
      }
    }
  }
  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "must be finite");
    return v;
  }
  double number(const json& obj, const std::string& path, const char* key, double fallback) const {
    return obj.contains(key) ? number(obj[key], join(path, key)) : fallback;
  }
  bool flag(const json& obj, const std::string& path, const char* key, bool fallback) const {
    if (!obj.contains(key)) return fallback;
    if (!obj[key].is_boolean()) fail(join(path, key), "expected true or false");
    return obj[key].get<bool>();
  }
  std::string text(const json& j, const std::string& path) const {
    if (!j.is_string()) fail(path, "expected a string");
    return j.get<std::string>();
  }
  Vec3 vec3(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 3) fail(path, "expected an array of three numbers");
    return Vec3(number(j[0], path + "[0]"), number(j[1], path + "[1]"), number(j[2], path + "[2]"));
  }
  Vec3 vec3(const json& obj, const std::string& path, const char* key, const Vec3& fallback) const {
    return obj.contains(key) ? vec3(obj[key], join(path, key)) : fallback;
  }
  const json& need(const json& obj, const std::string& path, const char* key) const {
    if (!obj.contains(key)) fail(join(path, key), "missing");
    return obj[key];
  }
  fs::path file(const json& j, const std::string& path) const {
    fs::path p = text(j, path);
    if (p.is_relative()) p = file_.parent_path() / p;
    if (!fs::exists(p)) fail(path, "no such file '" + p.string() + "'");
    return p;
  }
  // Runs f, turning library errors (a bad value, an unreadable data file) into errors at
  // `path` of this scene file.
  template <class F>
  auto at(const std::string& path, F&& f) const {
    try {
      return f();
    } catch (const Error& e) {
      fail(path, e.what());
    }
  }

 private:
  fs::path file_;
};

Material material(const Reader& r, const json& j, const std::string& path) {
  r.onlyKeys(j, path, {"color", "opacity", "modulation", "curvatureScale"});
  Material m;
  m.color = r.vec3(j, path, "color", m.color);
  m.opacity = r.number(j, path, "opacity", m.opacity);
  if (m.opacity < 0.0 || m.opacity > 1.0) r.fail(Reader::join(path, "opacity"), "must lie in [0, 1]");
  m.curvatureScale = r.number(j, path, "curvatureScale", m.curvatureScale);
  if (!(m.curvatureScale > 0.0)) r.fail(Reader::join(path, "curvatureScale"), "must be positive");
  if (j.contains("modulation")) {
    const std::string mod = r.text(j["modulation"], Reader::join(path, "modulation"));
    if (mod == "none") m.modulation = OpacityModulation::None;
    else if (mod == "maxabs") m.modulation = OpacityModulation::MaxAbsCurvature;
    else if (mod == "shapeindex") m.modulation = OpacityModulation::ShapeIndex;
    else r.fail(Reader::join(path, "modulation"), "'" + mod + "' is not none, maxabs or shapeindex");
  }
  return m;
}

std::shared_ptr<const Smurf> analytic(const Reader& r, const json& j, const std::string& path) {
  const std::string name = r.text(r.need(j, path, "name"), Reader::join(path, "name"));
  auto num = [&](const char* key, double fallback) { return r.number(j, path, key, fallback); };
  auto vec = [&](const char* key, const Vec3& fallback) { return r.vec3(j, path, key, fallback); };
  using Factory = std::function<std::shared_ptr<const Smurf>()>;
  const std::map<std::string, std::pair<std::set<std::string>, Factory>> table = {
      {"sphere", {{"center", "radius"}, [&] { return AnaSmurf::sphere(vec("center", Vec3(0.0)), num("radius", 1.0)); }}},
      {"ellipsoid", {{"axes"}, [&] { const Vec3 a = vec("axes", Vec3(1, 2, 3)); return AnaSmurf::ellipsoid(a.x, a.y, a.z); }}},
      {"torus", {{"R", "r"}, [&] { return AnaSmurf::torus(num("R", 1.0), num("r", 0.4)); }}},
      {"cylinder", {{"radius", "halfLength"}, [&] { return AnaSmurf::cylinder(num("radius", 1.0), num("halfLength", 2.0)); }}},
      {"plane", {{"halfSize"}, [&] { return AnaSmurf::plane(num("halfSize", 2.0)); }}},
      {"saddle", {{"halfSize"}, [&] { return AnaSmurf::saddle(num("halfSize", 1.5)); }}},
      {"tanglecube", {{}, [&] { return AnaSmurf::tangleCube(); }}},
      {"parametric-sphere", {{"center", "radius"}, [&] { return AnaSmurf::parametricSphere(vec("center", Vec3(0.0)), num("radius", 1.0)); }}},
      {"parametric-torus", {{"R", "r"}, [&] { return AnaSmurf::parametricTorus(num("R", 1.0), num("r", 0.4)); }}},
      {"enneper", {{"extent"}, [&] { return AnaSmurf::enneper(num("extent", 1.5)); }}},
  };
  const auto it = table.find(name);
  if (it == table.end()) {
    std::string list;
    for (const auto& [n, f] : table) list += (list.empty() ? "" : ", ") + n;
    r.fail(Reader::join(path, "name"), "unknown analytic surface '" + name + "' (known: " + list + ")");
  }
  std::set<std::string> keys = it->second.first;
  keys.insert({"id", "type", "name", "material"});
  r.onlyKeys(j, path, keys);
  return r.at(path, it->second.second);
}

}  // namespace

Scene loadScene(const fs::path& file) {
  const Reader r(file);
  std::error_code ec;
  if (fs::is_directory(file, ec)) throw FileError("'" + file.string() + "': a directory, not a scene file");
  std::ifstream in(file);
  if (!in) throw FileError("'" + file.string() + "': cannot open the scene file");
  json root;
  // JSON objects with a key twice are refused (nlohmann keeps the last one silently): the
  // parser's callback keeps each open object's keys.
  std::vector<std::vector<std::string>> keys;
  std::string duplicate;
  const json::parser_callback_t noDuplicates = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) keys.emplace_back();
    if (event == json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    if (event == json::parse_event_t::key && !keys.empty() && duplicate.empty()) {
      const std::string key = parsed.get<std::string>();
      auto& seen = keys.back();
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) duplicate = key;
      seen.push_back(key);
    }
    return true;
  };
  try {
    root = json::parse(in, noDuplicates);
  } catch (const json::exception& e) {  // syntax errors, numbers out of range (1e400)
    throw FileError("'" + file.string() + "': not valid JSON: " + e.what());
  }
  if (!duplicate.empty()) throw FileError("'" + file.string() + "': the key '" + duplicate + "' appears twice in one object");
  r.onlyKeys(root, "(top level)", {"surfaces", "camera", "lights", "render"});
  Scene scene;

  // Surfaces and their materials.
  const json& list = r.need(root, "", "surfaces");
  if (!list.is_array() || list.empty()) r.fail("surfaces", "expected a non-empty array");
  std::vector<SmurfSet::Member> members;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = "surfaces[" + std::to_string(i) + "]";
    const json& s = list[i];
    if (!s.is_object()) r.fail(path, "expected an object");
    const std::string type = r.text(r.need(s, path, "type"), path + ".type");
    const std::string id = s.contains("id") ? r.text(s["id"], path + ".id") : path;
    const Material m = s.contains("material") ? material(r, s["material"], path + ".material") : Material{};
    if (type == "volume") {
      r.onlyKeys(s, path, {"id", "type", "file", "raw", "grid", "frame", "iso", "kernel", "orientation", "material"});
      const fs::path f = r.file(r.need(s, path, "file"), path + ".file");
      std::shared_ptr<const ScalVolData> volume;
      for (const char* key : {"grid", "frame"}) {
        if (s.contains("raw") && s.contains(key)) r.fail(path + "." + key, "does not apply to a raw volume");
      }
      if (s.contains("raw")) {
        const std::string spec = r.text(s["raw"], path + ".raw");
        volume = r.at(path + ".raw", [&] { return readRaw(f, parseRawFormat(spec)); });
      } else {
        VolumeSelection which;
        if (s.contains("grid")) which.grid = r.text(s["grid"], path + ".grid");
        if (s.contains("frame")) {
          const double frame = r.number(s["frame"], path + ".frame");
          if (frame < 0 || frame > (1 << 20) || frame != std::floor(frame)) r.fail(path + ".frame", "must be an integer from 0");
          which.frame = int(frame);
        }
        volume = r.at(path + (s.contains("grid") ? ".grid" : s.contains("frame") ? ".frame" : ".file"),
                      [&] { return readScalarField(f, which); });
      }
      IsoOptions options;
      options.orientation = naturalOrientation(*volume);
      if (s.contains("orientation")) {
        const std::string o = r.text(s["orientation"], path + ".orientation");
        options.orientation = r.at(path + ".orientation", [&] { return parseIsoOrientation(o); });
      }
      if (s.contains("kernel")) {
        const std::string k = r.text(s["kernel"], path + ".kernel");
        options.kernel = r.at(path + ".kernel", [&] { return parseKernel(k); });
      }
      const json& iso = r.need(s, path, "iso");
      std::vector<double> values;
      if (iso.is_number()) {
        values.push_back(r.number(iso, path + ".iso"));
      } else if (iso.is_array() && !iso.empty()) {
        if (iso.size() > 256) r.fail(path + ".iso", "at most 256 iso-values, got " + std::to_string(iso.size()));
        for (std::size_t k = 0; k < iso.size(); ++k) values.push_back(r.number(iso[k], path + ".iso[" + std::to_string(k) + "]"));
      } else {
        r.fail(path + ".iso", "expected a number or an array of numbers");
      }
      for (std::size_t k = 0; k < values.size(); ++k) {  // stacked iso-surfaces share the volume
        members.push_back({IsoSmurf::create(volume, values[k], options),
                           values.size() == 1 ? id : id + "#" + std::to_string(k)});
        scene.options.materials.push_back(m);
      }
    } else if (type == "analytic") {
      members.push_back({analytic(r, s, path), id});
      scene.options.materials.push_back(m);
    } else if (type == "mesh") {
      r.onlyKeys(s, path, {"id", "type", "file", "material", "weighting", "robust", "bvh", "scale", "translate"});
      const fs::path f = r.file(r.need(s, path, "file"), path + ".file");
      PolyOptions po;
      if (s.contains("weighting")) {
        const std::string w = r.text(s["weighting"], path + ".weighting");
        if (w == "angle") po.weighting = NormalWeighting::Angle;
        else if (w == "area") po.weighting = NormalWeighting::Area;
        else r.fail(path + ".weighting", "'" + w + "' is not angle or area");
      }
      po.robust = r.flag(s, path, "robust", po.robust);
      if (s.contains("bvh")) {
        const std::string q = r.text(s["bvh"], path + ".bvh");
        if (q == "low") po.bvhQuality = BvhQuality::Low;
        else if (q == "medium") po.bvhQuality = BvhQuality::Medium;
        else r.fail(path + ".bvh", "'" + q + "' is not low or medium");
      }
      // Placed in the scene by x -> scale * x + translate.
      const double scale = r.number(s, path, "scale", 1.0);
      if (!(scale > 0.0)) r.fail(path + ".scale", "must be positive");
      const Vec3 shift = r.vec3(s, path, "translate", Vec3(0.0));
      members.push_back({r.at(path + ".file", [&] {
                           MeshReport report;
                           TriangleMesh mesh = readMesh(f, report);
                           for (Vec3& x : mesh.positions) x = scale * x + shift;
                           return PolySmurf::fromMesh(std::move(mesh), f.filename().string(), po);
                         }),
                         id});
      scene.options.materials.push_back(m);
    } else if (type == "stream") {
      r.onlyKeys(s, path, {"id", "type", "field", "flow", "seed", "time", "timeStep", "seeds", "refine", "material"});
      std::shared_ptr<const VectVolData> field;
      if (s.contains("field") == s.contains("flow")) r.fail(path, "give either field (a VTK vectors file: .vtk, .vti, .vts) or flow (a built-in flow)");
      if (s.contains("field")) {
        const fs::path f = r.file(s["field"], path + ".field");
        field = r.at(path + ".field", [&] { return readVectorField(f); });
      } else {
        const std::string name = r.text(s["flow"], path + ".flow");
        field = r.at(path + ".flow", [&] { return VectVolData::builtin(name); });
      }
      const json& seed = r.need(s, path, "seed");
      if (!seed.is_array() || seed.size() < 2) r.fail(path + ".seed", "expected an array of at least two points");
      std::vector<Vec3> points;
      for (std::size_t k = 0; k < seed.size(); ++k) points.push_back(r.vec3(seed[k], path + ".seed[" + std::to_string(k) + "]"));
      StreamSmurfOptions so;
      so.surface.maxTime = r.number(r.need(s, path, "time"), path + ".time");
      so.surface.timeStep = r.number(s, path, "timeStep", 0.0);
      const double seeds = r.number(s, path, "seeds", so.surface.seeds);
      if (seeds < 2 || seeds > 100000 || seeds != std::floor(seeds)) r.fail(path + ".seeds", "must be an integer from 2 to 100000");
      so.surface.seeds = int(seeds);
      so.refineHits = r.flag(s, path, "refine", so.refineHits);
      members.push_back({r.at(path, [&] { return StreamSmurf::create(field, SeedCurve::polyline(points), so); }), id});
      scene.options.materials.push_back(m);
    } else {
      r.fail(path + ".type", "'" + type + "' is not volume, analytic, mesh or stream");
    }
  }
  scene.surfaces = r.at("surfaces", [&] { return SmurfSet::create(members); });

  // Render options.
  if (root.contains("render")) {
    const json& o = root["render"];
    r.onlyKeys(o, "render", {"mode", "curvature", "background", "limit", "contourThreshold"});
    if (o.contains("mode")) {
      const std::string mode = r.text(o["mode"], "render.mode");
      scene.options.mode = r.at("render.mode", [&] { return parseRenderMode(mode); });
    }
    if (o.contains("curvature")) {
      const std::string c = r.text(o["curvature"], "render.curvature");
      scene.options.measure = r.at("render.curvature", [&] { return parseCurvatureMeasure(c); });
    }
    scene.options.background = r.vec3(o, "render", "background", scene.options.background);
    scene.options.curvatureLimit = r.number(o, "render", "limit", 0.0);
    scene.options.contourThreshold = r.number(o, "render", "contourThreshold", scene.options.contourThreshold);
  }
  if (!scene.options.materials.empty()) scene.options.surfaceColor = scene.options.materials.front().color;
  if (root.contains("lights")) {
    const json& lights = root["lights"];
    if (!lights.is_array()) r.fail("lights", "expected an array");
    for (std::size_t i = 0; i < lights.size(); ++i) {
      const std::string path = "lights[" + std::to_string(i) + "]";
      r.onlyKeys(lights[i], path, {"direction", "intensity"});
      Light l;
      l.direction = r.vec3(r.need(lights[i], path, "direction"), path + ".direction");
      if (glm::length(l.direction) == 0.0) r.fail(path + ".direction", "must not be zero");
      l.intensity = r.number(lights[i], path, "intensity", 1.0);
      if (l.intensity < 0.0) r.fail(path + ".intensity", "must be >= 0");
      scene.options.lights.push_back(l);
    }
  }

  // Camera.
  const json& cam = r.need(root, "", "camera");
  r.onlyKeys(cam, "camera", {"eye", "target", "view", "up", "fov", "size"});
  int w = 640, h = 480;
  if (cam.contains("size")) {
    const json& s = cam["size"];
    if (!s.is_array() || s.size() != 2 || !s[0].is_number_integer() || !s[1].is_number_integer()) {
      r.fail("camera.size", "expected [width, height] in pixels");
    }
    w = s[0].get<int>();
    h = s[1].get<int>();
  }
  const Vec3 up = r.vec3(cam, "camera", "up", Vec3(0, 0, 1));
  const double fov = r.number(cam, "camera", "fov", 30.0);
  if (cam.contains("eye") || cam.contains("target")) {
    const Vec3 eye = r.vec3(r.need(cam, "camera", "eye"), "camera.eye");
    const Vec3 target = r.vec3(r.need(cam, "camera", "target"), "camera.target");
    scene.camera = r.at("camera", [&] { return Camera(eye, target, up, fov, w, h); });
  } else {
    const Vec3 view = r.vec3(cam, "camera", "view", Vec3(-1, -1.3, -0.9));
    scene.camera = r.at("camera", [&] { return Camera::framing(scene.surfaces->bounds(), view, up, fov, w, h); });
  }
  return scene;
}

}  // namespace smurf
