#pragma once
// Kalman filter predict and update for linear-Gaussian models of any fixed dimension.
//
// Predict:   x^- = F x,   P^- = F P F^T + Q
// Innovate:  z^ = H x^-,  S = H P^- H^T + R,  S = L L^T (Cholesky, computed once),
//            K = P^- H^T S^{-1}  (solved with L, never an explicit inverse)
// Update:    nu = z - z^,  x^+ = x^- + K nu,
//            P^+ = (I - K H) P^- (I - K H)^T + K R K^T   (Joseph form, then symmetrised)
// Scores:    d^2 = nu^T S^{-1} nu = |L^{-1} nu|^2,  log|S| = 2 sum_i log L_ii,
//            log N(z; z^, S) = -(M log(2 pi) + log|S| + d^2) / 2
//
// The Innovation holds z^, S, its factor, K and log|S| so that gating, the likelihood and the
// update all reuse one factorisation.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "pedtrack/errors.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

inline constexpr double kLog2Pi = 1.8378770664093454835606594728112;

/// Eigen's LLT of an M x M covariance, with compute() written out for M = 2:
///   l00 = sqrt(s00),  l10 = s10 / l00,  l11 = sqrt(s11 - l10^2),
/// the operations of Eigen's unblocked factorisation in its order (a division, not a product
/// with the reciprocal; the same tests x <= 0 for failure, so a NaN passes as it does there),
/// and the same L1 norm for rcond(). So the factor is Eigen's to the bit (tested), without the
/// general loop, its block expressions and the norm's reductions, which cost as much as the
/// rest of a 2 x 2 innovation. Everything else (matrixL(), solve(), info()) is Eigen's.
template <int M>
class CovarianceFactor : public Eigen::LLT<Covariance<M>> {
  using Base = Eigen::LLT<Covariance<M>>;

 public:
  CovarianceFactor() = default;
  explicit CovarianceFactor(const Covariance<M>& s) { compute(s); }

  CovarianceFactor& compute(const Covariance<M>& s) {
    if constexpr (M == 2) {
      using std::abs;
      Covariance<M>& l = this->m_matrix;
      l = s;
      // max abs column sum of the symmetric matrix read from its lower triangle (Eigen's loop)
      const double col0 = abs(l(0, 0)) + abs(l(1, 0)), col1 = abs(l(1, 1)) + abs(l(1, 0));
      this->m_l1_norm = 0.0;
      if (col0 > this->m_l1_norm) this->m_l1_norm = col0;
      if (col1 > this->m_l1_norm) this->m_l1_norm = col1;
      this->m_isInitialized = true;
      this->m_info = Eigen::NumericalIssue;
      double x = l(0, 0);
      if (x <= 0.0) return *this;
      l(0, 0) = x = std::sqrt(x);
      l(1, 0) /= x;
      x = l(1, 1) - l(1, 0) * l(1, 0);
      if (x <= 0.0) return *this;
      l(1, 1) = std::sqrt(x);
      this->m_info = Eigen::Success;
    } else {
      Base::compute(s);
    }
    return *this;
  }
};

/// Predicted measurement statistics of one track, factored once.
template <int N, int M>
struct Innovation {
  Vector<M> predicted_measurement;  ///< z^ = H x^-
  Covariance<M> covariance;         ///< S = H P^- H^T + R
  CovarianceFactor<M> factor;        ///< S = L L^T
  KalmanGain<N, M> gain;             ///< K = P^- H^T S^{-1}
  double log_det = 0.0;              ///< log |S|
  /// |S|^{1/2} = prod_i L_ii: the Gaussian's normaliser without a logarithm (the gated
  /// likelihoods of pedtrack/association/likelihood.hpp). The product of the factor's diagonal
  /// cannot overflow (it is at most sqrt(prod_i S_ii)) nor, for M = 2, reach 0 (each L_ii is at
  /// least the square root of the smallest subnormal, 2.2e-162).
  double sqrt_det = 0.0;
};

/// Prior to predicted density: x^- = F x, P^- = F P F^T + Q (symmetrised).
template <int N>
Gaussian<N> predict(const Gaussian<N>& prior, const TransitionMatrix<N>& transition,
                    const Covariance<N>& process_noise) {
  Gaussian<N> out;
  out.mean.noalias() = transition * prior.mean;
  out.covariance.noalias() = transition * prior.covariance * transition.transpose();
  out.covariance += process_noise;
  out.covariance = (0.5 * (out.covariance + out.covariance.transpose())).eval();
  return out;
}

namespace detail {

/// K = B S^{-1} for B = P H^T, with S = L L^T: each row k of K solves S k^T = b^T by
/// forward (L y = b^T) and back (L^T x = y) substitution. For M = 2 it is written out:
///   y0 = b0 / l00,  y1 = (b1 - l10 y0) / l11,  x1 = y1 / l11,  x0 = (y0 - l10 x1) / l00,
/// each division done as a product with the reciprocal, the operations of Eigen's triangular
/// solver for a matrix right-hand side (so the result is the same to the bit; tested), without
/// its general blocked kernel, which dominated the cost of this 2 x 4 solve.
template <int N, int M>
KalmanGain<N, M> gain_from_factor(const Eigen::LLT<Covariance<M>>& factor, const Matrix<N, M>& b) {
  if constexpr (M == 2) {
    const auto& l = factor.matrixLLT();  // L in the lower triangle
    const double l00 = l(0, 0), l10 = l(1, 0), l11 = l(1, 1);
    const double inv00 = 1.0 / l00, inv11 = 1.0 / l11;
    KalmanGain<N, M> k;
    for (int r = 0; r < N; ++r) {
      const double y0 = b(r, 0) * inv00;
      const double y1 = (b(r, 1) - l10 * y0) * inv11;
      const double x1 = y1 * inv11;
      k(r, 1) = x1;
      k(r, 0) = (y0 - l10 * x1) * inv00;
    }
    return k;
  } else {
    return factor.solve(b.transpose()).transpose();
  }
}

}  // namespace detail

/// S, its factor, K = P H^T S^{-1}, |S|^{1/2} and log|S| of an Innovation from P H^T (`pht`)
/// and S = H P H^T + R before symmetrisation (the second half of innovate()). With_log_det
/// false leaves log_det NaN (M logarithms saved where nothing reads it: the box size, and the
/// Tracker's positions, whose likelihoods take sqrt_det).
template <int N, int M>
void finish_innovation(Innovation<N, M>& inn, const Matrix<N, M>& pht, bool with_log_det = true) {
  inn.covariance = (0.5 * (inn.covariance + inn.covariance.transpose())).eval();
  inn.factor.compute(inn.covariance);
  PEDTRACK_CHECK(inn.factor.info() == Eigen::Success,
                 "innovation covariance S is not positive definite");
  inn.gain = detail::gain_from_factor(inn.factor, pht);
  const auto& l = inn.factor.matrixLLT();  // L in the lower triangle
  if constexpr (M == 2) {
    // log|S| = 2 log(l00 l11): one logarithm (of sqrt_det, which is in range; log is exact to
    // rounding on subnormals).
    inn.sqrt_det = l(0, 0) * l(1, 1);
    inn.log_det = with_log_det ? 2.0 * std::log(inn.sqrt_det)
                               : std::numeric_limits<double>::quiet_NaN();
    return;
  }
  double sqrt_det = 1.0, log_det = 0.0;
  for (int i = 0; i < M; ++i) {
    sqrt_det *= l(i, i);
    if (with_log_det) log_det += std::log(l(i, i));
  }
  inn.sqrt_det = sqrt_det;
  inn.log_det = with_log_det ? 2.0 * log_det : std::numeric_limits<double>::quiet_NaN();
}

/// Innovation statistics of a predicted density under measurement model (H, R).
/// Throws InvalidArgument when S is not positive definite.
template <int N, int M>
Innovation<N, M> innovate(const Gaussian<N>& predicted, const MeasurementMatrix<M, N>& h,
                          const Covariance<M>& r) {
  Innovation<N, M> inn;
  inn.predicted_measurement.noalias() = h * predicted.mean;
  const Matrix<N, M> pht = predicted.covariance * h.transpose();
  inn.covariance.noalias() = h * pht;
  inn.covariance += r;
  // K = P H^T S^{-1}  <=>  S K^T = H P^T = (P H^T)^T  (S symmetric)
  finish_innovation(inn, pht);
  return inn;
}

/// predict() and innovate() for F = I and H = I (a random walk observed directly, e.g. the box
/// size): the same values bit for bit (products with the identity are exact), without the
/// matrix products.
template <int N>
Gaussian<N> predict_identity(const Gaussian<N>& prior, const Covariance<N>& process_noise) {
  Gaussian<N> out;
  out.mean = prior.mean;
  out.covariance = prior.covariance + process_noise;
  out.covariance = (0.5 * (out.covariance + out.covariance.transpose())).eval();
  return out;
}

template <int N>
void innovate_identity_into(const Gaussian<N>& predicted, const Covariance<N>& r,
                            bool with_log_det, Innovation<N, N>& inn) {
  inn.predicted_measurement = predicted.mean;
  inn.covariance = predicted.covariance + r;
  finish_innovation(inn, Matrix<N, N>(predicted.covariance), with_log_det);
}

/// innovate_identity_into() as a returned value.
template <int N>
Innovation<N, N> innovate_identity(const Gaussian<N>& predicted, const Covariance<N>& r,
                                   bool with_log_det = true) {
  Innovation<N, N> inn;
  innovate_identity_into(predicted, r, with_log_det, inn);
  return inn;
}

/// Squared Mahalanobis distance d^2 = nu^T S^{-1} nu of a measurement.
template <int N, int M>
double mahalanobis_squared(const Innovation<N, M>& inn, const Vector<M>& z) {
  const Vector<M> nu = z - inn.predicted_measurement;
  const Vector<M> w = inn.factor.matrixL().solve(nu);
  return w.squaredNorm();
}

/// log N(z; z^, S) from the squared Mahalanobis distance.
template <int N, int M>
double log_likelihood_from_distance(const Innovation<N, M>& inn, double mahalanobis2) {
  return -0.5 * (M * kLog2Pi + inn.log_det + mahalanobis2);
}

/// log N(z; z^, S).
template <int N, int M>
double log_likelihood(const Innovation<N, M>& inn, const Vector<M>& z) {
  return log_likelihood_from_distance(inn, mahalanobis_squared(inn, z));
}

/// Result of a Kalman update with one measurement.
template <int N, int M>
struct UpdateResult {
  Gaussian<N> posterior;
  Vector<M> residual;         ///< nu = z - z^
  double mahalanobis2 = 0.0;  ///< nu^T S^{-1} nu
  double log_likelihood = 0.0;
};

/// Joseph-form covariance update P^+ = (I - K H) P (I - K H)^T + K R K^T, symmetrised.
template <int N, int M>
Covariance<N> joseph_covariance(const Covariance<N>& predicted, const KalmanGain<N, M>& gain,
                                const MeasurementMatrix<M, N>& h, const Covariance<M>& r) {
  const Matrix<N, N> a = Matrix<N, N>::Identity() - gain * h;
  Covariance<N> p = a * predicted * a.transpose();
  p.noalias() += gain * r * gain.transpose();
  return 0.5 * (p + p.transpose());
}

/// Standard Kalman update of a predicted density with measurement z.
template <int N, int M>
UpdateResult<N, M> update(const Gaussian<N>& predicted, const Innovation<N, M>& inn,
                          const MeasurementMatrix<M, N>& h, const Covariance<M>& r,
                          const Vector<M>& z) {
  UpdateResult<N, M> out;
  out.residual = z - inn.predicted_measurement;
  out.mahalanobis2 = inn.factor.matrixL().solve(out.residual).squaredNorm();
  out.log_likelihood = log_likelihood_from_distance(inn, out.mahalanobis2);
  out.posterior.mean = predicted.mean + inn.gain * out.residual;
  out.posterior.covariance = joseph_covariance(predicted.covariance, inn.gain, h, r);
  return out;
}

}  // namespace pedtrack
