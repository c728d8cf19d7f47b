// VTK XML (.vti, .vts): VTK's own files read as VTK reads them (data/formats/, see
// make_format_fixtures.py; the .vti ones are also in FormatFixtures), round trips through
// smurf's writers in every data mode, pieces, and a table of hostile files.

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "smurf/smurf.h"
#include "support/files.h"
#include "support/temp_dir.h"

namespace smurf {
namespace {

namespace fs = std::filesystem;

class VtkXml : public testing::TempDirTest {};

const fs::path kFixtures = testing::formatFixtures();

TEST(VtkXmlFixtures, StructuredGridsReadAsVtkReadsThem) {
  std::ifstream in(kFixtures / "expected_vectors.json");
  ASSERT_TRUE(in);
  const auto expected = nlohmann::json::parse(in);
  ASSERT_GE(expected.size(), 2u);
  for (const auto& item : expected.items()) {
    const std::string name = item.key();
    const auto& e = item.value();
    SCOPED_TRACE(name);
    const auto field = readVectorField(kFixtures / name);
    ASSERT_TRUE(field->isCurvilinear());
    const auto points = e["points_x_fastest"].get<std::vector<double>>();
    const auto vectors = e["vectors_x_fastest"].get<std::vector<double>>();
    ASSERT_EQ(field->nodes().size() * 3, points.size());
    for (std::size_t i = 0; i < field->nodes().size(); ++i) {
      for (int a = 0; a < 3; ++a) ASSERT_EQ(field->nodes()[i][a], points[3 * i + std::size_t(a)]) << "point " << i;
    }
    ASSERT_EQ(field->samples().size(), vectors.size());
    for (std::size_t i = 0; i < vectors.size(); ++i) ASSERT_EQ(field->samples()[i], float(vectors[i])) << "value " << i;
    // The array by name, and a one-component array refused as vectors.
    EXPECT_EQ(readVectorField(kFixtures / name, "velocity")->samples(), field->samples());
    EXPECT_NE(testing::fileErrorOf([&] { readVectorField(kFixtures / name, "pressure"); }).find("DataArray pressure: has 1 components; need 3"),
              std::string::npos);
  }
}

TEST_F(VtkXml, RoundTripsInEveryDataMode) {
  Grid g;
  g.size = {7, 5, 4};
  g.spacing = Vec3(0.25, 0.5, 1.5);
  g.origin = Vec3(-2, 1, 0.5);
  const double c = std::cos(0.7), s = std::sin(0.7);
  g.direction = glm::dmat3(c, 0, -s, 0.3, 1, 0, s, 0, c);  // rotated, and sheared (non-unit column 1)
  std::vector<float> samples(g.sampleCount());
  for (std::size_t i = 0; i < samples.size(); ++i) samples[i] = std::sin(float(i)) * 1000.0f;
  const SampledScalVolData volume(g, samples, "wave");
  std::vector<float> vectors(3 * g.sampleCount());
  for (std::size_t i = 0; i < vectors.size(); ++i) vectors[i] = std::cos(float(i) * 0.3f);
  const SampledVectVolData field(g, vectors, "flow");
  std::vector<Vec3> nodes(g.sampleCount());
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i) nodes[g.index(i, j, k)] = Vec3(i + 0.1 * std::sin(j), j + 0.01 * k * k, k * 1.5);
  const SampledVectVolData curvilinear(g.size, nodes, vectors, "bent");
  int n = 0;
  for (const VtkXmlFormat format : {VtkXmlFormat::Ascii, VtkXmlFormat::Binary, VtkXmlFormat::Appended}) {
    for (const bool compress : {false, true}) {
      const std::string tag = std::to_string(n++);
      SCOPED_TRACE("format " + std::to_string(int(format)) + (compress ? " zlib" : ""));
      writeVti(volume, dir_ / ("s" + tag + ".vti"), format, compress);
      const auto back = readVolume(dir_ / ("s" + tag + ".vti"));
      EXPECT_EQ(back->samples(), samples);
      for (const Vec3 index : {Vec3(0), Vec3(6, 0, 0), Vec3(0, 4, 0), Vec3(0, 0, 3), Vec3(6, 4, 3)}) {
        EXPECT_LT(glm::length(back->grid().toWorld(index) - g.toWorld(index)), 1e-13);
      }
      writeVtkXmlVectors(field, dir_ / ("v" + tag + ".vti"), format, compress);
      const auto vback = readVectorField(dir_ / ("v" + tag + ".vti"));
      EXPECT_EQ(vback->samples(), vectors);
      EXPECT_LT(glm::length(vback->toWorld(Vec3(6, 4, 3)) - g.toWorld(Vec3(6, 4, 3))), 1e-13);
      writeVtkXmlVectors(curvilinear, dir_ / ("c" + tag + ".vts"), format, compress);
      const auto cback = readVectorField(dir_ / ("c" + tag + ".vts"));
      EXPECT_EQ(cback->samples(), vectors);
      EXPECT_EQ(cback->nodes(), nodes);  // float64 points, 17 digits in ASCII
    }
  }
  EXPECT_THROW(writeVtkXmlVectors(curvilinear, dir_ / "wrong.vti"), InvalidArgument);
}

// A .vti of 3x2x2 points, `pieces` as given (each a <Piece> with its PointData).
std::string vti(const std::string& pieces, const std::string& image = "WholeExtent=\"0 2 0 1 0 1\"",
                const std::string& file = "byte_order=\"LittleEndian\"") {
  return "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" " + file + ">\n<ImageData " + image +
         " Origin=\"0 0 0\" Spacing=\"1 1 1\">\n" + pieces + "</ImageData>\n</VTKFile>\n";
}
std::string asciiPiece(const std::string& extent, const std::string& values, const std::string& array = "type=\"Float32\" Name=\"d\"") {
  return "<Piece Extent=\"" + extent + "\"><PointData Scalars=\"d\"><DataArray " + array + " format=\"ascii\">" + values +
         "</DataArray></PointData></Piece>\n";
}

TEST_F(VtkXml, PiecesAssembleOverTheWholeExtent) {
  const auto v = readVolume(file("pieces.vti", vti(asciiPiece("0 2 0 1 1 1", "6 7 8 9 10 11") + asciiPiece("0 2 0 1 0 0", "0 1 2 3 4 5"))));
  ASSERT_EQ(v->samples().size(), 12u);
  for (std::size_t i = 0; i < 12; ++i) EXPECT_EQ(v->samples()[i], float(i));
  EXPECT_NE(testing::fileErrorOf([&] { readVolume(file("gap.vti", vti(asciiPiece("0 2 0 1 0 0", "0 1 2 3 4 5") + asciiPiece("0 2 0 0 0 1", "0 1 2 3 4 5")))); })
                .find("Piece: point 9 is in no piece"),
            std::string::npos);
}

TEST_F(VtkXml, HostileFiles) {
  const std::string ok = asciiPiece("0 2 0 1 0 1", "0 1 2 3 4 5 6 7 8 9 10 11");
  auto binary = [](const std::string& header, const std::string& payload) {
    return "<Piece Extent=\"0 2 0 1 0 1\"><PointData><DataArray type=\"UInt8\" Name=\"d\" format=\"binary\">" + header + payload +
           "</DataArray></PointData></Piece>\n";
  };
  // 12 bytes with a UInt32 header of 12: base64 of 0c000000 000102030405060708090a0b.
  const std::string good = "DAAAAAABAgMEBQYHCAkKCw==";
  ASSERT_EQ(testing::fileErrorOf([&] { readVolume(file("good.vti", vti(binary(good, "")))); }), "(no error)");
  struct Case {
    std::string name, content, message;
  };
  const std::vector<Case> cases = {
      {"empty.vti", "", "XML: line 1: no element found"},
      {"text.vti", "this is not XML", "XML: line 1: syntax error"},
      {"unclosed.vti", "<VTKFile type=\"ImageData\"><ImageData>", "XML: line 1: no element found"},
      {"root.vti", "<Other/>", "the root element is <Other>, not <VTKFile>"},
      {"type.vti", "<VTKFile type=\"PolyData\"><PolyData/></VTKFile>", "VTKFile type: 'PolyData'; expected ImageData"},
      {"noimage.vti", "<VTKFile type=\"ImageData\"></VTKFile>", "ImageData: missing"},
      {"noextent.vti", vti(ok, "Foo=\"1\""), "ImageData WholeExtent: missing"},
      {"flat.vti", vti(ok, "WholeExtent=\"0 2 0 0 0 1\""), "axis 1 has one point (a 2D image)"},
      {"reversed.vti", vti(ok, "WholeExtent=\"0 2 1 0 0 1\""), "axis 1 is empty"},
      {"hexextent.vti", vti(ok, "WholeExtent=\"0 0x2 0 1 0 1\""), "'0x2' is not a number"},
      {"order.vti", vti(ok, "WholeExtent=\"0 2 0 1 0 1\"", "byte_order=\"Middle\""), "byte_order: 'Middle' is neither"},
      {"header.vti", vti(ok, "WholeExtent=\"0 2 0 1 0 1\"", "header_type=\"UInt16\""), "header_type: 'UInt16'"},
      {"lz4.vti", vti(ok, "WholeExtent=\"0 2 0 1 0 1\"", "compressor=\"vtkLZ4DataCompressor\""), "compressor: 'vtkLZ4DataCompressor' is not supported"},
      {"huge.vti", vti(ok, "WholeExtent=\"0 1048575 0 1048575 0 1048575\""), "more than 2^34 samples"},
      {"lying.vti", vti(ok, "WholeExtent=\"0 1000 0 1000 0 1000\""), "Piece: the pieces hold 12 points; the WholeExtent has 1003003001"},
      {"beyond.vti", vti(asciiPiece("0 3 0 1 0 1", "0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15")), "Piece Extent: reaches beyond the WholeExtent"},
      {"nopiece.vti", vti(""), "Piece: none"},
      {"few.vti", vti(asciiPiece("0 2 0 1 0 1", "0 1 2 3 4 5 6 7 8 9 10")), "DataArray: 11 numbers; the extent needs 12"},
      {"many.vti", vti(asciiPiece("0 2 0 1 0 1", "0 1 2 3 4 5 6 7 8 9 10 11 12")), "DataArray: more numbers than the extent's 12"},
      {"word.vti", vti(asciiPiece("0 2 0 1 0 1", "0 1 2 3 4 5 6 7 8 9 10 eleven")), "'eleven' is not a number"},
      {"nan.vti", vti(asciiPiece("0 2 0 1 0 1", "0 1 2 3 4 5 6 7 8 9 10 nan")), "data: sample 11 is not finite"},
      {"string.vti", vti(asciiPiece("0 2 0 1 0 1", "a", "type=\"String\" Name=\"d\"")), "type 'String' is not a numeric type"},
      {"notype.vti", vti(asciiPiece("0 2 0 1 0 1", "1", "Name=\"d\"")), "DataArray: no type"},
      {"format.vti", vti("<Piece Extent=\"0 2 0 1 0 1\"><PointData><DataArray type=\"UInt8\" format=\"hex\"/></PointData></Piece>"), "format 'hex' is not ascii, binary or appended"},
      {"cells.vti", vti("<Piece Extent=\"0 2 0 1 0 1\"><PointData/><CellData><DataArray type=\"UInt8\" format=\"ascii\">1 2</DataArray></CellData></Piece>"),
       "PointData: no array of 1 components (no point data; smurf reads point data, not cell data)"},
      {"base64.vti", vti(binary("DAAAAAAB!gMEBQYHCAkKCw==", "")), "'!' at character 8 is not base64"},
      {"base64end.vti", vti(binary("DAAAAAABAgMEBQYHCAkKCw", "")), "base64 data ends inside a group of four characters"},
      {"count.vti", vti(binary("DQAAAAABAgMEBQYHCAkKCw==", "")), "holds 13 bytes; the extent needs 12"},
      {"short.vti", vti(binary("DAAAAAABAgMEBQYHCAkK", "")), "the data ends after 11 of its 12 bytes"},
      {"noappended.vti", vti("<Piece Extent=\"0 2 0 1 0 1\"><PointData><DataArray type=\"UInt8\" format=\"appended\" offset=\"0\"/></PointData></Piece>"),
       "format appended, but the file has no <AppendedData>"},
  };
  for (const Case& c : cases) {
    const fs::path p = file(c.name, c.content);
    const std::string m = testing::fileErrorOf([&] { readVolume(p); });
    EXPECT_NE(m.find(c.message), std::string::npos) << c.name << ": " << m;
    EXPECT_NE(m.find(c.name), std::string::npos) << c.name << ": " << m;
  }
  // Appended and compressed data: lying headers, a missing marker, a bad offset, a corrupt block.
  auto appended = [&](const std::string& name, const std::string& compressor, const std::string& offset, const std::string& data) {
    return file(name, "<VTKFile type=\"ImageData\" byte_order=\"LittleEndian\"" + compressor +
                          "><ImageData WholeExtent=\"0 2 0 1 0 1\"><Piece Extent=\"0 2 0 1 0 1\"><PointData>"
                          "<DataArray type=\"UInt8\" Name=\"d\" format=\"appended\" offset=\"" + offset +
                          "\"/></PointData></Piece></ImageData><AppendedData encoding=\"raw\">" + data + "</AppendedData></VTKFile>");
  };
  auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  std::string bytes12;
  for (char i = 0; i < 12; ++i) bytes12 += i;
  EXPECT_EQ(readVolume(appended("raw.vti", "", "0", "_" + u32(12) + bytes12))->samples()[11], 11.0f);
  const std::string zlib = " compressor=\"vtkZLibDataCompressor\"";
  std::string packed(64, '\0');
  uLongf packedSize = 64;
  compress2(reinterpret_cast<Bytef*>(packed.data()), &packedSize, reinterpret_cast<const Bytef*>(bytes12.data()), 12, 6);
  packed.resize(packedSize);
  EXPECT_EQ(readVolume(appended("zlib.vti", zlib, "0", "_" + u32(1) + u32(12) + u32(12) + u32(std::uint32_t(packedSize)) + packed))->samples()[7], 7.0f);
  const std::vector<Case> binaryCases = {
      {"nomark.vti", "", "AppendedData: no '_' before the data"},
      {"offset.vti", "_" + u32(12) + bytes12, "DataArray offset: 99 is not an integer from 0 to 16"},
      {"blocks.vti", "_" + u32(4000000000u) + u32(12) + u32(12), "the compression header (4000000000 blocks of 12, the last 12) does not give the extent's 12 bytes"},
      {"blocksizes.vti", "_" + u32(3) + u32(4) + u32(0) + u32(1), "the data ends inside its compression header"},
      {"runs.vti", "_" + u32(1) + u32(12) + u32(12) + u32(1000) + packed, "block 0 runs past the end of the data"},
      {"corrupt.vti", "_" + u32(1) + u32(12) + u32(12) + u32(std::uint32_t(packedSize)) + std::string(packedSize, 'x'), "corrupt compressed data"},
      {"shortblock.vti", "_" + u32(2) + u32(6) + u32(6) + u32(std::uint32_t(packedSize)) + u32(std::uint32_t(packedSize)) + packed + packed,
       "data: the compressed data holds more than the 6 bytes the sizes say"},
  };
  for (const Case& c : binaryCases) {
    const fs::path p = appended(c.name, c.name == "offset.vti" || c.name == "nomark.vti" ? "" : zlib, c.name == "offset.vti" ? "99" : "0", c.content);
    const std::string m = testing::fileErrorOf([&] { readVolume(p); });
    EXPECT_NE(m.find(c.message), std::string::npos) << c.name << ": " << m;
    EXPECT_NE(m.find(c.name), std::string::npos) << c.name << ": " << m;
  }
}

}  // namespace
}  // namespace smurf
