// DICOM series (GDCM): the series of data/formats/ (written by pydicom, compressed by GDCM's
// gdcmconv; their expected world positions and values are in expected.json, read by
// FormatFixtures) and the ways a series goes wrong: a missing slice, a repeated one, two
// series in one folder, a truncated file, a broken file meta information, no images.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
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
  fs::path series(const std::string& name) {
    const fs::path to = dir_ / name;
    fs::create_directories(to);
    for (const auto& f : fs::directory_iterator(testing::formatFixtures() / "dicom_ct")) {
      fs::copy_file(f.path(), to / f.path().filename());
    }
    return to;
  }
};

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

  // A VR in the file meta information that DICOM does not have (found by fuzzing): GDCM
  // aborts the process on it, so the reader checks the meta information first.
  const fs::path badVr = series("bad-vr");
  {
    std::fstream f(badVr / "IM0017", std::ios::in | std::ios::out | std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), {});
    const auto at = bytes.find(std::string("\x02\x00\x03\x00UI", 6));  // MediaStorageSOPInstanceUID
    ASSERT_NE(at, std::string::npos);
    f.seekp(std::streamoff(at + 4));
    f.write("TI", 2);
  }
  const std::string vr = testing::fileErrorOf([&] { readVolume(badVr); });
  EXPECT_NE(vr.find("IM0017"), std::string::npos) << vr;
  EXPECT_NE(vr.find("(0002,0003): its VR (bytes 0x54 0x49) is not a DICOM value representation"), std::string::npos) << vr;
  const fs::path longValue = series("long-value");
  {
    std::fstream f(longValue / "IM0024", std::ios::in | std::ios::out | std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), {});
    const auto at = bytes.find(std::string("\x02\x00\x10\x00UI", 6));  // TransferSyntaxUID
    ASSERT_NE(at, std::string::npos);
    f.seekp(std::streamoff(at + 6));
    f.write("\xff\xff", 2);
  }
  const std::string past = testing::fileErrorOf([&] { readVolume(longValue); });
  EXPECT_NE(past.find("(0002,0010): its value of 65535 bytes runs past the end of the file"), std::string::npos) << past;
  // An element of the data set whose length runs past the end of the file (found by fuzzing:
  // GDCM asserts in FileMetaInformation::ReadCompat), and an item tag among the elements.
  const fs::path longElement = series("long-element");
  const fs::path itemTag = series("item-tag");
  for (const auto& [folder, patch] : {std::pair{longElement, std::string("\x61\x6e", 2)}, std::pair{itemTag, std::string()}}) {
    std::fstream f(folder / "IM0003", std::ios::in | std::ios::out | std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), {});
    const auto at = bytes.find(std::string("\x18\x00\x50\x00" "DS", 6));  // SliceThickness
    ASSERT_NE(at, std::string::npos);
    if (patch.empty()) {
      f.seekp(std::streamoff(at));
      f.write("\xfe\xff\x00\xe0\0\0\0\0", 8);  // an item of length 0
    } else {
      f.seekp(std::streamoff(at + 6));
      f.write(patch.data(), 2);
    }
  }
  const std::string element = testing::fileErrorOf([&] { readVolume(longElement); });
  EXPECT_NE(element.find("(0018,0050): its value of 28257 bytes runs past the end of the file"), std::string::npos) << element;
  // An impossible BitsAllocated (found by fuzzing: GDCM's RLE codec asserts on 144).
  const fs::path bits = series("bits");
  {
    std::fstream f(bits / "IM0010", std::ios::in | std::ios::out | std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), {});
    const auto at = bytes.find(std::string("\x28\x00\x00\x01US\x02\x00", 8));  // BitsAllocated
    ASSERT_NE(at, std::string::npos);
    f.seekp(std::streamoff(at + 8));
    f.write("\x90\x00", 2);
  }
  const std::string bitsError = testing::fileErrorOf([&] { readVolume(bits); });
  EXPECT_NE(bitsError.find("IM0010': BitsAllocated: 144 is not 8, 16, 32 or 64"), std::string::npos) << bitsError;
  const std::string item = testing::fileErrorOf([&] { readVolume(itemTag); });
  EXPECT_NE(item.find("(fffe,e000): an item tag where a data element belongs"), std::string::npos) << item;

  fs::create_directories(dir_ / "empty");
  std::ofstream(dir_ / "empty" / "a.txt") << "x";
  EXPECT_NE(testing::fileErrorOf([&] { readVolume(dir_ / "empty"); }).find("no DICOM images among its 1 files"), std::string::npos);
}

}  // namespace
}  // namespace smurf
