// The extension module pose6d._pose6d: the exceptions, then each stage's bindings in data-flow order.
// python/pose6d/__init__.py re-exports it as the package pose6d.
#include <Python.h>

#include "bindings.hpp"

namespace pose6d::python {
namespace {

// pose6d.Error and its three kinds, each also a built-in exception type so that Python code that
// knows nothing of pose6d still catches them as it expects (a missing file is an OSError, a bad
// value a ValueError). Made with PyErr_NewException because they have two bases.
py::handle new_exception(py::module_& m, const char* name, py::handle bases, const char* doc) {
  PyObject* type = PyErr_NewExceptionWithDoc((std::string("pose6d.") + name).c_str(), doc, bases.ptr(), nullptr);
  if (type == nullptr) throw py::error_already_set();
  m.add_object(name, py::handle(type));  // the module holds the reference for the interpreter's life
  return type;
}

void bind_exceptions(py::module_& m) {
  static py::handle error, io_error, format_error, invalid_argument;
  error = new_exception(m, "Error", PyExc_Exception, "Base of every pose6d error (C++ pose6d::Error).");
  io_error = new_exception(m, "IoError", py::make_tuple(error, py::handle(PyExc_OSError)).release(),
                           "A file or folder is missing, unreadable or unwritable (pose6d::IoError).");
  format_error = new_exception(m, "FormatError", py::make_tuple(error, py::handle(PyExc_ValueError)).release(),
                               "A file was read but its content is malformed (pose6d::FormatError).");
  invalid_argument = new_exception(m, "InvalidArgument", py::make_tuple(error, py::handle(PyExc_ValueError)).release(),
                                   "A value is out of its domain (pose6d::InvalidArgument).");
  // The message is the C++ what() unchanged: it names the input and the problem.
  py::register_exception_translator([](std::exception_ptr thrown) {
    try {
      if (thrown) std::rethrow_exception(thrown);
    } catch (const IoError& e) {
      PyErr_SetString(io_error.ptr(), e.what());
    } catch (const FormatError& e) {
      PyErr_SetString(format_error.ptr(), e.what());
    } catch (const InvalidArgument& e) {
      PyErr_SetString(invalid_argument.ptr(), e.what());
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });
}

}  // namespace

}  // namespace pose6d::python

PYBIND11_MODULE(_pose6d, m) {
  using namespace pose6d::python;
  m.doc() = "pose6d: 6-DoF object poses from RGB-D frames on a CPU (the C++ library's bindings).";
  bind_exceptions(m);
  bind_core(m);
  bind_io(m);
  bind_segment(m);
  bind_estimate(m);
  bind_evaluate(m);
  bind_synth(m);
}
