#include "smurf/mesh/mesh_io.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <span>
#include <sstream>
#include <string_view>

#include "mesh_parse.h"
#include "../core/large_arrays.h"
#include "../core/parallel_chunks.h"
#include "vertex_faces.h"
#include "smurf/core/error.h"
#include "smurf/core/poly_data.h"

namespace smurf {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw FileError("'" + file + "': " + what);
}

// The whole file, read into a string of its size at once, its pages faulted in on every thread
// (detail::reserveFaulted): a stream copied through a growing buffer and then out of it touched
// three times the file's size in fresh pages. Whatever the file holds beyond the size it had
// when opened is read on.
std::string readAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path.string(), "cannot open for reading");
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  std::string s;
  if (!ec && size > 0 && size < std::uintmax_t(s.max_size())) {
    detail::reserveFaulted(s, std::size_t(size));
    s.resize(std::size_t(size));
    in.read(s.data(), std::streamsize(size));
    s.resize(std::size_t(in.gcount()));
    if (in.bad()) fail(path.string(), "read error");
    if (!in) return s;  // the file ended (at or before the size it had)
  }
  s.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) fail(path.string(), "read error");
  return s;
}

std::string describe(const char* what) { return what; }
template <class F>
  requires std::invocable<const F&>
std::string describe(const F& what) {
  return what();
}

// Where a number's digits start: after a leading '+' (which std::from_chars does not take)
// when a digit or a point follows it.
const char* digitsOf(std::string_view tok) {
  const bool plus = tok.size() > 1 && tok[0] == '+' && (std::isdigit(static_cast<unsigned char>(tok[1])) || tok[1] == '.');
  return tok.data() + (plus ? 1 : 0);
}

// A number as C++ spells it, whatever the program's locale (std::from_chars; a leading '+'
// is accepted too). Beyond a double it is infinite (1e999: reported later as a non-finite
// coordinate), below the smallest subnormal zero. False when `tok` is not a number.
bool parseNumber(std::string_view tok, double& v) {
  const char* b = digitsOf(tok);
  const char* e = tok.data() + tok.size();
  const auto r = std::from_chars(b, e, v);
  if (r.ec == std::errc::result_out_of_range && r.ptr == e) {
    const std::size_t exp = tok.find_first_of("eE");
    const bool tiny = exp != std::string_view::npos && exp + 1 < tok.size() && tok[exp + 1] == '-';
    const double magnitude = tiny ? 0.0 : std::numeric_limits<double>::infinity();
    v = tok[0] == '-' ? -magnitude : magnitude;
    return true;
  }
  return r.ec == std::errc() && r.ptr == e && b != e;
}

// An integer at the start of `tok`; `rest` is what follows it.
bool parseInteger(std::string_view tok, long long& v, std::string_view& rest) {
  const char* e = tok.data() + tok.size();
  const auto r = std::from_chars(digitsOf(tok), e, v);
  rest = std::string_view(r.ptr, std::size_t(e - r.ptr));
  return r.ec == std::errc();
}

// Whitespace-separated tokens of a text, with line numbers for messages.
class Tokens {
 public:
  Tokens(const std::string& text, std::size_t pos, std::string file)
      : t_(text), p_(pos), file_(std::move(file)) {}
  bool next(std::string_view& tok) {
    while (p_ < t_.size()) {
      if (t_[p_] == '#') {  // comment to end of line
        while (p_ < t_.size() && t_[p_] != '\n') ++p_;
      } else if (std::isspace(static_cast<unsigned char>(t_[p_]))) {
        if (t_[p_] == '\n') ++line_;
        ++p_;
      } else {
        break;
      }
    }
    if (p_ >= t_.size()) return false;
    const std::size_t b = p_;
    while (p_ < t_.size() && !std::isspace(static_cast<unsigned char>(t_[p_]))) ++p_;
    tok = std::string_view(t_).substr(b, p_ - b);
    return true;
  }
  // `what` names the item for messages: a string, or a callable making one (called only
  // when the message is needed, so that a reader's hot loop builds no strings).
  template <class What>
  std::string_view need(const What& what) {
    std::string_view tok;
    if (!next(tok)) fail(file_, describe(what) + ": the file ends early (truncated?)");
    return tok;
  }
  template <class What>
  double number(const What& what) {
    const std::string_view tok = need(what);
    double v = 0.0;
    if (!parseNumber(tok, v)) fail(file_, describe(what) + ": '" + std::string(tok) + "' is not a number");
    return v;
  }
  template <class What>
  long long integer(const What& what) {
    const std::string_view tok = need(what);
    long long v = 0;
    std::string_view rest;
    if (!parseInteger(tok, v, rest) || !rest.empty()) {
      fail(file_, describe(what) + ": '" + std::string(tok) + "' is not an integer");
    }
    return v;
  }
  int line() const { return line_; }

 private:
  const std::string& t_;
  std::size_t p_;
  std::string file_;
  int line_ = 1;
};

using Polygons = std::vector<std::vector<std::uint32_t>>;

// The polygons a file holds, as one array of vertex indices and where each face starts in it:
// no allocation per face (lucy's 100k faces as vectors of their own took a tenth of its
// reading, most of it in malloc and fresh pages).
class FaceList {
 public:
  void reserve(std::size_t faces, std::size_t indices) {
    detail::reserveFaulted(start_, faces + 1);
    detail::reserveFaulted(index_, indices);
  }
  void add(std::uint32_t v) { index_.push_back(v); }  ///< to the face being written
  std::size_t open() const { return index_.size() - start_.back(); }  ///< its indices so far
  void close() { start_.push_back(index_.size()); }  ///< ends the face being written
  std::size_t size() const { return start_.size() - 1; }
  std::span<const std::uint32_t> operator[](std::size_t f) const {
    return {index_.data() + start_[f], index_.data() + start_[f + 1]};
  }
  /// `n` faces of 3 indices each after the faces so far, for the caller to write on any thread:
  /// triangle(i) is the i-th one's 3 indices (no face may be open). dropFrom(f) forgets the
  /// faces from number f on.
  void appendTriangles(std::size_t n) {
    blockFace_ = size();
    blockIndex_ = index_.size();
    index_.resize(blockIndex_ + 3 * n);
    start_.resize(start_.size() + n);
  }
  std::uint32_t* triangle(std::size_t i) {
    start_[blockFace_ + i + 1] = blockIndex_ + 3 * (i + 1);
    return index_.data() + blockIndex_ + 3 * i;
  }
  void dropFrom(std::size_t f) {
    index_.resize(start_[f]);
    start_.resize(f + 1);
  }

 private:
  std::vector<std::uint32_t> index_;
  std::vector<std::size_t> start_{0};
  std::size_t blockFace_ = 0, blockIndex_ = 0;  // where appendTriangles' faces begin
};

std::uint32_t index(long long i, std::size_t nv, const std::string& file, std::size_t face) {
  if (i < 0 || std::size_t(i) >= nv) {
    fail(file, "face " + std::to_string(face) + ": vertex index " + std::to_string(i) +
                   " is out of range (the file has " + std::to_string(nv) + " vertices)");
  }
  return std::uint32_t(i);
}

void readOff(const std::string& text, const std::string& file, std::vector<Vec3>& pos, FaceList& faces) {
  Tokens t(text, 0, file);
  const std::string magic(t.need("header"));
  if (magic != "OFF" && magic != "COFF" && magic != "NOFF") fail(file, "header: expected OFF, got '" + magic + "'");
  const long long nv = t.integer("vertex count"), nf = t.integer("face count");
  t.integer("edge count");
  if (nv < 0 || nf < 0 || nv > (1LL << 31) || nf > (1LL << 31)) fail(file, "header: bad vertex or face count");
  if (std::size_t(nv + nf) > text.size()) fail(file, "header: more vertices and faces than the file can hold");
  pos.resize(std::size_t(nv));
  for (long long i = 0; i < nv; ++i) {
    const auto w = [i] { return "vertex " + std::to_string(i); };
    // One coordinate per statement: the order of a call's arguments is unspecified.
    const double x = t.number(w), y = t.number(w), z = t.number(w);
    pos[i] = Vec3(x, y, z);
    if (magic == "COFF") for (int c = 0; c < 4; ++c) t.number([&] { return w() + " colour"; });
    if (magic == "NOFF") for (int c = 0; c < 3; ++c) t.number([&] { return w() + " normal"; });
  }
  faces.reserve(std::size_t(nf), 3 * std::size_t(nf));
  // OFF faces may carry colours after their indices: read each face's line by count.
  for (long long f = 0; f < nf; ++f) {
    const auto w = [f] { return "face " + std::to_string(f); };
    const long long n = t.integer([&] { return w() + " size"; });
    if (n < 3 || n > 1000000) fail(file, w() + ": " + std::to_string(n) + " vertices (need at least 3)");
    for (long long k = 0; k < n; ++k) faces.add(index(t.integer(w), pos.size(), file, std::size_t(f)));
    faces.close();
  }
}

void readObj(const std::string& text, const std::string& file, std::vector<Vec3>& pos, FaceList& faces) {
  // The faces' indices as written (rawStart: where each face begins), and each face's line.
  std::vector<long long> raw;
  std::vector<std::size_t> rawStart{0};
  std::vector<int> rawLine;
  std::vector<std::string_view> tok;
  int lineNo = 0;
  for (std::size_t p = 0; p < text.size();) {
    std::size_t e = text.find('\n', p);
    if (e == std::string::npos) e = text.size();
    const std::string_view line(text.data() + p, e - p);
    p = e + 1;
    ++lineNo;
    tok.clear();
    for (std::size_t i = 0; i < line.size();) {
      while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      const std::size_t b = i;
      while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      if (i > b) tok.push_back(line.substr(b, i - b));
    }
    if (tok.empty() || tok[0][0] == '#') continue;
    const auto where = [&] { return "line " + std::to_string(lineNo); };
    if (tok[0] == "v") {
      Vec3 v;
      if (tok.size() < 4 || !parseNumber(tok[1], v.x) || !parseNumber(tok[2], v.y) || !parseNumber(tok[3], v.z)) {
        fail(file, where() + ": 'v' needs three numbers");
      }
      pos.push_back(v);
    } else if (tok[0] == "f") {
      for (std::size_t k = 1; k < tok.size(); ++k) {
        long long i = 0;
        std::string_view rest;  // "i", "i/t", "i//n", "i/t/n"
        if (!parseInteger(tok[k], i, rest) || (!rest.empty() && rest[0] != '/')) {
          fail(file, where() + ": '" + std::string(tok[k]) + "' is not a vertex index");
        }
        raw.push_back(i);
      }
      if (raw.size() - rawStart.back() < 3) fail(file, where() + ": a face needs at least 3 vertices");
      rawStart.push_back(raw.size());
      rawLine.push_back(lineNo);
    }
  }
  // Indices are 1-based; negative ones count back from the vertices read so far (here: all).
  faces.reserve(rawLine.size(), raw.size());
  for (std::size_t fi = 0; fi < rawLine.size(); ++fi) {
    for (std::size_t r = rawStart[fi]; r < rawStart[fi + 1]; ++r) {
      const long long i = raw[r];
      const long long k = i > 0 ? i - 1 : (i < 0 ? (long long)pos.size() + i : -1);
      if (k < 0 || std::size_t(k) >= pos.size()) {
        fail(file, "line " + std::to_string(rawLine[fi]) + " (face " + std::to_string(fi) + "): vertex index " +
                       std::to_string(i) + " is out of range (" + std::to_string(pos.size()) + " vertices)");
      }
      faces.add(std::uint32_t(k));
    }
    faces.close();
  }
}

// PLY: scalar types, parsed once from the header (the body is read value by value).
enum class PlyType : std::uint8_t { None, Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

PlyType plyType(const std::string& t) {
  if (t == "char" || t == "int8") return PlyType::Int8;
  if (t == "uchar" || t == "uint8") return PlyType::UInt8;
  if (t == "short" || t == "int16") return PlyType::Int16;
  if (t == "ushort" || t == "uint16") return PlyType::UInt16;
  if (t == "int" || t == "int32") return PlyType::Int32;
  if (t == "uint" || t == "uint32") return PlyType::UInt32;
  if (t == "float" || t == "float32") return PlyType::Float32;
  if (t == "double" || t == "float64") return PlyType::Float64;
  return PlyType::None;
}

int plyTypeSize(PlyType t) {
  switch (t) {
    case PlyType::Int8: case PlyType::UInt8: return 1;
    case PlyType::Int16: case PlyType::UInt16: return 2;
    case PlyType::Int32: case PlyType::UInt32: case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
    case PlyType::None: break;
  }
  return 0;
}

template <class T>
double plyAs(const unsigned char* p, bool swap) {
  constexpr int n = sizeof(T);
  unsigned char b[n];
  for (int i = 0; i < n; ++i) b[i] = swap ? p[n - 1 - i] : p[i];
  T v;
  std::memcpy(&v, b, n);
  return double(v);
}

double plyValue(const unsigned char* p, PlyType t, bool swap) {
  switch (t) {
    case PlyType::Int8: return plyAs<std::int8_t>(p, swap);
    case PlyType::UInt8: return plyAs<std::uint8_t>(p, swap);
    case PlyType::Int16: return plyAs<std::int16_t>(p, swap);
    case PlyType::UInt16: return plyAs<std::uint16_t>(p, swap);
    case PlyType::Int32: return plyAs<std::int32_t>(p, swap);
    case PlyType::UInt32: return plyAs<std::uint32_t>(p, swap);
    case PlyType::Float32: return plyAs<float>(p, swap);
    case PlyType::Float64: return plyAs<double>(p, swap);
    case PlyType::None: break;
  }
  return 0.0;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::None, countType = PlyType::None;  // countType set for lists
};
struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> props;
};

// A binary element whose records all have one size, read on every thread: one of scalars only
// (the vertices' x, y, z kept), or a face element whose one list holds 3 indices in every
// record (its counts read at that stride: record i starts at i times the size exactly when
// every count before it is 3). Returns the bytes read, or 0 with nothing kept where the
// element is not so or a record is not as it should be (an index out of range or not an
// integer): readPly's loop then reads it value by value and names the problem.
std::size_t readFixedRecords(const std::string& text, std::size_t p, const PlyElement& e, bool swap,
                             int iface, std::array<int, 3> ixyz, std::vector<Vec3>& pos, FaceList& faces) {
  const bool isVertex = e.name == "vertex", isFace = e.name == "face";
  std::vector<std::size_t> offset(e.props.size());
  std::size_t size = 0;
  for (std::size_t k = 0; k < e.props.size(); ++k) {
    const PlyProperty& pr = e.props[k];
    offset[k] = size;
    if (pr.countType == PlyType::None) {
      size += std::size_t(plyTypeSize(pr.type));
    } else {
      if (!(isFace && int(k) == iface)) return 0;  // another list: records of many sizes
      size += std::size_t(plyTypeSize(pr.countType)) + 3 * std::size_t(plyTypeSize(pr.type));
    }
  }
  if (e.count == 0 || size == 0 || (text.size() - p) / size < e.count) return 0;
  if (isFace && (iface < 0 || pos.empty())) return 0;
  const auto* data = reinterpret_cast<const unsigned char*>(text.data()) + p;
  constexpr std::size_t kGrain = 16384;
  if (isVertex) {
    detail::parallelChunks(e.count, kGrain, 0, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        const unsigned char* r = data + i * size;
        for (int a = 0; a < 3; ++a) pos[i][a] = plyValue(r + offset[ixyz[a]], e.props[ixyz[a]].type, swap);
      }
    });
  } else if (isFace) {
    const PlyProperty& list = e.props[iface];
    const std::size_t at = offset[iface], step = std::size_t(plyTypeSize(list.type));
    const std::size_t first = faces.size(), nv = pos.size();
    faces.appendTriangles(e.count);
    std::atomic<bool> unlike{false};
    detail::parallelChunks(e.count, kGrain, 0, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end && !unlike.load(std::memory_order_relaxed); ++i) {
        const unsigned char* r = data + i * size + at;
        bool ok = plyValue(r, list.countType, swap) == 3.0;
        std::uint32_t* t = faces.triangle(i);
        for (int c = 0; c < 3; ++c) {
          const double v = plyValue(r + plyTypeSize(list.countType) + c * step, list.type, swap);
          ok = ok && v >= 0.0 && v < double(nv) && v == std::floor(v);
          t[c] = ok ? std::uint32_t(v) : 0;
        }
        if (!ok) unlike.store(true, std::memory_order_relaxed);
      }
    });
    if (unlike.load()) {
      faces.dropFrom(first);
      return 0;
    }
  }
  return e.count * size;
}

void readPly(const std::string& text, const std::string& file, std::vector<Vec3>& pos, FaceList& faces) {
  const std::size_t end = text.find("end_header");
  if (text.rfind("ply", 0) != 0 || end == std::string::npos) fail(file, "header: not a PLY file (no 'ply' ... 'end_header')");
  std::istringstream h(text.substr(0, end));
  std::string line, format;
  std::vector<PlyElement> elements;
  while (std::getline(h, line)) {
    std::istringstream l(line);
    std::string key;
    l >> key;
    if (key == "format") {
      l >> format;
    } else if (key == "element") {
      PlyElement e;
      long long n = -1;
      l >> e.name >> n;
      if (n < 0 || n > (1LL << 31)) fail(file, "header: element '" + e.name + "' has a bad count");
      e.count = std::size_t(n);
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) fail(file, "header: a property before any element");
      PlyProperty p;
      std::string type, countType;
      l >> type;
      if (type == "list") l >> countType >> type;
      l >> p.name;
      p.type = plyType(type);
      p.countType = countType.empty() ? PlyType::None : plyType(countType);
      if (p.type == PlyType::None || (!countType.empty() && p.countType == PlyType::None)) {
        fail(file, "header: property '" + p.name + "' has an unknown type");
      }
      elements.back().props.push_back(p);
    }
  }
  if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") {
    fail(file, "header: unknown format '" + format + "'");
  }
  std::size_t p = text.find('\n', end);
  if (p == std::string::npos) fail(file, "header: nothing after end_header");
  ++p;
  const bool ascii = format == "ascii";
  const bool swap = (format == "binary_big_endian") != (std::endian::native == std::endian::big);
  Tokens tok(text, p, file);
  // Messages name the element and its index; they are only spelled out when needed.
  std::string elementName;
  std::size_t row = 0;
  auto what = [&](const char* part = "") { return elementName + " " + std::to_string(row) + part; };
  auto readScalar = [&](PlyType type, const char* part = "") -> double {
    if (ascii) return tok.number([&] { return what(part); });
    const int n = plyTypeSize(type);
    if (p + n > text.size()) fail(file, what(part) + ": the file ends early (truncated?)");
    const double v = plyValue(reinterpret_cast<const unsigned char*>(text.data()) + p, type, swap);
    p += n;
    return v;
  };
  bool haveVertices = false;
  for (const PlyElement& e : elements) {
    const bool isVertex = e.name == "vertex", isFace = e.name == "face";
    int ix = -1, iy = -1, iz = -1, iface = -1;
    for (int k = 0; k < int(e.props.size()); ++k) {
      if (e.props[k].name == "x") ix = k;
      if (e.props[k].name == "y") iy = k;
      if (e.props[k].name == "z") iz = k;
      if (e.props[k].name == "vertex_indices" || e.props[k].name == "vertex_index") iface = k;
    }
    if (isVertex && (ix < 0 || iy < 0 || iz < 0)) fail(file, "header: the vertex element has no x, y, z");
    if (isFace && iface < 0) fail(file, "header: the face element has no vertex_indices list");
    // Refuse counts the rest of the file cannot hold before allocating for them: an entry takes
    // at least its scalars' sizes (binary; a list at least its count) or two characters a
    // scalar (ASCII: a digit and a separator).
    std::size_t least = 0;
    for (const PlyProperty& pr : e.props) {
      const PlyType t = pr.countType != PlyType::None ? pr.countType : pr.type;
      least += ascii ? 2 : std::size_t(plyTypeSize(t));
    }
    if (e.count > 0 && std::max<std::size_t>(least, 1) > (text.size() - p) / e.count) {
      fail(file, "header: element '" + e.name + "' claims " + std::to_string(e.count) +
                     " entries, more than the rest of the file holds");
    }
    if (isVertex) {
      detail::reserveFaulted(pos, e.count);
      pos.resize(e.count);
    }
    if (isFace) faces.reserve(e.count, 3 * e.count);
    elementName = e.name;
    if (!ascii && (!isFace || haveVertices)) {
      if (const std::size_t read = readFixedRecords(text, p, e, swap, iface, {ix, iy, iz}, pos, faces)) {
        p += read;
        if (isVertex) haveVertices = true;
        continue;
      }
    }
    for (std::size_t i = 0; i < e.count; ++i) {
      row = i;
      for (int k = 0; k < int(e.props.size()); ++k) {
        const PlyProperty& pr = e.props[k];
        if (pr.countType != PlyType::None) {
          const double n = readScalar(pr.countType, " list size");
          if (!(n >= 0 && n <= 1e6)) fail(file, what() + ": bad list size");
          for (int c = 0; c < int(n); ++c) {
            const double v = readScalar(pr.type);
            if (isFace && k == iface) {
              if (!haveVertices) fail(file, "faces come before vertices");
              if (v != std::floor(v)) fail(file, what() + ": index " + std::to_string(v) + " is not an integer");
              faces.add(index((long long)v, pos.size(), file, i));
            }
          }
          if (isFace && k == iface && faces.open() < 3) {
            fail(file, what() + ": " + std::to_string(faces.open()) + " vertices (need at least 3)");
          }
        } else {
          const double v = readScalar(pr.type);
          if (isVertex) {
            if (k == ix) pos[i].x = v;
            if (k == iy) pos[i].y = v;
            if (k == iz) pos[i].z = v;
          }
        }
      }
      if (isFace) faces.close();
    }
    if (isVertex) haveVertices = true;
  }
}

void readStl(const std::string& text, const std::string& file, std::vector<Vec3>& corners) {
  const bool binary = text.size() >= 84 && [&] {
    std::uint32_t n;
    std::memcpy(&n, text.data() + 80, 4);
    return text.size() == 84 + std::size_t(n) * 50;
  }();
  if (binary) {
    std::uint32_t n;
    std::memcpy(&n, text.data() + 80, 4);
    for (std::uint32_t f = 0; f < n; ++f) {
      const char* p = text.data() + 84 + std::size_t(f) * 50 + 12;  // skip the normal
      for (int c = 0; c < 3; ++c) {
        float v[3];
        std::memcpy(v, p + 12 * c, 12);
        corners.emplace_back(v[0], v[1], v[2]);
      }
    }
    return;
  }
  if (text.rfind("solid", 0) != 0) fail(file, "neither a binary STL (size does not match its triangle count) nor ASCII ('solid')");
  Tokens t(text, 0, file);
  std::string_view w;
  while (t.next(w)) {
    if (w == "vertex") {
      const auto what = [n = corners.size()] { return "vertex " + std::to_string(n); };
      const double x = t.number(what), y = t.number(what), z = t.number(what);  // in this order
      corners.emplace_back(x, y, z);
    }
  }
  if (corners.size() % 3) fail(file, "the number of vertices is not a multiple of 3 (truncated?)");
}

}  // namespace

std::string MeshReport::summary() const {
  std::ostringstream s;
  s << vertices << " vertices, " << faces << " faces";
  auto item = [&](std::size_t n, const char* what) {
    if (n) s << "; " << n << ' ' << what;
  };
  item(polygonsTriangulated, "polygons triangulated");
  item(degenerateFaces, "degenerate faces removed");
  item(duplicateFaces, "duplicate faces removed");
  item(nonManifoldEdges, "non-manifold edges");
  item(nonManifoldVertices, "non-manifold vertices");
  item(isolatedVertices, "isolated vertices");
  item(boundaryLoops, "boundary loops");
  item(weldedVertices, "STL corners welded");
  if (orientationFlipped) s << "; faces reversed to point outward";
  return s.str();
}

namespace {

// validateMesh for any list of faces, each a range of vertex indices: polygons from a file,
// or triangles made in code (which then need no vector of their own each).
template <class Faces>
TriangleMesh validateFaces(std::vector<Vec3> positions, const Faces& polygons, const std::string& name,
                           MeshReport& report, detail::VertexFaceRows* rows = nullptr) {
  report.vertices = positions.size();
  report.faces = polygons.size();
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (!isFinite(positions[i])) {
      std::ostringstream s;
      s << "vertex " << i << " has a non-finite coordinate (" << positions[i].x << ", "
        << positions[i].y << ", " << positions[i].z << ")";
      fail(name, s.str());
    }
  }
  TriangleMesh mesh;
  mesh.positions = std::move(positions);
  const std::size_t nv = mesh.positions.size();
  // The fan triangles of every polygon, degenerate ones counted and dropped.
  detail::reserveFaulted(mesh.triangles, polygons.size());
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const auto& poly = polygons[f];
    if (poly.size() < 3) fail(name, "face " + std::to_string(f) + " has fewer than 3 vertices");
    for (std::uint32_t v : poly) {
      if (v >= nv) {
        fail(name, "face " + std::to_string(f) + ": vertex index " + std::to_string(v) + " is out of range");
      }
    }
    if (poly.size() > 3) ++report.polygonsTriangulated;
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      const std::array<std::uint32_t, 3> t{poly[0], poly[k], poly[k + 1]};
      const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || glm::length(glm::cross(b - a, c - a)) == 0.0) {
        ++report.degenerateFaces;
        continue;
      }
      mesh.triangles.push_back(t);
    }
  }
  // Every vertex's triangles (compressed rows), then, vertex by vertex, the other corners of
  // those triangles sorted: a run of equal neighbours w is the edge (v, w), its length the
  // number of triangles on it (one: a boundary edge; three or more: non-manifold).
  std::vector<std::uint32_t> start, around;
  detail::vertexFaceRows(mesh.triangles, nv, start, around);
  // Duplicates (the same vertex set as an earlier triangle), which all lie in the row of their
  // smallest vertex: vertex by vertex, on every core, the few triangles whose smallest vertex it
  // is are sorted by their vertex sets and all but the first of a set marked (each triangle is
  // looked at in one row only). Only where some are found are they dropped and the rows made
  // again.
  {
    std::vector<char> duplicate(mesh.triangles.size(), 0);
    detail::parallelChunks(nv, 8192, 0, [&](std::size_t begin, std::size_t end) {
      std::vector<std::pair<std::array<std::uint32_t, 3>, std::uint32_t>> own;
      for (std::size_t v = begin; v < end; ++v) {
        own.clear();
        for (std::uint32_t i = start[v]; i < start[v + 1]; ++i) {
          const std::array<std::uint32_t, 3>& t = mesh.triangles[around[i]];
          if (std::min({t[0], t[1], t[2]}) != v) continue;
          std::array<std::uint32_t, 3> set = t;
          std::sort(set.begin(), set.end());
          own.emplace_back(set, around[i]);
        }
        if (own.size() < 2) continue;
        std::sort(own.begin(), own.end());
        for (std::size_t i = 1; i < own.size(); ++i) {
          if (own[i].first == own[i - 1].first) duplicate[own[i].second] = 1;
        }
      }
    });
    const auto duplicates = std::size_t(std::count(duplicate.begin(), duplicate.end(), char(1)));
    report.duplicateFaces += duplicates;
    if (duplicates > 0) {
      std::size_t kept = 0;
      for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
        if (!duplicate[i]) mesh.triangles[kept++] = mesh.triangles[i];
      }
      mesh.triangles.resize(kept);
      detail::vertexFaceRows(mesh.triangles, nv, start, around);
    }
  }
  report.isolatedVertices = 0;
  for (std::size_t v = 0; v < nv; ++v) report.isolatedVertices += start[v + 1] == start[v];
  // Union-find, for the fans around a vertex and for the boundary loops (over vertices).
  auto find = [](std::vector<std::uint32_t>& parent, std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  // Vertex by vertex, in chunks on every core: each chunk counts its vertices' non-manifold
  // edges and vertices and lists their boundary edges (v, w), v < w, in vertex order.
  struct Chunk {
    std::size_t nonManifoldEdges = 0, nonManifoldVertices = 0;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> boundaryEdges;
  };
  constexpr std::size_t kGrain = 8192;
  std::vector<Chunk> chunks(detail::numberedChunkCount(nv, kGrain));
  detail::parallelNumberedChunks(nv, kGrain, 0, [&](std::size_t index, std::size_t begin, std::size_t end) {
    Chunk& c = chunks[index];
    std::vector<std::uint32_t> fanParent;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> others;  // (w, slot of the triangle)
    for (std::uint32_t v = std::uint32_t(begin); v < end; ++v) {
      const std::uint32_t k = start[v + 1] - start[v];
      others.clear();
      fanParent.resize(k);
      for (std::uint32_t i = 0; i < k; ++i) {
        fanParent[i] = i;
        for (std::uint32_t w : mesh.triangles[around[start[v] + i]]) {
          if (w != v) others.emplace_back(w, i);
        }
      }
      std::sort(others.begin(), others.end());
      for (std::size_t i = 0; i < others.size();) {
        std::size_t j = i + 1;
        for (; j < others.size() && others[j].first == others[i].first; ++j) {
          fanParent[find(fanParent, others[j].second)] = find(fanParent, others[i].second);
        }
        const std::uint32_t w = others[i].first;
        if (v < w && j - i > 2) ++c.nonManifoldEdges;
        if (v < w && j - i == 1) c.boundaryEdges.emplace_back(v, w);
        i = j;
      }
      std::uint32_t fans = 0;
      for (std::uint32_t i = 0; i < k; ++i) fans += find(fanParent, i) == i;
      if (fans > 1) ++c.nonManifoldVertices;
    }
  });
  std::vector<std::uint32_t> loopParent, boundaryVertices;
  for (const Chunk& c : chunks) {
    report.nonManifoldEdges += c.nonManifoldEdges;
    report.nonManifoldVertices += c.nonManifoldVertices;
    for (const auto& [v, w] : c.boundaryEdges) {
      if (loopParent.empty()) {
        loopParent.resize(nv);
        for (std::uint32_t x = 0; x < nv; ++x) loopParent[x] = x;
      }
      loopParent[find(loopParent, v)] = find(loopParent, w);
      boundaryVertices.push_back(v);
    }
  }
  // Boundary loops: connected components of the boundary edges.
  for (std::uint32_t& v : boundaryVertices) v = find(loopParent, v);
  std::sort(boundaryVertices.begin(), boundaryVertices.end());
  report.boundaryLoops = std::size_t(std::unique(boundaryVertices.begin(), boundaryVertices.end()) - boundaryVertices.begin());
  if (mesh.triangles.empty()) fail(name, "no usable triangles (" + report.summary() + ")");
  if (rows) {  // the final triangles' rows (made again above where duplicates were dropped)
    rows->start = std::move(start);
    rows->list = std::move(around);
  }
  return mesh;
}

}  // namespace

TriangleMesh validateMesh(std::vector<Vec3> positions, const Polygons& polygons, const std::string& name,
                          MeshReport& report) {
  return validateFaces(std::move(positions), polygons, name, report);
}

TriangleMesh validateMesh(std::vector<Vec3> positions, const std::vector<std::array<std::uint32_t, 3>>& triangles,
                          const std::string& name, MeshReport& report) {
  return validateFaces(std::move(positions), triangles, name, report);
}

TriangleMesh detail::validateMesh(std::vector<Vec3> positions, const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                  const std::string& name, MeshReport& report, VertexFaceRows& rows) {
  return validateFaces(std::move(positions), triangles, name, report, &rows);
}

namespace detail {

TriangleMesh parseMesh(const std::string& text, std::string ext, const std::string& file, MeshReport& report,
                       VertexFaceRows* rows) {
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  std::vector<Vec3> pos;
  FaceList faces;
  if (ext == ".off") {
    readOff(text, file, pos, faces);
  } else if (ext == ".obj") {
    readObj(text, file, pos, faces);
  } else if (ext == ".ply") {
    readPly(text, file, pos, faces);
  } else if (ext == ".stl") {
    std::vector<Vec3> corners;
    readStl(text, file, corners);
    for (std::size_t i = 0; i < corners.size(); ++i) {
      if (!isFinite(corners[i])) {
        fail(file, "triangle " + std::to_string(i / 3) + ", corner " + std::to_string(i % 3) +
                       " has a non-finite coordinate");
      }
    }
    // STL repeats the corners of every triangle: exact duplicates are welded into shared
    // vertices, numbered in the order they first appear (sorted, not a tree: no allocation
    // per corner).
    std::vector<std::uint32_t> order(corners.size());
    for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    const auto key = [&](std::uint32_t i) { return std::array<double, 3>{corners[i].x, corners[i].y, corners[i].z}; };
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) { return key(x) < key(y); });
    std::vector<std::uint32_t> firstOf(corners.size());  // corner -> first corner equal to it
    for (std::size_t k = 0; k < order.size(); ++k) {
      firstOf[order[k]] = k > 0 && key(order[k]) == key(order[k - 1]) ? firstOf[order[k - 1]] : order[k];
    }
    std::vector<std::uint32_t> id(corners.size());
    for (std::uint32_t i = 0; i < corners.size(); ++i) {
      if (firstOf[i] == i) {
        id[i] = std::uint32_t(pos.size());
        pos.push_back(corners[i]);
      } else {
        id[i] = id[firstOf[i]];  // an earlier corner: numbered already
      }
    }
    faces.reserve(corners.size() / 3, corners.size());
    for (std::size_t i = 0; i < corners.size(); i += 3) {
      for (std::size_t c = 0; c < 3; ++c) faces.add(id[i + c]);
      faces.close();
    }
    report.weldedVertices = corners.size() - pos.size();
  } else {
    fail(file, "unknown mesh format '" + ext + "' (use .obj, .ply, .off, .stl or .vtp)");
  }
  const std::size_t welded = report.weldedVertices;
  TriangleMesh mesh = validateFaces(std::move(pos), faces, file, report, rows);
  report.weldedVertices = welded;
  return mesh;
}

}  // namespace detail

namespace {

TriangleMesh readMeshFile(const fs::path& path, MeshReport& report, detail::VertexFaceRows* rows) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".vtp") {  // VTK XML PolyData: its polygons, through the same checks
    PolyData data = readVtp(path);
    return validateFaces(std::move(data.points), data.triangles, path.string(), report, rows);
  }
  return detail::parseMesh(readAll(path), ext, path.string(), report, rows);
}

}  // namespace

TriangleMesh readMesh(const fs::path& path, MeshReport& report) { return readMeshFile(path, report, nullptr); }

TriangleMesh detail::readMesh(const fs::path& path, MeshReport& report, VertexFaceRows& rows) {
  return readMeshFile(path, report, &rows);
}

}  // namespace smurf
