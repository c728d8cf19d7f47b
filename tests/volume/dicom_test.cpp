// DICOM series (GDCM): the series of data/formats/ (written by pydicom, compressed by GDCM's
// gdcmconv; their expected world positions and values are in expected.json, read by
// FormatFixtures) and the ways a series goes wrong: a missing slice, a repeated one, two
// series in one folder, a truncated file, a broken file meta information, no images.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include "smurf/smurf.h"
#include "support/files.h"
#include "support/temp_dir.h"

namespace smurf {
namespace {

namespace fs = std::filesystem;

class Dicom : public testing::TempDirTest {
 protected:
  // A copy of the fixture series in the test's folder, to break.
  fs::path series(const std::string& name, const char* fixture = "dicom_ct") {
    const fs::path to = dir_ / name;
    fs::create_directories(to);
    for (const auto& f : fs::directory_iterator(testing::formatFixtures() / fixture)) {
      fs::copy_file(f.path(), to / f.path().filename());
    }
    return to;
  }
  // Reads `file`, lets `edit` change its bytes, writes them back.
  static void rewrite(const fs::path& file, const std::function<void(std::string&)>& edit) {
    std::string bytes;
    {
      std::ifstream in(file, std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    edit(bytes);
    std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  }
};

// The fixture series compressed by GDCM's gdcmconv (JPEG-LS, RLE, lossless JPEG process 14),
// by OpenJPEG (lossless JPEG 2000) and deflated by pydicom decode to the uncompressed series'
// voxels on the same grid.
TEST_F(Dicom, CompressedSeriesDecodeToTheUncompressedOne) {
  if (!dicomSupported()) GTEST_SKIP() << "built without GDCM";
  const auto plain = readVolume(testing::formatFixtures() / "dicom_ct");
  for (const char* name : {"dicom_ct_jpegls", "dicom_ct_rle", "dicom_ct_jpeg", "dicom_ct_j2k", "dicom_ct_deflated"}) {
    const auto v = readVolume(testing::formatFixtures() / name);
    EXPECT_EQ(v->grid().size, plain->grid().size) << name;
    EXPECT_EQ(v->grid().origin, plain->grid().origin) << name;
    EXPECT_EQ(v->grid().direction, plain->grid().direction) << name;
    EXPECT_EQ(v->samples(), plain->samples()) << name;
  }
}

// An Enhanced CT image holds the series as frames (data/formats/dicom_enhanced, read against
// pydicom by FormatFixtures: frames sorted by their positions, per-frame rescale in
// dicom_enhanced_rescale); its broken forms name the file, the frame and the sequence.
TEST_F(Dicom, MultiFrameImagesAreReadByTheirFramesPositions) {
  if (!dicomSupported()) GTEST_SKIP() << "built without GDCM";
  const auto plain = readVolume(testing::formatFixtures() / "dicom_ct");
  const auto frames = readVolume(testing::formatFixtures() / "dicom_enhanced");
  EXPECT_EQ(frames->grid().size, plain->grid().size);
  EXPECT_EQ(frames->samples(), plain->samples());
  // The frames in file order lie at slices 3, 0, 4, 1, 2 of the series. `at`: the n-th
  // occurrence of `element` (0: the first).
  auto patch = [&](const std::string& name, const std::string& element, int n, std::size_t at, const std::string& bytes) {
    const fs::path folder = series(name, "dicom_enhanced");
    rewrite(folder / "ENHANCED", [&](std::string& b) {
      std::size_t found = b.find(element);
      for (int k = 0; k < n && found != std::string::npos; ++k) found = b.find(element, found + 1);
      ASSERT_NE(found, std::string::npos) << name;
      b.replace(found + at, bytes.size(), bytes);
    });
    return testing::fileErrorOf([&] { readVolume(folder); });
  };
  const std::string position("\x20\x00\x32\x00" "DS", 6);  // ImagePositionPatient, in each frame's group
  // Frame 3's position tag made (0020,0033).
  const std::string missing = patch("no-position", position, 2, 2, "\x33");
  EXPECT_NE(missing.find("ENHANCED': PlanePositionSequence: frame 3 has no ImagePositionPatient"), std::string::npos) << missing;
  // Frame 4 (slice 1) given frame 2's position (slice 0), padded to its length.
  std::string repeated = "-30.0\\12.5\\100.0";
  repeated.resize(58, ' ');
  const std::string twice = patch("repeated", position, 3, 8, repeated);
  EXPECT_NE(twice.find("lie at the same position"), std::string::npos) << twice;
  EXPECT_NE(twice.find("'ENHANCED' frame 2"), std::string::npos) << twice;
  EXPECT_NE(twice.find("'ENHANCED' frame 4"), std::string::npos) << twice;
  // NumberOfFrames 5 made 4: the per-frame groups no longer match.
  const std::string count = patch("frames", std::string("\x28\x00\x08\x00" "IS", 6), 0, 8, "4");
  EXPECT_NE(count.find("ENHANCED': PerFrameFunctionalGroupsSequence: 5 items for 4 frames"), std::string::npos) << count;
  // The shared orientation's tag made (0020,0034): GDCM (Debian's, with its assertions) aborts
  // in ComputeZSpacingFromIPP while it reads the file, in the child process that decodes the
  // series, and the error names the file (found by fuzzing). A GDCM that read on would meet
  // smurf's own check that every frame has an orientation.
  const std::string broken = patch("orientation", std::string("\x20\x00\x37\x00" "DS", 6), 0, 2, "\x34");
  EXPECT_NE(broken.find("ENHANCED': "), std::string::npos) << broken;
  EXPECT_TRUE(broken.find("GDCM's reading and decoding was stopped by signal 6") != std::string::npos ||
              broken.find("frame 1 has no ImageOrientationPatient") != std::string::npos)
      << broken;
  // A position that is not three numbers.
  const std::string two = patch("two-numbers", position, 0, 8, "1\\2" + std::string(55, ' '));
  EXPECT_NE(two.find("ENHANCED': ImagePositionPatient of frame 1: 2 values where 3 belong"), std::string::npos) << two;
}

TEST_F(Dicom, BrokenSeriesAreErrorsNamingTheFiles) {
  if (!dicomSupported()) {
    EXPECT_NE(testing::fileErrorOf([&] { readVolume(series("x")); }).find("built without GDCM"), std::string::npos);
    GTEST_SKIP() << "built without GDCM";
  }
  // The fixture's slice files by position: IM0010, IM0024, IM0031, IM0003, IM0017.
  const fs::path ok = series("ok");
  std::ofstream(ok / "notes.txt") << "not an image";
  EXPECT_EQ(readVolume(ok)->grid().size[2], 5);  // the note is passed over

  const fs::path gap = series("gap");
  fs::remove(gap / "IM0031");
  EXPECT_NE(testing::fileErrorOf([&] { readVolume(gap); })
                .find("ImagePositionPatient: the slices are not evenly spaced: 2.5 mm between 'IM0024' and 'IM0003' where the "
                      "others are 1.25 mm apart (a missing slice?)"),
            std::string::npos)
      << testing::fileErrorOf([&] { readVolume(gap); });

  const fs::path twice = series("twice");
  fs::copy_file(twice / "IM0031", twice / "IM9999");
  EXPECT_NE(testing::fileErrorOf([&] { readVolume(twice); }).find("lie at the same position"), std::string::npos);

  const fs::path mixed = series("mixed");
  fs::copy_file(testing::formatFixtures() / "dicom_other_series" / "IM0003", mixed / "IM9999");
  EXPECT_NE(testing::fileErrorOf([&] { readVolume(mixed); }).find("SeriesInstanceUID: the folder holds 2 series"), std::string::npos);

  const fs::path cut = series("cut");
  fs::resize_file(cut / "IM0017", fs::file_size(cut / "IM0017") - 40);
  const std::string truncated = testing::fileErrorOf([&] { readVolume(cut); });
  EXPECT_NE(truncated.find("IM0017"), std::string::npos) << truncated;

  const fs::path one = series("one");
  for (const char* f : {"IM0010", "IM0024", "IM0031", "IM0003"}) fs::remove(one / f);
  EXPECT_NE(testing::fileErrorOf([&] { readVolume(one); }).find("one slice is not a volume"), std::string::npos);

  // Broken elements, each in a copy of the series (the first three found by fuzzing: GDCM
  // aborts the process on them, so the reader checks the file's structure first). `element`:
  // the bytes that start the element in the fixture; `at`: where the new bytes go from there.
  struct Broken {
    const char* name;
    const char* file;
    std::string element;
    std::size_t at;
    std::string bytes;
    const char* message;
    const char* fixture = "dicom_ct";
  };
  // The RLE fixture's frame header (2 segments, at bytes 64 and 72); its image is 6 x 4 pixels
  // of 16 bits, so each segment decodes to 24 bytes. GDCM's RLE codec reads segment offsets
  // beyond its 15-entry header when the count is larger (a segfault, found by fuzzing); on the
  // others it says only that the pixels cannot be decoded.
  const std::string rle("\x02\0\0\0\x40\0\0\0\x48\0\0\0", 12);
  // The JPEG 2000 fixture's code stream: SOC, then SIZ (length 41; 6 x 4 pixels from 0, one
  // 6 x 4 tile; 1 component, signed 16 bits, not subsampled).
  const std::string j2k("\xff\x4f\xff\x51\x00\x29", 6);
  const Broken cases[] = {
      {"bad-vr", "IM0017", std::string("\x02\x00\x03\x00UI", 6), 4, "TI",  // MediaStorageSOPInstanceUID
       "IM0017': (0002,0003): its VR (bytes 0x54 0x49) is not a DICOM value representation"},
      {"long-value", "IM0024", std::string("\x02\x00\x10\x00UI", 6), 6, "\xff\xff",  // TransferSyntaxUID
       "(0002,0010): its value of 65535 bytes runs past the end of the file"},
      // A data set element running past the end (GDCM asserts in FileMetaInformation::ReadCompat).
      {"long-element", "IM0003", std::string("\x18\x00\x50\x00" "DS", 6), 6, "\x61\x6e",  // SliceThickness
       "(0018,0050): its value of 28257 bytes runs past the end of the file"},
      // An impossible BitsAllocated (GDCM's RLE codec asserts on 144).
      {"bits", "IM0010", std::string("\x28\x00\x00\x01US\x02\x00", 8), 8, std::string("\x90\x00", 2),
       "IM0010': BitsAllocated: 144 is not 8, 16, 32 or 64"},
      {"item-tag", "IM0003", std::string("\x18\x00\x50\x00" "DS", 6), 0, std::string("\xfe\xff\x00\xe0\0\0\0\0", 8),
       "(fffe,e000): an item tag where a data element belongs"},
      // BitsStored above BitsAllocated, HighBit not below BitsStored (GDCM asserts on both when
      // it meets them; see the missing BitsAllocated below).
      {"bits-stored", "IM0017", std::string("\x28\x00\x01\x01US\x02\x00", 8), 8, std::string("\x11\x00", 2),
       "IM0017': BitsStored: 17 is not between 1 and BitsAllocated (16)"},
      {"high-bit", "IM0017", std::string("\x28\x00\x02\x01US\x02\x00", 8), 8, std::string("\x10\x00", 2),
       "IM0017': HighBit: 16 is not below BitsStored (16)"},
      // A group length whose value is not 4 bytes: the fuzzer's was 260 bytes in a file that ended
      // inside them, and GDCM asserted (here the file goes on, and the element after it is
      // broken too; the group length is named first).
      {"group-length-size", "IM0031", std::string("\x02\x00\x00\x00UL\x04\x00", 8), 6, std::string("\x04\x01", 2),
       "IM0031': (0002,0000): the group length's value has 260 bytes, not 4"},
      // SliceThickness made a second InstanceNumber (0020,0013), ahead of the first: GDCM keeps
      // the first of two and the checks here read the last (the fuzzer's was SamplesPerPixel,
      // 256 then 1, and GDCM asserted).
      {"twice-tag", "IM0003", std::string("\x18\x00\x50\x00" "DS", 6), 0, std::string("\x20\x00\x13\x00IS", 6),
       "IM0003': (0020,0013): appears twice in one data set"},
      // A meta element running across the end the group length gives: the fuzzer's SourceApplicationName
      // (0002,0013) of 780 bytes (GDCM asserted); here the last meta element, 14 bytes long, made 15.
      {"meta-end", "IM0031", std::string("\x02\x00\x13\x00SH", 6), 6, std::string("\x0f\x00", 2),
       "IM0031': (0002,0013): runs past byte 350, where the group length ends the file meta information"},
      // A RescaleIntercept whose VR is not DS (GDCM asserts reading it; found by fuzzing).
      {"vr", "IM0024", std::string("\x28\x00\x52\x10" "DS", 6), 4, "DA",
       "IM0024': (0028,1052): Rescale Intercept has VR DA where DICOM has DS"},
      // A JPEG-LS slice whose Rows (4) became 1028: GDCM's codec asserts that the stream
      // decodes to the size the data set says (found by fuzzing); a JPEG one whose Columns
      // became 7, which GDCM decodes without a word into a wrong image. The streams' own frame
      // headers say 6 x 4.
      {"jpegls-rows", "IM0003", std::string("\x28\x00\x10\x00US\x02\x00", 8), 9, "\x04",
       "IM0003': PixelData: JPEG-LS: the stream is 6 x 4 pixels where Columns x Rows say 6 x 1028", "dicom_ct_jpegls"},
      {"jpeg-columns", "IM0003", std::string("\x28\x00\x11\x00US\x02\x00", 8), 8, "\x07",
       "IM0003': PixelData: JPEG: the stream is 6 x 4 pixels where Columns x Rows say 7 x 4", "dicom_ct_jpeg"},
      {"rle-segments", "IM0003", rle, 2, "\xf6",
       "IM0003': PixelData: RLE the header lists 16121858 segments; BitsAllocated 16 needs 2", "dicom_ct_rle"},
      {"rle-3-segments", "IM0003", rle, 0, "\x03", "PixelData: RLE the header lists 3 segments", "dicom_ct_rle"},
      {"rle-first", "IM0003", rle, 4, "\x41", "PixelData: RLE segment 1 starts at byte 65, not 64", "dicom_ct_rle"},
      {"rle-beyond", "IM0003", rle, 8, "\xff", "PixelData: RLE segment 2 starts at byte 255, beyond the data's 100",
       "dicom_ct_rle"},
      // Segment 1's first run (6 copies of a byte) made 128 copies.
      {"rle-long", "IM0003", rle, 64, "\x81", "PixelData: RLE segment 1 decodes to 128 bytes; rows x columns is 24",
       "dicom_ct_rle"},
      // JPEG 2000 streams that do not fit the data set: 3 components (GDCM asserts that the
      // decoded image has SamplesPerPixel's), 60000 x 60000 pixels (GDCM decoded for minutes),
      // 7 x 3 pixels (GDCM decoded a wrong image without a word), 21 bits, subsampled, a tile
      // grid that misses the image, no start-of-codestream marker. Found by hand.
      {"j2k-components", "IM0003", j2k, 41, "\x03",
       "IM0003': PixelData: JPEG 2000: the stream has 3 components where SamplesPerPixel says 1", "dicom_ct_j2k"},
      {"j2k-huge", "IM0003", j2k, 8, std::string("\0\0\xea\x60\0\0\xea\x60", 8),
       "PixelData: JPEG 2000: the stream is 60000 x 60000 pixels where Columns x Rows say 6 x 4", "dicom_ct_j2k"},
      {"j2k-size", "IM0003", j2k, 11, std::string("\x07\0\0\0\x03", 5),
       "PixelData: JPEG 2000: the stream is 7 x 3 pixels where Columns x Rows say 6 x 4", "dicom_ct_j2k"},
      {"j2k-precision", "IM0003", j2k, 42, "\x94",
       "PixelData: JPEG 2000: the stream's precision of 21 bits does not fit BitsAllocated (16)", "dicom_ct_j2k"},
      {"j2k-subsampled", "IM0003", j2k, 43, "\x02",
       "PixelData: JPEG 2000: a subsampled component (the image would not be Rows x Columns)", "dicom_ct_j2k"},
      {"j2k-tiles", "IM0003", j2k, 27, std::string("\0", 1), "PixelData: JPEG 2000: its image or tile grid (SIZ) is impossible",
       "dicom_ct_j2k"},
      {"j2k-start", "IM0003", j2k, 1, "\x4e",
       "PixelData: JPEG 2000: the stream does not start with a start-of-codestream and an image size (SIZ) marker",
       "dicom_ct_j2k"},
      // Segment 2's last run (6 literal bytes, the fragment's last) made 128 bytes.
      {"rle-past-end", "IM0003", rle, 93, "\x7f", "PixelData: RLE segment 2 runs past the end of the data", "dicom_ct_rle"},
  };
  for (const Broken& c : cases) {
    const fs::path folder = series(c.name, c.fixture);
    {
      std::fstream f(folder / c.file, std::ios::in | std::ios::out | std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(f)), {});
      const auto at = bytes.find(c.element);
      ASSERT_NE(at, std::string::npos) << c.name;
      f.seekp(std::streamoff(at + c.at));
      f.write(c.bytes.data(), std::streamsize(c.bytes.size()));
    }
    const std::string error = testing::fileErrorOf([&] { readVolume(folder); });
    EXPECT_NE(error.find(c.message), std::string::npos) << c.name << ": " << error;
  }

  // Bytes after the last element: up to 3 pass, from 4 on they start an element that must be
  // whole (GDCM aborts on 4 to 7 of them; found by fuzzing).
  for (int extra : {3, 4, 7}) {
    const fs::path folder = series("trailing-" + std::to_string(extra));
    std::ofstream(folder / "IM0010", std::ios::app | std::ios::binary) << std::string(std::size_t(extra), '\0');
    if (extra == 3) {
      EXPECT_EQ(readVolume(folder)->grid().size[2], 5);
    } else {
      const std::string error = testing::fileErrorOf([&] { readVolume(folder); });
      EXPECT_NE(error.find("IM0010': the data ends inside the header of an element at byte 984"), std::string::npos)
          << extra << ": " << error;
    }
  }

  {  // A file that ends 2 bytes after its meta information, whose group length claims more
     // (GDCM asserts reading the next meta element; found by fuzzing).
    const fs::path folder = series("group-length");
    rewrite(folder / "IM0031", [](std::string& bytes) {
      bytes.resize(352);        // the meta information ends at byte 350
      bytes[132 + 8] = '\xf2';  // (0002,0000) says 242 bytes follow it
    });
    const std::string error = testing::fileErrorOf([&] { readVolume(folder); });
    EXPECT_NE(error.find("IM0031': (0002,0000): the file meta information's group length (242 bytes) runs past the end of "
                         "the file"),
              std::string::npos)
        << error;
  }

  {  // The fuzzer's input, reduced to the four bytes it needs: a JPEG-LS slice whose BitsAllocated
     // tag became (0000,0100) (and whose meta group tag, and a UID's byte, changed). GDCM then
     // takes BitsAllocated for less than BitsStored's 16 and asserts BitsStored <= BitsAllocated.
    const fs::path folder = series("no-bits-allocated", "dicom_ct_jpegls");
    rewrite(folder / "IM0003", [](std::string& bytes) {
      for (auto [at, value] : {std::pair{132, '\x0a'}, std::pair{412, '0'}, std::pair{935, '\x10'}, std::pair{936, '\0'}}) {
        bytes[std::size_t(at)] = value;
      }
    });
    const std::string error = testing::fileErrorOf([&] { readVolume(folder); });
    EXPECT_NE(error.find("IM0003': BitsAllocated: missing in an image with pixel data"), std::string::npos) << error;
  }

  {  // The fuzzer's input, remade: the preamble, DICM, one meta element (0002,4300) of 260 bytes
     // and 3 bytes more. GDCM reads on for more meta information and asserts.
    const fs::path folder = series("no-data-set");
    std::ofstream(folder / "IM0031", std::ios::binary | std::ios::trunc)
        << std::string(128, '\0') << "DICM" << std::string("\x02\x00\x00\x43SL\x04\x01", 8) << std::string(263, '\0');
    const std::string error = testing::fileErrorOf([&] { readVolume(folder); });
    EXPECT_NE(error.find("IM0031': the file ends after its file meta information (no data set)"), std::string::npos) << error;
  }

  {  // A deflated slice is checked inflated: its RescaleIntercept made VR DA (unchecked, GDCM
     // asserted in the child process that decodes the slices).
    const fs::path folder = series("deflated-vr", "dicom_ct_deflated");
    rewrite(folder / "IM0024", [](std::string& bytes) {
      const std::size_t start = 132 + 12 + std::size_t(std::uint8_t(bytes[140])) + (std::size_t(std::uint8_t(bytes[141])) << 8);
      std::string data = testing::inflateRaw(bytes.substr(start));
      const auto at = data.find(std::string("\x28\x00\x52\x10" "DS", 6));
      ASSERT_NE(at, std::string::npos);
      data.replace(at + 4, 2, "DA");
      bytes = bytes.substr(0, start) + testing::deflateRaw(data);
    });
    const std::string error = testing::fileErrorOf([&] { readVolume(folder); });
    EXPECT_NE(error.find("IM0024': (0028,1052): Rescale Intercept has VR DA where DICOM has DS"), std::string::npos) << error;
    // Cut short, it inflates to less than its pixel data.
    const fs::path cut = series("deflated-cut", "dicom_ct_deflated");
    fs::resize_file(cut / "IM0010", fs::file_size(cut / "IM0010") - 20);
    const std::string short_ = testing::fileErrorOf([&] { readVolume(cut); });
    EXPECT_NE(short_.find("IM0010': (7fe0,0010): its value of 48 bytes runs past the end of the file"), std::string::npos) << short_;
  }

  fs::create_directories(dir_ / "empty");
  std::ofstream(dir_ / "empty" / "a.txt") << "x";
  EXPECT_NE(testing::fileErrorOf([&] { readVolume(dir_ / "empty"); }).find("no DICOM images among its 1 files"), std::string::npos);
}

}  // namespace
}  // namespace smurf
