// Bindings of pedtrack/filter/motion.hpp and pedtrack/filter/kalman.hpp for the constant-velocity
// model (state [x, vx, y, vy], position measurement [x, y]). Inputs are copied into fixed-size
// Eigen matrices (16 doubles at most); outputs are new NumPy arrays.
#include <cmath>

#include "common.hpp"
#include "pedtrack/filter/kalman.hpp"
#include "pedtrack/filter/motion.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::as_matrix;
using pedtrack::bindings::as_vector;
using pedtrack::bindings::check_shape;
using pedtrack::bindings::DoubleArray;

namespace {

template <int R, int C>
Matrix<R, C> fixed_matrix(const DoubleArray& a, const char* name, const char* shape_text) {
  check_shape(a, name, {R, C}, shape_text);
  Matrix<R, C> out = as_matrix(a);
  PEDTRACK_CHECK(out.allFinite(), name, " must be finite");
  return out;
}

template <int N>
Vector<N> fixed_vector(const DoubleArray& a, const char* name, const char* shape_text) {
  check_shape(a, name, {N}, shape_text);
  Vector<N> out = as_vector(a);
  PEDTRACK_CHECK(out.allFinite(), name, " must be finite");
  return out;
}

template <int N>
Gaussian<N> gaussian(const DoubleArray& mean, const DoubleArray& covariance) {
  Gaussian<N> g;
  g.mean = fixed_vector<N>(mean, "mean", "(4,)");
  g.covariance = fixed_matrix<N, N>(covariance, "covariance", "(4, 4)");
  return g;
}

}  // namespace

void bind_kalman(py::module_& m) {
  m.def("cv_transition", &cv_transition, py::arg("dt"),
        "F(dt) of the constant-velocity model, shape (4, 4), state [x, vx, y, vy].");
  m.def("cv_process_noise", &cv_process_noise, py::arg("sigma_q"), py::arg("dt"),
        "Q(dt) = sigma_q^2 blockdiag(G G^T, G G^T), G = [dt^2/2, dt]: shape (4, 4).");
  m.def("position_measurement_matrix", &position_measurement_matrix,
        "H = [[1, 0, 0, 0], [0, 0, 1, 0]], shape (2, 4).");
  m.def("position_measurement_noise", &position_measurement_noise, py::arg("sigma_r"),
        "R = sigma_r^2 I, shape (2, 2).");

  m.def(
      "kalman_predict",
      [](const DoubleArray& mean, const DoubleArray& covariance, const DoubleArray& transition,
         const DoubleArray& process_noise) {
        const auto prior = gaussian<kStateDim>(mean, covariance);
        const auto f = fixed_matrix<kStateDim, kStateDim>(transition, "transition", "(4, 4)");
        const auto q =
            fixed_matrix<kStateDim, kStateDim>(process_noise, "process_noise", "(4, 4)");
        const auto out = predict<kStateDim>(prior, f, q);
        return py::make_tuple(Vector<kStateDim>(out.mean), Covariance<kStateDim>(out.covariance));
      },
      py::arg("mean"), py::arg("covariance"), py::arg("transition"), py::arg("process_noise"),
      "Kalman prediction x = F x, P = F P F^T + Q. Returns (mean (4,), covariance (4, 4)).");

  m.def(
      "kalman_update",
      [](const DoubleArray& mean, const DoubleArray& covariance, const DoubleArray& measurement,
         const DoubleArray& measurement_matrix, const DoubleArray& measurement_noise) {
        const auto predicted = gaussian<kStateDim>(mean, covariance);
        const auto z = fixed_vector<kMeasurementDim>(measurement, "measurement", "(2,)");
        const auto h = fixed_matrix<kMeasurementDim, kStateDim>(measurement_matrix,
                                                                "measurement_matrix", "(2, 4)");
        const auto r = fixed_matrix<kMeasurementDim, kMeasurementDim>(
            measurement_noise, "measurement_noise", "(2, 2)");
        const auto inn = innovate<kStateDim, kMeasurementDim>(predicted, h, r);
        const auto out = update<kStateDim, kMeasurementDim>(predicted, inn, h, r, z);
        py::dict d;
        d["mean"] = Vector<kStateDim>(out.posterior.mean);
        d["covariance"] = Covariance<kStateDim>(out.posterior.covariance);
        d["residual"] = Vector<kMeasurementDim>(out.residual);
        d["predicted_measurement"] = Vector<kMeasurementDim>(inn.predicted_measurement);
        d["innovation_covariance"] = Covariance<kMeasurementDim>(inn.covariance);
        d["gain"] = KalmanGain<kStateDim, kMeasurementDim>(inn.gain);
        d["mahalanobis2"] = out.mahalanobis2;
        d["log_likelihood"] = out.log_likelihood;
        return d;
      },
      py::arg("mean"), py::arg("covariance"), py::arg("measurement"),
      py::arg("measurement_matrix"), py::arg("measurement_noise"),
      "Kalman update (Joseph form) with one position measurement. Returns a dict with mean (4,),\n"
      "covariance (4, 4), residual (2,), predicted_measurement (2,), innovation_covariance (2, 2),\n"
      "gain (4, 2), mahalanobis2 and log_likelihood (floats).");
}
