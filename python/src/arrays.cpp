// NumPy conversions of the Python module (see bindings.h).

#include <cmath>
#include <limits>

#include "bindings.h"

namespace smurf::python {

py::array_t<double, py::array::c_style> float64Array(py::handle value, const char* name) {
  py::array a = py::array::ensure(value);
  if (!a) throw py::type_error(std::string(name) + ": expected an array of numbers");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::type_error(std::string(name) + ": expected real numbers, got dtype " +
                         py::str(a.dtype()).cast<std::string>());
  }
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
}

std::vector<Vec3> rows3(py::handle value, const char* name, bool finite) {
  const auto a = float64Array(value, name);
  const bool one = a.ndim() == 1 && a.shape(0) == 3;
  if (!one && !(a.ndim() == 2 && a.shape(1) == 3)) {
    std::string shape = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
    throw py::value_error(std::string(name) + ": expected an (N, 3) array, got shape " + shape +
                          (a.ndim() == 1 ? ",)" : ")"));
  }
  const std::size_t n = one ? 1 : std::size_t(a.shape(0));
  const double* p = a.data();
  std::vector<Vec3> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = Vec3(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    if (finite && !isFinite(out[i])) {
      throw py::value_error(std::string(name) + "[" + std::to_string(i) + "] is not finite");
    }
  }
  return out;
}

Vec3 vec3(py::handle value, const char* name) {
  const auto a = float64Array(value, name);
  if (a.ndim() != 1 || a.shape(0) != 3) throw py::value_error(std::string(name) + ": expected 3 numbers");
  const Vec3 v(a.data()[0], a.data()[1], a.data()[2]);
  if (!isFinite(v)) throw py::value_error(std::string(name) + " is not finite");
  return v;
}

py::array_t<double> filled(std::vector<py::ssize_t> shape, double fill) {
  py::array_t<double> a(shape);
  double* p = a.mutable_data();
  for (py::ssize_t i = 0; i < a.size(); ++i) p[i] = fill;
  return a;
}

py::array_t<double> boundsArray(const Bounds& b) {
  py::array_t<double> a({2, 3});
  double* p = a.mutable_data();
  for (int k = 0; k < 3; ++k) {
    p[k] = b.lo[k];
    p[3 + k] = b.hi[k];
  }
  return a;
}

}  // namespace smurf::python
