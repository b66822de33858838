#pragma once
// What the binding files share: one bind_<stage>() per file, called by module.cpp in data-flow order,
// and the keyword-argument constructor of the parameter structs.
#include <string>

#include <pybind11/pybind11.h>

#include "pose6d/core/error.hpp"

namespace pose6d::python {

namespace py = pybind11;

void bind_core(py::module_& m);
void bind_io(py::module_& m);
void bind_segment(py::module_& m);
void bind_estimate(py::module_& m);
void bind_evaluate(py::module_& m);
void bind_synth(py::module_& m);

// Gives a bound parameter struct T the constructor T(**kwargs): the defaults of T{}, then each keyword
// set as the attribute of that name, so a struct is made in one call, e.g.
// DbscanParams(eps_m=0.015, min_points=8). An unknown name raises InvalidArgument naming it (a typo
// must not fall back to the default silently); a value of the wrong type raises TypeError.
template <typename T, typename Class>
void def_keyword_init(Class& cls) {
  const std::string type_name = py::str(cls.attr("__name__"));
  cls.def(py::init([type_name](const py::kwargs& kwargs) {
            py::object self = py::cast(T{});
            for (const auto& [key, value] : kwargs) {
              const std::string name = py::str(key);
              if (name.rfind('_', 0) == 0 || !py::hasattr(self, name.c_str())) {
                throw InvalidArgument(type_name + ": unknown parameter '" + name + "'");
              }
              self.attr(name.c_str()) = value;
            }
            return self.cast<T>();
          }),
          ("A " + type_name + " with the library's defaults, the given fields set by name.").c_str());
}

}  // namespace pose6d::python
