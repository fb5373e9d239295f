// Bindings of pedtrack/association/gating.hpp: chi-square CDF and quantile, gate threshold,
// validation matrix. d2 is read in place when it is a C-contiguous float64 array (copied
// otherwise); the validation matrix is a new bool array.
#include "common.hpp"
#include "pedtrack/association/gating.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::as_matrix;
using pedtrack::bindings::check_shape;
using pedtrack::bindings::DoubleArray;

void bind_gating(py::module_& m) {
  m.def("chi2_cdf", &chi2_cdf, py::arg("x"), py::arg("dof"),
        "Chi-square CDF F(x; dof) = P(dof/2, x/2) (regularised lower incomplete gamma).\n"
        "Raises ValueError for dof < 1 or x = nan.");
  m.def("chi2_quantile", &chi2_quantile, py::arg("p"), py::arg("dof"),
        "Inverse chi-square CDF: x with F(x; dof) = p, p in (0, 1), dof >= 1.\n"
        "A few 1e-15 relative accuracy for dof <= 100 and p in [1e-10, 1 - 1e-12].");
  m.def("gate_threshold", &gate_threshold, py::arg("p_gate"), py::arg("measurement_dim"),
        "Gate threshold gamma with P(d^2 <= gamma) = P_G for a measurement of dimension\n"
        "measurement_dim: the chi-square quantile of p_gate.");
  m.def(
      "validation_matrix",
      [](const DoubleArray& d2, double threshold) {
        check_shape(d2, "d2", {-1, -1}, "(tracks, measurements)");
        return RowMatrixXb(validation_matrix(as_matrix(d2), threshold));
      },
      py::arg("d2"), py::arg("threshold"),
      "Validation matrix: d2 (tracks, measurements) float64 squared Mahalanobis distances ->\n"
      "bool array of the same shape, True where d2 <= threshold (nan is outside).");
}
