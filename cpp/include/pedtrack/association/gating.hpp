#pragma once
// Measurement validation (gating) by the chi-square quantile of the gating probability P_G.
//
// The innovation nu_ij = z_i - z^_j of a measurement z_i against target j is N(0, S_j) when z_i
// originates from j, so its squared Mahalanobis distance
//     d^2_ij = nu_ij^T S_j^{-1} nu_ij = |L_j^{-1} nu_ij|^2        (S_j = L_j L_j^T, factored once)
// is chi-square distributed with M = dim(z) degrees of freedom. The validation gate of target j
// is the ellipsoid {z : d^2 <= gamma} with gamma chosen so that the true measurement falls inside
// it with probability P_G (Bar-Shalom & Fortmann 1975), which is why the paper's likelihood is
// g_ij = P_G^{-1} N(z_i; z^_j, S_j) inside the gate and 0 outside:
//     P(d^2 <= gamma) = F_chi2(gamma; M) = P_G,    gamma = F_chi2^{-1}(P_G; M).
//
// Chi-square CDF: F_chi2(x; k) = P(k/2, x/2) with the regularised lower incomplete gamma
//     P(a, y) = gamma(a, y) / Gamma(a),   Q(a, y) = 1 - P(a, y)
// evaluated (Numerical Recipes 3rd ed., Sec. 6.2; Abramowitz & Stegun 6.5.29 and 6.5.31) by
//   * the series   P(a, y) = y^a e^{-y} / Gamma(a) * sum_{n>=0} y^n / (a (a+1) ... (a+n))
//     for y < a + 1, and
//   * the continued fraction
//         Q(a, y) = y^a e^{-y} / Gamma(a) * 1 / (y + 1 - a - 1 (1 - a) / (y + 3 - a - ...))
//     (modified Lentz) for y >= a + 1,
// each on the side where it converges fast, so that the smaller of P and Q is always computed
// directly (no cancellation in 1 - P). The prefactor is exp(a log y - y - log Gamma(a)).
//
// Quantile: x = F^{-1}(p; k) solves P(k/2, x/2) = p for p <= 1/2 and Q(k/2, x/2) = 1 - p for
// p > 1/2 (1 - p is exact there), starting from
//   * Wilson-Hilferty (1931): x0 = k (1 - 2/(9k) + z sqrt(2/(9k)))^3, z = Phi^{-1}(p) from
//     Abramowitz & Stegun 26.2.23, or
//   * the small-x limit P(a, y) ~ y^a / Gamma(a + 1), x0 = 2 (p Gamma(a + 1))^{1/a}, when
//     k < -1.24 log p (the switch of Best & Roberts, AS 91),
// then Halley steps on f(x) = P(k/2, x/2) - p with f' = chi-square density
//     f'(x) = x^{k/2-1} e^{-x/2} / (2^{k/2} Gamma(k/2)),   f''/f' = (k/2 - 1)/x - 1/2,
// safeguarded by a bracket [lo, hi] that every evaluation narrows: a step that leaves the bracket
// is replaced by bisection (geometric while the bracket spans decades). Accuracy: a few 1e-15
// relative for k in 1..100 and p in [1e-10, 1 - 1e-12] (worst 5e-15 against a 35-digit mpmath
// reference on a 100 x 29 grid); the tests check closed forms, tables, round trips and SciPy.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "pedtrack/errors.hpp"
#include "pedtrack/filter/kalman.hpp"
#include "pedtrack/interrupt.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

namespace detail {

/// exp(a log y - y - log Gamma(a)): the common prefactor of the series and the fraction.
inline double gamma_prefactor(double a, double y) {
  return std::exp(a * std::log(y) - y - std::lgamma(a));
}

/// P(a, y) by its series; converges quickly for y < a + 1.
inline double gamma_p_series(double a, double y) {
  constexpr int kMaxTerms = 100000;
  double denominator = a;
  double term = 1.0 / a;
  double sum = term;
  for (int n = 0; n < kMaxTerms; ++n) {
    denominator += 1.0;
    term *= y / denominator;
    sum += term;
    if (std::abs(term) < std::abs(sum) * std::numeric_limits<double>::epsilon()) break;
  }
  return sum * gamma_prefactor(a, y);
}

/// Q(a, y) by its continued fraction (modified Lentz); converges quickly for y >= a + 1.
inline double gamma_q_fraction(double a, double y) {
  constexpr int kMaxTerms = 100000;
  constexpr double kTiny = 1e-300;
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  double b = y + 1.0 - a;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  for (int n = 1; n <= kMaxTerms; ++n) {
    const double an = -n * (n - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < kEps) break;
  }
  return h * gamma_prefactor(a, y);
}

/// Regularised lower incomplete gamma P(a, y), a > 0, y >= 0.
inline double regularized_gamma_p(double a, double y) {
  if (y <= 0.0) return 0.0;
  if (std::isinf(y)) return 1.0;
  return y < a + 1.0 ? gamma_p_series(a, y) : 1.0 - gamma_q_fraction(a, y);
}

/// Regularised upper incomplete gamma Q(a, y) = 1 - P(a, y), a > 0, y >= 0.
inline double regularized_gamma_q(double a, double y) {
  if (y <= 0.0) return 1.0;
  if (std::isinf(y)) return 0.0;
  return y < a + 1.0 ? 1.0 - gamma_p_series(a, y) : gamma_q_fraction(a, y);
}

/// Chi-square density f(x; k), x > 0.
inline double chi2_density(double x, int dof) {
  const double a = 0.5 * dof;
  return std::exp((a - 1.0) * std::log(x) - 0.5 * x - a * std::log(2.0) - std::lgamma(a));
}

/// Standard normal quantile to about 4.5e-4 absolute (Abramowitz & Stegun 26.2.23); only a
/// starting value for the chi-square inversion.
inline double normal_quantile_rough(double p) {
  const double tail = p < 0.5 ? p : 1.0 - p;
  const double t = std::sqrt(-2.0 * std::log(tail));
  const double z = t - (2.515517 + t * (0.802853 + t * 0.010328)) /
                           (1.0 + t * (1.432788 + t * (0.189269 + t * 0.001308)));
  return p < 0.5 ? -z : z;
}

/// Starting value of the chi-square quantile (see the header comment).
inline double chi2_quantile_start(double p, int dof) {
  const double k = dof;
  const double a = 0.5 * k;
  const double small = 2.0 * std::exp((std::log(p) + std::lgamma(a + 1.0)) / a);
  if (k < -1.24 * std::log(p)) return small;
  const double c = 2.0 / (9.0 * k);
  const double base = 1.0 - c + normal_quantile_rough(p) * std::sqrt(c);
  const double wh = k * base * base * base;
  return wh > 0.0 ? wh : small;
}

inline void check_dof(int dof) { PEDTRACK_CHECK(dof >= 1, "dof must be >= 1, got ", dof); }

}  // namespace detail

/// Chi-square CDF F(x; dof) = P(dof/2, x/2); 0 for x <= 0, 1 for x = +inf.
/// Throws InvalidArgument for dof < 1 or x = NaN.
inline double chi2_cdf(double x, int dof) {
  detail::check_dof(dof);
  PEDTRACK_CHECK(!std::isnan(x), "x must not be nan, got ", x);
  return detail::regularized_gamma_p(0.5 * dof, 0.5 * x);
}

/// Inverse chi-square CDF: the x with F(x; dof) = p. Throws InvalidArgument unless p in (0, 1)
/// and dof >= 1. Accurate to a few 1e-15 relative for dof <= 100, p in [1e-10, 1 - 1e-12].
inline double chi2_quantile(double p, int dof) {
  PEDTRACK_CHECK(p > 0.0 && p < 1.0, "p must be in (0, 1), got ", p);
  detail::check_dof(dof);
  const double a = 0.5 * dof;
  // Solve on the tail that holds the smaller probability, where it is computed without
  // cancellation: g(x) = P(a, x/2) - p increasing, or g(x) = q - Q(a, x/2) increasing.
  const bool upper = p > 0.5;
  const double q = 1.0 - p;  // exact for p > 1/2 (Sterbenz)
  auto residual = [&](double x) {
    return upper ? q - detail::regularized_gamma_q(a, 0.5 * x)
                 : detail::regularized_gamma_p(a, 0.5 * x) - p;
  };

  double lo = 0.0;
  double hi = std::numeric_limits<double>::infinity();
  double x = detail::chi2_quantile_start(p, dof);
  constexpr int kMaxIterations = 200;
  constexpr double kRelTol = 4.0 * std::numeric_limits<double>::epsilon();
  for (int it = 0; it < kMaxIterations; ++it) {
    const double g = residual(x);
    if (g == 0.0) return x;
    if (g < 0.0) {
      lo = x;
    } else {
      hi = x;
    }
    // Halley step: dx = -g / g' / (1 - g g'' / (2 g'^2)), g''/g' = (a - 1)/x - 1/2.
    const double density = detail::chi2_density(x, dof);
    double next;
    if (density > 0.0 && std::isfinite(density)) {
      const double newton = g / density;
      const double curvature = (a - 1.0) / x - 0.5;
      const double denom = 1.0 - 0.5 * newton * curvature;
      const double step = denom > 0.5 ? newton / denom : newton;  // fall back to Newton
      next = x - step;
    } else {
      next = std::numeric_limits<double>::quiet_NaN();
    }
    if (!(next > lo && next < hi)) {
      // Outside the bracket: bisect, geometrically while it spans decades, or expand it.
      if (std::isinf(hi)) {
        next = 2.0 * x;
      } else if (lo == 0.0) {
        next = 0.5 * x;
      } else {
        next = hi / lo > 4.0 ? std::sqrt(lo * hi) : 0.5 * (lo + hi);
      }
    }
    if (std::abs(next - x) <= kRelTol * x ||
        (std::isfinite(hi) && hi - lo <= kRelTol * hi)) {
      return next;
    }
    x = next;
  }
  return x;
}

/// Gate threshold gamma with P(d^2 <= gamma) = P_G for an M-dimensional measurement.
/// Throws InvalidArgument unless p_gate in (0, 1) and measurement_dim >= 1.
inline double gate_threshold(double p_gate, int measurement_dim) {
  PEDTRACK_CHECK(p_gate > 0.0 && p_gate < 1.0, "p_gate must be in (0, 1), got ", p_gate);
  PEDTRACK_CHECK(measurement_dim >= 1, "measurement_dim must be >= 1, got ", measurement_dim);
  return chi2_quantile(p_gate, measurement_dim);
}

/// d^2_ij for every target j (row) and measurement i (column): result T x count with
/// d2(j, i) = (z_i - z^_j)^T S_j^{-1} (z_i - z^_j), reusing each innovation's Cholesky factor.
/// Throws InvalidArgument unless `measurements` has M columns and finite entries.
template <int M>
void check_measurements(const Eigen::Ref<const RowMatrixXd>& measurements) {
  PEDTRACK_CHECK(measurements.cols() == M, "measurements must have ", M, " columns, got ",
                 measurements.cols());
  const Eigen::Index count = measurements.rows();
  for (Eigen::Index i = 0; i < count; ++i) {
    for (Eigen::Index c = 0; c < M; ++c) {
      PEDTRACK_CHECK(std::isfinite(measurements(i, c)), "measurements[", i, ", ", c,
                     "] must be finite, got ", measurements(i, c));
    }
  }
}

/// `measurements` is count x M (one measurement per row). Throws InvalidArgument on a column
/// count other than M or a non-finite measurement.
template <int N, int M>
RowMatrixXd squared_mahalanobis_matrix(const std::vector<Innovation<N, M>>& innovations,
                                       const Eigen::Ref<const RowMatrixXd>& measurements,
                                       const Interrupt* interrupt = nullptr) {
  check_measurements<M>(measurements);
  const Eigen::Index count = measurements.rows();
  const auto targets = static_cast<Eigen::Index>(innovations.size());
  RowMatrixXd d2(targets, count);
  // One fixed-size triangular solve per pair: the same arithmetic as mahalanobis_squared (so a
  // gate decision never depends on which of the two computed it), and for M = 2 as fast as a
  // blocked solve over all measurements.
  for (Eigen::Index j = 0; j < targets; ++j) {
    const auto& inn = innovations[static_cast<std::size_t>(j)];
    if (interrupt != nullptr) interrupt->poll();
    for (Eigen::Index i = 0; i < count; ++i)
      d2(j, i) = mahalanobis_squared(inn, Vector<M>(measurements.row(i).transpose()));
  }
  return d2;
}

/// The validation matrix: entry (j, i) is true when measurement i lies in the gate of target j,
/// i.e. d2(j, i) <= threshold (NaN distances are outside). Throws InvalidArgument for a negative
/// or NaN threshold.
inline RowMatrixXb validation_matrix(const Eigen::Ref<const RowMatrixXd>& d2, double threshold) {
  PEDTRACK_CHECK(threshold >= 0.0, "threshold must be >= 0, got ", threshold);
  return (d2.array() <= threshold).matrix();
}

}  // namespace pedtrack
