// Bindings of pedtrack/geometry/camera_motion.hpp (Tracker.apply_camera_motion is in
// bind_tracker.cpp).
#include <pybind11/stl.h>

#include <utility>

#include "affine_arg.hpp"
#include "common.hpp"
#include "pedtrack/geometry/camera_motion.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::as_affine;
using pedtrack::bindings::check_shape;
using pedtrack::bindings::DoubleArray;

void bind_camera_motion(py::module_& m) {
  m.def(
      "camera_motion_state",
      [](const DoubleArray& mean, const DoubleArray& covariance, const DoubleArray& affine) {
        check_shape(mean, "mean", {4}, "(4,)");
        check_shape(covariance, "covariance", {4, 4}, "(4, 4)");
        const Affine a = as_affine(affine);
        validate_camera_motion(a);
        StateGaussian g;
        g.mean = Eigen::Map<const State>(mean.data());
        g.covariance = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(
            covariance.data());
        const StateGaussian out = transform_state(g, a);
        return std::make_pair(out.mean, out.covariance);
      },
      py::arg("mean"), py::arg("covariance"), py::arg("affine"),
      "A kinematic state [x, vx, y, vy] carried by the camera motion p' = A p + t: returns\n"
      "(T mean + (t_x, 0, t_y, 0), T covariance T^T) with T the map of A on positions and\n"
      "velocities. affine: (2, 3) [A | t] or (3, 3) with last row (0, 0, 1).");
  m.def(
      "camera_motion_matrix",
      [](const DoubleArray& affine) {
        const Affine a = as_affine(affine);
        validate_camera_motion(a);
        return camera_motion_matrix(a);
      },
      py::arg("affine"), "T (4, 4): the map of A on the interleaved state [x, vx, y, vy].");
}
