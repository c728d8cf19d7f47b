#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "smurf/smurf.h"
#include "support/files.h"
#include "support/temp_dir.h"
#include "support/data_dir.h"

namespace smurf {
namespace {

namespace fs = std::filesystem;

class Readers : public testing::TempDirTest {};

std::string bytesOf(const std::vector<std::uint16_t>& v, bool big) {
  std::string s;
  for (auto x : v) {
    const char hi = char(x >> 8), lo = char(x & 0xff);
    s += big ? std::string{hi, lo} : std::string{lo, hi};
  }
  return s;
}

std::vector<std::uint16_t> ramp(std::size_t n) {
  std::vector<std::uint16_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = std::uint16_t(i * 37 % 65536);
  return v;
}

TEST_F(Readers, NrrdRoundTrip) {
  Grid g;
  g.size = {3, 4, 5};
  g.spacing = Vec3(0.5, 1.5, 2.0);
  g.origin = Vec3(-1, 2, 3.25);
  std::vector<float> s(g.sampleCount());
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = float(i) * 0.25f - 3.0f;
  SampledScalVolData v(g, s, "ramp");
  writeNrrd(v, dir_ / "a.nrrd");
  auto r = readNrrd(dir_ / "a.nrrd");
  EXPECT_EQ(r->grid().size, g.size);
  EXPECT_EQ(r->grid().spacing, g.spacing);
  EXPECT_EQ(r->grid().origin, g.origin);
  EXPECT_EQ(r->samples(), s);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(Readers, NrrdEncodingsEndiannessAndDetachedData) {
  const auto v = ramp(2 * 3 * 4);
  const std::string header = "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 2 3 4\nspacings: 1 2 3\n";
  const auto big = readNrrd(file("big.nrrd", header + "endian: big\nencoding: raw\n\n" + bytesOf(v, true)));
  const auto little = readNrrd(file("little.nrrd", header + "endian: little\nencoding: raw\n\n" + bytesOf(v, false)));
  const auto gz = readNrrd(file("gz.nrrd", header + "endian: little\nencoding: gzip\n\n" + testing::gzipped(bytesOf(v, false))));
  file("data.raw", bytesOf(v, true));
  const auto detached = readNrrd(file("d.nhdr", header + "endian: big\nencoding: raw\ndata file: data.raw\n"));
  for (const auto& r : {big, little, gz, detached}) {
    ASSERT_EQ(r->samples().size(), v.size());
    for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(r->samples()[i], float(v[i]));
    EXPECT_EQ(r->grid().spacing, Vec3(1, 2, 3));
  }
}

TEST_F(Readers, RawWithExplicitFormat) {
  const auto v = ramp(4 * 3 * 2);
  const fs::path p = file("v.raw", bytesOf(v, true));
  const RawFormat f = parseRawFormat("4x3x2:uint16:big:1,1,1.4");
  EXPECT_EQ(f.grid.spacing.z, 1.4);
  const auto r = readRaw(p, f);
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(r->samples()[i], float(v[i]));
  // The same bytes read as little endian are different numbers: the flag matters.
  const auto le = readRaw(p, parseRawFormat("4x3x2:uint16"));
  EXPECT_NE(le->samples()[1], float(v[1]));
  EXPECT_THROW(readRaw(p, parseRawFormat("4x3x3:uint16:big")), FileError);  // file too short
  EXPECT_THROW(readRaw(p, parseRawFormat("2x3x2:uint16:big")), FileError);  // file too long
  EXPECT_THROW(parseRawFormat("4x3:uint16"), InvalidArgument);
  EXPECT_THROW(parseRawFormat("4x3x2:uint12"), InvalidArgument);
  EXPECT_THROW(parseRawFormat("4x3x2:uint16:big:1,1"), InvalidArgument);
}

TEST_F(Readers, VtkStructuredPointsAsciiAndBinary) {
  const std::string head = "# vtk DataFile Version 3.0\nvolume\n";
  const std::string geo = "DATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 3\nSPACING 1 1 2\nORIGIN 5 6 7\nPOINT_DATA 12\n";
  std::string ascii = head + "ASCII\n" + geo + "SCALARS density float 1\nLOOKUP_TABLE default\n";
  for (int i = 0; i < 12; ++i) ascii += std::to_string(i * 0.5) + " ";
  const auto a = readVtkScalars(file("a.vtk", ascii));
  EXPECT_EQ(a->grid().origin, Vec3(5, 6, 7));
  EXPECT_EQ(a->samples()[11], 5.5f);
  std::string bin = head + "BINARY\n" + geo + "VECTORS v float\n";
  for (int i = 0; i < 36; ++i) bin += std::string(4, '\0');
  bin += "\nSCALARS s short\nLOOKUP_TABLE default\n";
  for (int i = 0; i < 12; ++i) bin += std::string{char(0), char(i * 3)};  // big-endian int16
  const auto b = readVtkScalars(file("b.vtk", bin));
  EXPECT_EQ(b->samples()[4], 12.0f);
  EXPECT_THROW(readVtkScalars(file("c.vtk", bin), "nope"), FileError);
}

// Every malformed header of a table of cases is a FileError naming the file and the field.
TEST_F(Readers, MalformedNrrdHeaders) {
  const std::string ok = "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n";
  struct Case {
    std::string name, content, field;
  };
  const std::vector<Case> cases = {
      {"magic", "NRRX0004\n" + ok + "\n" + std::string(8, 'a'), "magic"},
      {"truncated", "NRRD0004\n" + ok + "\n" + std::string(5, 'a'), "data"},
      {"toolong", "NRRD0004\n" + ok + "\n" + std::string(9, 'a'), "data"},
      {"type", "NRRD0004\ntype: complex\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n", "type"},
      {"encoding", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: bzip2\n\nxx", "encoding"},
      {"nosizes", "NRRD0004\ntype: uchar\ndimension: 3\nencoding: raw\n\n", "sizes"},
      {"badsizes", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 two 2\nencoding: raw\n\n", "sizes"},
      {"overflow", "NRRD0004\ntype: double\ndimension: 3\nsizes: 1048576 1048576 1048576\nendian: little\nencoding: raw\n\n", "sizes"},
      {"dimension", "NRRD0004\ntype: uchar\ndimension: 2\nsizes: 2 2\nencoding: raw\n\n", "dimension"},
      {"endian", "NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n" + std::string(16, 'a'), "endian"},
      {"zerostep", "NRRD0004\n" + ok + "space directions: (0,0,0) (0,1,0) (0,0,1)\n\n" + std::string(8, 'a'), "space directions: axis 0 has a zero step"},
      {"dependent", "NRRD0004\n" + ok + "space directions: (1,0,0) (2,0,0) (0,0,1)\n\n" + std::string(8, 'a'), "must be finite and independent"},
      {"spacing", "NRRD0004\n" + ok + "spacings: 1 0 1\n\n" + std::string(8, 'a'), "spacing"},
      {"gzipshort", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\n" + testing::gzipped("abc"), "data"},
      {"gziplong", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\n" + testing::gzipped(std::string(100, 'x')), "data"},
      {"gziphuge", "NRRD0004\ntype: double\ndimension: 3\nsizes: 2048 2048 4096\nendian: little\nencoding: gzip\n\n" + testing::gzipped("abc"), "data"},
      {"gzipjunk", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\nnot gzip at all", "data"},
      {"nodatafile", "NRRD0004\n" + ok + "data file: missing.raw\n", "cannot open"},
      {"line", "NRRD0004\ntype uchar\n\n", "header"},
      // Numbers are decimal: no hexadecimal, no silent zero, no inf or nan.
      {"hexsizes", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 0x2 2 2\nencoding: raw\n\n" + std::string(8, 'a'), "sizes: '0x2' is not a number"},
      {"nansizes", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: nan 2 2\nencoding: raw\n\n" + std::string(8, 'a'), "sizes: 'nan' is not a number"},
      {"skipword", "NRRD0004\n" + ok + "byte skip: abc\n\n" + std::string(8, 'a'), "byte skip: 'abc' is not a number"},
      {"skipfraction", "NRRD0004\n" + ok + "byte skip: 1.5\n\n" + std::string(9, 'a'), "byte skip: '1.5' is not an integer"},
      {"infspacing", "NRRD0004\n" + ok + "spacings: 1 inf 1\n\n" + std::string(8, 'a'), "spacings: 'inf' is not a number"},
  };
  for (const Case& c : cases) {
    const fs::path p = file(c.name + ".nrrd", c.content);
    try {
      readNrrd(p);
      ADD_FAILURE() << c.name << ": no error";
    } catch (const FileError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(c.field), std::string::npos) << c.name << ": " << m;
      EXPECT_NE(m.find(".nrrd") == std::string::npos ? m.find(".raw") : m.find(".nrrd"), std::string::npos) << m;
    }
  }
}

// A binary file that starts like NRRD: its bytes are not echoed raw (escaped, and cut short).
TEST_F(Readers, BinaryHeaderIsNotEchoed) {
  std::string junk = "NRRD0004\n";
  for (int i = 0; i < 20000; ++i) junk += char(i * 37 % 251 + 1 == '\n' ? 1 : i * 37 % 251 + 1);
  try {
    readNrrd(file("binary.nrrd", junk));
    FAIL() << "no error";
  } catch (const FileError& e) {
    const std::string m = e.what();
    EXPECT_LT(m.size(), 600u) << m;
    for (char c : m) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << "byte " << int(static_cast<unsigned char>(c)) << " in " << m;
    EXPECT_NE(m.find("\\x"), std::string::npos) << m;
  }
}

TEST_F(Readers, MalformedVtk) {
  const std::string head = "# vtk DataFile Version 3.0\nvolume\n";
  EXPECT_THROW(readVtkScalars(file("a.vtk", "hello\n")), FileError);
  EXPECT_THROW(readVtkScalars(file("b.vtk", head + "TEXT\n")), FileError);
  EXPECT_THROW(readVtkScalars(file("c.vtk", head + "ASCII\nDATASET POLYDATA\n")), FileError);
  EXPECT_THROW(readVtkScalars(file("d.vtk", head + "ASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\nPOINT_DATA 9\n")), FileError);
  EXPECT_THROW(readVtkScalars(file("e.vtk", head + "BINARY\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\nPOINT_DATA 8\nSCALARS s float\nLOOKUP_TABLE default\n" + std::string(10, 'a'))), FileError);
  EXPECT_THROW(readVtkScalars(file("f.vtk", head + "ASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\nPOINT_DATA 8\nSCALARS s float\nLOOKUP_TABLE default\n1 2 3\n")), FileError);
  EXPECT_THROW(readVolume(file("g.xyz", "")), FileError);
  // A point count beyond any integer type (UBSan: an undefined float-to-integer conversion).
  try {
    readVtkScalars(file("l.vtk", head + "ASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\nPOINT_DATA 1.15e63\n"));
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("POINT_DATA: 1.15e+63 is not a point count"), std::string::npos) << e.what();
  }
  for (const char* comps : {"x", "0", "0x1", "5"}) {  // strict: no silent zero, no hexadecimal
    EXPECT_THROW(readVtkScalars(file("k.vtk", head + "ASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\nPOINT_DATA 8\nSCALARS s float " +
                                          comps + "\nLOOKUP_TABLE default\n1 2 3 4 5 6 7 8\n")),
                 FileError) << comps;
  }
  // A header claiming 2^34 ASCII numbers in a tiny file: refused before allocating.
  EXPECT_THROW(readVtkScalars(file("h.vtk", head + "ASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 1048576 1048576 16\nPOINT_DATA 17592186044416\nSCALARS s float\nLOOKUP_TABLE default\n1 2 3\n")), FileError);
}

TEST(RealData, VolumesLoadWithTheRightSizesAndRanges) {
  SMURF_REQUIRE_DATA("volumes");
  const auto dir = testing::dataDir() / "volumes";
  const auto lobster = readRaw(dir / "lobster_301x324x56_uint8.raw", parseRawFormat("301x324x56:uint8:little:1,1,1.4"));
  EXPECT_EQ(lobster->grid().sampleCount(), 301u * 324 * 56);
  EXPECT_GE(lobster->minValue(), 0.0f);
  EXPECT_LE(lobster->maxValue(), 255.0f);
  EXPECT_GT(lobster->maxValue(), 100.0f);
  const auto nucleon = readNrrd(dir / "nucleon.nrrd");  // detached data file
  EXPECT_EQ(nucleon->grid().size, (std::array<int, 3>{41, 41, 41}));
  const auto head = readRaw(dir / "cthead_256x256x113_uint16be.raw", parseRawFormat("256x256x113:uint16:big:1,1,2"));
  EXPECT_EQ(head->minValue(), 0.0f);
  // The data README says "values 0..2846"; the file's maximum is 3272 (4585 voxels lie above
  // 2846), still inside the 12-bit range of the scanner. Read as little endian it would be
  // far larger, so this also checks the byte order.
  EXPECT_GE(head->maxValue(), 2846.0f);
  EXPECT_LT(head->maxValue(), 4096.0f);
  const auto walnut = readRaw(dir / "walnut_128x96x114_uint16.raw", parseRawFormat("128x96x114:uint16:little:0.015625,0.015625,0.015625"));
  EXPECT_LT(walnut->maxValue(), 30000.0f);
  EXPECT_GT(walnut->maxValue(), 10000.0f);
  SMURF_REQUIRE_DATA("vectors/carotid.vtk");
  const auto carotid = readVtkScalars(testing::dataDir() / "vectors" / "carotid.vtk");
  EXPECT_EQ(carotid->grid().size, (std::array<int, 3>{76, 49, 45}));
  EXPECT_EQ(carotid->grid().origin, Vec3(100, 80, 1));
}

}  // namespace
}  // namespace smurf
