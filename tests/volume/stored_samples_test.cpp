// Volumes keep 8- and 16-bit integer samples as they are: the same field, bit for bit, as the
// float volume of the same numbers, in a quarter or half of the memory; readers keep the
// file's type and writers write it.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "smurf/smurf.h"
#include "support/temp_dir.h"
#include "volume/grid_util.h"

namespace smurf {
namespace {

namespace fs = std::filesystem;

Grid oddGrid() {
  Grid g;
  g.size = {11, 9, 8};
  g.spacing = Vec3(0.5, 0.75, 1.25);
  g.origin = Vec3(-2.0, 1.0, 0.5);
  return g;
}

// A smooth blob of T's range plus noise, so that every kernel sees varied coefficients.
template <class T>
std::vector<T> blob(const Grid& g, unsigned seed) {
  const double lo = double(std::numeric_limits<T>::min()), hi = double(std::numeric_limits<T>::max());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-0.05, 0.05);
  std::vector<T> v(g.sampleCount());
  for (int k = 0; k < g.size[2]; ++k) {
    for (int j = 0; j < g.size[1]; ++j) {
      for (int i = 0; i < g.size[0]; ++i) {
        const double r2 = (i - 5.2) * (i - 5.2) + (j - 4.1) * (j - 4.1) + (k - 3.7) * (k - 3.7);
        const double f = std::clamp(std::exp(-r2 / 12.0) + noise(rng), 0.0, 1.0);
        v[g.index(i, j, k)] = T(std::lround(lo + f * (hi - lo)));
      }
    }
  }
  return v;
}

template <class T>
class StoredSamples : public ::testing::Test {};
using Types = ::testing::Types<std::uint8_t, std::int8_t, std::uint16_t, std::int16_t>;
TYPED_TEST_SUITE(StoredSamples, Types);

// Everything a volume answers, on the stored type and on float: exactly the same.
TYPED_TEST(StoredSamples, ReconstructLikeTheFloatVolumeOfTheSameNumbers) {
  using T = TypeParam;
  const Grid g = oddGrid();
  const std::vector<T> values = blob<T>(g, 1);
  const std::vector<float> floats(values.begin(), values.end());
  const SampledScalVolData stored(g, values, "stored"), wide(g, floats, "float");

  EXPECT_EQ(stored.samples().type(), voxelTypeOf<T>());
  EXPECT_EQ(stored.samples().bytes(), values.size() * sizeof(T));
  EXPECT_EQ(wide.samples().bytes(), values.size() * sizeof(float));
  EXPECT_EQ(stored.samples(), wide.samples());
  EXPECT_EQ(stored.samples().toFloats(), floats);
  EXPECT_EQ(stored.minValue(), wide.minValue());
  EXPECT_EQ(stored.maxValue(), wide.maxValue());
  EXPECT_LT(stored.minValue(), stored.maxValue());
  const auto span = stored.samples().template as<T>();
  ASSERT_EQ(span.size(), values.size());
  EXPECT_TRUE(std::equal(span.begin(), span.end(), values.begin()));

  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const Bounds box = g.bounds();
  for (Kernel kernel : {Kernel::Trilinear, Kernel::CatmullRom, Kernel::BSpline, Kernel::BSplineInterpolating}) {
    SCOPED_TRACE(kernelName(kernel));
    VoxelCache a, b;
    for (int n = 0; n < 400; ++n) {
      // Inside and up to a sixth beyond the box (clamped reconstruction at the border).
      Vec3 p;
      for (int q = 0; q < 3; ++q) p[q] = 0.5 * (box.lo[q] + box.hi[q]) + U(rng) * 0.6 * (box.hi[q] - box.lo[q]);
      ASSERT_EQ(stored.value(p, kernel, a), wide.value(p, kernel, b));
      const FieldSample fs = stored.evaluate(p, kernel, a), fw = wide.evaluate(p, kernel, b);
      ASSERT_EQ(fs.value, fw.value);
      ASSERT_EQ(fs.gradient, fw.gradient);
      for (int r = 0; r < 3; ++r) ASSERT_EQ(fs.hessian[r], fw.hessian[r]);
    }
    for (int c = 0; c < 60; ++c) {
      const int cell[3] = {c % (g.size[0] - 1), c / 3 % (g.size[1] - 1), c / 7 % (g.size[2] - 1)};
      ASSERT_EQ(stored.cellRange(cell, kernel, a), wide.cellRange(cell, kernel, b));
    }
    for (int block : {1, 3, 8}) ASSERT_EQ(stored.blockRanges(kernel, block), wide.blockRanges(kernel, block));
    EXPECT_EQ(stored.coefficients(kernel), wide.coefficients(kernel));
  }
  const int cell[3] = {3, 2, 4};
  float c8[8], w8[8];
  stored.cellCorners(cell, c8);
  wide.cellCorners(cell, w8);
  EXPECT_EQ(std::memcmp(c8, w8, sizeof c8), 0);
  EXPECT_EQ(c8[7], float(values[g.index(4, 3, 5)]));
  EXPECT_EQ(stored.sample(-3, 100, 2), wide.sample(-3, 100, 2));
  EXPECT_EQ(stored.centralDifferenceGradient(g.toWorld(Vec3(4.3, 2.2, 5.9))), wide.centralDifferenceGradient(g.toWorld(Vec3(4.3, 2.2, 5.9))));
  // Blurring reads the stored samples and gives float.
  const auto bs = stored.blurred(0.8, {2, 1, 3}), bw = wide.blurred(0.8, {2, 1, 3});
  EXPECT_EQ(bs->samples().type(), VoxelType::Float32);
  EXPECT_EQ(bs->samples(), bw->samples());
  EXPECT_EQ(bs->grid().size, bw->grid().size);
}

// Iso-surfaces of both: the same hits, normals and curvatures, for the exact trilinear
// traversal (which reads cell corners directly) and a cubic kernel (which gathers).
TYPED_TEST(StoredSamples, IsoSurfacesHitLikeTheFloatVolume) {
  using T = TypeParam;
  const Grid g = oddGrid();
  const std::vector<T> values = blob<T>(g, 3);
  auto stored = std::make_shared<SampledScalVolData>(g, values, "stored");
  auto wide = std::make_shared<SampledScalVolData>(g, std::vector<float>(values.begin(), values.end()), "float");
  const double iso = 0.5 * (double(stored->minValue()) + double(stored->maxValue()));
  for (Kernel kernel : {Kernel::Trilinear, Kernel::CatmullRom}) {
    SCOPED_TRACE(kernelName(kernel));
    IsoOptions options;
    options.kernel = kernel;
    options.blockSize = 2;
    const auto a = IsoSmurf::create(stored, iso, options), b = IsoSmurf::create(wide, iso, options);
    EXPECT_EQ(a->activeBlockFraction(), b->activeBlockFraction());
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> U(-1.0, 9.0);
    int hits = 0;
    for (int n = 0; n < 600; ++n) {
      const Vec3 from(U(rng) - 2.0, U(rng), -4.0), to(U(rng) - 2.0, U(rng), 14.0);
      const Ray ray{from, glm::normalize(to - from)};
      const HitList ha = a->hitList(ray), hb = b->hitList(ray);
      ASSERT_EQ(ha.size(), hb.size()) << n;
      for (std::size_t k = 0; k < ha.size(); ++k) {
        ASSERT_EQ(ha[k].t, hb[k].t);
        const SmurfPoint pa = a->point(ha, k), pb = b->point(hb, k);
        ASSERT_EQ(pa.normal(), pb.normal());
        ASSERT_EQ(pa.curvature().k1, pb.curvature().k1);
        ASSERT_EQ(pa.curvature().k2, pb.curvature().k2);
      }
      hits += int(ha.size());
    }
    EXPECT_GT(hits, 300);  // not vacuous
  }
}

class StoredSampleFiles : public testing::TempDirTest {};

// Every writer writes the stored type and every reader keeps it.
template <class T>
class StoredSamplesRoundTrip : public testing::TempDirTest {};
TYPED_TEST_SUITE(StoredSamplesRoundTrip, Types);
TYPED_TEST(StoredSamplesRoundTrip, WritersWriteAndReadersKeepTheType) {
  using T = TypeParam;
  const Grid g = oddGrid();
  const SampledScalVolData v(g, blob<T>(g, 5), "typed");
  for (const char* name : {"a.nrrd", "a.nii", "a.nii.gz", "a.mha", "a.vti"}) {
    SCOPED_TRACE(name);
    const fs::path path = this->dir_ / name;
    writeVolume(v, path);
    const auto back = readVolume(path);
    EXPECT_EQ(back->samples().type(), voxelTypeOf<T>());
    EXPECT_EQ(back->samples(), v.samples());
    EXPECT_EQ(back->grid().size, g.size);
  }
  writeVti(v, this->dir_ / "ascii.vti", VtkXmlFormat::Ascii, false);
  const auto ascii = readVolume(this->dir_ / "ascii.vti");
  EXPECT_EQ(ascii->samples().type(), voxelTypeOf<T>());
  EXPECT_EQ(ascii->samples(), v.samples());
  // The file is the stored size: a uint8 NIfTI holds one byte a voxel after its header.
  EXPECT_EQ(fs::file_size(this->dir_ / "a.nii"), 352 + g.sampleCount() * sizeof(T));
}

TEST_F(StoredSampleFiles, ReadersKeepNarrowTypesAndWidenTheRest) {
  Grid g;
  g.size = {2, 3, 2};
  auto bytes = [](const auto& v) { return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0])); };
  std::vector<std::uint16_t> u16(12);
  std::vector<std::int32_t> i32(12);
  for (int i = 0; i < 12; ++i) u16[i] = std::uint16_t(5000 * i), i32[i] = 100000 * i - 7;
  const auto a = readRaw(file("u16.raw", bytes(u16)), parseRawFormat("2x3x2:uint16"));
  EXPECT_EQ(a->samples().type(), VoxelType::UInt16);
  EXPECT_EQ(a->samples().as<std::uint16_t>()[11], 55000);
  const auto b = readRaw(file("i32.raw", bytes(i32)), parseRawFormat("2x3x2:int32"));
  EXPECT_EQ(b->samples().type(), VoxelType::Float32);
  EXPECT_EQ(b->samples()[11], float(1099993));
  // Big-endian 16-bit voxels, byte-swapped into their own type.
  std::string big;
  for (std::uint16_t x : u16) big += std::string{char(x >> 8), char(x & 0xff)};
  const auto c = readNrrd(file("be.nrrd", "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 2 3 2\nendian: big\nencoding: raw\n\n" + big));
  EXPECT_EQ(c->samples().type(), VoxelType::UInt16);
  EXPECT_EQ(c->samples(), a->samples());
  // A file that scales its values (NIfTI's scl_slope) gives float.
  const SampledScalVolData u8(g, std::vector<std::uint8_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 255}, "u8");
  writeNifti(u8, dir_ / "s.nii");
  std::string nii = [&] {
    std::ifstream in(dir_ / "s.nii", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  const float slope = 0.5f, inter = 10.0f;
  std::memcpy(nii.data() + 112, &slope, 4);
  std::memcpy(nii.data() + 116, &inter, 4);
  const auto scaled = readNifti(file("scaled.nii", nii));
  EXPECT_EQ(scaled->samples().type(), VoxelType::Float32);
  EXPECT_EQ(scaled->samples()[11], 0.5f * 255 + 10);
  EXPECT_EQ(readNifti(dir_ / "s.nii")->samples().type(), VoxelType::UInt8);
  // VTK legacy SCALARS of a 16-bit type, binary (big-endian) and ASCII, keep it; an ASCII array
  // whose numbers do not fit its declared type is kept as float.
  const std::string head = "# vtk DataFile Version 3.0\nv\n";
  const std::string grid = "DATASET STRUCTURED_POINTS\nDIMENSIONS 2 3 2\nSPACING 1 1 1\nORIGIN 0 0 0\nPOINT_DATA 12\n";
  const auto vb = readVtkScalars(file("b.vtk", head + "BINARY\n" + grid + "SCALARS d unsigned_short\nLOOKUP_TABLE default\n" + big));
  EXPECT_EQ(vb->samples().type(), VoxelType::UInt16);
  EXPECT_EQ(vb->samples(), a->samples());
  const auto va = readVtkScalars(file("a.vtk", head + "ASCII\n" + grid + "SCALARS d short\nLOOKUP_TABLE default\n-5 0 1 2 3 4 5 6 7 8 9 30000\n"));
  EXPECT_EQ(va->samples().type(), VoxelType::Int16);
  EXPECT_EQ(va->samples()[0], -5.0f);
  const auto vf = readVtkScalars(file("f.vtk", head + "ASCII\n" + grid + "SCALARS d unsigned_char\nLOOKUP_TABLE default\n0 1 2 3 4 5 6 7 8 9 10 300\n"));
  EXPECT_EQ(vf->samples().type(), VoxelType::Float32);
  EXPECT_EQ(vf->samples()[11], 300.0f);
}

// DICOM's rescaled pixels arrive as float and are kept in the narrowest integer type that
// holds every one of them exactly.
TEST(StoredSampleView, WholeNumbersAreNarrowedOnlyWhenATypeHoldsThemAll) {
  auto typeOf = [](std::vector<float> v) {
    const std::vector<float> copy = v;
    const SampleVector s = detail::narrowedIntegers(std::move(v));
    const VoxelType t = std::visit([](const auto& x) { return voxelTypeOf<typename std::decay_t<decltype(x)>::value_type>(); }, s);
    // The values survive whatever the type.
    std::visit([&](const auto& x) { EXPECT_TRUE(std::equal(x.begin(), x.end(), copy.begin(), [](auto a, float b) { return float(a) == b || (std::isnan(float(a)) && std::isnan(b)); })); }, s);
    return t;
  };
  EXPECT_EQ(typeOf({0, 17, 255}), VoxelType::UInt8);
  EXPECT_EQ(typeOf({-1, 100, 127}), VoxelType::Int8);
  EXPECT_EQ(typeOf({0, 300, 65535}), VoxelType::UInt16);
  EXPECT_EQ(typeOf({-1024, 3071, 32767}), VoxelType::Int16);
  EXPECT_EQ(typeOf({-1, 40000}), VoxelType::Float32);   // no 16-bit type holds both
  EXPECT_EQ(typeOf({-40000, 0}), VoxelType::Float32);
  EXPECT_EQ(typeOf({1, 2.5f}), VoxelType::Float32);     // not whole
  EXPECT_EQ(typeOf({1, std::nanf("")}), VoxelType::Float32);
}

TEST(StoredSampleView, AsTheWrongTypeNamesBoth) {
  Grid g;
  g.size = {2, 2, 2};
  const SampledScalVolData v(g, std::vector<std::int16_t>{-3, 0, 1, 2, 3, 4, 5, 32767}, "s");
  EXPECT_EQ(v.samples().as<std::int16_t>()[0], -3);
  try {
    (void)v.samples().as<float>();
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "SampleView::as: the samples are int16, not float32");
  }
  // Iterating gives floats.
  std::vector<float> seen;
  for (float x : v.samples()) seen.push_back(x);
  EXPECT_EQ(seen, (std::vector<float>{-3, 0, 1, 2, 3, 4, 5, 32767}));
  EXPECT_THROW(SampledScalVolData(g, std::vector<std::uint8_t>(7), "short"), InvalidArgument);
}

}  // namespace
}  // namespace smurf
