#pragma once
// The probabilistic-data-association state update of one track (Fortmann, Bar-Shalom and
// Scheffe 1983; the paper's eqs. jipda_state_update and jipda_cov_update):
//
//   nu_ij = z_i - z^_j                              innovation of measurement i
//   nu_j  = sum_i beta_ij nu_ij                     weighted innovation
//   x+    = x- + K nu_j
//   P+    = P- - (1 - beta_0j) K S K^T + P~_j
//   P~_j  = K [ sum_i beta_ij nu_ij nu_ij^T - nu_j nu_j^T ] K^T   (spread of the innovations)
//
// beta_0j = 1 - sum_i beta_ij is the probability that none of the measurements is the track's.
// P- - (1 - beta_0j) K S K^T = beta_0j P- + (1 - beta_0j)(P- - K S K^T) is a convex combination of
// positive-definite matrices and P~ is positive semi-definite, so P+ stays positive definite; it is
// symmetrised after the update.

#include <Eigen/Core>

#include "pedtrack/filter/kalman.hpp"
#include "pedtrack/sparse_rows.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

namespace detail {

/// The PDA update with the terms (i, beta_ij) that for_each_term(visit) passes to visit(i, b),
/// in increasing i; terms with b = 0 are skipped (the dense and the sparse forms below add the
/// same terms in the same order, so they agree bit for bit).
template <int N, int M, typename MeasurementsDerived, typename ForEachTerm>
Gaussian<N> pda_update_terms(const Gaussian<N>& predicted, const Innovation<N, M>& inn,
                             const Eigen::MatrixBase<MeasurementsDerived>& measurements,
                             ForEachTerm&& for_each_term) {
  PEDTRACK_ASSERT(measurements.cols() == M);
  Vector<M> nu = Vector<M>::Zero();
  Covariance<M> spread = Covariance<M>::Zero();
  double associated = 0.0;
  for_each_term([&](Eigen::Index i, double b) {
    if (b == 0.0) return;
    const Vector<M> nu_i = measurements.row(i).transpose() - inn.predicted_measurement;
    nu.noalias() += b * nu_i;
    spread.noalias() += b * nu_i * nu_i.transpose();
    associated += b;
  });
  spread.noalias() -= nu * nu.transpose();
  Gaussian<N> out;
  out.mean = predicted.mean + inn.gain * nu;
  // P+ = P- + K [spread - (1 - beta_0j) S] K^T: the header's two terms in one product.
  const Covariance<M> inner = spread - associated * inn.covariance;
  Covariance<N> p = predicted.covariance;
  p.noalias() += inn.gain * inner * inn.gain.transpose();
  out.covariance = 0.5 * (p + p.transpose());
  return out;
}

}  // namespace detail

/// PDA update of a predicted density with weighted measurements.
/// `measurements` is count x M (row-major); `beta` has one weight per row (the association
/// probabilities beta_ij, summing to at most 1; the remainder is beta_0j).
template <int N, int M, typename MeasurementsDerived, typename BetaDerived>
Gaussian<N> pda_update(const Gaussian<N>& predicted, const Innovation<N, M>& inn,
                       const Eigen::MatrixBase<MeasurementsDerived>& measurements,
                       const Eigen::MatrixBase<BetaDerived>& beta) {
  PEDTRACK_ASSERT(measurements.rows() == beta.size());
  return detail::pda_update_terms<N, M>(predicted, inn, measurements, [&](auto&& visit) {
    for (Eigen::Index i = 0; i < measurements.rows(); ++i) visit(i, beta(i));
  });
}

/// The same with the weights of one row of a sparse association (the track's gated pairs).
template <int N, int M, typename MeasurementsDerived>
Gaussian<N> pda_update(const Gaussian<N>& predicted, const Innovation<N, M>& inn,
                       const Eigen::MatrixBase<MeasurementsDerived>& measurements,
                       const SparseRowView& beta) {
  return detail::pda_update_terms<N, M>(predicted, inn, measurements, [&](auto&& visit) {
    for (int e = 0; e < beta.size; ++e) {
      PEDTRACK_ASSERT(beta.col[e] < measurements.rows());
      visit(beta.col[e], beta.value[e]);
    }
  });
}

}  // namespace pedtrack
