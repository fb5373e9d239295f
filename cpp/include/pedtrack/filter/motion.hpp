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
#include "pedtrack/filter/kalman.hpp"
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
/// predict() with F = cv_transition(dt), written out: F = I + dt E (E moves each velocity into
/// its position), so each entry of F P and of (F P) F^T is one sum of two terms, e.g.
///   (F P)(x, l) = P(x, l) + dt P(vx, l),   (F P F^T)(i, x) = (F P)(i, x) + dt (F P)(i, vx).
/// The general products add the same two terms and exact zeros, so the values are the same bit
/// for bit (tested) for finite P; a non-finite P gives a non-finite prediction in both.
/// Into `out`, which may be `prior` (the Tracker predicts its tracks in place).
inline void cv_predict_into(const StateGaussian& prior, double dt,
                            const StateCovariance& process_noise, StateGaussian& out) {
  detail::check_time_step(dt);
  using namespace state;
  const State& m = prior.mean;
  const StateCovariance& p = prior.covariance;
  const State mean(m(kX) + dt * m(kVx), m(kVx), m(kY) + dt * m(kVy), m(kVy));
  StateCovariance fp;
  for (int l = 0; l < kStateDim; ++l) {
    fp(kX, l) = p(kX, l) + dt * p(kVx, l);
    fp(kVx, l) = p(kVx, l);
    fp(kY, l) = p(kY, l) + dt * p(kVy, l);
    fp(kVy, l) = p(kVy, l);
  }
  StateCovariance c;
  for (int i = 0; i < kStateDim; ++i) {
    c(i, kX) = fp(i, kX) + dt * fp(i, kVx);
    c(i, kVx) = fp(i, kVx);
    c(i, kY) = fp(i, kY) + dt * fp(i, kVy);
    c(i, kVy) = fp(i, kVy);
  }
  c += process_noise;
  out.mean = mean;
  out.covariance = 0.5 * (c + c.transpose());  // c is a local: no aliasing
}

/// cv_predict_into() as a returned value.
inline StateGaussian cv_predict(const StateGaussian& prior, double dt,
                                const StateCovariance& process_noise) {
  StateGaussian out;
  cv_predict_into(prior, dt, process_noise, out);
  return out;
}

/// innovate() with H = position_measurement_matrix(), written out: H x = (x, y), P H^T = the
/// columns x and y of P, H P H^T = P's (x, y) block; the same values bit for bit (tested).
/// With_log_det false leaves log_det NaN (see finish_innovation). Into `inn` (every field
/// written), which saves a caller keeping an array of innovations the copy of a returned one.
inline void position_innovate_into(const StateGaussian& predicted, const MeasurementCovariance& r,
                                   bool with_log_det,
                                   Innovation<kStateDim, kMeasurementDim>& inn) {
  using namespace state;
  inn.predicted_measurement << predicted.mean(kX), predicted.mean(kY);
  Matrix<kStateDim, kMeasurementDim> pht;
  pht.col(0) = predicted.covariance.col(kX);
  pht.col(1) = predicted.covariance.col(kY);
  inn.covariance << pht(kX, 0), pht(kX, 1), pht(kY, 0), pht(kY, 1);
  inn.covariance += r;
  finish_innovation(inn, pht, with_log_det);
}

/// position_innovate_into() as a returned value.
inline Innovation<kStateDim, kMeasurementDim> position_innovate(const StateGaussian& predicted,
                                                                const MeasurementCovariance& r,
                                                                bool with_log_det = true) {
  Innovation<kStateDim, kMeasurementDim> inn;
  position_innovate_into(predicted, r, with_log_det, inn);
  return inn;
}

/// The posterior of update() with H = position_measurement_matrix(), written out (the Joseph
/// form's structure used, not a cheaper formula). A = I - K H is the identity but for columns x
/// and y, A(:, x) = e_x - K(:, 0), A(:, y) = e_y - K(:, 1), so every entry of A P and of
/// (A P) A^T is the general product's sum over l in order, with its terms of an exact 0 in A
/// left out and those of an exact 1 taken as the other factor:
///   (A P)(i, c)     = A(i, x) P(x, c) [+ P(vx, c) if i = vx] + A(i, y) P(y, c) [+ P(vy, c) if i = vy]
///   ((A P) A^T)(i, r) likewise with A(r, .), then + (K R) K^T and symmetrised,
/// so the values equal the general update's for finite inputs (tested, bit for bit where the
/// general products sum in order); it leaves out the general 4 x 4 products, which cost most of a
/// hard update. The residual's distance and likelihood, which a posterior does not need, are
/// not formed.
inline StateGaussian position_update(const StateGaussian& predicted,
                                     const Innovation<kStateDim, kMeasurementDim>& inn,
                                     const MeasurementCovariance& r, const Measurement& z) {
  using namespace state;
  const KalmanGain<kStateDim, kMeasurementDim>& k = inn.gain;
  StateGaussian out;
  const Measurement residual = z - inn.predicted_measurement;
  out.mean = predicted.mean + k * residual;
  // A(i, x) and A(i, y): (K H)(i, x) = K(i, 0) and (K H)(i, y) = K(i, 1) exactly. Written by
  // columns (Eigen's packets of two), each entry with the same operations in the same order as
  // the sums above; 0 - K(i, 0) rather than -K(i, 0), which differs in the sign of a zero.
  const State ax = State::Unit(kX) - k.col(0), ay = State::Unit(kY) - k.col(1);
  const StateCovariance& p = predicted.covariance;
  StateCovariance ap;
  for (int c = 0; c < kStateDim; ++c) {
    State v = ax * p(kX, c);
    v(kVx) += p(kVx, c);
    v += ay * p(kY, c);
    v(kVy) += p(kVy, c);
    ap.col(c) = v;
  }
  Matrix<kStateDim, kMeasurementDim> kr;  // K R
  for (int m = 0; m < kMeasurementDim; ++m) kr.col(m) = k.col(0) * r(0, m) + k.col(1) * r(1, m);
  StateCovariance c;
  for (int col = 0; col < kStateDim; ++col) {
    State v = ap.col(kX) * ax(col);
    if (col == kVx) v += ap.col(kVx);
    v += ap.col(kY) * ay(col);
    if (col == kVy) v += ap.col(kVy);
    c.col(col) = v + (kr.col(0) * k(col, 0) + kr.col(1) * k(col, 1));
  }
  out.covariance = 0.5 * (c + c.transpose());  // c is a local: no aliasing
  return out;
}

inline Covariance<kMeasurementDim> position_measurement_noise(double sigma_r) {
  PEDTRACK_CHECK(std::isfinite(sigma_r) && sigma_r > 0.0,
                 "sigma_r must be positive and finite, got ", sigma_r);
  return Covariance<kMeasurementDim>::Identity() * (sigma_r * sigma_r);
}

}  // namespace pedtrack
