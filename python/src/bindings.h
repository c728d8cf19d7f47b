#pragma once
// What the translation units of the Python module share: NumPy conversions (arrays.cpp), the
// vectorised queries (queries.cpp), rendering and line art (drawing.cpp), and the functions
// that register each part with the module.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <string>
#include <vector>

#include "smurf/smurf.h"

namespace smurf::python {

namespace py = pybind11;

// --- arrays.cpp: NumPy in and out ------------------------------------------------------
// Any array-like of real numbers as a C-contiguous float64 array (a view when it is one
// already, a converted copy otherwise); TypeError naming `name` for anything else (strings,
// objects, complex, bool).
py::array_t<double, py::array::c_style> float64Array(py::handle value, const char* name);
// An (N, 3) array (or one (3,) row: N = 1) as N points; ValueError for another shape and for
// values that are not finite when `finite`.
std::vector<Vec3> rows3(py::handle value, const char* name, bool finite = true);
// One 3-vector.
Vec3 vec3(py::handle value, const char* name);
// A float64 array of `shape` filled with `fill`.
py::array_t<double> filled(std::vector<py::ssize_t> shape, double fill);
// Bounds as a (2, 3) array: lower and upper corner.
py::array_t<double> boundsArray(const Bounds& b);

// --- queries.cpp: vectorised ray casts, mesh curvature ------------------------------------
py::dict firstHits(const Smurf& surface, py::handle origins, py::handle directions, py::handle quantities,
                   double tMin, double tMax);
py::dict hitLists(const Smurf& surface, py::handle origins, py::handle directions, py::handle quantities,
                  double tMin, double tMax);
py::dict vertexCurvature(const PolySmurf& mesh, const std::string& method);

// --- the parts of the module ----------------------------------------------------------
void bindSurfaces(py::module_& m);  // surfaces.cpp
void bindDrawing(py::module_& m);   // drawing.cpp

}  // namespace smurf::python
