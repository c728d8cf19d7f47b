#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <algorithm>
#include <limits>
#include <random>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>

#include "smurf/smurf.h"

namespace smurf {
namespace {

namespace fs = std::filesystem;

// A fresh empty folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("smurf-test-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }
  std::size_t count() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(path_), fs::directory_iterator()));
  }

 private:
  fs::path path_;
};

TEST(Camera, CentreRayLooksAtTarget) {
  const Camera c(Vec3(0, 0, 5), Vec3(0.0), Vec3(0, 1, 0), 40.0, 101, 51);
  const Ray r = c.ray(50.5, 25.5);
  EXPECT_LT(glm::length(r.direction - Vec3(0, 0, -1)), 1e-15);
  EXPECT_EQ(r.origin, Vec3(0, 0, 5));
  // Top edge of the image at half the vertical field of view.
  const Ray top = c.ray(50.5, 0.0);
  EXPECT_NEAR(std::acos(-top.direction.z) * 180 / 3.14159265358979, 20.0, 1e-9);
  EXPECT_GT(top.direction.y, 0.0);
  // Pixel x grows to the right (+x when looking down -z with y up).
  EXPECT_GT(c.ray(100.0, 25.5).direction.x, 0.0);
}

TEST(Camera, BadArgumentsThrow) {
  EXPECT_THROW(Camera(Vec3(0.0), Vec3(0.0), Vec3(0, 1, 0), 40, 10, 10), InvalidArgument);
  EXPECT_THROW(Camera(Vec3(0, 0, 1), Vec3(0.0), Vec3(0, 0, 1), 40, 10, 10), InvalidArgument);
  EXPECT_THROW(Camera(Vec3(0, 0, 1), Vec3(0.0), Vec3(0, 1, 0), 180, 10, 10), InvalidArgument);
  EXPECT_THROW(Camera(Vec3(0, 0, 1), Vec3(0.0), Vec3(0, 1, 0), 40, 0, 10), InvalidArgument);
}

// Framing names what is wrong: the field of view (not the eye it would make), a box whose
// diagonal overflows (a mesh with coordinates near 1e308), not a "non-finite eye".
TEST(Camera, FramingErrorsNameTheirCause) {
  const Bounds box{Vec3(-1.0), Vec3(1.0)};
  auto message = [](const auto& call) {
    try {
      call();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { (void)Camera::framing(box, Vec3(0, 0, -1), Vec3(0, 1, 0), 0.0, 10, 10); })
                .find("vertical field of view must lie in (0, 180) degrees, got 0"),
            std::string::npos);
  EXPECT_NE(message([&] { (void)Camera::framing(box, Vec3(0, 0, -1), Vec3(0, 1, 0), 30.0, 0, 10); }).find("image size"),
            std::string::npos);
  const Bounds huge{Vec3(-1e308), Vec3(1e308)};
  EXPECT_NE(message([&] { (void)Camera::framing(huge, Vec3(0, 0, -1), Vec3(0, 1, 0), 30.0, 10, 10); })
                .find("too large to frame"),
            std::string::npos);
}

TEST(Camera, FramingShowsTheWholeBox) {
  const Bounds b{Vec3(-1.0, -2.0, -0.5), Vec3(1.0, 2.0, 0.5)};
  const Camera c = Camera::framing(b, Vec3(0, 0, -1), Vec3(0, 1, 0), 30, 200, 100);
  // Every box corner projects inside the image: the angle to the axis is within the fov.
  for (int i = 0; i < 8; ++i) {
    const Vec3 p(i & 1 ? b.hi.x : b.lo.x, i & 2 ? b.hi.y : b.lo.y, i & 4 ? b.hi.z : b.lo.z);
    const Vec3 d = glm::normalize(p - c.eye());
    const double vertical = std::atan2(std::fabs(d.y), -d.z) * 180 / 3.14159265358979;
    EXPECT_LT(vertical, 15.0);
  }
}

TEST(Image, PngAndExrRoundTrip) {
  TempDir dir;
  Image img(7, 5);
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x < 7; ++x) img.set(x, y, Vec3(x / 6.0, y / 4.0, 0.25));
  }
  writeImage(img, dir.path() / "a.png");
  writeImage(img, dir.path() / "a.exr");
  EXPECT_EQ(dir.count(), 2u);  // no temporary files left behind
  const Image png = readImage(dir.path() / "a.png");
  const Image exr = readImage(dir.path() / "a.exr");
  ASSERT_EQ(png.width(), 7);
  ASSERT_EQ(png.height(), 5);
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x < 7; ++x) {
      EXPECT_LT(glm::length(png.at(x, y) - img.at(x, y)), 1.0 / 255 * 1.8);  // 8-bit quantisation
      EXPECT_LT(glm::length(exr.at(x, y) - img.at(x, y)), 1e-3);  // half floats
    }
  }
}

// smurf writes PNG itself (no image module); OpenImageIO, an independent decoder, reads back
// exactly the nearest of the 256 levels of every value: levels and the points half-way between
// them, values outside [0, 1] and NaN, and 1.5 MB of noise (every row filter chosen, the zlib
// stream split over more than one IDAT chunk).
TEST(Image, PngLevelsAreExactAndReadBackByAnotherDecoder) {
  TempDir dir;
  std::vector<float> values;
  for (int k = 0; k <= 255; ++k) {
    values.push_back(float(k) / 255.0f);
    values.push_back((float(k) + 0.49f) / 255.0f);
    values.push_back((float(k) + 0.51f) / 255.0f);
  }
  for (float v : {-1.0f, -0.0f, 1.5f, 1e30f, -std::numeric_limits<float>::infinity(),
                  std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()}) {
    values.push_back(v);
  }
  auto expected = [](float v) {
    if (std::isnan(v)) return 0.0f;
    return float(std::lround(std::clamp(double(v), 0.0, 1.0) * 255.0)) / 255.0f;
  };
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> U(-0.1f, 1.1f);
  // One band of rows, eight (noise), and three whose last holds one row (the writer deflates
  // bands of 64 rows apart and joins them into one zlib stream).
  for (const auto& [w, h] : {std::pair{37, 21}, std::pair{1024, 512}, std::pair{53, 129}}) {
    Image img(w, h);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = 3 * (std::size_t(y) * w + x);
        Vec3 c;
        for (int a = 0; a < 3; ++a) c[a] = w < 100 ? values[(i + a) % values.size()] : U(rng);
        img.set(x, y, c);
      }
    }
    const auto path = dir.path() / ("levels" + std::to_string(w) + ".png");
    writeImage(img, path);
    const Image back = readImage(path);
    ASSERT_EQ(back.width(), w);
    ASSERT_EQ(back.height(), h);
    long wrong = 0;
    for (std::size_t i = 0; i < back.data().size(); ++i) {
      const float v = img.data()[i];
      if (std::fabs(back.data()[i] - expected(v)) > 1e-6f) {
        if (++wrong < 5) ADD_FAILURE() << "value " << v << " read back as " << back.data()[i] * 255 << "/255";
      }
    }
    EXPECT_EQ(wrong, 0) << w << "x" << h;
  }
  // The noise does not compress: its stream spans two IDAT chunks of at most 1 MiB.
  std::ifstream in(dir.path() / "levels1024.png", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t idats = 0;
  for (std::size_t at = 8; at + 12 <= bytes.size();) {  // length, type, data, CRC
    std::uint32_t length = 0;
    for (int k = 0; k < 4; ++k) length = length << 8 | static_cast<unsigned char>(bytes[at + k]);
    EXPECT_LE(length, 1u << 20);
    idats += bytes.compare(at + 4, 4, "IDAT") == 0;
    at += 12 + length;
  }
  EXPECT_GE(idats, 2u);
  // The file ends with the one IEND chunk there is: length 0, its type, and its fixed CRC-32.
  const std::string iend("\0\0\0\0IEND\xae\x42\x60\x82", 12);
  ASSERT_GE(bytes.size(), 12u);
  EXPECT_EQ(bytes.substr(bytes.size() - 12), iend);
}

TEST(Image, WriteErrorsAreFileErrorsAndLeaveNothing) {
  TempDir dir;
  const Image img(4, 4);
  try {
    writeImage(img, dir.path() / "missing-folder" / "a.png");
    FAIL() << "no throw";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("missing-folder"), std::string::npos) << e.what();
  }
  EXPECT_THROW(writeImage(img, dir.path() / "a.unknown-format"), FileError);
  EXPECT_EQ(dir.count(), 0u);
  // An output path that is a directory: the rename's own reason, not the cleanup's "Success".
  std::filesystem::create_directory(dir.path() / "taken.png");
  try {
    writeImage(img, dir.path() / "taken.png");
    FAIL() << "no throw";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("Is a directory"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("Success"), std::string::npos) << e.what();
  }
  EXPECT_EQ(dir.count(), 1u);  // the directory, and no temporary file beside it
  std::filesystem::remove(dir.path() / "taken.png");
  EXPECT_THROW(readImage(dir.path() / "nope.png"), FileError);
  std::ofstream(dir.path() / "garbage.png") << "not a png";
  EXPECT_THROW(readImage(dir.path() / "garbage.png"), FileError);
  EXPECT_THROW(Image(0, 3), InvalidArgument);
}

TEST(Colormap, DivergingEndsAndMiddle) {
  const Vec3 lo = divergingColor(-1.0), mid = divergingColor(0.0), hi = divergingColor(1.0);
  EXPECT_GT(lo.z, lo.x);  // blue
  EXPECT_GT(hi.x, hi.z);  // red
  EXPECT_NEAR(mid.x, mid.z, 1e-12);  // neutral
  EXPECT_EQ(divergingColor(5.0), hi);  // clamped
}

TEST(Render, ContourOfASphere) {
  auto s = AnaSmurf::sphere(Vec3(0.0), 1.0);
  const Camera cam(Vec3(0, 0, 10), Vec3(0.0), Vec3(0, 1, 0), 15.0, 101, 101);
  RenderOptions o;
  o.mode = RenderMode::Contour;
  const Image img = render(*s, cam, o);
  EXPECT_EQ(img.at(50, 50), Vec3(1.0));  // facing the camera: no contour
  EXPECT_EQ(img.at(0, 0), Vec3(1.0));    // miss: background
  // Just inside the silhouette (the sphere spans about +-38.5 pixels here), dark ink.
  int dark = 0;
  for (int x = 0; x < 101; ++x) dark += img.at(x, 50).x < 0.5;
  EXPECT_GE(dark, 4);
  EXPECT_LE(dark, 30);
  EXPECT_LT(img.at(50 - 37, 50).x, 0.5);
}

TEST(Render, CurvatureOfASphereIsUniform) {
  auto s = AnaSmurf::sphere(Vec3(0.0), 2.0);
  const Camera cam(Vec3(0, 0, 10), Vec3(0.0), Vec3(0, 1, 0), 30.0, 64, 64);
  RenderOptions o;
  o.mode = RenderMode::Curvature;
  o.legend = false;
  o.curvatureLimit = 1.0;  // mean curvature 0.5: halfway to full red
  const Image img = render(*s, cam, o);
  const Vec3 c = img.at(32, 32);
  EXPECT_LT(glm::length(c - divergingColor(0.5)), 0.01);
  EXPECT_GT(c.x, c.z);
}

TEST(Transparent, CompositingOfKnownLayers) {
  // Two planes facing the camera at z = 0 and z = -1; head-on rays see |n . d| = 1.
  auto front = AnaSmurf::implicit([](const auto& p) { return p.z + 0.0 * p.x; }, Bounds{Vec3(-2, -2, -0.5), Vec3(2, 2, 0.5)});
  auto back = AnaSmurf::implicit([](const auto& p) { return p.z + 1.0 + 0.0 * p.x; }, Bounds{Vec3(-2, -2, -1.5), Vec3(2, 2, -0.5)});
  const auto set = SmurfSet::create({{front, "front"}, {back, "back"}});
  const Camera cam(Vec3(0, 0, 10), Vec3(0.0), Vec3(0, 1, 0), 1.0, 3, 3);
  RenderOptions o;
  o.mode = RenderMode::Transparent;
  o.background = Vec3(0.0, 0.0, 1.0);
  o.materials = {Material{Vec3(1, 0, 0), 0.25}, Material{Vec3(0, 1, 0), 0.5}};
  const Image img = render(*set, cam, o);
  // shade = 0.2 + 0.8 |n . d| = 1 for head-on rays (to float precision of the image).
  const Vec3 expect = 0.25 * Vec3(1, 0, 0) + 0.75 * 0.5 * Vec3(0, 1, 0) + 0.75 * 0.5 * Vec3(0, 0, 1);
  EXPECT_LT(glm::length(img.at(1, 1) - expect), 1e-5);
  // Opaque front layer hides everything behind it.
  o.materials[0].opacity = 1.0;
  EXPECT_LT(glm::length(render(*set, cam, o).at(1, 1) - Vec3(1, 0, 0)), 1e-5);
  // Curvature-modulated opacity: a plane has no curvature, so it vanishes.
  o.materials[0].modulation = OpacityModulation::MaxAbsCurvature;
  const Vec3 only = 0.5 * Vec3(0, 1, 0) + 0.5 * Vec3(0, 0, 1);
  EXPECT_LT(glm::length(render(*set, cam, o).at(1, 1) - only), 1e-5);
  o.materials[0].opacity = 2.0;
  EXPECT_THROW(render(*set, cam, o), InvalidArgument);
}

// The PNG writer filters and deflates bands of rows on every core: the file's bytes are the
// same on one thread and on two.
TEST(Image, PngBytesDoNotDependOnTheThreads) {
  TempDir dir;
  Image img(300, 200);
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 300; ++x) img.set(x, y, Vec3(0.5 + 0.5 * std::sin(0.05 * x * y), y / 199.0, (x % 7) / 6.0));
  }
  std::string bytes[2];
  for (int threads : {1, 2}) {
    setMaxThreads(threads);
    const auto path = dir.path() / ("t" + std::to_string(threads) + ".png");
    writeImage(img, path);
    std::ifstream in(path, std::ios::binary);
    bytes[threads - 1].assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  setMaxThreads(0);
  EXPECT_GT(bytes[0].size(), 1000u);
  EXPECT_TRUE(bytes[0] == bytes[1]) << "the PNG written on 1 thread differs from the one on 2";
}

// setMaxThreads caps every parallel loop of the process; 0 lifts the cap.
TEST(Parallel, MaxThreadsCapsTheLoops) {
  auto threadsUsed = [] {
    std::mutex m;
    std::set<std::thread::id> ids;
    parallelFor(2000, [&](std::size_t) {
      volatile double x = 0.0;
      for (int k = 0; k < 20000; ++k) x = x + std::sqrt(double(k));
      const std::lock_guard<std::mutex> lock(m);
      ids.insert(std::this_thread::get_id());
    });
    return ids.size();
  };
  setMaxThreads(1);
  EXPECT_EQ(maxThreads(), 1);
  EXPECT_EQ(threadsUsed(), 1u);
  setMaxThreads(0);
  EXPECT_EQ(maxThreads(), 0);
  if (std::thread::hardware_concurrency() > 1) {
    EXPECT_GT(threadsUsed(), 1u);  // more than one where the machine has them
  }
  EXPECT_THROW(setMaxThreads(-1), InvalidArgument);
  EXPECT_THROW(setMaxThreads(5000), InvalidArgument);
  EXPECT_EQ(maxThreads(), 0);
}

}  // namespace
}  // namespace smurf

// Wide images on one and two threads: a mesh's picture covers exactly the pixels whose ray
// hits it, as firstHit says pixel by pixel.
TEST(Render, MeshPixelsAreWhatFirstHitSaysAtEveryImageWidth) {
  const auto s = smurf::PolySmurf::fromMesh(smurf::reference::icosphere(3).mesh, "icosphere");
  for (int threads : {1, 2}) {
    const auto cam = smurf::Camera::framing(s->bounds(), smurf::Vec3(0, 0, -1), smurf::Vec3(0, 1, 0), 40, 777, 41);
    smurf::RenderOptions o;
    o.mode = smurf::RenderMode::Shaded;
    o.background = smurf::Vec3(1.0, 0.0, 1.0);  // a colour no shaded pixel has
    o.parallel.threads = threads;
    const smurf::Image image = smurf::render(*s, cam, o);
    // The renderer casts each tile's rays as one batch (4 x 4 blocks, which a mesh traverses as
    // packets); every pixel must still be what firstHit says, to the bit of its shade (no
    // lights: the diffuse factor is |d . n|; the image keeps floats).
    long wrong = 0, hits = 0, shadeWrong = 0;
    smurf::Image expected(cam.width(), cam.height(), o.background);
    for (int y = 0; y < cam.height(); ++y) {
      for (int x = 0; x < cam.width(); ++x) {
        const smurf::Ray ray = cam.ray(x + 0.5, y + 0.5);
        const auto p = s->firstHit(ray);
        hits += bool(p);
        wrong += bool(p) == (image.at(x, y) == o.background);
        if (!p) continue;
        expected.set(x, y, o.surfaceColor * (0.15 + 0.85 * std::fabs(glm::dot(ray.direction, p->normal()))));
        shadeWrong += expected.at(x, y) != image.at(x, y);
      }
    }
    EXPECT_EQ(wrong, 0) << threads << " threads";
    EXPECT_EQ(shadeWrong, 0) << threads << " threads";
    // The same mesh in a set, whose queries go one ray at a time (no packets), gives the same
    // pictures to the bit in every mode, hit lists (transparent) included.
    const auto set = smurf::SmurfSet::create({{s, "mesh"}});
    for (auto mode : {smurf::RenderMode::Shaded, smurf::RenderMode::Transparent, smurf::RenderMode::Curvature}) {
      o.mode = mode;
      const smurf::Image mine = smurf::render(*s, cam, o), alone = smurf::render(*set, cam, o);
      long differ = 0;
      for (int y = 0; y < cam.height(); ++y) {
        for (int x = 0; x < cam.width(); ++x) differ += mine.at(x, y) != alone.at(x, y);
      }
      EXPECT_EQ(differ, 0) << threads << " threads, mode " << int(mode);
    }
    EXPECT_GT(hits, 300) << threads << " threads";  // the sphere is in the picture
  }
}
