#pragma once
// Constant-velocity (CV) motion model and position measurement model.
//
// State x = [x, vx, y, vy]^T. Over a step of dt:
//
//   x_k = F(dt) x_{k-1} + w,   F(dt) = blockdiag(A, A),  A = [[1, dt], [0, 1]]
//
// with discrete white-noise acceleration (Bar-Shalom, Li, Kirubarajan, "Estimation with
// Applications to Tracking and Navigation", 2001, Sec. 6.3.3): a piecewise-constant acceleration
// a ~ N(0, sigma_q^2) per step acts through G = [dt^2 / 2, dt]^T on each axis, so
//
//   Q(dt) = sigma_q^2 * blockdiag(G G^T, G G^T),  G G^T = [[dt^4/4, dt^3/2], [dt^3/2, dt^2]].
//
// The measurement is the position, z = H x + v, H = [[1, 0, 0, 0], [0, 0, 1, 0]],
// v ~ N(0, R), R = sigma_r^2 I_2.

#include <cmath>

#include "pedtrack/errors.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

namespace detail {
inline void check_time_step(double dt) {
  PEDTRACK_CHECK(std::isfinite(dt) && dt >= 0.0, "dt must be non-negative and finite, got ", dt);
}
}  // namespace detail

/// F(dt) of the CV model. dt >= 0.
inline TransitionMatrix<kStateDim> cv_transition(double dt) {
  detail::check_time_step(dt);
  TransitionMatrix<kStateDim> f = TransitionMatrix<kStateDim>::Identity();
  f(state::kX, state::kVx) = dt;
  f(state::kY, state::kVy) = dt;
  return f;
}

/// Q(dt) of the CV model with white acceleration of standard deviation sigma_q.
inline Covariance<kStateDim> cv_process_noise(double sigma_q, double dt) {
  detail::check_time_step(dt);
  PEDTRACK_CHECK(std::isfinite(sigma_q) && sigma_q > 0.0,
                 "sigma_q must be positive and finite, got ", sigma_q);
  const double q = sigma_q * sigma_q;
  const double dt2 = dt * dt;
  const double pp = q * dt2 * dt2 / 4.0;  // position-position
  const double pv = q * dt2 * dt / 2.0;   // position-velocity
  const double vv = q * dt2;              // velocity-velocity
  Covariance<kStateDim> noise = Covariance<kStateDim>::Zero();
  for (const int p : {state::kX, state::kY}) {
    const int v = p + 1;  // kVx follows kX, kVy follows kY
    noise(p, p) = pp;
    noise(p, v) = pv;
    noise(v, p) = pv;
    noise(v, v) = vv;
  }
  return noise;
}

/// H of the position measurement.
inline MeasurementMatrix<kMeasurementDim, kStateDim> position_measurement_matrix() {
  MeasurementMatrix<kMeasurementDim, kStateDim> h =
      MeasurementMatrix<kMeasurementDim, kStateDim>::Zero();
  h(0, state::kX) = 1.0;
  h(1, state::kY) = 1.0;
  return h;
}

/// R = sigma_r^2 I of the position measurement.
inline Covariance<kMeasurementDim> position_measurement_noise(double sigma_r) {
  PEDTRACK_CHECK(std::isfinite(sigma_r) && sigma_r > 0.0,
                 "sigma_r must be positive and finite, got ", sigma_r);
  return Covariance<kMeasurementDim>::Identity() * (sigma_r * sigma_r);
}

}  // namespace pedtrack
