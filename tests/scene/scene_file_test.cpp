#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <tuple>

#include "smurf/smurf.h"
#include "support/temp_dir.h"
#include "support/data_dir.h"

namespace smurf {
namespace {

namespace fs = std::filesystem;

class SceneFile : public testing::TempDirTest {
 protected:
  fs::path write(const std::string& name, const std::string& text) { return file(name, text); }
  // The message of the FileError that loading `text` raises ("" if none).
  std::string error(const std::string& text) {
    try {
      loadScene(write("s.json", text));
    } catch (const FileError& e) {
      return e.what();
    }
    return "";
  }
};

const std::string kCamera = R"("camera": {"view": [0, 0, -1], "up": [0, 1, 0], "size": [32, 24]})";

TEST_F(SceneFile, LoadsSurfacesMaterialsCameraAndOptions) {
  const Scene s = loadScene(write("ok.json", R"({
    "surfaces": [
      {"id": "t", "type": "analytic", "name": "torus", "R": 2, "r": 0.5, "material": {"opacity": 0.3, "modulation": "shapeindex"}},
      {"type": "analytic", "name": "tanglecube"}],
    "lights": [{"direction": [0, 0, -1], "intensity": 0.5}],
    "render": {"mode": "curvature", "curvature": "gaussian", "limit": 2.5},
    )" + kCamera + "}"));
  ASSERT_EQ(s.surfaces->size(), 2u);
  EXPECT_EQ(s.surfaces->id(0), "t");
  EXPECT_EQ(s.surfaces->id(1), "surfaces[1]");
  EXPECT_EQ(s.options.mode, RenderMode::Curvature);
  EXPECT_EQ(s.options.measure, CurvatureMeasure::Gaussian);
  EXPECT_EQ(s.options.curvatureLimit, 2.5);
  ASSERT_EQ(s.options.materials.size(), 2u);
  EXPECT_EQ(s.options.materials[0].opacity, 0.3);
  EXPECT_EQ(s.options.materials[0].modulation, OpacityModulation::ShapeIndex);
  ASSERT_EQ(s.options.lights.size(), 1u);
  EXPECT_EQ(s.camera->width(), 32);
  // The torus has R = 2: a ray along x from far away meets it at x = -2.5 first.
  const auto p = s.surfaces->firstHit(Ray{Vec3(-10, 0, 0), Vec3(1, 0, 0)});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->position().x, -2.5, 1e-12);
}

// Every class of scene-file error names the JSON path of the problem.
TEST_F(SceneFile, ErrorsNameTheJsonPath) {
  const std::string torus = R"({"type": "analytic", "name": "torus"})";
  struct Case {
    std::string text, expect;
  };
  std::string manyIsoValues = "1";
  for (int i = 1; i < 300; ++i) manyIsoValues += ", 1";
  const std::vector<Case> cases = {
      {"{not json", "not valid JSON"},
      {R"({"surfaces": [{"type": "analytic", "name": "sphere", "radius": 1e400}], )" + kCamera + "}", "not valid JSON: [json.exception.out_of_range.406] number overflow"},
      {R"({"surfaces": [)" + torus + R"(], )" + kCamera + ", " + kCamera + "}", "the key 'camera' appears twice"},
      {R"({"surfaces": [{"type": "analytic", "name": "torus", "R": 2, "R": 3}], )" + kCamera + "}", "the key 'R' appears twice"},
      {"[]", "(top level): expected an object"},
      {R"({"surfaces": [], )" + kCamera + "}", "surfaces: expected a non-empty array"},
      {R"({"surfaces": [)" + torus + R"(], "extra": 1, )" + kCamera + "}", "extra: unknown key"},
      {R"({"surfaces": [)" + torus + "]}", "camera: missing"},
      {R"({"surfaces": [{"type": "analytic", "name": "torus", "R": "big"}], )" + kCamera + "}", "surfaces[0].R: expected a number"},
      {R"({"surfaces": [{"type": "analytic", "name": "torus", "colour": 1}], )" + kCamera + "}", "surfaces[0].colour: unknown key"},
      {R"({"surfaces": [{"type": "analytic", "name": "klein"}], )" + kCamera + "}", "surfaces[0].name: unknown analytic surface 'klein'"},
      {R"({"surfaces": [{"type": "analytic", "name": "torus", "R": 0.2, "r": 0.4}], )" + kCamera + "}", "surfaces[0]: torus: R must be"},
      {R"({"surfaces": [{"type": "blob"}], )" + kCamera + "}", "surfaces[0].type: 'blob' is not"},
      {R"({"surfaces": [{"type": "stream", "file": "x.vtk"}], )" + kCamera + "}", "surfaces[0].file: unknown key"},
      {R"({"surfaces": [{"type": "stream", "flow": "abc", "time": 1}], )" + kCamera + "}", "surfaces[0].seed: missing"},
      {R"({"surfaces": [{"type": "stream", "flow": "vortex", "seed": [[0,0,0],[1,0,0]], "time": 1}], )" + kCamera + "}", "surfaces[0].flow: unknown flow 'vortex'"},
      {R"({"surfaces": [{"type": "stream", "flow": "abc", "field": "x.vtk", "seed": [[1,1,1],[2,1,1]], "time": 1}], )" + kCamera + "}", "surfaces[0]: give either field"},
      {R"({"surfaces": [{"type": "stream", "flow": "abc", "seed": [[1,1,1]], "time": 1}], )" + kCamera + "}", "surfaces[0].seed: expected an array of at least two points"},
      {R"({"surfaces": [{"type": "stream", "flow": "abc", "seed": [[1,1,1],[2,1,1]], "time": -1}], )" + kCamera + "}", "surfaces[0]: StreamSurfaceOptions.maxTime"},
      {R"({"surfaces": [{"type": "stream", "flow": "abc", "seed": [[1,1,1],[2,1,1]], "time": 1, "seeds": 1.5}], )" + kCamera + "}", "surfaces[0].seeds: must be an integer"},
      {R"({"surfaces": [{"type": "stream", "flow": "abc", "seed": [[1,1,1],[2,1,1]], "time": 1, "refine": 1}], )" + kCamera + "}", "surfaces[0].refine: expected true or false"},
      {R"({"surfaces": [{"type": "mesh", "file": "x.ply"}], )" + kCamera + "}", "surfaces[0].file: no such file"},
      {R"({"surfaces": [{"type": "mesh", "file": "v.raw"}], )" + kCamera + "}", "surfaces[0].file: '"},
      {R"({"surfaces": [{"type": "volume", "file": "missing.nrrd", "iso": 1}], )" + kCamera + "}", "surfaces[0].file: no such file"},
      {R"({"surfaces": [{"type": "volume", "file": "s.json", "raw": "2x2:uint8", "iso": 1}], )" + kCamera + "}", "surfaces[0].raw: raw format"},
      {R"({"surfaces": [{"type": "volume", "file": "v.raw", "raw": "2x2x3:uint8", "iso": 1}], )" + kCamera + "}", "surfaces[0].raw: '" + (dir_ / "v.raw").string() + "': size: the file has 8 bytes"},
      {R"({"surfaces": [{"type": "volume", "file": "v.raw", "raw": "2x2x2:uint8", "iso": "high"}], )" + kCamera + "}", "surfaces[0].iso: expected a number or an array"},
      {R"({"surfaces": [{"type": "volume", "file": "v.raw", "raw": "2x2x2:uint8", "iso": [)" + manyIsoValues + "]}], " + kCamera + "}", "surfaces[0].iso: at most 256 iso-values, got 300"},
      {R"({"surfaces": [{"type": "volume", "file": "v.raw", "raw": "2x2x2:uint8", "iso": 1, "kernel": "sinc"}], )" + kCamera + "}", "surfaces[0].kernel: unknown kernel"},
      {R"({"surfaces": [)" + torus + R"(], "render": {"mode": "wireframe"}, )" + kCamera + "}", "render.mode: unknown render mode"},
      {R"({"surfaces": [{"type": "analytic", "name": "torus", "material": {"opacity": 2}}], )" + kCamera + "}", "surfaces[0].material.opacity: must lie in [0, 1]"},
      {R"({"surfaces": [)" + torus + R"(], "lights": [{"direction": [0, 0, 0]}], )" + kCamera + "}", "lights[0].direction: must not be zero"},
      {R"({"surfaces": [)" + torus + R"(], "camera": {"eye": [0, 0, 5]}})", "camera.target: missing"},
      {R"({"surfaces": [)" + torus + R"(], "camera": {"size": [10.5, 3]}})", "camera.size: expected [width, height]"},
      {R"({"surfaces": [)" + torus + R"(], "camera": {"view": [0, 0, 1], "fov": 200}})", "camera: Camera::framing: vertical field of view must lie in (0, 180) degrees, got 200"},
  };
  write("v.raw", std::string(8, '\x10'));  // a valid 2x2x2 uint8 volume
  for (const Case& c : cases) {
    const std::string m = error(c.text);
    EXPECT_NE(m.find(c.expect), std::string::npos) << "for " << c.text << "\n got: " << m;
    if (!m.empty()) {
      EXPECT_NE(m.find("s.json"), std::string::npos) << m;
    }
  }
}

// "robust" picks the mesh's traversal mode (PolyOptions::robust, default true) and "bvh"
// Embree's builder (PolyOptions::bvhQuality, default medium); every choice finds the same
// crossings, and a value that is none of them is refused by name.
TEST_F(SceneFile, MeshTraversalMode) {
  write("cube.off", "OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 1 2 6 5\n4 0 4 7 3\n");
  for (const char* keys : {"", R"(, "robust": true)", R"(, "robust": false)", R"(, "bvh": "low")", R"(, "bvh": "medium")",
                           R"(, "robust": false, "bvh": "low")"}) {
    const std::string k = keys;
    const std::string text = std::string(R"({"surfaces": [{"type": "mesh", "file": "cube.off")") + k + "}], " + kCamera + "}";
    const Scene scene = loadScene(write("m.json", text));
    const PolySmurf* mesh = scene.surfaces->member(0).asMesh();
    ASSERT_NE(mesh, nullptr);
    EXPECT_EQ(mesh->options().robust, k.find("false") == std::string::npos) << text;
    EXPECT_EQ(mesh->options().bvhQuality, k.find("low") == std::string::npos ? BvhQuality::Medium : BvhQuality::Low) << text;
    const HitList hits = scene.surfaces->hitList(Ray{Vec3(0.3, 0.4, 5), Vec3(0, 0, -1)});
    ASSERT_EQ(hits.size(), 2u) << text;
    EXPECT_DOUBLE_EQ(hits[0].t, 4.0);
    EXPECT_DOUBLE_EQ(hits[1].t, 5.0);
  }
  EXPECT_NE(error(R"({"surfaces": [{"type": "mesh", "file": "cube.off", "robust": "yes"}], )" + kCamera + "}")
                .find("surfaces[0].robust: expected true or false"),
            std::string::npos);
  EXPECT_NE(error(R"({"surfaces": [{"type": "mesh", "file": "cube.off", "bvh": "high"}], )" + kCamera + "}")
                .find("surfaces[0].bvh: 'high' is not low or medium"),
            std::string::npos);
}

TEST_F(SceneFile, StreamSurfaces) {
  write("s.json", R"({"surfaces": [{"type": "stream", "id": "helix", "flow": "screw", "seed": [[0.5, 0, 0], [1.5, 0, 0]],
                      "time": 6.283185307179586, "seeds": 12, "refine": true}],
                      "camera": {"view": [0, 0, -1], "up": [0, 1, 0], "size": [32, 24]}})");
  const Scene scene = loadScene(dir_ / "s.json");
  // Straight down the z axis at radius 1: the helicoid's sheets at z = 0.2 (t + 2 pi k).
  const HitList hits = scene.surfaces->hitList(Ray{Vec3(1, 0, 5), Vec3(0, 0, -1)});
  ASSERT_GE(hits.size(), 1u);
  EXPECT_NEAR(hits[0].t, 5.0 - 0.2 * 2 * 3.14159265358979323846, 1e-8);  // the t = 2 pi sheet, refined
}

// 8^3 samples of 10 - |x - (3.5, 3.5, 3.5)|: nested spheres about the grid's centre.
SampledScalVolData ball() {
  Grid g;
  g.size = {8, 8, 8};
  std::vector<float> s(g.sampleCount());
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) s[g.index(i, j, k)] = float(10.0 - glm::length(Vec3(i, j, k) - Vec3(3.5)));
  return SampledScalVolData(g, std::move(s), "ball");
}

TEST_F(SceneFile, StackedIsoValuesShareTheVolume) {
  writeNrrd(ball(), dir_ / "ball.nrrd");
  const Scene scene = loadScene(write("v.json", R"({"surfaces": [{"id": "ball", "type": "volume", "file": "ball.nrrd", "iso": [7, 8]}], )" + kCamera + "}"));
  ASSERT_EQ(scene.surfaces->size(), 2u);
  EXPECT_EQ(scene.surfaces->id(1), "ball#1");
  const auto& a = dynamic_cast<const IsoSmurf&>(scene.surfaces->member(0));
  const auto& b = dynamic_cast<const IsoSmurf&>(scene.surfaces->member(1));
  EXPECT_EQ(&a.volume(), &b.volume());  // one volume for both iso-surfaces
  // and one min/max block table: the volume built it for the first and hands out the same.
  const auto& table = a.volume().asSampled()->blockRanges(a.options().kernel, a.options().blockSize);
  EXPECT_EQ(&table, &b.volume().asSampled()->blockRanges(b.options().kernel, b.options().blockSize));
  EXPECT_GT(a.activeBlockFraction(), 0.0);
  // Through the centre: in and out of both nested spheres (radii 3 and 2).
  EXPECT_EQ(scene.surfaces->hitList(Ray{Vec3(3.5, 3.5, -5), Vec3(0, 0, 1)}).size(), 4u);
}

// A deterministic scene against a reference image made by this code (checked by eye when it
// was made): guards the whole path scene file -> SmurfSet -> transparent rendering.
TEST(SceneReference, SmallAnalyticSceneMatchesTheReferenceImage) {
  const fs::path src = fs::path(SMURF_SOURCE_DIR);
  const Scene scene = loadScene(src / "tests/scene/scenes/small.json");
  const Image img = render(*scene.surfaces, *scene.camera, scene.options);
  const Image ref = readImage(src / "data/reference/scene_small_64x48.png");
  ASSERT_EQ(img.width(), ref.width());
  ASSERT_EQ(img.height(), ref.height());
  double worst = 0;
  for (int y = 0; y < ref.height(); ++y) {
    for (int x = 0; x < ref.width(); ++x) {
      const Vec3 d = glm::abs(glm::clamp(img.at(x, y), Vec3(0.0), Vec3(1.0)) - ref.at(x, y));
      worst = std::max({worst, d.x, d.y, d.z});
    }
  }
  EXPECT_LE(worst, 1.0 / 255.0 + 1e-6);  // 8-bit quantisation of the reference
}

// Volumes of every format by their file's extension, a DICOM series by its folder, and a
// stream surface of a VTK XML curvilinear grid: the same iso-surface hit from a NRRD, NIfTI,
// MetaImage and VTK XML copy of one volume.
TEST_F(SceneFile, VolumesAndFlowsOfEveryFormat) {
  const SampledScalVolData volume = ball();
  std::vector<double> hits;
  for (const char* name : {"ball.nrrd", "ball.nii.gz", "ball.mha", "ball.vti"}) {
    writeVolume(volume, dir_ / name);
    const Scene scene = loadScene(write("v.json", std::string(R"({"surfaces": [{"type": "volume", "file": ")") + name +
                                                      R"(", "iso": 7}], )" + kCamera + "}"));
    const auto p = scene.surfaces->firstHit(Ray{Vec3(3.5, 3.5, -5), Vec3(0, 0, 1)});
    ASSERT_TRUE(p) << name;
    hits.push_back(p->position().z);
  }
  EXPECT_NEAR(hits[0], 0.5, 0.1);  // radius 3 about z = 3.5, trilinear on the distance samples
  for (std::size_t f = 1; f < hits.size(); ++f) EXPECT_EQ(hits[f], hits[0]) << f;  // bit for bit as NRRD
  {  // "frame" picks a volume of a NIfTI series (a single volume is frame 0)
    const Scene scene = loadScene(write("f0.json", std::string(R"({"surfaces": [{"type": "volume", "file": "ball.nii.gz", "frame": 0, "iso": 7}], )") + kCamera + "}"));
    EXPECT_EQ(scene.surfaces->firstHit(Ray{Vec3(3.5, 3.5, -5), Vec3(0, 0, 1)})->position().z, hits[0]);
    for (const auto& [file, frame, message] : {std::tuple{"ball.nii.gz", "1", "surfaces[0].frame: '"},
                                               std::tuple{"ball.nrrd", "0", "frame: picks a volume of a NIfTI time series"},
                                               std::tuple{"ball.nii.gz", "0.5", "surfaces[0].frame: must be an integer from 0"}}) {
      try {
        loadScene(write("f.json", std::string(R"({"surfaces": [{"type": "volume", "file": ")") + file + R"(", "frame": )" + frame +
                                      R"(, "iso": 7}], )" + kCamera + "}"));
        ADD_FAILURE() << "no error for frame " << frame << " of " << file;
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      }
    }
  }
  if (vdbSupported()) {  // sparse: the same samples (its traversal clips differently: the last bits)
    writeVdb(volume, dir_ / "ball.vdb", VdbWriteOptions{.gridName = "ball", .background = 0.0f, .levelSet = true});
    const Scene scene = loadScene(write("v.json", std::string(R"({"surfaces": [{"type": "volume", "file": "ball.vdb", "iso": 7}], )") + kCamera + "}"));
    const auto& iso = dynamic_cast<const IsoSmurf&>(scene.surfaces->member(0));
    EXPECT_TRUE(iso.volume().asSparse());
    EXPECT_EQ(iso.options().orientation, IsoOrientation::LevelSet);  // the grid's class, no "orientation" given
    const auto p = scene.surfaces->firstHit(Ray{Vec3(3.5, 3.5, -5), Vec3(0, 0, 1)});
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->position().z, hits[0], 1e-12);
    const Scene named = loadScene(write("g.json", std::string(R"({"surfaces": [{"type": "volume", "file": "ball.vdb", "grid": "ball", "iso": 7, "orientation": "density"}], )") + kCamera + "}"));
    EXPECT_EQ(dynamic_cast<const IsoSmurf&>(named.surfaces->member(0)).options().orientation, IsoOrientation::Density);
    try {
      loadScene(write("n.json", std::string(R"({"surfaces": [{"type": "volume", "file": "ball.vdb", "grid": "nope", "iso": 7}], )") + kCamera + "}"));
      ADD_FAILURE() << "no error for a missing grid";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find("surfaces[0].grid"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("grid 'nope': not in the file, which holds 'ball' (float)"), std::string::npos) << e.what();
    }
  }
  const fs::path formats = fs::path(SMURF_SOURCE_DIR) / "data" / "formats";
  if (dicomSupported()) {
    const Scene ct = loadScene(write("ct.json", R"({"surfaces": [{"type": "volume", "file": ")" + (formats / "dicom_ct").string() +
                                                    R"(", "iso": -700}], )" + kCamera + "}"));
    EXPECT_EQ(ct.surfaces->size(), 1u);
  }
  const Scene flow = loadScene(write("f.json", R"({"surfaces": [{"type": "stream", "field": ")" +
                                                   (formats / "vts_appended_zlib.vts").string() +
                                                   R"(", "seed": [[1, 0.5, 1], [1, 2.5, 1]], "time": 0.3}], )" + kCamera + "}"));
  EXPECT_EQ(flow.surfaces->size(), 1u);
}

}  // namespace
}  // namespace smurf
