// Bindings of pedtrack/learning/appearance.hpp (AppearanceConfig is bound with the other configs in
// bind_config.cpp).
#include "common.hpp"
#include "pedtrack/learning/appearance.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::as_vector;
using pedtrack::bindings::DoubleArray;

void bind_appearance(py::module_& m) {
  m.def(
      "fit_appearance_kappa",
      [](const DoubleArray& similarities) {
        bindings::check_shape(similarities, "similarities", {-1}, "(n,)");
        return appearance::fit_kappa(as_vector(similarities));
      },
      py::arg("similarities"),
      "Maximum-likelihood kappa of p(s | k) = k exp(k s) / (2 sinh k) from cosine similarities\n"
      "s (n,) in [-1, 1]: the root of coth(k) - 1/k = mean(s). Fit kappa_same on pairs of one\n"
      "identity and kappa_other on pairs of different identities. Raises ValueError on values\n"
      "outside [-1, 1], an empty array, or all values equal to 1 (or -1).");
  m.def("appearance_log_density", py::vectorize(&appearance::log_density), py::arg("s"),
        py::arg("kappa"), "log p(s | kappa) = kappa s - log(2 sinh(kappa) / kappa), elementwise.");
  m.def("appearance_log_ratio", py::vectorize(&appearance::log_likelihood_ratio), py::arg("s"),
        py::arg("kappa_same"), py::arg("kappa_other"),
        "log rho(s) = log p(s | kappa_same) - log p(s | kappa_other), elementwise.");
  m.def("appearance_kappa_from_mean", &appearance::kappa_from_mean_similarity,
        py::arg("mean_similarity"),
        "The kappa whose mean similarity coth(k) - 1/k equals the argument (in (-1, 1)).");
}
