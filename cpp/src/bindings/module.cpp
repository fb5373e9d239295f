// The extension module pedtrack_cpp._core. Each bind_<area>.cpp binds one group of headers;
// bind_registry.cpp (generated) calls them in the order of PEDTRACK_BINDING_AREAS
// (CMakeLists.txt).
#include <pybind11/pybind11.h>

#include "pedtrack/errors.hpp"

void pedtrack_bind_all(pybind11::module_& m);

PYBIND11_MODULE(_core, m) {
  m.doc() = "pedtrack's C++ engine (Kalman filtering, gating, assignment, JIPDA, GNN).";
  m.attr("__version__") = PEDTRACK_VERSION_STRING;
  // InvalidArgument and ParseError derive from std::invalid_argument -> ValueError already.
  pybind11::register_exception<pedtrack::IoError>(m, "IoError", PyExc_OSError);
  pedtrack_bind_all(m);
}
