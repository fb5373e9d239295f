#pragma once
// Scoring track-measurement pairs for JIPDA: the gated likelihood of the paper's eq:likelihood,
// optionally times an appearance likelihood ratio (beyond the paper).
//
//   d^2_ij = (z_i - z^_j)^T S_j^{-1} (z_i - z^_j)           squared_mahalanobis_matrix (gating.hpp)
//   gamma  = chi2^-1(P_G, 2)                                gate_threshold (gating.hpp)
//   g_ij   = N(z_i; z^_j, S_j) / P_G   if d^2_ij <= gamma,  0 otherwise
//          = c_j exp(-d^2_ij / 2),   c_j = 1 / ((2 pi)^{M/2} |S_j|^{1/2} P_G)
//   (c_j once per track from the factor's |S_j|^{1/2}: no logarithm; with per-measurement noise,
//   whose |S_ij| comes as log|S_ij|, exp(-(M log 2 pi + log|S_ij| + d^2_ij) / 2 - log P_G)).
//   With appearance: g_ij rho(s_ij), log rho(s) = log p(s | kappa_same) - log p(s | kappa_other),
//   s_ij = e_j . e_i the cosine similarity of track j's memory and detection i's unit embedding
//   (pedtrack/learning/appearance.hpp), added to the exponent. A factor of measurement i alone (the
//   score evidence of pedtrack/learning/detector_model.hpp) multiplies the result.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/filter/kalman.hpp"
#include "pedtrack/learning/appearance.hpp"
#include "pedtrack/learning/embedding_memory.hpp"
#include "pedtrack/sparse_rows.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// log rho(s_ij), T x n: row j for `memories[j]`, column i for the unit embedding row i. Rows of
/// tracks with an empty memory are 0 (rho = 1: no appearance evidence).
inline RowMatrixXd appearance_log_ratios(const std::vector<const AppearanceMemory*>& memories,
                                         const Eigen::Ref<const RowMatrixXd>& embeddings,
                                         const AppearanceConfig& config) {
  const auto t = static_cast<Eigen::Index>(memories.size());
  RowMatrixXd out = RowMatrixXd::Zero(t, embeddings.rows());
  for (Eigen::Index j = 0; j < t; ++j) {
    const AppearanceMemory& memory = *memories[static_cast<std::size_t>(j)];
    if (memory.mean.size() == 0) continue;
    for (Eigen::Index i = 0; i < embeddings.rows(); ++i)
      out(j, i) = appearance::detail::log_ratio_unchecked(
          memory.similarity(embeddings.row(i)), config.kappa_same, config.kappa_other);
  }
  return out;
}

namespace detail {

/// (2 pi)^{M/2}: the Gaussian's normaliser but for |S|^{1/2}.
template <int M>
constexpr double two_pi_power_half() {
  double p = M % 2 == 0 ? 1.0 : 2.5066282746310005024157652848110;  // sqrt(2 pi)
  for (int k = 0; k < M / 2; ++k) p *= 6.2831853071795864769252867665590;
  return p;
}

/// g_ij of one gated pair (the header's formula): c_j exp(-d2 / 2 + log_ratio), or with
/// per_pair from the pair's own log|S_ij| (`pair_log_det`, read only then), then times
/// `column_ratio`.
template <int M>
double gated_likelihood(double c_j, double d2, double log_ratio, double pair_log_det,
                        bool per_pair, double log_p_gate, double column_ratio) {
  const double g = per_pair
                       ? std::exp(-0.5 * (M * kLog2Pi + pair_log_det + d2) - log_p_gate + log_ratio)
                       : c_j * std::exp(-0.5 * d2 + log_ratio);
  return g * column_ratio;
}

}  // namespace detail

/// gated_likelihoods into `g` (T x n, already of d2's shape; every entry is written).
/// `column_ratio` (n, or nullptr) multiplies g_ij: a factor that depends on the measurement only
/// (the score evidence rho(u_i) of detector_model.hpp), without a T x n matrix.
template <int N, int M>
void gated_likelihoods_into(const std::vector<Innovation<N, M>>& innovations,
                            const Eigen::Ref<const RowMatrixXd>& d2, double gate, double p_gate,
                            const Eigen::Ref<const RowMatrixXd>& log_ratio,
                            const RowMatrixXd* pair_log_det, Eigen::Ref<RowMatrixXd> g,
                            const Eigen::Ref<const VectorXd>* column_ratio = nullptr) {
  const auto t = static_cast<Eigen::Index>(innovations.size());
  PEDTRACK_CHECK(d2.rows() == t, "d2 must have one row per innovation (", t, "), got ",
                 d2.rows());
  PEDTRACK_CHECK(p_gate > 0.0 && p_gate < 1.0, "p_gate must be in (0, 1), got ", p_gate);
  const bool appearance = log_ratio.size() > 0;
  PEDTRACK_CHECK(!appearance || (log_ratio.rows() == t && log_ratio.cols() == d2.cols()),
                 "log_ratio must have the shape of d2 (", t, ", ", d2.cols(), "), got (",
                 log_ratio.rows(), ", ", log_ratio.cols(), ")");
  PEDTRACK_CHECK(pair_log_det == nullptr ||
                     (pair_log_det->rows() == t && pair_log_det->cols() == d2.cols()),
                 "pair_log_det must have the shape of d2");
  PEDTRACK_CHECK(g.rows() == t && g.cols() == d2.cols(), "g must have the shape of d2");
  PEDTRACK_CHECK(column_ratio == nullptr || column_ratio->size() == d2.cols(),
                 "column_ratio must have one entry per column of d2 (", d2.cols(), ")");
  const double log_p_gate = std::log(p_gate);
  const bool per_pair = pair_log_det != nullptr;
  for (Eigen::Index j = 0; j < t; ++j) {
    const auto& inn = innovations[static_cast<std::size_t>(j)];
    const double c = 1.0 / (detail::two_pi_power_half<M>() * inn.sqrt_det * p_gate);
    for (Eigen::Index i = 0; i < d2.cols(); ++i) {
      if (!(d2(j, i) <= gate)) {
        g(j, i) = 0.0;
        continue;
      }
      g(j, i) = detail::gated_likelihood<M>(
          c, d2(j, i), appearance ? log_ratio(j, i) : 0.0, per_pair ? (*pair_log_det)(j, i) : 0.0,
          per_pair, log_p_gate, column_ratio != nullptr ? (*column_ratio)(i) : 1.0);
    }
  }
}

/// gated_likelihoods on the pairs inside the gate only: `d2_pairs` holds d^2_ij <= gamma of each
/// track's gated measurements (columns ascending); `g` gets g_ij on the pairs where it is > 0
/// (the positive entries of the dense gated_likelihoods, the same values bit for bit).
/// `log_ratio` (T x n, or empty), `pair_log_det` (T x n, or nullptr) and `column_ratio` (n, or
/// nullptr) as there.
template <int N, int M>
void gated_likelihood_pairs(const std::vector<Innovation<N, M>>& innovations,
                            const SparseRows& d2_pairs, double p_gate,
                            const Eigen::Ref<const RowMatrixXd>& log_ratio,
                            const RowMatrixXd* pair_log_det, SparseRows& g,
                            const Eigen::Ref<const VectorXd>* column_ratio = nullptr) {
  const auto t = static_cast<Eigen::Index>(innovations.size());
  const Eigen::Index n = d2_pairs.cols;
  PEDTRACK_CHECK(d2_pairs.rows() == t, "d2 must have one row per innovation (", t, "), got ",
                 d2_pairs.rows());
  PEDTRACK_CHECK(p_gate > 0.0 && p_gate < 1.0, "p_gate must be in (0, 1), got ", p_gate);
  const bool appearance = log_ratio.size() > 0;
  PEDTRACK_CHECK(!appearance || (log_ratio.rows() == t && log_ratio.cols() == n),
                 "log_ratio must have the shape of d2 (", t, ", ", n, "), got (",
                 log_ratio.rows(), ", ", log_ratio.cols(), ")");
  PEDTRACK_CHECK(pair_log_det == nullptr || (pair_log_det->rows() == t && pair_log_det->cols() == n),
                 "pair_log_det must have the shape of d2");
  PEDTRACK_CHECK(column_ratio == nullptr || column_ratio->size() == n,
                 "column_ratio must have one entry per column of d2 (", n, ")");
  const double log_p_gate = std::log(p_gate);
  const bool per_pair = pair_log_det != nullptr;
  g.reset(n);
  for (Eigen::Index j = 0; j < t; ++j) {
    const auto& inn = innovations[static_cast<std::size_t>(j)];
    const double c = 1.0 / (detail::two_pi_power_half<M>() * inn.sqrt_det * p_gate);
    const SparseRowView row = d2_pairs.row(j);
    for (int e = 0; e < row.size; ++e) {
      const int i = row.col[e];
      const double value = detail::gated_likelihood<M>(
          c, row.value[e], appearance ? log_ratio(j, i) : 0.0,
          per_pair ? (*pair_log_det)(j, i) : 0.0, per_pair, log_p_gate,
          column_ratio != nullptr ? (*column_ratio)(i) : 1.0);
      // (inf when |S_j| is near the smallest double: c_j overflows; JIPDA needs finite g)
      PEDTRACK_CHECK(value <= std::numeric_limits<double>::max(), "likelihood of track ", j,
                     " and measurement ", i, " must be finite, got ", value,
                     " (|S_j|^1/2 = ", inn.sqrt_det, ")");
      if (value > 0.0) g.push(i, value);
    }
    g.end_row();
  }
}

/// The pairs of a dense d2 inside the gate (d^2 <= gamma), as the `d2_pairs` of
/// gated_likelihood_pairs.
inline void gated_pairs_from_dense(const Eigen::Ref<const RowMatrixXd>& d2, double gate,
                                   SparseRows& out) {
  out.reset(d2.cols());
  for (Eigen::Index j = 0; j < d2.rows(); ++j) {
    for (Eigen::Index i = 0; i < d2.cols(); ++i)
      if (d2(j, i) <= gate) out.push(static_cast<int>(i), d2(j, i));
    out.end_row();
  }
}

/// g_ij (T x n) from the innovations, their squared distances d2 (T x n) and the gate gamma;
/// `log_ratio` (T x n, or empty) is added to log g_ij inside the gate. `pair_log_det` (T x n,
/// or nullptr) replaces log|S_j| by log|S_ij| (per-measurement noise,
/// pedtrack/association/measurement_covariance.hpp). Throws InvalidArgument on mismatched shapes or
/// a p_gate outside (0, 1).
template <int N, int M>
RowMatrixXd gated_likelihoods(const std::vector<Innovation<N, M>>& innovations,
                              const Eigen::Ref<const RowMatrixXd>& d2, double gate, double p_gate,
                              const Eigen::Ref<const RowMatrixXd>& log_ratio,
                              const RowMatrixXd* pair_log_det = nullptr) {
  RowMatrixXd g(d2.rows(), d2.cols());  // a d2 of the wrong shape is rejected, named, below
  gated_likelihoods_into(innovations, d2, gate, p_gate, log_ratio, pair_log_det, g);
  return g;
}

}  // namespace pedtrack
