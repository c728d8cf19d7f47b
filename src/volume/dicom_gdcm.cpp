// The GDCM side of readDicomSeries (readers.h; dicom.cpp is the other side): the folder's
// files checked, decoded by GDCM in a child process, and assembled into one stack of slices
// (dicom_series.h). Built only when GDCM is found; in the shared build it is the module
// libsmurf_dicom.so next to libsmurf_volume, loaded on the first DICOM series read (GDCM
// builds its dictionaries when its libraries load: 0.029 s of the tool's 0.038 s start).

#include <algorithm>
#include <bit>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string_view>
#include <set>
#include <utility>
#include <vector>

#include "../core/reader_util.h"
#include "child_process.h"
#include "dicom_series.h"
#include "smurf/core/error.h"

#include <gdcmAttribute.h>
#include <gdcmDict.h>
#include <gdcmDicts.h>
#include <gdcmGlobal.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmPixelFormat.h>
#include <gdcmTrace.h>

namespace smurf {
namespace fs = std::filesystem;
using namespace detail;

namespace {

// One slice file: its geometry, its voxels as float and where they came from.
// One slice of the volume: a single-frame file, or a frame of a multi-frame one.
struct Slice {
  fs::path file;
  unsigned frame = 0, frames = 1;  // which of the file's frames (from 0), of how many
  std::string series;
  Vec3 position{0.0}, row{0.0}, column{0.0};  // ImagePositionPatient, the orientation's X and Y
  double spacing[2] = {0, 0};                 // between columns (x), between rows (y)
  unsigned size[2] = {0, 0};                  // columns, rows
  std::vector<float> values;
  bool integers = false;  // integer pixel data (rescaled or not)
};

// A DICOM text value without its padding: spaces (and the NUL some writers use) at its end,
// spaces at its start.
std::string unpadded(std::string text) {
  while (!text.empty() && (text.back() == ' ' || text.back() == '\0')) text.pop_back();
  const std::size_t start = text.find_first_not_of(' ');
  return start == std::string::npos ? std::string() : text.substr(start);
}

// The file's structure, checked before GDCM reads it: GDCM (as Debian builds it, with its
// assertions) aborts the process on some broken files, such as an element in the file meta
// information whose VR is not one of DICOM's, or an element whose value runs past the end of
// the file. Checked: the file meta information (group 0002, explicit VR little endian, PS3.10
// 7.1), then the data set in its transfer syntax (PS3.5 7: explicit or implicit VR, either byte
// order; sequences and items of defined or undefined length; encapsulated pixel data): every
// element's VR one of DICOM's, every value inside the file and inside the item holding it;
// RLE-compressed pixels decode to the image's size (rle()), a JPEG, JPEG-LS or JPEG 2000
// stream's header agrees with the image's (jpegHeader(), j2kHeader()). A deflated data set is
// checked inflated.
class StructureCheck {
 public:
  StructureCheck(const fs::path& file, const std::string& bytes) : file_(file), b_(&bytes) {}

  void run() {
    std::size_t at = 132;
    std::string syntax;
    std::optional<std::size_t> metaEnd;  // where the group length says the meta information ends
    while (at + 4 <= b().size() && u16(at, false) == 0x0002) {
      const Element e = element(at, b().size(), true, false);
      if (e.length == kUndefined) bad(e, "undefined length in the file meta information");
      // An element that starts inside the group length's extent must end inside it (GDCM
      // asserts on one that runs across its end: found by fuzzing).
      if (metaEnd && at < *metaEnd && e.value + e.length > *metaEnd) {
        bad(e, "runs past byte " + std::to_string(*metaEnd) + ", where the group length ends the file meta information");
      }
      // GDCM reads as many bytes of meta information as the group length says (and asserts
      // when the file ends first: found by fuzzing, as was a group length of 260 bytes).
      if (e.elem == 0x0000 && e.length != 4) bad(e, "the group length's value has " + std::to_string(e.length) + " bytes, not 4");
      if (e.elem == 0x0000 && e.value + 4 + std::uint64_t(u32(e.value, false)) > b().size()) {
        bad(e, "the file meta information's group length (" + std::to_string(u32(e.value, false)) +
                   " bytes) runs past the end of the file");
      }
      if (e.elem == 0x0000) metaEnd = e.value + 4 + std::size_t(u32(e.value, false));
      if (e.elem == 0x0010) {
        syntax = b().substr(e.value, e.length);
        while (!syntax.empty() && (syntax.back() == '\0' || syntax.back() == ' ')) syntax.pop_back();
      }
      at = e.value + e.length;
    }
    // A data set must follow (GDCM asserts reading on for meta information when only a few
    // bytes are left: found by fuzzing).
    if (at + 8 > b().size()) fail(file_, "", "the file ends after its file meta information (no data set)");
    if (syntax == "1.2.840.10008.1.2.1.99") {
      // A deflated data set is checked as GDCM will read it, inflated: the file's bytes up to
      // it, then what its deflate stream gives (at most deflate's own ratio, 1032 to 1).
      const auto* stream = reinterpret_cast<const unsigned char*>(b().data() + at);
      Inflater inflater(file_, stream, b().size() - at, true);
      const std::vector<unsigned char> inflated = inflater.readToEnd(1032 * (b().size() - at) + 64);
      inflated_ = b().substr(0, at);
      inflated_.append(inflated.begin(), inflated.end());
      b_ = &inflated_;
    }
    big_ = syntax == "1.2.840.10008.1.2.2";
    dataset(at, b().size(), syntax != "1.2.840.10008.1.2", 0, false);
    // GDCM's codecs assert on some impossible pixel descriptions (an RLE frame of 144 bits
    // allocated): those that smurf cannot read anyway are refused here.
    if (bitsAllocated_ && *bitsAllocated_ != 8 && *bitsAllocated_ != 16 && *bitsAllocated_ != 32 && *bitsAllocated_ != 64) {
      fail(file_, "BitsAllocated", std::to_string(*bitsAllocated_) + " is not 8, 16, 32 or 64");
    }
    // GDCM asserts BitsStored <= BitsAllocated and HighBit < BitsStored as it reads the pixel
    // format, taking a missing BitsAllocated for 8 (found by fuzzing: a JPEG-LS image without it).
    if (pixels_ && !bitsAllocated_) fail(file_, "BitsAllocated", "missing in an image with pixel data");
    if (bitsStored_ && (*bitsStored_ == 0 || (bitsAllocated_ && *bitsStored_ > *bitsAllocated_))) {
      fail(file_, "BitsStored", std::to_string(*bitsStored_) + " is not between 1 and BitsAllocated (" +
                                    (bitsAllocated_ ? std::to_string(*bitsAllocated_) : "missing") + ")");
    }
    if (highBit_ && bitsStored_ && *highBit_ >= *bitsStored_) {
      fail(file_, "HighBit", std::to_string(*highBit_) + " is not below BitsStored (" + std::to_string(*bitsStored_) + ")");
    }
    if (pixelRepresentation_ && *pixelRepresentation_ > 1) {
      fail(file_, "PixelRepresentation", std::to_string(*pixelRepresentation_) + " is neither 0 (unsigned) nor 1 (signed)");
    }
    if (samplesPerPixel_ && *samplesPerPixel_ != 1) {
      fail(file_, "SamplesPerPixel", std::to_string(*samplesPerPixel_) + ": only single-sample (grey) images are read");
    }
    if (syntax == "1.2.840.10008.1.2.5" && !fragments_.empty()) rle();
    static const std::set<std::string> jpeg = {"1.2.840.10008.1.2.4.50", "1.2.840.10008.1.2.4.51", "1.2.840.10008.1.2.4.57",
                                               "1.2.840.10008.1.2.4.70"};
    if (jpeg.count(syntax) && !fragments_.empty()) jpegHeader("JPEG");
    if ((syntax == "1.2.840.10008.1.2.4.80" || syntax == "1.2.840.10008.1.2.4.81") && !fragments_.empty()) jpegHeader("JPEG-LS");
    if ((syntax == "1.2.840.10008.1.2.4.90" || syntax == "1.2.840.10008.1.2.4.91") && !fragments_.empty()) j2kHeader();
  }

 private:
  static constexpr std::uint32_t kUndefined = 0xffffffffu;
  struct Element {
    unsigned group = 0, elem = 0;
    std::string vr;  // empty: implicit VR, or an item tag
    std::size_t value = 0;
    std::uint32_t length = 0;
  };

  unsigned u16(std::size_t at, bool big) const {
    const unsigned first = std::uint8_t(b()[at]), second = std::uint8_t(b()[at + 1]);
    return big ? first << 8 | second : first | second << 8;
  }
  std::uint32_t u32(std::size_t at, bool big) const {
    const std::uint32_t lo = u16(at, big), hi = u16(at + 2, big);
    return big ? lo << 16 | hi : lo | hi << 16;
  }
  [[noreturn]] void bad(const Element& e, const std::string& what) const {
    char tag[16];
    std::snprintf(tag, sizeof tag, "(%04x,%04x)", e.group, e.elem);
    fail(file_, tag, what);
  }

  // The element whose header starts at `at`; its value must end by `end` (the file's, or the
  // item's holding it) unless its length is undefined.
  Element element(std::size_t at, std::size_t end, bool explicitVR, bool big) const {
    static const std::set<std::string> vrs = {"AE", "AS", "AT", "CS", "DA", "DS", "DT", "FD", "FL", "IS", "LO", "LT",
                                              "OB", "OD", "OF", "OL", "OV", "OW", "PN", "SH", "SL", "SQ", "SS", "ST",
                                              "SV", "TM", "UC", "UI", "UL", "UN", "UR", "US", "UT", "UV"};
    static const std::set<std::string> longLength = {"OB", "OD", "OF", "OL", "OV", "OW", "SQ",
                                                     "SV", "UC", "UN", "UR", "UT", "UV"};
    if (at + 8 > end) fail(file_, "", "the data ends inside the header of an element at byte " + std::to_string(at));
    Element e;
    e.group = u16(at, big);
    e.elem = u16(at + 2, big);
    if (e.group == 0xfffe || !explicitVR) {  // item tags have no VR
      e.length = u32(at + 4, big);
      e.value = at + 8;
    } else {
      e.vr = b().substr(at + 4, 2);
      if (!vrs.count(e.vr)) {
        char shown[16];
        std::snprintf(shown, sizeof shown, "0x%02x 0x%02x", unsigned(std::uint8_t(e.vr[0])), unsigned(std::uint8_t(e.vr[1])));
        bad(e, std::string("its VR (bytes ") + shown + ") is not a DICOM value representation");
      }
      if (longLength.count(e.vr)) {
        if (at + 12 > end) fail(file_, "", "the data ends inside the header of an element at byte " + std::to_string(at));
        e.length = u32(at + 8, big);
        e.value = at + 12;
      } else {
        e.length = u16(at + 6, big);
        e.value = at + 8;
      }
    }
    if (e.length != kUndefined && e.value + e.length > end) {
      bad(e, "its value of " + std::to_string(e.length) + " bytes runs past the end of the " +
                 (end == b().size() ? "file" : "item holding it"));
    }
    return e;
  }

  // Elements from `at` to `end`, or to the item delimitation (FFFE,E00D) of an item of undefined
  // length; the offset after them.
  std::size_t dataset(std::size_t at, std::size_t end, bool explicitVR, int depth, bool delimited) {
    if (depth > 32) fail(file_, "", "sequences nested more than 32 deep");
    // A tag appears once in a data set: GDCM keeps the first of two (a SamplesPerPixel of 256
    // before one of 1, which the checks here read last, made it assert: found by fuzzing).
    std::set<std::uint32_t> tags;
    while (at < end) {
      // Up to 3 bytes of trailing padding pass (GDCM reads them as the end); from 4 on, the start
      // of an element that must be whole (GDCM asserts on 4-7 bytes: found by fuzzing).
      if (!delimited && depth == 0 && at + 4 > end) return end;
      const Element e = element(at, end, explicitVR, big_);
      if (e.group == 0xfffe) {
        if (delimited && e.elem == 0xe00d) return e.value;
        bad(e, "an item tag where a data element belongs");
      }
      if (!tags.insert(std::uint32_t(e.group) << 16 | e.elem).second) bad(e, "appears twice in one data set");
      if (depth == 0 && !e.vr.empty()) dictionaryVr(e);
      if (depth == 0 && e.group == 0x0028 && e.length == 2) {
        for (auto [elem, value] : {std::pair{0x0100u, &bitsAllocated_}, std::pair{0x0101u, &bitsStored_},
                                   std::pair{0x0102u, &highBit_}, std::pair{0x0103u, &pixelRepresentation_},
                                   std::pair{0x0002u, &samplesPerPixel_}, std::pair{0x0010u, &rows_},
                                   std::pair{0x0011u, &columns_}}) {
          if (e.elem == elem) *value = u16(e.value, big_);
        }
      }
      if (depth == 0 && e.group == 0x0028 && e.elem == 0x0008) frames_ = numberOfFrames(e);
      if (depth == 0 && e.group == 0x7fe0 && e.elem == 0x0010) pixels_ = true;
      if (e.length == kUndefined) {
        const bool pixels = e.group == 0x7fe0 && e.elem == 0x0010 && (e.vr == "OB" || e.vr == "OW");
        if (!pixels && e.vr != "SQ" && e.vr != "UN" && !e.vr.empty()) bad(e, "undefined length for VR " + e.vr);
        // A UN of undefined length holds implicit VR little endian items (PS3.5 6.2.2).
        at = items(e.value, end, e.vr == "UN" ? false : explicitVR, depth + 1, pixels, false);
      } else {
        if (e.vr == "SQ") items(e.value, e.value + e.length, explicitVR, depth + 1, false, true);
        at = e.value + e.length;
      }
    }
    if (delimited) fail(file_, "", "an item of undefined length has no item delimitation before the data ends");
    return at;
  }

  // The items (FFFE,E000) of a sequence or of encapsulated pixel data (`fragments`) from `at`:
  // to `end` for a sequence of defined length, else to the sequence delimitation (FFFE,E0DD).
  std::size_t items(std::size_t at, std::size_t end, bool explicitVR, int depth, bool fragments, bool defined) {
    for (;;) {
      if (defined && at == end) return at;
      const Element it = element(at, end, false, big_);
      if (it.group != 0xfffe) bad(it, "a data element where an item of a sequence belongs");
      if (it.elem == 0xe0dd) {
        if (defined) bad(it, "a sequence delimitation in a sequence of defined length");
        return it.value;
      }
      if (it.elem != 0xe000) bad(it, "not an item");
      if (fragments) {
        if (it.length == kUndefined) bad(it, "a pixel data fragment of undefined length");
        if (depth == 1) fragments_.push_back(b().substr(it.value, it.length));  // the image's own pixels
        at = it.value + it.length;
      } else if (it.length == kUndefined) {
        at = dataset(it.value, end, explicitVR, depth, true);
      } else {
        dataset(it.value, it.value + it.length, explicitVR, depth, false);
        at = it.value + it.length;
      }
    }
  }

  // The element's VR against the dictionary's for the groups GDCM reads while it makes the
  // image (file meta, identification, acquisition, relationship, image pixel, pixel data):
  // GDCM asserts when one of those it reads has another VR (a RescaleIntercept of VR DA,
  // found by fuzzing). UN and the dictionary's alternatives (US or SS, OB or OW) pass.
  void dictionaryVr(const Element& e) const {
    static const std::set<unsigned> groups = {0x0002, 0x0008, 0x0018, 0x0020, 0x0028, 0x7fe0};
    if (!groups.count(e.group)) return;
    const gdcm::DictEntry& entry = gdcm::Global::GetInstance().GetDicts().GetDictEntry(gdcm::Tag(e.group, e.elem));
    const gdcm::VR expected = entry.GetVR();
    if (expected == gdcm::VR::INVALID || expected.Compatible(gdcm::VR::GetVRType(e.vr.c_str()))) return;
    bad(e, std::string(entry.GetName()) + " has VR " + e.vr + " where DICOM has " + gdcm::VR::GetVRString(expected));
  }

  // NumberOfFrames (IS): empty is one frame.
  unsigned numberOfFrames(const Element& e) const {
    const std::string text = unpadded(b().substr(e.value, e.length));
    if (text.empty()) return 1;
    unsigned n = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
    if (ec != std::errc() || end != text.data() + text.size() || n == 0) bad(e, "NumberOfFrames is not a positive integer");
    return n;
  }

  // The compressed frames of encapsulated pixel data: one frame is the fragments after the basic
  // offset table, joined; several frames are a fragment each.
  std::vector<std::string> frameStreams(const std::string& codec) const {
    std::vector<std::string> frames(fragments_.begin() + 1, fragments_.end());
    if (frames.empty()) fail(file_, "PixelData", codec + ": no compressed frame after the offset table");
    if (frames_ == 1) {
      std::string joined;
      for (const auto& f : frames) joined += f;
      frames.assign(1, joined);
    } else if (frames.size() != frames_) {
      fail(file_, "PixelData", std::to_string(frames.size()) + " " + codec + " fragments for " + std::to_string(frames_) + " frames");
    }
    return frames;
  }

  // A JPEG or JPEG-LS frame's own header against the data set's: GDCM's codecs assert when the
  // stream decodes to another size than Rows x Columns says (found by fuzzing: a JPEG-LS slice
  // whose Rows was changed). The frame header (SOF0..SOF15, or JPEG-LS's SOF55) gives the
  // precision, the rows, the columns and the components; it must come before the scan.
  void jpegHeader(const std::string& codec) const {
    const std::vector<std::string> frames = frameStreams(codec);
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const std::string& d = frames[f];
      const std::string frame = codec + (frames.size() > 1 ? " frame " + std::to_string(f + 1) : "") + ": ";
      auto error = [&](const std::string& what) { fail(file_, "PixelData", frame + what); };
      auto byte = [&](std::size_t at) { return unsigned(std::uint8_t(d[at])); };
      if (d.size() < 4 || byte(0) != 0xff || byte(1) != 0xd8) error("the stream does not start with a JPEG start-of-image marker");
      std::size_t at = 2;
      for (;;) {
        while (at < d.size() && byte(at) == 0xff && at + 1 < d.size() && byte(at + 1) == 0xff) ++at;  // fill bytes
        if (at + 4 > d.size() || byte(at) != 0xff) error("the stream ends or breaks before its frame header");
        const unsigned marker = byte(at + 1);
        const std::size_t length = byte(at + 2) << 8 | byte(at + 3);
        const bool sof = (marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc) || marker == 0xf7;
        if (marker == 0xda) error("the scan starts before any frame header");
        if (length < 2 || at + 2 + length > d.size()) error("a marker segment runs past the end of the stream");
        if (!sof) {
          at += 2 + length;
          continue;
        }
        if (length < 8) error("its frame header is too short");
        const unsigned precision = byte(at + 4), rows = byte(at + 5) << 8 | byte(at + 6), columns = byte(at + 7) << 8 | byte(at + 8),
                       components = byte(at + 9);
        if (rows != rows_.value_or(0) || columns != columns_.value_or(0)) {
          error("the stream is " + std::to_string(columns) + " x " + std::to_string(rows) + " pixels where Columns x Rows say " +
                std::to_string(columns_.value_or(0)) + " x " + std::to_string(rows_.value_or(0)));
        }
        if (components != samplesPerPixel_.value_or(1)) {
          error("the stream has " + std::to_string(components) + " components where SamplesPerPixel says " +
                std::to_string(samplesPerPixel_.value_or(1)));
        }
        if (precision < 2 || precision > bitsAllocated_.value_or(0)) {
          error("the stream's precision of " + std::to_string(precision) + " bits does not fit BitsAllocated (" +
                std::to_string(bitsAllocated_.value_or(0)) + ")");
        }
        break;
      }
    }
  }

  // A JPEG 2000 frame's image and tile size (SIZ, ITU-T T.800 A.5.1) against the data set's,
  // before GDCM decodes it: GDCM asserts on a stream with another number of components than
  // SamplesPerPixel, returns a wrongly sized image for other dimensions than Rows x Columns,
  // and a stream claiming 60000 x 60000 pixels for a 6 x 4 image kept it busy for minutes (all
  // three found by hand, after the fuzzer's findings in the other codecs). A JP2 file's boxes
  // (GDCM accepts them in place of the bare code stream) are passed to its code stream box.
  void j2kHeader() const {
    const std::vector<std::string> frames = frameStreams("JPEG 2000");
    for (std::size_t f = 0; f < frames.size(); ++f) {
      std::string_view d = frames[f];
      const std::string frame = std::string("JPEG 2000") + (frames.size() > 1 ? " frame " + std::to_string(f + 1) : "") + ": ";
      auto error = [&](const std::string& what) { fail(file_, "PixelData", frame + what); };
      auto be = [&](std::size_t at, int bytes) {
        std::uint64_t v = 0;
        for (int k = 0; k < bytes; ++k) v = v << 8 | std::uint8_t(d[at + std::size_t(k)]);
        return v;
      };
      if (d.size() >= 12 && be(0, 4) == 12 && d.substr(4, 4) == "jP  ") {
        std::size_t at = 0;
        for (;;) {
          if (at + 8 > d.size()) error("a JP2 file without a code stream box (jp2c)");
          std::uint64_t length = be(at, 4), header = 8;
          if (length == 1) {
            if (at + 16 > d.size()) error("a JP2 box runs past the end of the stream");
            length = be(at + 8, 8), header = 16;
          } else if (length == 0) {
            length = d.size() - at;
          }
          if (length < header || length > d.size() - at) error("a JP2 box runs past the end of the stream");
          if (d.substr(at + 4, 4) == "jp2c") {
            d = d.substr(at + header, length - header);
            break;
          }
          at += length;
        }
      }
      if (d.size() < 4 || be(0, 2) != 0xff4f || be(2, 2) != 0xff51) {
        error("the stream does not start with a start-of-codestream and an image size (SIZ) marker");
      }
      if (d.size() < 6) error("the stream ends inside its image size (SIZ) segment");
      const std::size_t length = be(4, 2);
      if (length < 41 || 2 + 2 + length > d.size()) error("the image size (SIZ) segment is too short or runs past the stream's end");
      const std::uint64_t width = be(8, 4), height = be(12, 4), x0 = be(16, 4), y0 = be(20, 4), tileW = be(24, 4), tileH = be(28, 4),
                          tileX = be(32, 4), tileY = be(36, 4), components = be(40, 2);
      if (x0 >= width || y0 >= height || tileW == 0 || tileH == 0 || tileX > x0 || tileY > y0 || tileX + tileW <= x0 ||
          tileY + tileH <= y0) {
        error("its image or tile grid (SIZ) is impossible");
      }
      if (width - x0 != columns_.value_or(0) || height - y0 != rows_.value_or(0)) {
        error("the stream is " + std::to_string(width - x0) + " x " + std::to_string(height - y0) +
              " pixels where Columns x Rows say " + std::to_string(columns_.value_or(0)) + " x " + std::to_string(rows_.value_or(0)));
      }
      const std::uint64_t tiles = ((width - tileX + tileW - 1) / tileW) * ((height - tileY + tileH - 1) / tileH);
      if (tiles > 65535) error(std::to_string(tiles) + " tiles, more than a stream can index (65535)");
      if (components != samplesPerPixel_.value_or(1)) {
        error("the stream has " + std::to_string(components) + " components where SamplesPerPixel says " +
              std::to_string(samplesPerPixel_.value_or(1)));
      }
      if (length != 38 + 3 * components) error("the image size (SIZ) segment's length does not fit its component count");
      for (std::uint64_t c = 0; c < components; ++c) {
        const std::size_t at = 42 + 3 * std::size_t(c);
        const unsigned precision = unsigned(be(at, 1) & 0x7f) + 1;
        if (precision > bitsAllocated_.value_or(0)) {
          error("the stream's precision of " + std::to_string(precision) + " bits does not fit BitsAllocated (" +
                std::to_string(bitsAllocated_.value_or(0)) + ")");
        }
        if (be(at + 1, 1) != 1 || be(at + 2, 1) != 1) error("a subsampled component (the image would not be Rows x Columns)");
      }
    }
  }

  // RLE Lossless pixel data (PS3.5 annex G), checked before GDCM decodes it: its codec asserts
  // (so the process aborts) on a header whose segment count does not match BitsAllocated or
  // whose first segment is not at byte 64, and on a segment that decodes to more or fewer
  // bytes than the image's rows x columns or runs past the end of its frame. One frame is the
  // fragments after the basic offset table, joined; several frames are a fragment each.
  void rle() const {
    const std::size_t plane = std::size_t(rows_.value_or(0)) * columns_.value_or(0);
    if (plane == 0) fail(file_, "Rows/Columns", "missing or zero in an RLE-compressed image");
    const unsigned bits = bitsAllocated_.value_or(0);
    if (bits != 8 && bits != 16 && bits != 32) {
      fail(file_, "BitsAllocated", std::to_string(bits) + " in an RLE-compressed image (it has 8, 16 or 32)");
    }
    const std::vector<std::string> frames = frameStreams("RLE");
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const std::string& d = frames[f];
      const std::string frame = frames.size() > 1 ? "frame " + std::to_string(f + 1) + ": " : "";
      auto error = [&](const std::string& what) { fail(file_, "PixelData", "RLE " + frame + what); };
      auto le32 = [&](std::size_t at) {
        std::uint32_t v = 0;
        for (int k = 3; k >= 0; --k) v = v << 8 | std::uint8_t(d[at + std::size_t(k)]);
        return v;
      };
      if (d.size() < 64) error("the data (" + std::to_string(d.size()) + " bytes) is shorter than its 64-byte header");
      const std::uint32_t segments = le32(0);
      if (segments != bits / 8) {
        error("the header lists " + std::to_string(segments) + " segments; BitsAllocated " + std::to_string(bits) + " needs " +
              std::to_string(bits / 8));
      }
      for (std::uint32_t i = 0; i < segments; ++i) {
        const std::size_t start = le32(4 + 4 * i);
        const std::string segment = "segment " + std::to_string(i + 1) + " ";
        if (i == 0 && start != 64) error(segment + "starts at byte " + std::to_string(start) + ", not 64");
        if (start >= d.size()) {
          error(segment + "starts at byte " + std::to_string(start) + ", beyond the data's " + std::to_string(d.size()));
        }
        // PackBits: n in 0..127 copies n + 1 bytes, -127..-1 repeats the next byte 1 - n times.
        std::size_t at = start, out = 0;
        while (out < plane) {
          if (at >= d.size()) error(segment + "ends after " + std::to_string(out) + " of its " + std::to_string(plane) + " bytes");
          const int n = std::int8_t(d[at++]);
          if (n == -128) continue;
          const std::size_t taken = n >= 0 ? std::size_t(n) + 1 : 1, made = n >= 0 ? taken : std::size_t(1 - n);
          if (at + taken > d.size()) error(segment + "runs past the end of the data");
          at += taken;
          out += made;
        }
        if (out > plane) {
          error(segment + "decodes to " + std::to_string(out) + " bytes; rows x columns is " + std::to_string(plane));
        }
      }
    }
  }

  const std::string& b() const { return *b_; }

  const fs::path& file_;
  const std::string* b_;   // the file's bytes, or inflated_
  std::string inflated_;   // a deflated file's bytes as GDCM reads them
  bool big_ = false;
  // (0028,0100) to (0028,0103), (0028,0002), (0028,0010), (0028,0011)
  std::optional<unsigned> bitsAllocated_, bitsStored_, highBit_, pixelRepresentation_, samplesPerPixel_, rows_, columns_;
  unsigned frames_ = 1;                 // (0028,0008)
  bool pixels_ = false;                 // (7fe0,0010) at the top level
  std::vector<std::string> fragments_;  // of the image's encapsulated pixel data, the offset table first
};

// Whether `file` is a DICOM file (DICM after the 128-byte preamble: not a note, a
// thumbnail); one that is must hold a well-formed data set (StructureCheck). A DICOM file that
// cannot be read is an error: leaving out a truncated slice would shorten the volume silently.
bool isCheckedDicomFile(const fs::path& file) {
  const std::string head = readText(file, 132);
  if (head.size() < 132 || head.compare(128, 4, "DICM") != 0) return false;
  const std::string bytes = readText(file, std::size_t(fileSize(file)));
  StructureCheck(file, bytes).run();
  return true;
}

// What GDCM made of one file, as the child process that decoded it sends it back: this
// header, a FrameGeometry per frame, the SeriesInstanceUID's bytes, the decoded pixels' bytes.
struct DecodedHeader {
  unsigned size[2] = {0, 0};  // columns, rows
  std::uint64_t frames = 0;
  unsigned samplesPerPixel = 0, pixelRepresentation = 0, bitsAllocated = 0;
  int scalarType = 0;  // gdcm::PixelFormat::ScalarType
  std::uint64_t seriesBytes = 0, pixelBytes = 0;
};
// One frame's place and rescale: GDCM's for a single-frame file; for a multi-frame one, its
// functional groups' (PS3.3 C.7.6.16: the per-frame group's macro, else the shared one's).
struct FrameGeometry {
  double position[3] = {0, 0, 0}, cosines[6] = {0, 0, 0, 0, 0, 0};
  double spacing[2] = {0, 0};  // between columns (x), between rows (y)
  double slope = 1, intercept = 0;
};

// The items of sequence `tag` in `ds` (none when it is missing or not a sequence).
class Items {
 public:
  Items(const gdcm::DataSet& ds, const gdcm::Tag& tag) {
    if (ds.FindDataElement(tag)) sq_ = ds.GetDataElement(tag).GetValueAsSQ();
  }
  std::size_t size() const { return sq_ ? sq_->GetNumberOfItems() : 0; }
  const gdcm::DataSet& operator[](std::size_t i) const { return sq_->GetItem(i + 1).GetNestedDataSet(); }

 private:
  gdcm::SmartPointer<gdcm::SequenceOfItems> sq_;  // keeps a sequence GDCM made from the bytes alive
};

// The `count` numbers of the DS element `tag` of a functional group macro (`sequence`'s first
// item) for one frame: from its per-frame group, else from the shared group; empty when neither
// has it.
std::vector<double> groupNumbers(const fs::path& file, const char* field, const gdcm::DataSet* perFrame,
                                 const gdcm::DataSet* shared, gdcm::Tag sequence, gdcm::Tag tag, std::size_t count) {
  for (const gdcm::DataSet* group : {perFrame, shared}) {
    if (!group) continue;
    const Items macro(*group, sequence);
    if (macro.size() == 0 || !macro[0].FindDataElement(tag)) continue;
    const gdcm::ByteValue* value = macro[0].GetDataElement(tag).GetByteValue();
    const std::string text = value ? std::string(value->GetPointer(), value->GetLength()) : std::string();
    std::vector<double> numbers;
    for (std::size_t at = 0; at <= text.size();) {
      const std::size_t end = std::min(text.find('\\', at), text.size());
      numbers.push_back(parseNumber(file, field, unpadded(text.substr(at, end - at))));
      at = end + 1;
    }
    if (numbers.size() != count) {
      fail(file, field, std::to_string(numbers.size()) + " values where " + std::to_string(count) + " belong");
    }
    return numbers;
  }
  return {};
}

// The frames of a multi-frame image from its functional groups: each frame's position, and
// the orientation, pixel spacing and rescale, per frame or shared.
void functionalGroups(const fs::path& file, const gdcm::DataSet& data, std::vector<FrameGeometry>& frames) {
  const Items shared(data, gdcm::Tag(0x5200, 0x9229)), perFrame(data, gdcm::Tag(0x5200, 0x9230));
  if (perFrame.size() != frames.size()) {
    fail(file, "PerFrameFunctionalGroupsSequence", std::to_string(perFrame.size()) + " items for " +
                                                       std::to_string(frames.size()) +
                                                       " frames (a multi-frame image is read by its frames' own positions)");
  }
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const std::string frame = " of frame " + std::to_string(k + 1);
    auto numbers = [&](const std::string& field, unsigned seqElem, unsigned group, unsigned elem, std::size_t count) {
      const std::string named = field + frame;
      return groupNumbers(file, named.c_str(), &perFrame[k], shared.size() ? &shared[0] : nullptr,
                          gdcm::Tag(group, seqElem), gdcm::Tag(group, elem), count);
    };
    const auto position = numbers("ImagePositionPatient", 0x9113, 0x0020, 0x0032, 3);
    const auto orientation = numbers("ImageOrientationPatient", 0x9116, 0x0020, 0x0037, 6);
    const auto spacing = numbers("PixelSpacing", 0x9110, 0x0028, 0x0030, 2);
    const auto slope = numbers("RescaleSlope", 0x9145, 0x0028, 0x1053, 1);
    const auto intercept = numbers("RescaleIntercept", 0x9145, 0x0028, 0x1052, 1);
    if (position.empty()) fail(file, "PlanePositionSequence", "frame " + std::to_string(k + 1) + " has no ImagePositionPatient");
    if (orientation.empty()) fail(file, "PlaneOrientationSequence", "frame " + std::to_string(k + 1) + " has no ImageOrientationPatient");
    if (spacing.empty()) fail(file, "PixelMeasuresSequence", "frame " + std::to_string(k + 1) + " has no PixelSpacing");
    FrameGeometry& g = frames[k];
    std::copy(position.begin(), position.end(), g.position);
    std::copy(orientation.begin(), orientation.end(), g.cosines);
    g.spacing[0] = spacing[1], g.spacing[1] = spacing[0];  // PixelSpacing is (between rows, between columns)
    if (!slope.empty()) g.slope = slope[0];
    if (!intercept.empty()) g.intercept = intercept[0];
  }
}

// GDCM's reading and decoding of one file (in the child process: its assertions end only the
// child), sent to the parent: a DecodedHeader, the frames' geometry, the series UID, the
// pixels (which GDCM decodes straight into the message).
void decodeWithGdcm(const fs::path& file, ChildChannel& parent) {
  gdcm::ImageReader reader;
  reader.SetFileName(file.c_str());
  if (!reader.Read()) fail(file, "", "a DICOM file GDCM cannot read as an image (truncated or corrupt?)");
  // Uncompressed pixel data cut short: GDCM reads on (with a warning) and pads with zeros, so
  // the file must hold the element's whole value from where it starts (where a reader that
  // skips the value stops).
  const gdcm::DataSet& data = reader.GetFile().GetDataSet();
  const gdcm::Tag pixelData(0x7fe0, 0x0010);
  const bool deflated = reader.GetFile().GetHeader().GetDataSetTransferSyntax() == gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian;
  if (!deflated && data.FindDataElement(pixelData) && data.GetDataElement(pixelData).GetByteValue()) {
    gdcm::Reader upTo;
    upTo.SetFileName(file.c_str());
    upTo.ReadUpToTag(pixelData, {pixelData});
    const std::uintmax_t end = std::uintmax_t(upTo.GetStreamCurrentPosition()) + std::uintmax_t(data.GetDataElement(pixelData).GetVL());
    if (fileSize(file) < end) {
      fail(file, "PixelData", "the file ends " + std::to_string(end - fileSize(file)) +
                                  " bytes before its pixel data does (truncated)");
    }
  }
  const gdcm::Image& image = reader.GetImage();
  gdcm::Attribute<0x0020, 0x000e> seriesUid;
  seriesUid.SetFromDataSet(data);
  const std::string series = seriesUid.GetValue();
  DecodedHeader h;
  h.size[0] = image.GetDimensions()[0], h.size[1] = image.GetDimensions()[1];
  h.frames = image.GetNumberOfDimensions() > 2 ? image.GetDimensions()[2] : 1;
  std::vector<FrameGeometry> frames(h.frames);
  if (h.frames == 1) {
    FrameGeometry& g = frames[0];
    std::copy_n(image.GetOrigin(), 3, g.position);
    std::copy_n(image.GetDirectionCosines(), 6, g.cosines);
    std::copy_n(image.GetSpacing(), 2, g.spacing);
    g.slope = image.GetSlope();
    g.intercept = image.GetIntercept();
  } else {
    functionalGroups(file, data, frames);
  }
  const gdcm::PixelFormat& pf = image.GetPixelFormat();
  h.samplesPerPixel = pf.GetSamplesPerPixel();
  h.pixelRepresentation = pf.GetPixelRepresentation();
  h.bitsAllocated = pf.GetBitsAllocated();
  h.scalarType = int(pf.GetScalarType());
  h.seriesBytes = series.size();
  h.pixelBytes = image.GetBufferLength();
  const std::size_t table = frames.size() * sizeof(FrameGeometry);
  parent.send(sizeof h + table + series.size() + h.pixelBytes, [&](char* message) {
    std::memcpy(message, &h, sizeof h);
    std::memcpy(message + sizeof h, frames.data(), table);
    std::memcpy(message + sizeof h + table, series.data(), series.size());
    if (!image.GetBuffer(message + sizeof h + table + series.size())) fail(file, "PixelData", "cannot be decoded");
  });
}

VoxelType typeOf(const fs::path& file, const DecodedHeader& h) {
  if (h.samplesPerPixel != 1) {
    fail(file, "SamplesPerPixel", std::to_string(h.samplesPerPixel) + " (colour); smurf reads grey-scale images");
  }
  const bool signedValues = h.pixelRepresentation == 1;
  switch (h.scalarType) {
    case gdcm::PixelFormat::FLOAT32: return VoxelType::Float32;
    case gdcm::PixelFormat::FLOAT64: return VoxelType::Float64;
    default: break;
  }
  switch (h.bitsAllocated) {
    case 8: return signedValues ? VoxelType::Int8 : VoxelType::UInt8;
    case 16: return signedValues ? VoxelType::Int16 : VoxelType::UInt16;
    case 32: return signedValues ? VoxelType::Int32 : VoxelType::UInt32;
    default: break;
  }
  fail(file, "BitsAllocated", std::to_string(h.bitsAllocated) + " is not 8, 16 or 32");
}

// The slices (frames) that GDCM's `message` (decodeWithGdcm) describes, checked: their
// geometry, the pixel format, the voxels as float after the rescale.
std::vector<Slice> slicesOf(const fs::path& file, std::string_view message) {
  DecodedHeader h;
  if (message.size() < sizeof h) throw Error("DICOM: a short message from the decoding process");
  std::memcpy(&h, message.data(), sizeof h);
  if (h.frames == 0 || h.frames > message.size() / sizeof(FrameGeometry) ||
      message.size() != sizeof h + h.frames * sizeof(FrameGeometry) + h.seriesBytes + h.pixelBytes) {
    throw Error("DICOM: a message of the wrong size from the decoding process");
  }
  std::vector<FrameGeometry> frames(h.frames);
  std::memcpy(frames.data(), message.data() + sizeof h, frames.size() * sizeof(FrameGeometry));
  const char* series = message.data() + sizeof h + frames.size() * sizeof(FrameGeometry);
  const VoxelType type = typeOf(file, h);
  const std::size_t count = std::size_t(h.size[0]) * h.size[1];
  if (h.pixelBytes != count * frames.size() * voxelBytes(type)) {
    fail(file, "PixelData", std::to_string(h.pixelBytes) + " bytes decoded; the image needs " +
                                std::to_string(count * frames.size() * voxelBytes(type)));
  }
  // GDCM hands the pixels over in the machine's byte order, whatever the transfer syntax.
  const auto* pixels = reinterpret_cast<const unsigned char*>(series + h.seriesBytes);
  std::vector<Slice> slices(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const FrameGeometry& g = frames[k];
    Slice& s = slices[k];
    s.file = file;
    s.frame = unsigned(k), s.frames = unsigned(frames.size());
    s.series.assign(series, std::size_t(h.seriesBytes));
    s.size[0] = h.size[0], s.size[1] = h.size[1];
    s.position = Vec3(g.position[0], g.position[1], g.position[2]);
    s.row = Vec3(g.cosines[0], g.cosines[1], g.cosines[2]);
    s.column = Vec3(g.cosines[3], g.cosines[4], g.cosines[5]);
    s.spacing[0] = g.spacing[0], s.spacing[1] = g.spacing[1];
    const std::string frame = frames.size() > 1 ? " of frame " + std::to_string(k + 1) : "";
    if (!isFinite(s.position) || !isFinite(s.row) || !isFinite(s.column) || !(std::fabs(glm::length(s.row) - 1.0) < 1e-3) ||
        !(std::fabs(glm::length(s.column) - 1.0) < 1e-3) || !(std::fabs(glm::dot(s.row, s.column)) < 1e-3)) {
      fail(file, "ImageOrientationPatient/ImagePositionPatient" + frame, "missing or not two orthonormal directions and a position");
    }
    for (double sp : s.spacing) {
      if (!(sp > 0.0) || !std::isfinite(sp)) fail(file, "PixelSpacing" + frame, "missing or not positive");
    }
    if (!std::isfinite(g.slope) || !std::isfinite(g.intercept) || g.slope == 0.0) {
      fail(file, "RescaleSlope/RescaleIntercept" + frame, printNumber(g.slope) + " / " + printNumber(g.intercept));
    }
    s.integers = type != VoxelType::Float32 && type != VoxelType::Float64;
    s.values = convert(pixels + k * count * voxelBytes(type), count, type,
                       std::endian::native == std::endian::little ? Endian::Little : Endian::Big);
    if (g.slope != 1.0 || g.intercept != 0.0) {
      for (float& v : s.values) v = float(g.slope * double(v) + g.intercept);
    }
  }
  return slices;
}

// GDCM may still abort (an assertion) or loop on a file that passed StructureCheck, so it
// decodes the slices in a child process: a file that ends the child is an error naming it.
// How long one slice may take before it counts as a hang: decoding a 4096 x 4096 JPEG 2000
// slice takes seconds.
constexpr std::chrono::seconds kSliceTimeLimit{60};

std::vector<Slice> decodeSlices(const std::vector<fs::path>& files) {
  std::vector<Slice> slices;
  slices.reserve(files.size());
  std::size_t decoded = 0;  // files
  runInChild(
      [&](ChildChannel& channel) {
        gdcm::Trace::SetWarning(false);  // what matters is a FileError
        for (const auto& f : files) decodeWithGdcm(f, channel);
      },
      [&](std::string_view message) {
        for (Slice& s : slicesOf(files[decoded], message)) slices.push_back(std::move(s));
        ++decoded;
      },
      [&](const std::string& how) {
        if (decoded < files.size()) fail(files[decoded], "", "GDCM's reading and decoding " + how);
        fail(files.back().parent_path(), "", "GDCM's reading and decoding " + how);
      },
      kSliceTimeLimit);
  return slices;
}

std::string name(const Slice& s) {
  return "'" + s.file.filename().string() + "'" + (s.frames > 1 ? " frame " + std::to_string(s.frame + 1) : "");
}

}  // namespace

}  // namespace smurf

void smurf_dicom_read(const std::filesystem::path& directory, smurf::detail::DicomStack& out) {
  using namespace smurf;
  using namespace smurf::detail;
  std::error_code ec;
  if (!fs::is_directory(directory, ec)) fail(directory, "", "not a directory (a DICOM series is read from its folder)");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(directory, ec)) {
    if (entry.is_regular_file(ec)) files.push_back(entry.path());
  }
  if (ec) fail(directory, "", "cannot list: " + ec.message());
  std::sort(files.begin(), files.end());
  std::vector<fs::path> dicom;  // files that are not DICOM (notes, thumbnails) are passed over
  for (const auto& f : files) {
    if (isCheckedDicomFile(f)) dicom.push_back(f);
  }
  std::vector<Slice> slices = dicom.empty() ? std::vector<Slice>() : decodeSlices(dicom);
  if (slices.empty()) {
    fail(directory, "", "no DICOM images among its " + std::to_string(files.size()) + " files");
  }
  std::set<std::string> series;
  for (const auto& s : slices) series.insert(s.series);
  if (series.size() > 1) {
    std::string list;
    for (const auto& uid : series) list += (list.empty() ? "" : ", ") + uid;
    fail(directory, "SeriesInstanceUID", "the folder holds " + std::to_string(series.size()) + " series (" + list +
                                             "); put each in a folder of its own");
  }
  const Slice& first = slices.front();
  for (const auto& s : slices) {
    if (s.size[0] != first.size[0] || s.size[1] != first.size[1]) {
      fail(directory, "Rows/Columns", name(s) + " is " + std::to_string(s.size[0]) + "x" + std::to_string(s.size[1]) + ", " +
                                          name(first) + " " + std::to_string(first.size[0]) + "x" + std::to_string(first.size[1]));
    }
    if (glm::length(s.row - first.row) > 1e-4 || glm::length(s.column - first.column) > 1e-4) {
      fail(directory, "ImageOrientationPatient", name(s) + " is oriented differently from " + name(first));
    }
    if (std::fabs(s.spacing[0] - first.spacing[0]) > 1e-6 * first.spacing[0] ||
        std::fabs(s.spacing[1] - first.spacing[1]) > 1e-6 * first.spacing[1]) {
      fail(directory, "PixelSpacing", name(s) + " differs from " + name(first));
    }
  }
  if (slices.size() < 2) fail(directory, "", "one slice is not a volume (smurf needs at least 2)");
  // Slices in order along the normal; their spacing from their positions (SliceThickness and
  // SpacingBetweenSlices are often wrong), which must be even.
  const Vec3 normal = glm::cross(first.row, first.column);
  std::sort(slices.begin(), slices.end(), [&](const Slice& a, const Slice& b) {
    return glm::dot(a.position, normal) < glm::dot(b.position, normal);
  });
  std::vector<double> gaps;
  for (std::size_t k = 1; k < slices.size(); ++k) gaps.push_back(glm::dot(slices[k].position - slices[k - 1].position, normal));
  std::vector<double> sorted = gaps;
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2), sorted.end());
  const double typical = sorted[sorted.size() / 2];
  for (std::size_t k = 0; k < gaps.size(); ++k) {
    const std::string between = name(slices[k]) + " and " + name(slices[k + 1]);
    if (!(gaps[k] > 1e-6 * std::max(1.0, typical))) {
      fail(directory, "ImagePositionPatient", between + " lie at the same position (a repeated slice, or two series?)");
    }
    if (std::fabs(gaps[k] - typical) > 1e-3 * typical + 1e-4) {
      fail(directory, "ImagePositionPatient", "the slices are not evenly spaced: " + printNumber(gaps[k]) + " mm between " +
                                                  between + " where the others are " + printNumber(typical) + " mm apart" +
                                                  (gaps[k] > 1.5 * typical ? " (a missing slice?)" : ""));
    }
  }
  // A tilted gantry shears the stack: the third axis follows the positions, which must lie on
  // one line.
  const Vec3 step = (slices.back().position - slices.front().position) / double(slices.size() - 1);
  for (std::size_t k = 0; k < slices.size(); ++k) {
    const Vec3 expected = slices.front().position + step * double(k);
    if (glm::length(slices[k].position - expected) > 1e-3 * glm::length(step) + 1e-4) {
      fail(directory, "ImagePositionPatient", name(slices[k]) + " is off the line of the others' positions");
    }
  }
  out.size = {int(first.size[0]), int(first.size[1]), int(slices.size())};
  out.samples.clear();
  out.samples.reserve(std::size_t(out.size[0]) * out.size[1] * slices.size());
  for (const auto& s : slices) out.samples.insert(out.samples.end(), s.values.begin(), s.values.end());
  const Slice& origin = slices.front();
  out.steps[0] = origin.row * origin.spacing[0];
  out.steps[1] = origin.column * origin.spacing[1];
  out.steps[2] = step;
  out.origin = origin.position;
  out.integers = std::all_of(slices.begin(), slices.end(), [](const Slice& s) { return s.integers; });
}
