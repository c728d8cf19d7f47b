// Vector fields (see vect_vol_data.h).

#include "smurf/volume/vect_vol_data.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>

#include "../core/atomic_write.h"
#include "smurf/core/error.h"
#include "vtk_array.h"

namespace smurf {

VectVolData::VectVolData(const Grid& grid, std::vector<float> samples, std::string name)
    : grid_(grid), samples_(std::move(samples)), name_(std::move(name)) {
  grid_.validate("VectVolData '" + name_ + "' grid");
  if (samples_.size() != 3 * grid_.sampleCount()) {
    throw InvalidArgument("VectVolData '" + name_ + "': " + std::to_string(samples_.size()) +
                          " values for a grid of " + std::to_string(grid_.sampleCount()) +
                          " points (need 3 per point)");
  }
  for (std::size_t i = 0; i < samples_.size(); i += 3) {
    const Vec3 v(samples_[i], samples_[i + 1], samples_[i + 2]);
    if (!isFinite(v)) {
      throw InvalidArgument("VectVolData '" + name_ + "': vector " + std::to_string(i / 3) + " is not finite");
    }
    maxSpeed_ = std::max(maxSpeed_, glm::length(v));
  }
  bounds_ = grid_.bounds();
}

VectVolData::VectVolData(VectorFunction f, const Bounds& domain, std::string name)
    : f_(std::move(f)), bounds_(domain), name_(std::move(name)) {
  if (!f_.value) throw InvalidArgument("VectVolData '" + name_ + "': no function");
  if (bounds_.empty() || !isFinite(bounds_.lo) || !isFinite(bounds_.hi)) {
    throw InvalidArgument("VectVolData '" + name_ + "': the domain must be a finite, non-empty box");
  }
  const Vec3 v = f_.value(bounds_.center());
  if (!isFinite(v)) throw InvalidArgument("VectVolData '" + name_ + "': the field is not finite at the domain's centre");
  // The speed scale: the largest |v| at the centre and the corners of the domain.
  maxSpeed_ = glm::length(v);
  for (int k = 0; k < 8; ++k) {
    const Vec3 c((k & 1 ? bounds_.hi : bounds_.lo).x, (k & 2 ? bounds_.hi : bounds_.lo).y, (k & 4 ? bounds_.hi : bounds_.lo).z);
    const Vec3 w = f_.value(c);
    if (isFinite(w)) maxSpeed_ = std::max(maxSpeed_, glm::length(w));
  }
}

std::shared_ptr<VectVolData> VectVolData::fromOpaque(std::function<Vec3(const Vec3&)> f,
                                                     const Bounds& domain, std::string name) {
  VectorFunction fn;
  fn.value = std::move(f);
  return std::make_shared<VectVolData>(std::move(fn), domain, std::move(name));
}

std::vector<std::string> VectVolData::builtinNames() { return {"abc", "lorenz", "saddle", "screw"}; }

std::shared_ptr<VectVolData> VectVolData::builtin(const std::string& name) {
  const double pi = 3.14159265358979323846;
  if (name == "abc") {
    return analytic([](const auto& p) {
      using T = std::decay_t<decltype(p.x)>;
      const double A = std::sqrt(3.0), B = std::sqrt(2.0), C = 1.0;
      return Vec3T<T>{A * sin(p.z) + C * cos(p.y), B * sin(p.x) + A * cos(p.z), C * sin(p.y) + B * cos(p.x)};
    }, Bounds{Vec3(0.0), Vec3(2 * pi)}, "abc");
  }
  if (name == "lorenz") {
    return analytic([](const auto& p) {
      using T = std::decay_t<decltype(p.x)>;
      return Vec3T<T>{10.0 * (p.y - p.x), p.x * (28.0 - p.z) - p.y, p.x * p.y - (8.0 / 3.0) * p.z};
    }, Bounds{Vec3(-30, -30, -5), Vec3(30, 30, 60)}, "lorenz");
  }
  if (name == "screw") {
    return analytic([](const auto& p) {
      using T = std::decay_t<decltype(p.x)>;
      return Vec3T<T>{-p.y, p.x, T(0.2)};
    }, Bounds{Vec3(-2, -2, -1), Vec3(2, 2, 3)}, "screw");
  }
  if (name == "saddle") {
    return analytic([](const auto& p) {
      using T = std::decay_t<decltype(p.x)>;
      return Vec3T<T>{p.x, -p.y, T(0.3)};
    }, Bounds{Vec3(-3, -3, -1), Vec3(3, 3, 2)}, "saddle");
  }
  std::string list;
  for (const auto& n : builtinNames()) list += (list.empty() ? "" : ", ") + n;
  throw InvalidArgument("unknown flow '" + name + "' (known: " + list + ")");
}

bool VectVolData::contains(const Vec3& x) const {
  return x.x >= bounds_.lo.x && x.x <= bounds_.hi.x && x.y >= bounds_.lo.y && x.y <= bounds_.hi.y &&
         x.z >= bounds_.lo.z && x.z <= bounds_.hi.z;
}

std::optional<Vec3> VectVolData::value(const Vec3& x) const {
  if (!contains(x)) return std::nullopt;
  if (isAnalytic()) {
    const Vec3 v = f_.value(x);
    if (!isFinite(v)) return std::nullopt;
    return v;
  }
  return sample(x)->value;
}

std::optional<VectorSample> VectVolData::sample(const Vec3& x) const {
  if (!contains(x)) return std::nullopt;
  VectorSample s;
  if (isAnalytic()) {
    s.value = f_.value(x);
    if (!isFinite(s.value)) return std::nullopt;
    if (f_.jet) {
      using J = Jet<3>;
      const Vec3T<J> r = f_.jet({J::variable(0, x.x), J::variable(1, x.y), J::variable(2, x.z)});
      const J* c[3] = {&r.x, &r.y, &r.z};
      for (int i = 0; i < 3; ++i) s.jacobian[i] = Vec3(c[i]->g[0], c[i]->g[1], c[i]->g[2]);
    } else {
      // Central differences with a step of 1e-6 of the domain's diagonal, kept inside it.
      const double h = 1e-6 * bounds_.diagonal();
      for (int j = 0; j < 3; ++j) {
        Vec3 a = x, b = x;
        a[j] = std::max(bounds_.lo[j], x[j] - h);
        b[j] = std::min(bounds_.hi[j], x[j] + h);
        const Vec3 d = (f_.value(b) - f_.value(a)) / (b[j] - a[j]);
        for (int i = 0; i < 3; ++i) s.jacobian[i][j] = d[i];
      }
    }
    return s;
  }
  // Trilinear in the cell holding x (the last cell for points on the far faces).
  const Vec3 g = grid_.toIndex(x);
  int c[3];
  double f[3];
  for (int a = 0; a < 3; ++a) {
    c[a] = std::clamp(int(std::floor(g[a])), 0, grid_.size[a] - 2);
    f[a] = g[a] - c[a];
  }
  auto at = [&](int i, int j, int k) {
    const std::size_t n = 3 * grid_.index(c[0] + i, c[1] + j, c[2] + k);
    return Vec3(samples_[n], samples_[n + 1], samples_[n + 2]);
  };
  const Vec3 v000 = at(0, 0, 0), v100 = at(1, 0, 0), v010 = at(0, 1, 0), v110 = at(1, 1, 0);
  const Vec3 v001 = at(0, 0, 1), v101 = at(1, 0, 1), v011 = at(0, 1, 1), v111 = at(1, 1, 1);
  // Along x, then y, then z; the derivatives from the same bilinear pieces.
  const Vec3 x00 = v000 + f[0] * (v100 - v000), x10 = v010 + f[0] * (v110 - v010);
  const Vec3 x01 = v001 + f[0] * (v101 - v001), x11 = v011 + f[0] * (v111 - v011);
  const Vec3 y0 = x00 + f[1] * (x10 - x00), y1 = x01 + f[1] * (x11 - x01);
  s.value = y0 + f[2] * (y1 - y0);
  const Vec3 dx0 = (v100 - v000) + f[1] * ((v110 - v010) - (v100 - v000));
  const Vec3 dx1 = (v101 - v001) + f[1] * ((v111 - v011) - (v101 - v001));
  const Vec3 dx = (dx0 + f[2] * (dx1 - dx0)) / grid_.spacing.x;
  const Vec3 dy = ((x10 - x00) + f[2] * ((x11 - x01) - (x10 - x00))) / grid_.spacing.y;
  const Vec3 dz = (y1 - y0) / grid_.spacing.z;
  for (int i = 0; i < 3; ++i) s.jacobian[i] = Vec3(dx[i], dy[i], dz[i]);
  return s;
}

std::shared_ptr<VectVolData> readVtkVectors(const std::filesystem::path& path, const std::string& field) {
  detail::VtkArray a = detail::readVtkArray(path, "VECTORS", field);
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    if (!std::isfinite(a.values[i])) {
      throw FileError("'" + path.string() + "': VECTORS " + a.name + ": vector " + std::to_string(i / 3) +
                      " is not finite");
    }
  }
  return std::make_shared<VectVolData>(a.grid, std::move(a.values), path.filename().string());
}

void writeVtkVectors(const VectVolData& field, const std::filesystem::path& path) {
  if (field.isAnalytic()) {
    throw InvalidArgument("writeVtkVectors: '" + field.name() + "' is analytic (sample it on a grid first)");
  }
  detail::writeAtomically(path, "writing vectors '" + path.string() + "'",
                          [&](const std::filesystem::path& tmp, std::string& error) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) {
      error = "cannot open for writing";
      return false;
    }
    const Grid& g = field.grid();
    out.precision(17);
    out << "# vtk DataFile Version 3.0\n" << field.name() << "\nBINARY\nDATASET STRUCTURED_POINTS\n"
        << "DIMENSIONS " << g.size[0] << ' ' << g.size[1] << ' ' << g.size[2] << "\nSPACING " << g.spacing.x
        << ' ' << g.spacing.y << ' ' << g.spacing.z << "\nORIGIN " << g.origin.x << ' ' << g.origin.y << ' '
        << g.origin.z << "\nPOINT_DATA " << g.sampleCount() << "\nVECTORS velocity float\n";
    std::vector<char> bytes(field.samples().size() * 4);
    for (std::size_t i = 0; i < field.samples().size(); ++i) {
      std::uint32_t u = std::bit_cast<std::uint32_t>(field.samples()[i]);
      if constexpr (std::endian::native == std::endian::little) u = __builtin_bswap32(u);  // VTK binary is big-endian
      std::memcpy(&bytes[4 * i], &u, 4);
    }
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out << '\n';
    out.close();
    return bool(out);
  });
}

}  // namespace smurf
