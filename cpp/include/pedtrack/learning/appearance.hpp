#pragma once
// Appearance inside JIPDA: a likelihood ratio of the cosine similarity of correspondence
// embeddings, multiplied into the kinematic likelihood g_ij. The paper (Bicanic et al.,
// Sec. VII) names "integrating correspondence embeddings within JIPDA" as future work; this is
// one principled way to do it.
//
// Similarity model. s = e_j . e_i in [-1, 1] is the cosine similarity of track j's appearance
// memory e_j and detection i's embedding e_i (both unit norm). Its density given the pair's kind
// (the same target, or clutter / another target) is the normalised exponential on [-1, 1]
//
//     p(s | k) = k e^{k s} / (2 sinh k),    p(s | 0) = 1/2 (uniform),
//
// the law of mu . x for x von Mises-Fisher distributed on the unit sphere of R^3 with mean
// direction mu and concentration k (the cosine of a vMF_3 draw; Mardia and Jupp, "Directional
// Statistics", 2000, Sec. 9.3.2). k > 0 puts mass near s = 1; k < 0 near s = -1. In logs,
//
//     log p(s | k) = k s - A(k),    A(k) = log(2 sinh(k) / k),  A(0) = log 2,
//
// with A computed as log 2 + |k| + log(-expm1(-2|k|) / (2|k|)) (no overflow of sinh for large
// |k|, no cancellation for small |k|; A is even).
//
// Likelihood ratio (kappa_same >= kappa_other, AppearanceConfig):
//
//     rho(s) = p(s | kappa_same) / p(s | kappa_other),
//     log rho(s) = (kappa_same - kappa_other) s - A(kappa_same) + A(kappa_other).
//
// JIPDA treats a measurement as either the target's own (density g_ij) or clutter (density
// lambda) [eq:joint_event_prob]; with the similarity as a second, conditionally independent
// observation, the target term becomes g_ij p(s_ij | same) and the clutter term
// lambda p(s_ij | other), i.e. g_ij <- g_ij rho(s_ij) with lambda unchanged. kappa_same =
// kappa_other gives rho = 1 exactly (the paper's kinematic JIPDA). The tracker forms
// log g_ij + log rho(s_ij) and exponentiates once.
//
// Appearance memory of a JIPDA track (the posterior expectation, over the association events,
// of the moving-average update a GNN track would get; cf. the PDA state update):
//
//     e_j <- normalise((1 - (1 - m) B_j) e_j + (1 - m) sum_i beta_ij e_i),  B_j = sum_i beta_ij,
//
// when B_j > 0 (unchanged otherwise). When a detection is certain (B_j = 1) this is
// normalise(m e_j + (1 - m) sum_i beta_ij e_i / B_j); a likely miss moves the memory little. A
// newborn track's memory is its detection's embedding; a track without memory (born in a frame
// without embeddings) gets rho = 1 until its first update with embeddings.
//
// Fitting k. For samples s_1..s_n of one kind, the log-likelihood n (k mean(s) - A(k)) is
// concave (A''(k) = Var(s | k) > 0), and its maximiser solves
//
//     L(k) = A'(k) = coth(k) - 1/k = mean(s)          (L: the Langevin function, E[s | k])
//
// which has a unique root for mean(s) in (-1, 1) (L is odd and increasing from -1 to 1). Since
// 1 - 1/k < L(k) < k/3 for k > 0, the root of L(k) = m > 0 lies in [3m, 1/(1 - m)]; it is found
// by Newton's method safeguarded by bisection on that bracket, started at the approximation
// m (3 - m^2) / (1 - m^2) (Banerjee et al., "Clustering on the unit hypersphere using von
// Mises-Fisher distributions", JMLR 2005, with dimension 3). L(k) for |k| < 0.05 comes from its
// series k/3 - k^3/45 + 2 k^5/945 - k^7/4725 (relative truncation error < 3e-15).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

namespace appearance {

/// Similarities within this of [-1, 1] (rounding of normalised float embeddings) are clamped;
/// ones further outside are rejected by the checked functions.
inline constexpr double kSimilarityTolerance = 1e-6;

/// A(k) = log(2 sinh(k) / k), A(0) = log 2: the log-normaliser of p(s | k).
inline double log_normaliser(double kappa) {
  const double a = std::abs(kappa);
  if (a == 0.0) return std::log(2.0);
  // 2 sinh(a) / a = 2 e^a (1 - e^{-2a}) / (2a): the last factor is computed without
  // cancellation for small a and tends to 1 / (2a) for large a.
  return std::log(2.0) + a + std::log(-std::expm1(-2.0 * a) / (2.0 * a));
}

/// L(k) = coth(k) - 1/k = E[s | k] = A'(k), L(0) = 0.
inline double mean_similarity(double kappa) {
  const double a = std::abs(kappa);
  double l;
  if (a < 0.05) {
    const double a2 = a * a;
    l = a * (1.0 / 3.0 + a2 * (-1.0 / 45.0 + a2 * (2.0 / 945.0 - a2 / 4725.0)));
  } else {
    l = 1.0 / std::tanh(a) - 1.0 / a;
  }
  return std::copysign(l, kappa);
}

/// L'(k) = 1/k^2 - 1/sinh^2(k) = Var(s | k) > 0, L'(0) = 1/3.
inline double similarity_variance(double kappa) {
  const double a = std::abs(kappa);
  if (a < 0.05) {
    const double a2 = a * a;
    return 1.0 / 3.0 + a2 * (-1.0 / 15.0 + a2 * (2.0 / 189.0 - a2 / 675.0));
  }
  const double inv_sinh = a > 350.0 ? 0.0 : 1.0 / std::sinh(a);
  return 1.0 / (a * a) - inv_sinh * inv_sinh;
}

namespace detail {

/// log p(s | k) for s already in [-1, 1].
inline double log_density_unchecked(double s, double kappa) {
  return kappa * s - log_normaliser(kappa);
}

/// log rho(s) for s already in [-1, 1].
inline double log_ratio_unchecked(double s, double kappa_same, double kappa_other) {
  return (kappa_same - kappa_other) * s - log_normaliser(kappa_same) +
         log_normaliser(kappa_other);
}

/// s clamped into [-1, 1] after checking it is within kSimilarityTolerance of it.
inline double checked_similarity(double s) {
  PEDTRACK_CHECK(std::isfinite(s) && std::abs(s) <= 1.0 + kSimilarityTolerance,
                 "similarity must be in [-1, 1] (a cosine), got ", s);
  return std::clamp(s, -1.0, 1.0);
}

inline void check_kappa(const char* field, double kappa) {
  PEDTRACK_CHECK(std::isfinite(kappa), field, " must be finite, got ", kappa);
}

}  // namespace detail

/// log p(s | kappa); s in [-1, 1] (within kSimilarityTolerance).
inline double log_density(double s, double kappa) {
  detail::check_kappa("kappa", kappa);
  return detail::log_density_unchecked(detail::checked_similarity(s), kappa);
}

/// log rho(s) = log p(s | kappa_same) - log p(s | kappa_other).
inline double log_likelihood_ratio(double s, double kappa_same, double kappa_other) {
  detail::check_kappa("kappa_same", kappa_same);
  detail::check_kappa("kappa_other", kappa_other);
  return detail::log_ratio_unchecked(detail::checked_similarity(s), kappa_same, kappa_other);
}

/// The k with L(k) = mean_s, for mean_s in (-1, 1): safeguarded Newton on [3m, 1/(1 - m)].
inline double kappa_from_mean_similarity(double mean_s) {
  PEDTRACK_CHECK(std::isfinite(mean_s) && std::abs(mean_s) < 1.0,
                 "mean similarity must be in (-1, 1) for a finite kappa, got ", mean_s);
  const double m = std::abs(mean_s);
  if (m == 0.0) return 0.0;
  double lo = 3.0 * m;
  double hi = 1.0 / (1.0 - m);
  double k = std::clamp(m * (3.0 - m * m) / (1.0 - m * m), lo, hi);
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double f = mean_similarity(k) - m;
    if (f == 0.0) break;
    if (f < 0.0) {
      lo = k;
    } else {
      hi = k;
    }
    double next = k - f / similarity_variance(k);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const bool converged = std::abs(next - k) <= 4.0 * std::numeric_limits<double>::epsilon() * k;
    k = next;
    if (converged || hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * hi) break;
  }
  return std::copysign(k, mean_s);
}

/// Maximum-likelihood k of p(s | k) from samples of s (each in [-1, 1]; at least one; not all
/// equal to 1, nor all to -1, where the maximum is at infinity).
inline double fit_kappa(const Eigen::Ref<const Eigen::VectorXd>& similarities) {
  const Eigen::Index n = similarities.size();
  PEDTRACK_CHECK(n >= 1, "similarities must hold at least one sample, got ", n);
  double sum = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double s = similarities(i);
    PEDTRACK_CHECK(std::isfinite(s) && std::abs(s) <= 1.0 + kSimilarityTolerance,
                   "similarities[", i, "] must be in [-1, 1] (a cosine), got ", s);
    sum += std::clamp(s, -1.0, 1.0);
  }
  const double mean = sum / static_cast<double>(n);
  PEDTRACK_CHECK(std::abs(mean) < 1.0,
                 "similarities must not all be 1 (or all -1): the maximum-likelihood kappa is "
                 "infinite, got mean ",
                 mean);
  return kappa_from_mean_similarity(mean);
}

/// The JIPDA memory update (see the header comment). `memory` is unit norm or empty (no memory
/// yet: it becomes the beta-weighted mean direction). `embeddings` are unit-norm rows; `beta`
/// the track's beta_ij, i = 1..n. Returns false (memory unchanged) when sum_i beta_ij = 0.
inline bool update_memory(Eigen::RowVectorXd& memory,
                          const Eigen::Ref<const RowMatrixXd>& embeddings,
                          const Eigen::Ref<const Eigen::VectorXd>& beta, double momentum) {
  const double b = beta.sum();
  if (!(b > 0.0)) return false;
  const Eigen::RowVectorXd weighted = beta.transpose() * embeddings;
  Eigen::RowVectorXd next = memory.size() == 0
                                ? weighted
                                : Eigen::RowVectorXd((1.0 - (1.0 - momentum) * b) * memory +
                                                     (1.0 - momentum) * weighted);
  const double norm = next.norm();
  if (!(norm > 0.0)) return false;  // opposite embeddings cancelled exactly: keep the memory
  memory = next / norm;
  return true;
}

}  // namespace appearance

}  // namespace pedtrack
