// The Python module smurf._smurf: errors, threads, and the parts in the other files.

#include "bindings.h"

namespace smurf::python {

namespace {

// smurf.Error and its subclasses, mirroring the C++ ones; each also derives from the Python
// exception a caller would catch for it (InvalidArgument is a ValueError, FileError an
// OSError, NumericalError an ArithmeticError).
PyObject* newException(py::module_& m, const char* name, PyObject* bases, const char* doc) {
  const std::string qualified = std::string("smurf.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases, nullptr);
  if (!type) throw py::error_already_set();
  m.add_object(name, py::handle(type));
  return type;
}

}  // namespace

}  // namespace smurf::python

PYBIND11_MODULE(_smurf, m) {
  namespace py = pybind11;
  using namespace smurf::python;
  m.doc() = "smurf: one interface to every kind of surface (the C++ extension; import smurf).";

  static PyObject* error = newException(m, "Error", PyExc_RuntimeError, "Any error of the smurf library.");
  static PyObject* invalid = newException(m, "InvalidArgument", py::make_tuple(py::handle(error), py::handle(PyExc_ValueError)).release().ptr(),
                                          "An argument out of its range (also a ValueError).");
  static PyObject* file = newException(m, "FileError", py::make_tuple(py::handle(error), py::handle(PyExc_OSError)).release().ptr(),
                                       "A file that cannot be read or written (also an OSError).");
  static PyObject* numerical = newException(m, "NumericalError", py::make_tuple(py::handle(error), py::handle(PyExc_ArithmeticError)).release().ptr(),
                                            "A computation that could not reach its accuracy (also an ArithmeticError).");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const smurf::InvalidArgument& e) {
      PyErr_SetString(invalid, e.what());
    } catch (const smurf::FileError& e) {
      PyErr_SetString(file, e.what());
    } catch (const smurf::NumericalError& e) {
      PyErr_SetString(numerical, e.what());
    } catch (const smurf::Error& e) {
      PyErr_SetString(error, e.what());
    }
  });

  m.def("set_num_threads", &smurf::setMaxThreads, py::arg("n"), R"doc(
Caps the worker threads of every parallel call in this process (the C++ library's too) at n;
0 lifts the cap (all cores). Many processes on one machine: give each its share.)doc");
  m.def("get_num_threads", &smurf::maxThreads, "The cap set_num_threads set, or 0 for none.");

  bindSurfaces(m);
  bindDrawing(m);
}
