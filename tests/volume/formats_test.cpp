// NIfTI, MetaImage, VTK XML image data and DICOM series: files written by other projects
// (data/formats/, made by make_format_fixtures.py with nibabel, VTK, pydicom and GDCM) read as
// those projects read them (DICOM: at the positions the standard's formula gives), round trips
// through smurf's writers, every datatype and byte order, the layout variants, and tables of
// hostile files that must give a FileError naming the file and the field.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "smurf/smurf.h"
#include "support/files.h"
#include "support/temp_dir.h"

namespace smurf {
namespace {

namespace fs = std::filesystem;

class Formats : public testing::TempDirTest {};

const fs::path kFixtures = testing::formatFixtures();

TEST(FormatFixtures, ReadAsNibabelAndVtkReadThem) {
  std::ifstream in(kFixtures / "expected.json");
  ASSERT_TRUE(in) << kFixtures;
  const auto expected = nlohmann::json::parse(in);
  ASSERT_GE(expected.size(), 6u);
  for (const auto& [name, e] : expected.items()) {
    SCOPED_TRACE(name);
    if (fs::is_directory(kFixtures / name) && !dicomSupported()) continue;  // dicom_test checks the message
    const auto volume = readVolume(kFixtures / name);
    const Grid& g = volume->grid();
    const auto size = e["size"].get<std::vector<int>>();
    ASSERT_EQ(g.size, (std::array<int, 3>{size[0], size[1], size[2]}));
    const auto m = e["index_to_world"].get<std::vector<std::vector<double>>>();
    double worst = 0.0;
    for (int k = 0; k < g.size[2]; ++k) {
      for (int j = 0; j < g.size[1]; ++j) {
        for (int i = 0; i < g.size[0]; ++i) {
          const Vec3 world = g.toWorld(Vec3(i, j, k));
          for (int r = 0; r < 3; ++r) {
            const double want = m[r][0] * i + m[r][1] * j + m[r][2] * k + m[r][3];
            worst = std::max(worst, std::fabs(world[r] - want) / (1.0 + std::fabs(want)));
          }
        }
      }
    }
    // Both compute in double from the header's float32 (or double) numbers; what is left is
    // the rounding of the qform's quaternion algebra and of the spacing/direction split.
    EXPECT_LT(worst, 1e-12) << "index-to-world differs from the other project's by " << worst;
    // The stored type: the file's own for 8- and 16-bit integers and float32 (as each file's
    // header declares it), float for wider types and scaled values; DICOM's rescaled integers
    // in the narrowest integer type that holds them.
    static const std::map<std::string, VoxelType> stored = {
        {"nifti1_int16_sform.nii.gz", VoxelType::Int16}, {"nifti1_uint16be_qform.nii", VoxelType::Float32},  // scl_slope
        {"nifti2_float64.nii", VoxelType::Float32},      {"pair_uint8.hdr", VoxelType::UInt8},
        {"meta_short.mhd", VoxelType::Int16},            {"meta_float_zlib.mha", VoxelType::Float32},
        {"vti_ascii.vti", VoxelType::Int16},             {"vti_appended_raw.vti", VoxelType::UInt16},
        {"vti_binary_be_pieces.vti", VoxelType::UInt8},  {"vti_appended_zlib_be.vti", VoxelType::Float32},  // Int32
        {"vti_binary.vti", VoxelType::Float32}};
    const auto want = stored.find(name);
    EXPECT_EQ(volume->samples().type(), want != stored.end() ? want->second
                                         : name.rfind("dicom", 0) == 0 ? VoxelType::Int16  // -1104 .. -214
                                                                         : VoxelType::Float32);
    const auto values = e["values_x_fastest"].get<std::vector<double>>();
    ASSERT_EQ(values.size(), volume->samples().size());
    for (std::size_t i = 0; i < values.size(); ++i) {
      ASSERT_EQ(volume->samples()[i], float(values[i])) << "sample " << i;
    }
  }
}

// A NIfTI header byte by byte, at the offsets of the NIfTI-1 and NIfTI-2 standards.
struct NiftiSpec {
  int version = 1;
  bool big = false;
  bool singleFile = true;
  std::int64_t dim[8] = {3, 3, 2, 2, 1, 1, 1, 1};
  int datatype = 2, bitpix = 8;
  double pixdim[8] = {1, 1, 1, 1, 0, 0, 0, 0};
  double voxOffset = -1;  // -1: right after the header and the extension flag (0 for a pair)
  double slope = 0, inter = 0;
  int qformCode = 0, sformCode = 0;
  double quatern[3] = {0, 0, 0}, qoffset[3] = {0, 0, 0};
  double srow[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
  std::string magic;  // empty: the right one

  std::size_t headerBytes() const { return version == 1 ? 348 : 540; }
  std::size_t offset() const { return voxOffset >= 0 ? std::size_t(voxOffset) : singleFile ? headerBytes() + 4 : 0; }

  template <class T>
  void put(std::string& h, std::size_t at, T value) const {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));
    if (big) std::reverse(b, b + sizeof(T));
    std::memcpy(h.data() + at, b, sizeof(T));
  }
  // The header (and, for a single file, the extension flag and the padding to the data).
  std::string header() const {
    std::string h(singleFile ? std::max(offset(), headerBytes()) : headerBytes(), '\0');
    if (version == 1) {
      put<std::int32_t>(h, 0, 348);
      for (int i = 0; i < 8; ++i) put<std::int16_t>(h, 40 + 2 * i, std::int16_t(dim[i]));
      put<std::int16_t>(h, 70, std::int16_t(datatype));
      put<std::int16_t>(h, 72, std::int16_t(bitpix));
      for (int i = 0; i < 8; ++i) put<float>(h, 76 + 4 * i, float(pixdim[i]));
      put<float>(h, 108, float(voxOffset >= 0 ? voxOffset : double(offset())));
      put<float>(h, 112, float(slope));
      put<float>(h, 116, float(inter));
      put<std::int16_t>(h, 252, std::int16_t(qformCode));
      put<std::int16_t>(h, 254, std::int16_t(sformCode));
      for (int i = 0; i < 3; ++i) put<float>(h, 256 + 4 * i, float(quatern[i]));
      for (int i = 0; i < 3; ++i) put<float>(h, 268 + 4 * i, float(qoffset[i]));
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) put<float>(h, 280 + 16 * r + 4 * c, float(srow[r][c]));
      }
      const std::string m = magic.empty() ? std::string(singleFile ? "n+1" : "ni1", 4) : magic;
      std::memcpy(h.data() + 344, m.data(), 4);
    } else {
      put<std::int32_t>(h, 0, 540);
      const std::string m = magic.empty() ? std::string(singleFile ? "n+2" : "ni2", 4) + "\r\n\032\n" : magic;
      std::memcpy(h.data() + 4, m.data(), 8);
      put<std::int16_t>(h, 12, std::int16_t(datatype));
      put<std::int16_t>(h, 14, std::int16_t(bitpix));
      for (int i = 0; i < 8; ++i) put<std::int64_t>(h, 16 + 8 * i, dim[i]);
      for (int i = 0; i < 8; ++i) put<double>(h, 104 + 8 * i, pixdim[i]);
      put<std::int64_t>(h, 168, std::int64_t(offset()));
      put<double>(h, 176, slope);
      put<double>(h, 184, inter);
      put<std::int32_t>(h, 344, qformCode);
      put<std::int32_t>(h, 348, sformCode);
      for (int i = 0; i < 3; ++i) put<double>(h, 352 + 8 * i, quatern[i]);
      for (int i = 0; i < 3; ++i) put<double>(h, 376 + 8 * i, qoffset[i]);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) put<double>(h, 400 + 32 * r + 8 * c, srow[r][c]);
      }
    }
    return h;
  }
  // `count` voxels of the datatype, voxel n holding n * 3 - 7 (negative only for signed
  // types), in the header's byte order.
  std::string voxels(std::size_t count) const {
    std::string out;
    for (std::size_t n = 0; n < count; ++n) {
      const double v = double(n) * 3 - (datatype == 2 || datatype == 512 || datatype == 768 || datatype == 1280 ? 0 : 7);
      unsigned char b[8];
      std::size_t size = std::size_t(bitpix / 8);
      switch (datatype) {
        case 2: b[0] = (unsigned char)v; break;
        case 256: b[0] = (unsigned char)(signed char)v; break;
        case 4: { auto x = std::int16_t(v); std::memcpy(b, &x, 2); break; }
        case 512: { auto x = std::uint16_t(v); std::memcpy(b, &x, 2); break; }
        case 8: { auto x = std::int32_t(v); std::memcpy(b, &x, 4); break; }
        case 768: { auto x = std::uint32_t(v); std::memcpy(b, &x, 4); break; }
        case 1024: { auto x = std::int64_t(v); std::memcpy(b, &x, 8); break; }
        case 1280: { auto x = std::uint64_t(v); std::memcpy(b, &x, 8); break; }
        case 16: { auto x = float(v); std::memcpy(b, &x, 4); break; }
        case 64: { std::memcpy(b, &v, 8); break; }
        default: size = std::size_t(bitpix / 8); std::memset(b, 0, 8); break;
      }
      if (big) std::reverse(b, b + size);
      out.append(reinterpret_cast<const char*>(b), size);
    }
    return out;
  }
  std::size_t count() const { return std::size_t(dim[1] * dim[2] * dim[3]); }
  // The header and its voxels (no more than 64 of them: a lying header claims more).
  std::string file() const { return header() + voxels(std::min<std::size_t>(count(), 64)); }
};

TEST_F(Formats, NiftiEveryDatatypeByteOrderVersionAndLayout) {
  const std::pair<int, int> types[] = {{2, 8}, {256, 8}, {4, 16}, {512, 16}, {8, 32}, {768, 32},
                                       {1024, 64}, {1280, 64}, {16, 32}, {64, 64}};
  int files = 0;
  for (int version : {1, 2}) {
    for (bool big : {false, true}) {
      for (const auto& [datatype, bitpix] : types) {
        NiftiSpec s;
        s.version = version, s.big = big, s.datatype = datatype, s.bitpix = bitpix;
        const bool unsignedType = datatype == 2 || datatype == 512 || datatype == 768 || datatype == 1280;
        const std::string name = "v" + std::to_string(version) + (big ? "be" : "le") + std::to_string(datatype);
        // One layout per case, in turn: .nii, .nii.gz, .hdr/.img, .hdr/.img.gz.
        const int layout = files++ % 4;
        fs::path path;
        if (layout < 2) {
          path = layout == 0 ? file(name + ".nii", s.file()) : file(name + ".nii.gz", testing::gzipped(s.file()));
        } else {
          s.singleFile = false;
          file(name + ".hdr", s.header());
          const std::string img = s.voxels(s.count());
          file(name + (layout == 2 ? ".img" : ".img.gz"), layout == 2 ? img : testing::gzipped(img));
          path = dir_ / (name + (layout == 2 ? ".img" : ".hdr"));  // either name opens the pair
        }
        SCOPED_TRACE(path.filename().string());
        const auto v = readVolume(path);
        ASSERT_EQ(v->samples().size(), 12u);
        for (std::size_t n = 0; n < 12; ++n) ASSERT_EQ(v->samples()[n], float(double(n) * 3 - (unsignedType ? 0 : 7)));
        EXPECT_TRUE(v->grid().axisAligned());
      }
    }
  }
}

TEST_F(Formats, NiftiScalingAndTransformMethods) {
  NiftiSpec s;
  s.datatype = 4, s.bitpix = 16;
  s.slope = 0.5, s.inter = 10;
  s.pixdim[1] = 0.7, s.pixdim[2] = 0.8, s.pixdim[3] = 0.9;
  // Method 1: pixdim only.
  auto v = readNifti(file("m1.nii", s.file()));
  EXPECT_EQ(v->samples()[0], float(0.5 * -7 + 10));
  EXPECT_EQ(v->samples()[11], float(0.5 * 26 + 10));
  EXPECT_EQ(v->grid().toWorld(Vec3(1, 1, 1)), Vec3(double(0.7f), double(0.8f), double(0.9f)));
  // A NaN or zero slope means no scaling.
  s.slope = std::nan("");
  EXPECT_EQ(readNifti(file("nan.nii", s.file()))->samples()[0], -7.0f);
  s.slope = 0;
  // Method 2: a 90-degree rotation about z (quaternion (cos 45, 0, 0, sin 45)) with qfac -1.
  s.qformCode = 1;
  s.quatern[2] = std::sqrt(0.5);
  s.qoffset[0] = 4, s.qoffset[1] = 5, s.qoffset[2] = 6;
  s.pixdim[0] = -1;
  v = readNifti(file("m2.nii", s.file()));
  const Vec3 o(4, 5, 6);
  auto near = [](const Vec3& a, const Vec3& b) { return glm::length(a - b) < 1e-6; };
  EXPECT_TRUE(near(v->grid().toWorld(Vec3(1, 0, 0)), o + Vec3(0, 0.7, 0))) << v->grid().toWorld(Vec3(1, 0, 0)).x;
  EXPECT_TRUE(near(v->grid().toWorld(Vec3(0, 1, 0)), o + Vec3(-0.8, 0, 0)));
  EXPECT_TRUE(near(v->grid().toWorld(Vec3(0, 0, 1)), o + Vec3(0, 0, -0.9)));
  // Method 3 wins over the qform when sform_code > 0: a shear.
  s.sformCode = 2;
  const double rows[3][4] = {{2, 0.5, 0, -1}, {0, 3, 0, -2}, {0, 0, 4, -3}};
  std::memcpy(s.srow, rows, sizeof rows);
  v = readNifti(file("m3.nii", s.file()));
  EXPECT_EQ(v->grid().toWorld(Vec3(0, 0, 0)), Vec3(-1, -2, -3));
  EXPECT_TRUE(near(v->grid().toWorld(Vec3(1, 1, 1)), Vec3(1.5, 1, 1)));
  EXPECT_FALSE(v->grid().axisAligned());
}

TEST_F(Formats, NiftiRoundTripThroughTheWriter) {
  Grid g;
  g.size = {6, 5, 4};
  g.spacing = Vec3(0.5, 1.25, 2.0);
  g.origin = Vec3(-3, 4.5, 10);
  const double c = std::cos(0.4), s = std::sin(0.4);
  const glm::dmat3 rotated(c, s, 0, -s, c, 0, 0, 0, 1), mirrored(c, s, 0, -s, c, 0, 0, 0, -1),
      sheared(1, 0, 0, 0.6, 0.8, 0, 0, 0, 1);
  std::vector<float> samples(g.sampleCount());
  for (std::size_t i = 0; i < samples.size(); ++i) samples[i] = float(i) * 0.375f - 11.0f;
  int n = 0;
  double worstWorld = 0.0;
  for (const glm::dmat3& d : {glm::dmat3(1.0), rotated, mirrored, sheared}) {
    g.direction = d;
    for (const char* ext : {".nii", ".nii.gz"}) {
      const fs::path path = dir_ / ("r" + std::to_string(n++) + ext);
      writeNifti(SampledScalVolData(g, samples, "ramp"), path);
      const auto back = readVolume(path);
      EXPECT_EQ(back->samples(), samples) << path;
      for (const Vec3 index : {Vec3(0), Vec3(5, 0, 0), Vec3(0, 4, 0), Vec3(0, 0, 3), Vec3(5, 4, 3)}) {
        // The header's numbers are float32 in NIfTI-1: relative 6e-8 of coordinates up to about
        // 15 (measured 2.3e-7).
        const double error = glm::length(back->grid().toWorld(index) - g.toWorld(index));
        worstWorld = std::max(worstWorld, error);
        EXPECT_LT(error, 1e-6) << path;
      }
    }
  }
  std::printf("NIfTI-1 round trips: world positions within %.1e\n", worstWorld);
}

// A 4D time series of 3 volumes in every layout: one volume read by its index, none without one.
TEST_F(Formats, NiftiTimeSeriesGivesTheVolumeAskedFor) {
  NiftiSpec s;
  s.dim[0] = 4, s.dim[4] = 3;
  const std::string all = s.voxels(36);  // voxel n holds 3n: volume v's voxel i is 3 (12 v + i)
  std::vector<fs::path> paths = {file("series.nii", s.header() + all), file("series.nii.gz", testing::gzipped(s.header() + all))};
  s.singleFile = false;
  file("pair.hdr", s.header());
  file("pair.img.gz", testing::gzipped(all));
  paths.push_back(dir_ / "pair.hdr");
  for (const fs::path& p : paths) {
    SCOPED_TRACE(p.filename().string());
    for (int volume = 0; volume < 3; ++volume) {
      const auto v = readNifti(p, volume);
      ASSERT_EQ(v->samples().size(), 12u);
      for (std::size_t i = 0; i < 12; ++i) ASSERT_EQ(v->samples()[i], float(3 * (12 * volume + int(i))));
    }
    EXPECT_EQ(std::dynamic_pointer_cast<const SampledScalVolData>(readScalarField(p, VolumeSelection{.grid = "", .frame = 1}))->samples()[0], 36.0f);
    EXPECT_NE(testing::fileErrorOf([&] { readVolume(p); }).find("dim[4]: 3 volumes (a time series): pick one"), std::string::npos);
    EXPECT_NE(testing::fileErrorOf([&] { readNifti(p, 3); }).find("dim[4]: volume 3 asked for, but the series has 3 (from 0)"),
              std::string::npos);
  }
  // Cut short in its last volume: an error whichever volume is asked for.
  s.singleFile = true;
  const fs::path cut = file("cut.nii", s.header() + all.substr(0, all.size() - 1));
  EXPECT_NE(testing::fileErrorOf([&] { readNifti(cut, 0); }).find("data: the file has 387 bytes, the header needs 352 + 36"),
            std::string::npos)
      << testing::fileErrorOf([&] { readNifti(cut, 0); });
  const fs::path gzcut = file("cut.nii.gz", testing::gzipped(s.header() + all.substr(0, all.size() - 1)));
  EXPECT_NE(testing::fileErrorOf([&] { readNifti(gzcut, 0); }).find("data"), std::string::npos);
  // A frame is for NIfTI; a grid for OpenVDB.
  writeNrrd(*readNifti(paths[0], 0), dir_ / "one.nrrd");
  EXPECT_NE(testing::fileErrorOf([&] { readScalarField(dir_ / "one.nrrd", VolumeSelection{.grid = "", .frame = 0}); })
                .find("frame: picks a volume of a NIfTI time series"),
            std::string::npos);
  EXPECT_NE(testing::fileErrorOf([&] { readScalarField(dir_ / "one.nrrd", VolumeSelection{.grid = "density"}); })
                .find("grid: names a grid of an OpenVDB (.vdb) file"),
            std::string::npos);
}

TEST_F(Formats, HostileNiftiFiles) {
  struct Case {
    std::string name;
    std::string content;
    std::string message;
  };
  std::vector<Case> cases;
  auto add = [&](const std::string& name, const NiftiSpec& s, const std::string& message) {
    cases.push_back({name + ".nii", s.file(), message});
  };
  NiftiSpec ok;
  const std::string good = ok.file();
  cases.push_back({"empty.nii", "", "sizeof_hdr: the file is too short"});
  cases.push_back({"text.nii", "hello, this is not an image", "sizeof_hdr"});
  cases.push_back({"cut.nii", good.substr(0, 200), "header: the file ends after 200 of the header's 348 bytes"});
  cases.push_back({"data.nii", good.substr(0, good.size() - 1), "data: the file has 363 bytes, the header needs 352 + 12"});
  cases.push_back({"long.nii", good + "x", "data: the file has 365 bytes"});
  cases.push_back({"gzcut.nii.gz", testing::gzipped(good).substr(0, 30), "data"});
  cases.push_back({"gzempty.nii.gz", "", "data: the compressed data ends after 0 bytes"});
  cases.push_back({"gzlong.nii.gz", testing::gzipped(good + "xyz"), "data: the compressed data holds more"});
  cases.push_back({"gzjunk.nii.gz", std::string("\x1f\x8b") + std::string(400, 'q'), "data"});
  NiftiSpec s = ok;
  s.magic = std::string(4, '\0');
  add("analyze", s, "magic: '\\x00\\x00\\x00\\x00' is neither 'n+1' nor 'ni1' (an Analyze 7.5 header?)");
  s = ok, s.version = 2, s.magic = std::string("n+2\0\n\032\n\n", 8);
  add("transfer", s, "text-mode transfer");
  s = ok, s.dim[0] = 2;
  add("twod", s, "dim[0]: a 2D image");
  s = ok, s.dim[0] = 9;
  add("rank", s, "dim[0]: 9 is not an integer from 1 to 7");
  s = ok, s.dim[0] = 4, s.dim[4] = 5;
  add("series", s, "dim[4]: 5 volumes (a time series): pick one");
  s = ok, s.dim[0] = 5, s.dim[5] = 3;
  add("vector", s, "dim[5]: 3 (a vector or higher-dimensional image)");
  s = ok, s.dim[2] = 1;
  add("flat", s, "dim[2]: 1 is not an integer from 2 to 1048576");
  s = ok, s.dim[1] = -3;
  add("negative", s, "dim[1]: -3");
  s = ok, s.version = 2, s.dim[1] = s.dim[2] = s.dim[3] = 1 << 20;
  add("huge", s, "more than 2^34 samples");
  s = ok, s.datatype = 32, s.bitpix = 64;
  add("complex", s, "datatype: 32 (complex64) is not a scalar type");
  s = ok, s.datatype = 128, s.bitpix = 24;
  add("rgb", s, "datatype: 128 (rgb24)");
  s = ok, s.bitpix = 16;
  add("bitpix", s, "bitpix: 16 does not match the datatype's 8 bits");
  s = ok, s.voxOffset = 100;
  add("offset", s, "vox_offset: 100 is not an integer from 348");
  s = ok, s.voxOffset = 352.5;
  add("fraction", s, "vox_offset: 352.5 is not an integer");
  s = ok, s.pixdim[2] = 0;
  add("pixdim", s, "pixdim[2]: 0 (must be positive and finite");
  s = ok, s.qformCode = 1, s.pixdim[3] = std::nan("");
  add("qpixdim", s, "pixdim[3]: nan (must be positive and finite for the qform)");
  s = ok, s.sformCode = 1, s.srow[1][1] = 0;
  add("zerostep", s, "srow_x/y/z: axis 1 has a zero step");
  s = ok, s.sformCode = 1, s.srow[0][1] = 1, s.srow[1][1] = 0;  // index axes 0 and 1 both along x
  add("singular", s, "srow_x/y/z: grid: the directions of the index axes must be finite and independent");
  s = ok, s.sformCode = 1, s.srow[2][3] = std::nan("");
  add("nanorigin", s, "origin");
  s = ok, s.slope = INFINITY;
  add("slope", s, "scl_slope/scl_inter: inf");
  s = ok, s.slope = 2, s.inter = -INFINITY;
  add("inter", s, "scl_slope/scl_inter: 2 / -inf (not finite)");
  s = ok, s.datatype = 16, s.bitpix = 32;
  {
    std::string nan = s.header() + s.voxels(12);
    const float q = std::nanf("");
    std::memcpy(nan.data() + 352 + 4 * 5, &q, 4);
    cases.push_back({"nansample.nii", nan, "data: sample 5 is not finite"});
  }
  s = ok, s.singleFile = false;
  cases.push_back({"pairmagic.nii", s.file(), "magic: says the data is in a separate .img file"});
  cases.push_back({"lonely.hdr", s.header(), "lonely.img': cannot open"});
  cases.push_back({"single.hdr", ok.header(), "magic: says the data follows the header in one file"});
  for (const Case& c : cases) {
    const fs::path p = file(c.name, c.content);
    const std::string m = testing::fileErrorOf([&] { readVolume(p); });
    EXPECT_NE(m.find(c.message), std::string::npos) << c.name << ": " << m;
    EXPECT_NE(m.find(c.name.substr(0, c.name.find('.'))), std::string::npos) << c.name << ": " << m;
  }
}

// A MetaImage of 3x2x2 uint16 ramps (voxel n holds 5n + 1), its header and data as given.
std::string metaHeader(const std::string& extra, const std::string& dataFile) {
  return "ObjectType = Image\nNDims = 3\nDimSize = 3 2 2\nElementType = MET_USHORT\n" + extra +
         "ElementDataFile = " + dataFile + "\n";
}
std::string metaVoxels(std::size_t from, std::size_t count, bool big) {
  std::string out;
  for (std::size_t n = from; n < from + count; ++n) {
    const auto v = std::uint16_t(5 * n + 1);
    const char lo = char(v & 0xff), hi = char(v >> 8);
    out += big ? std::string{hi, lo} : std::string{lo, hi};
  }
  return out;
}

TEST_F(Formats, MetaImageLayoutsAndOrientation) {
  auto expectRamp = [](const SampledScalVolData& v, const std::string& what) {
    ASSERT_EQ(v.samples().size(), 12u) << what;
    for (std::size_t n = 0; n < 12; ++n) ASSERT_EQ(v.samples()[n], float(5 * n + 1)) << what << " sample " << n;
  };
  expectRamp(*readVolume(file("local.mha", metaHeader("", "LOCAL") + metaVoxels(0, 12, false))), "LOCAL");
  expectRamp(*readVolume(file("msb.mha", metaHeader("BinaryDataByteOrderMSB = True\n", "LOCAL") + metaVoxels(0, 12, true))), "MSB");
  expectRamp(*readVolume(file("zlib.mha", metaHeader("CompressedData = True\n", "LOCAL") + testing::gzipped(metaVoxels(0, 12, false)))), "compressed");
  file("one.raw", "HEADER" + metaVoxels(0, 12, false));
  expectRamp(*readVolume(file("skip.mhd", metaHeader("HeaderSize = 6\n", "one.raw"))), "HeaderSize");
  expectRamp(*readVolume(file("end.mhd", metaHeader("HeaderSize = -1\n", "one.raw"))), "HeaderSize -1");
  file("s0.raw", metaVoxels(0, 6, false));
  file("s1.raw", metaVoxels(6, 6, false));
  expectRamp(*readVolume(file("list.mhd", metaHeader("", "LIST\ns0.raw\ns1.raw"))), "LIST");
  expectRamp(*readVolume(file("list2d.mhd", metaHeader("", "LIST 2D\ns0.raw\n\ns1.raw\n"))), "LIST 2D");
  file("slice007.raw", metaVoxels(0, 6, false));
  file("slice009.raw", metaVoxels(6, 6, false));
  expectRamp(*readVolume(file("pattern.mhd", metaHeader("", "slice%03d.raw 7 9 2"))), "pattern");
  // ASCII data (BinaryData = False): numbers separated by blanks, after the header or in files.
  auto asciiVoxels = [](std::size_t from, std::size_t count) {
    std::string out;
    for (std::size_t n = from; n < from + count; ++n) out += std::to_string(5 * n + 1) + (n % 3 == 2 ? "\n" : " \t ");
    return out;
  };
  expectRamp(*readVolume(file("ascii.mha", metaHeader("BinaryData = False\n", "LOCAL") + asciiVoxels(0, 12))), "ASCII");
  file("a0.txt", asciiVoxels(0, 6));
  file("a1.txt", asciiVoxels(6, 6));
  expectRamp(*readVolume(file("asciilist.mhd", metaHeader("BinaryData = False\n", "LIST\na0.txt\na1.txt"))), "ASCII LIST");

  // TransformMatrix lists the world direction of index axis 0, then 1, then 2 (as ITK writes it).
  const auto v = readVolume(file("oriented.mha", metaHeader("TransformMatrix = 0 1 0 -1 0 0 0 0 1\nOffset = 10 20 30\n"
                                                            "ElementSpacing = 2 3 4\n", "LOCAL") + metaVoxels(0, 12, false)));
  EXPECT_EQ(v->grid().toWorld(Vec3(1, 0, 0)), Vec3(10, 22, 30));
  EXPECT_EQ(v->grid().toWorld(Vec3(0, 1, 0)), Vec3(7, 20, 30));
  EXPECT_EQ(v->grid().toWorld(Vec3(0, 0, 1)), Vec3(10, 20, 34));

  // The writer, raw and compressed, of an oblique grid.
  Grid g = v->grid();
  const double c = std::cos(1.1), s = std::sin(1.1);
  g.direction = glm::dmat3(c, 0, s, 0, 1, 0, -s, 0, c);
  const SampledScalVolData oblique(g, v->samples().toFloats(), "oblique");
  for (bool compress : {false, true}) {
    const fs::path path = dir_ / (compress ? "w1.mha" : "w0.mha");
    writeMetaImage(oblique, path, compress);
    const auto back = readVolume(path);
    EXPECT_EQ(back->samples(), oblique.samples());
    for (const Vec3 index : {Vec3(0), Vec3(2, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(2, 1, 1)}) {
      EXPECT_LT(glm::length(back->grid().toWorld(index) - g.toWorld(index)), 1e-13);  // 17 digits
    }
  }
}

TEST_F(Formats, HostileMetaImageFiles) {
  const std::string data = metaVoxels(0, 12, false);
  file("short.raw", data.substr(0, 20));
  file("s0.raw", metaVoxels(0, 6, false));
  struct Case {
    std::string name, content, message;
  };
  const std::vector<Case> cases = {
      {"nodata.mha", "ObjectType = Image\nNDims = 3\n", "ElementDataFile: missing (it ends the header)"},
      {"line.mha", "ObjectType = Image\nNDims 3\n", "header: line 'NDims 3' is not 'Key = Value'"},
      {"twice.mha", "NDims = 3\nNDims = 3\nElementDataFile = LOCAL\n", "NDims: appears twice"},
      {"object.mha", "ObjectType = Mesh\nNDims = 3\nElementDataFile = LOCAL\n" + data, "ObjectType: 'Mesh' is not Image"},
      {"ndims.mha", "NDims = 2\nDimSize = 3 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", "NDims: '2'; smurf reads 3D images"},
      {"dims.mha", "NDims = 3\nDimSize = 3 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", "DimSize: expected 3 numbers, got 2"},
      {"hexdims.mha", "NDims = 3\nDimSize = 0x3 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", "DimSize: '0x3' is not a number"},
      {"flat.mha", "NDims = 3\nDimSize = 3 1 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", "DimSize: 1 is not an integer from 2"},
      {"huge.mha", "NDims = 3\nDimSize = 1048576 1048576 1048576\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", "more than 2^34 samples"},
      {"type.mha", metaHeader("", "LOCAL").replace(metaHeader("", "LOCAL").find("MET_USHORT"), 10, "MET_STRING"), "ElementType: 'MET_STRING' is not a scalar type"},
      {"channels.mha", metaHeader("ElementNumberOfChannels = 3\n", "LOCAL") + data + data + data, "ElementNumberOfChannels: '3'"},
      {"ascii.mha", metaHeader("BinaryData = False\n", "LOCAL") + "1 2 3 4 5 6 7 8 9 10 11", "data: 11 ASCII values where DimSize says 12"},
      {"asciilong.mha", metaHeader("BinaryData = False\n", "LOCAL") + "1 2 3 4 5 6 7 8 9 10 11 12 13", "data: more than the 12 values"},
      {"asciihex.mha", metaHeader("BinaryData = False\n", "LOCAL") + "1 2 3 4 5 0x6 7 8 9 10 11 12", "ASCII value 5: '0x6' is not a number"},
      {"asciirange.mha", metaHeader("BinaryData = False\n", "LOCAL") + "1 2 3 4 5 65536 7 8 9 10 11 12",
       "ASCII value 5: '65536' is not an integer of the element type"},
      {"asciifrac.mha", metaHeader("BinaryData = False\n", "LOCAL") + "1 2 3 4 5 6.5 7 8 9 10 11 12",
       "ASCII value 5: '6.5' is not an integer of the element type"},
      {"asciibomb.mha", "NDims = 3\nDimSize = 4096 4096 1024\nElementType = MET_FLOAT\nBinaryData = False\nElementDataFile = LOCAL\n1 2 3",
       "data: the ASCII data (5 bytes) is too short for 17179869184 values"},
      {"asciizlib.mha", metaHeader("BinaryData = False\nCompressedData = True\n", "LOCAL") + "1", "CompressedData: True with ASCII data"},
      {"bool.mha", metaHeader("CompressedData = Maybe\n", "LOCAL") + data, "CompressedData: 'Maybe' is not True or False"},
      {"spacing.mha", metaHeader("ElementSpacing = 1 -1 1\n", "LOCAL") + data, "spacing"},
      {"matrix.mha", metaHeader("TransformMatrix = 1 0 0 1 0 0 0 0 1\n", "LOCAL") + data, "independent"},
      {"zeroaxis.mha", metaHeader("TransformMatrix = 1 0 0 0 0 0 0 0 1\n", "LOCAL") + data, "TransformMatrix: the direction of index axis 1 is zero"},
      {"cut.mha", metaHeader("", "LOCAL") + data.substr(0, 23), "data: the file has"},
      {"long.mha", metaHeader("", "LOCAL") + data + "x", "data: the file has"},
      {"zcut.mha", metaHeader("CompressedData = True\n", "LOCAL") + testing::gzipped(data).substr(0, 12), "data"},
      {"zempty.mha", metaHeader("CompressedData = True\n", "LOCAL"), "data: the compressed data ends after 0 bytes"},
      {"zlong.mha", metaHeader("CompressedData = True\n", "LOCAL") + testing::gzipped(data + data), "data: the compressed data holds more"},
      {"zsize.mha", metaHeader("CompressedData = True\nCompressedDataSize = 100000\n", "LOCAL") + testing::gzipped(data), "CompressedDataSize: 100000 bytes, but the file holds"},
      {"zbomb.mha", "NDims = 3\nDimSize = 4096 4096 1024\nElementType = MET_DOUBLE\nCompressedData = True\nElementDataFile = LOCAL\n" + testing::gzipped(data), "data: the compressed data ends after 24 bytes"},
      {"skipall.mha", metaHeader("HeaderSize = -1\nCompressedData = True\n", "LOCAL"), "HeaderSize: -1 is only valid for uncompressed data"},
      {"missing.mhd", metaHeader("", "nowhere.raw"), "nowhere.raw': cannot open"},
      {"shortfile.mhd", metaHeader("", "short.raw"), "short.raw': data: the file has 20 bytes, the header needs 0 + 24"},
      {"list.mhd", metaHeader("", "LIST\ns0.raw"), "ElementDataFile: the list names 1 files; DimSize has 2 slices"},
      {"list3d.mhd", metaHeader("", "LIST 3D\ns0.raw"), "only lists of 2D slices"},
      {"pattern.mhd", metaHeader("", "s%d.raw 0 4"), "ElementDataFile: 's%d.raw 0 4' names 5 files; the image has 2 slices"},
      {"format.mhd", metaHeader("", "s%s.raw 0 1"), "only %d, %i, %u with a width are supported"},
      {"two.mhd", metaHeader("", "s%d%d.raw 0 1"), "more than one conversion"},
      {"step.mhd", metaHeader("", "s%d.raw 0 1 0"), "names no files"},
  };
  for (const Case& c : cases) {
    const fs::path p = file(c.name, c.content);
    const std::string m = testing::fileErrorOf([&] { readVolume(p); });
    EXPECT_NE(m.find(c.message), std::string::npos) << c.name << ": " << m;
    EXPECT_NE(m.find(".mh") == std::string::npos ? m.find(".raw") : m.find(".mh"), std::string::npos) << c.name << ": " << m;
  }
}

}  // namespace
}  // namespace smurf

namespace smurf {
namespace {

// The same oblique samples written as NRRD, NIfTI and MetaImage give the same iso-surface:
// the same samples bit for bit and the same hits (to the float32 numbers of NIfTI-1's
// header; MetaImage and NRRD write 17 digits).
TEST_F(Formats, EveryFormatGivesTheHitsOfTheSameSamplesInNrrd) {
  Grid g;
  g.size = {24, 22, 20};
  g.spacing = Vec3(0.11, 0.1, 0.12);
  const double c = std::cos(0.5), s = std::sin(0.5);
  g.direction = glm::dmat3(c, s, 0, -s * 0.8, c * 0.8, 0.6, 0.2, 0, 1);  // rotated and sheared
  const Vec3 centre(1.0, -2.0, 0.5);
  g.origin = centre - g.direction * (0.5 * Vec3(g.size[0] - 1, g.size[1] - 1, g.size[2] - 1) * g.spacing);
  std::vector<float> samples(g.sampleCount());
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i) {
        const Vec3 x = g.toWorld(Vec3(i, j, k));
        samples[g.index(i, j, k)] = float(glm::dot(x - centre, x - centre));
      }
  const SampledScalVolData volume(g, samples, "sphere");
  writeNrrd(volume, dir_ / "v.nrrd");
  writeNifti(volume, dir_ / "v.nii");
  writeNifti(volume, dir_ / "v.nii.gz");
  writeMetaImage(volume, dir_ / "v.mha", true);
  IsoOptions o;
  o.kernel = Kernel::CatmullRom;
  o.orientation = IsoOrientation::LevelSet;
  const auto reference = IsoSmurf::create(readVolume(dir_ / "v.nrrd"), 0.8, o);
  for (const auto& [name, tolerance] : {std::pair{"v.nii", 1e-6}, {"v.nii.gz", 1e-6}, {"v.mha", 1e-12}}) {
    const auto read = readVolume(dir_ / name);
    EXPECT_EQ(read->samples(), samples) << name;
    const auto surface = IsoSmurf::create(read, 0.8, o);
    int hits = 0;
    double worst = 0.0;
    for (int n = 0; n < 200; ++n) {
      const double a = 0.1 * n, b = 0.37 * n;
      const Vec3 from = centre + 2.0 * Vec3(std::cos(a) * std::cos(b), std::sin(a) * std::cos(b), std::sin(b));
      const Ray ray{from, centre + 0.3 * Vec3(std::sin(b), 0.0, std::cos(a)) - from};
      const auto want = reference->firstHit(ray), got = surface->firstHit(ray);
      ASSERT_EQ(bool(want), bool(got)) << name << " ray " << n;
      if (!want) continue;
      ++hits;
      worst = std::max(worst, glm::length(got->position() - want->position()));
    }
    EXPECT_GT(hits, 150) << name;
    EXPECT_LT(worst, tolerance) << name;
    std::printf("%s: %d hits, within %.1e of the NRRD's\n", name, hits, worst);
  }
}

}  // namespace
}  // namespace smurf
