#pragma once
// Per-measurement noise: when each measurement z_i comes with its own covariance R_i (a ground
// position propagated from pixel noise, pedtrack/geometry/ground_plane.hpp), the innovation
// covariance depends on the pair, S_ij = H P_j H^T + R_i, so gating, the likelihood and the update
// use one factorisation per pair instead of one per track:
//
//   d^2_ij   = nu_ij^T S_ij^{-1} nu_ij,   log|S_ij|           pairwise_gating
//            (sparse_pairwise_gating: the same values for the pairs that can be inside the gate,
//            found by the bound of pedtrack/association/sparse_gating.hpp with g(S_ij) <= g(H P_j
//            H^T) + max_i g(R_i); the other pairs get d^2 = +inf and log|S_ij| = NaN, never read)
//   g_ij     = N(z_i; z^_j, S_ij) / P_G inside the gate         gated_likelihoods (log_det)
//   PDA      the Gaussian mixture of the per-measurement Kalman posteriors, reduced to its
//            first two moments (Bar-Shalom, Daum and Huang, "The probabilistic data association
//            filter", IEEE CSM 29(6), 2009, eq. 30-33 generalised to R_i):
//              x_i = x + K_i nu_i,  P_i = (I - K_i H) P (I - K_i H)^T + K_i R_i K_i^T (Joseph)
//              x+  = beta_0 x + sum_i beta_i x_i
//              P+  = beta_0 (P + (x - x+)(x - x+)^T) + sum_i beta_i (P_i + (x_i - x+)(x_i - x+)^T)
//            which equals pda_update (pedtrack/filter/pda.hpp) when every R_i is the same R.
// The fixed-R path (no covariances given) does not use this header.

#include <Eigen/Core>
#include <algorithm>
#include <limits>
#include <vector>

#include "pedtrack/association/sparse_gating.hpp"
#include "pedtrack/filter/kalman.hpp"
#include "pedtrack/filter/track.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// d2 (T x n) and log|S_ij| (T x n) of every track and measurement with R_i = m.covariance(i).
/// Throws InvalidArgument when an S_ij is not positive definite.
inline void pairwise_gating(const std::vector<Track>& tracks,
                            const MeasurementMatrix<kMeasurementDim, kStateDim>& h,
                            const Measurements& m, RowMatrixXd& d2, RowMatrixXd& log_det) {
  const auto t = static_cast<Eigen::Index>(tracks.size());
  d2.resize(t, m.size());
  log_det.resize(t, m.size());
  for (Eigen::Index j = 0; j < t; ++j) {
    const Track& track = tracks[static_cast<std::size_t>(j)];
    for (Eigen::Index i = 0; i < m.size(); ++i) {
      const auto inn = innovate<kStateDim, kMeasurementDim>(track.state, h, m.covariance(i));
      d2(j, i) = mahalanobis_squared(inn, Measurement(m.z.row(i).transpose()));
      log_det(j, i) = inn.log_det;
    }
  }
}

/// pairwise_gating for the pairs that can lie inside `gate` (the same d2 and log_det, computed
/// by the same calls), d2 = +inf and log_det = NaN for the others (see the header).
inline void sparse_pairwise_gating(const std::vector<Track>& tracks,
                                   const MeasurementMatrix<kMeasurementDim, kStateDim>& h,
                                   const Measurements& m, double gate, RowMatrixXd& d2,
                                   RowMatrixXd& log_det, GateSweep& sweep) {
  PEDTRACK_CHECK(gate >= 0.0, "gate must be >= 0, got ", gate);
  const auto t = static_cast<Eigen::Index>(tracks.size());
  d2.resize(t, m.size());
  d2.setConstant(std::numeric_limits<double>::infinity());
  log_det.resize(t, m.size());
  log_det.setConstant(std::numeric_limits<double>::quiet_NaN());
  if (t == 0 || m.size() == 0) return;
  double noise_bound = 0.0;  // max_i g(R_i)
  for (Eigen::Index i = 0; i < m.size(); ++i)
    noise_bound = std::max(noise_bound, largest_eigenvalue_bound<kMeasurementDim>(m.covariance(i)));
  sweep.build(m.z);
  for (Eigen::Index j = 0; j < t; ++j) {
    const Track& track = tracks[static_cast<std::size_t>(j)];
    const Measurement predicted = h * track.state.mean;
    const Covariance<kMeasurementDim> hph = h * track.state.covariance * h.transpose();
    const double r2 =
        candidate_radius2(gate, largest_eigenvalue_bound<kMeasurementDim>(hph) + noise_bound);
    sweep.for_each_in_strip(predicted(0), std::sqrt(r2), [&](Eigen::Index i) {
      const Measurement z = m.z.row(i).transpose();
      if (!in_candidate_disc<kMeasurementDim>(z, predicted, r2)) return;
      const auto inn = innovate<kStateDim, kMeasurementDim>(track.state, h, m.covariance(i));
      d2(j, i) = mahalanobis_squared(inn, z);
      log_det(j, i) = inn.log_det;
    });
  }
}

/// The PDA update of a predicted state with per-measurement noise (see the header); `beta` has
/// one weight per measurement (summing to at most 1, the rest is beta_0).
template <typename BetaDerived>
StateGaussian pda_update_per_measurement(const StateGaussian& predicted,
                                         const MeasurementMatrix<kMeasurementDim, kStateDim>& h,
                                         const Measurements& m,
                                         const Eigen::MatrixBase<BetaDerived>& beta) {
  std::vector<StateGaussian> posteriors;
  std::vector<double> weights;
  double associated = 0.0;
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    if (beta(i) == 0.0) continue;
    const auto r = m.covariance(i);
    const auto inn = innovate<kStateDim, kMeasurementDim>(predicted, h, r);
    posteriors.push_back(
        update<kStateDim, kMeasurementDim>(predicted, inn, h, r, Measurement(m.z.row(i).transpose()))
            .posterior);
    weights.push_back(beta(i));
    associated += beta(i);
  }
  const double beta0 = 1.0 - associated;
  StateGaussian out;
  out.mean = beta0 * predicted.mean;
  for (std::size_t k = 0; k < posteriors.size(); ++k) out.mean += weights[k] * posteriors[k].mean;
  const State d0 = predicted.mean - out.mean;
  StateCovariance p = beta0 * (predicted.covariance + d0 * d0.transpose());
  for (std::size_t k = 0; k < posteriors.size(); ++k) {
    const State dk = posteriors[k].mean - out.mean;
    p += weights[k] * (posteriors[k].covariance + dk * dk.transpose());
  }
  out.covariance = 0.5 * (p + p.transpose());
  return out;
}

}  // namespace pedtrack
