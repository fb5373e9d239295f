#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/association/gating.hpp"
#include "pedtrack/filter/kalman.hpp"

using namespace pedtrack;

namespace {

double rel_err(double a, double b) { return std::abs(a - b) / std::abs(b); }

// Probability grid: both tails down to 1e-10 and 1e-12, and the bulk.
std::vector<double> probability_grid() {
  std::vector<double> ps;
  for (int e = -10; e <= -1; ++e) {
    ps.push_back(std::pow(10.0, e));
    ps.push_back(3.0 * std::pow(10.0, e));
  }
  for (int k = 1; k < 20; ++k) ps.push_back(0.05 * k);
  for (int e = -12; e <= -2; ++e) {
    ps.push_back(1.0 - std::pow(10.0, e));
    ps.push_back(1.0 - 3.0 * std::pow(10.0, e));
  }
  return ps;
}

}  // namespace

// Published chi-square table values (e.g. Abramowitz & Stegun Table 26.8, NIST/SEMATECH
// e-Handbook 1.3.6.7.4), quoted to more digits.
TEST(Gating, QuantileMatchesTableValues) {
  struct Row {
    double p;
    int dof;
    double x;
  };
  const Row table[] = {
      {0.95, 1, 3.841458820694124},  {0.99, 1, 6.634896601021214},
      {0.95, 2, 5.991464547107979},  {0.99, 2, 9.21034037197618},
      {0.999, 2, 13.815510557964274}, {0.95, 3, 7.814727903251178},
      {0.99, 3, 11.344866730144373}, {0.95, 4, 9.487729036781154},
      {0.99, 4, 13.276704135987622}, {0.95, 5, 11.070497693516351},
      {0.99, 5, 15.08627246938899},  {0.95, 10, 18.307038053275146},
      {0.99, 10, 23.209251158954356},
  };
  for (const auto& row : table) {
    EXPECT_LT(rel_err(chi2_quantile(row.p, row.dof), row.x), 1e-12)
        << "p = " << row.p << ", dof = " << row.dof;
    EXPECT_LT(rel_err(gate_threshold(row.p, row.dof), row.x), 1e-12);
  }
}

// dof = 2 has the closed form F(x) = 1 - exp(-x/2), so x = -2 log(1 - p).
TEST(Gating, QuantileMatchesClosedFormForTwoDof) {
  for (const double p : probability_grid()) {
    EXPECT_LT(rel_err(chi2_quantile(p, 2), -2.0 * std::log1p(-p)), 1e-13) << "p = " << p;
  }
}

// Closed forms of the CDF: dof 1 via erf/erfc, even dof via the Poisson sum
// Q(k/2, x/2) = exp(-x/2) sum_{n < k/2} (x/2)^n / n!.
TEST(Gating, CdfMatchesClosedForms) {
  for (double x = 1e-6; x < 400.0; x *= 1.7) {
    const double s = std::sqrt(0.5 * x);
    EXPECT_LT(rel_err(chi2_cdf(x, 1), std::erf(s)), 1e-13) << "x = " << x;
    if (std::erfc(s) > 1e-300) {
      EXPECT_LT(rel_err(detail::regularized_gamma_q(0.5, 0.5 * x), std::erfc(s)), 1e-12)
          << "x = " << x;
    }
    const double y = 0.5 * x;
    EXPECT_LT(rel_err(chi2_cdf(x, 2), -std::expm1(-y)), 1e-13) << "x = " << x;
    for (const int dof : {4, 6, 10, 20}) {
      double term = 1.0;
      double sum = 1.0;
      for (int n = 1; n < dof / 2; ++n) {
        term *= y / n;
        sum += term;
      }
      const double q = std::exp(-y) * sum;
      if (q > 1e-300) {
        EXPECT_LT(rel_err(detail::regularized_gamma_q(0.5 * dof, y), q), 1e-12)
            << "x = " << x << ", dof = " << dof;
      }
    }
  }
  EXPECT_EQ(chi2_cdf(0.0, 3), 0.0);
  EXPECT_EQ(chi2_cdf(-1.0, 3), 0.0);
  EXPECT_EQ(chi2_cdf(std::numeric_limits<double>::infinity(), 3), 1.0);
}

// The quantile inverts the CDF on the tail that holds the smaller probability.
TEST(Gating, QuantileRoundTripsThroughCdf) {
  for (int dof = 1; dof <= 100; ++dof) {
    for (const double p : probability_grid()) {
      const double x = chi2_quantile(p, dof);
      if (p <= 0.5) {
        EXPECT_LT(rel_err(chi2_cdf(x, dof), p), 1e-12) << "p = " << p << ", dof = " << dof;
      } else {
        EXPECT_LT(rel_err(detail::regularized_gamma_q(0.5 * dof, 0.5 * x), 1.0 - p), 1e-12)
            << "p = " << p << ", dof = " << dof;
      }
    }
  }
}

TEST(Gating, QuantileIsMonotone) {
  const auto ps = probability_grid();
  std::vector<double> sorted = ps;
  std::sort(sorted.begin(), sorted.end());
  // Drop near-duplicates (0.1 appears as 1e-1 and as 2 * 0.05).
  sorted.erase(std::unique(sorted.begin(), sorted.end(),
                           [](double a, double b) { return b - a < 1e-9 * b; }),
               sorted.end());
  for (int dof = 1; dof <= 100; dof += 3) {
    for (std::size_t k = 1; k < sorted.size(); ++k) {
      EXPECT_LT(chi2_quantile(sorted[k - 1], dof), chi2_quantile(sorted[k], dof))
          << "dof = " << dof << ", p = " << sorted[k];
    }
  }
  for (const double p : ps) {
    for (int dof = 2; dof <= 100; ++dof) {
      EXPECT_LT(chi2_quantile(p, dof - 1), chi2_quantile(p, dof)) << "p = " << p;
    }
  }
}

TEST(Gating, ErrorMessagesNameArgumentAndValue) {
  EXPECT_THROW_MSG(chi2_quantile(1.5, 2), InvalidArgument, "p must be in (0, 1), got 1.5");
  EXPECT_THROW_MSG(chi2_quantile(0.0, 2), InvalidArgument, "p must be in (0, 1), got 0");
  EXPECT_THROW_MSG(chi2_quantile(1.0, 2), InvalidArgument, "p must be in (0, 1), got 1");
  EXPECT_THROW_MSG(chi2_quantile(std::nan(""), 2), InvalidArgument,
                   "p must be in (0, 1), got nan");
  EXPECT_THROW_MSG(chi2_quantile(0.5, 0), InvalidArgument, "dof must be >= 1, got 0");
  EXPECT_THROW_MSG(chi2_cdf(1.0, -3), InvalidArgument, "dof must be >= 1, got -3");
  EXPECT_THROW_MSG(chi2_cdf(std::nan(""), 2), InvalidArgument, "x must not be nan, got nan");
  EXPECT_THROW_MSG(gate_threshold(1.5, 2), InvalidArgument, "p_gate must be in (0, 1), got 1.5");
  EXPECT_THROW_MSG(gate_threshold(0.99, 0), InvalidArgument,
                   "measurement_dim must be >= 1, got 0");
  const RowMatrixXd d2 = RowMatrixXd::Zero(2, 3);
  EXPECT_THROW_MSG(validation_matrix(d2, -1.0), InvalidArgument, "threshold must be >= 0, got -1");
}

namespace {

template <int N, int M>
Innovation<N, M> random_innovation(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Gaussian<N> g;
  for (int i = 0; i < N; ++i) g.mean(i) = 5.0 * normal(rng);
  Matrix<N, N> a;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) a(i, j) = normal(rng);
  g.covariance = a * a.transpose() + 0.1 * Covariance<N>::Identity();
  MeasurementMatrix<M, N> h = MeasurementMatrix<M, N>::Zero();
  for (int i = 0; i < M; ++i) h(i, i) = 1.0;
  const Covariance<M> r = 0.05 * Covariance<M>::Identity();
  return innovate<N, M>(g, h, r);
}

}  // namespace

// Oracle: d^2 = nu^T S^{-1} nu with the explicit 2 x 2 inverse S^{-1} = adj(S) / det(S).
TEST(Gating, MahalanobisMatrixMatchesDirectComputation2D) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::vector<Innovation<4, 2>> innovations;
  for (int t = 0; t < 5; ++t) innovations.push_back(random_innovation<4, 2>(rng));
  RowMatrixXd z(7, 2);
  for (int i = 0; i < 7; ++i)
    for (int c = 0; c < 2; ++c) z(i, c) = 5.0 * normal(rng);
  const RowMatrixXd d2 = squared_mahalanobis_matrix(innovations, z);
  ASSERT_EQ(d2.rows(), 5);
  ASSERT_EQ(d2.cols(), 7);
  for (int t = 0; t < 5; ++t) {
    const auto& s = innovations[static_cast<std::size_t>(t)].covariance;
    const double det = s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0);
    for (int i = 0; i < 7; ++i) {
      const double a = z(i, 0) - innovations[static_cast<std::size_t>(t)].predicted_measurement(0);
      const double b = z(i, 1) - innovations[static_cast<std::size_t>(t)].predicted_measurement(1);
      const double expected =
          (s(1, 1) * a * a - (s(0, 1) + s(1, 0)) * a * b + s(0, 0) * b * b) / det;
      EXPECT_NEAR(d2(t, i), expected, 1e-10 * (1.0 + expected)) << "t = " << t << ", i = " << i;
    }
  }
}

// Oracle for M = 3: a full-pivot LU solve of S y = nu, d^2 = nu^T y.
TEST(Gating, MahalanobisMatrixMatchesDirectComputation3D) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  std::vector<Innovation<6, 3>> innovations;
  for (int t = 0; t < 4; ++t) innovations.push_back(random_innovation<6, 3>(rng));
  RowMatrixXd z(5, 3);
  for (int i = 0; i < 5; ++i)
    for (int c = 0; c < 3; ++c) z(i, c) = 3.0 * normal(rng);
  const RowMatrixXd d2 = squared_mahalanobis_matrix(innovations, z);
  for (int t = 0; t < 4; ++t) {
    const auto& inn = innovations[static_cast<std::size_t>(t)];
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(inn.covariance);
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector3d nu = z.row(i).transpose() - inn.predicted_measurement;
      const double expected = nu.dot(lu.solve(nu));
      EXPECT_NEAR(d2(t, i), expected, 1e-10 * (1.0 + expected));
    }
  }
}

TEST(Gating, MahalanobisMatrixShapesAndErrors) {
  std::mt19937 rng(3);
  std::vector<Innovation<4, 2>> none;
  const RowMatrixXd z = RowMatrixXd::Zero(3, 2);
  EXPECT_EQ(squared_mahalanobis_matrix(none, z).rows(), 0);
  EXPECT_EQ(squared_mahalanobis_matrix(none, z).cols(), 3);
  std::vector<Innovation<4, 2>> two{random_innovation<4, 2>(rng), random_innovation<4, 2>(rng)};
  const RowMatrixXd empty(0, 2);
  EXPECT_EQ(squared_mahalanobis_matrix(two, empty).rows(), 2);
  EXPECT_EQ(squared_mahalanobis_matrix(two, empty).cols(), 0);
  const RowMatrixXd wrong = RowMatrixXd::Zero(3, 3);
  EXPECT_THROW_MSG(squared_mahalanobis_matrix(two, wrong), InvalidArgument,
                   "measurements must have 2 columns, got 3");
  RowMatrixXd bad = RowMatrixXd::Zero(3, 2);
  bad(1, 1) = std::nan("");
  EXPECT_THROW_MSG(squared_mahalanobis_matrix(two, bad), InvalidArgument,
                   "measurements[1, 1] must be finite, got nan");
}

// A measurement drawn from N(z^, S) falls inside the gate with probability P_G.
TEST(Gating, GateHoldsPGOfTrueMeasurements) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  std::vector<Innovation<4, 2>> one{random_innovation<4, 2>(rng)};
  const auto& inn = one[0];
  const int n = 20000;
  RowMatrixXd z(n, 2);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d w(normal(rng), normal(rng));
    z.row(i) = (inn.predicted_measurement + inn.factor.matrixL() * w).transpose();
  }
  const double p_gate = 0.9;
  const RowMatrixXb inside = validation_matrix(squared_mahalanobis_matrix(one, z),
                                               gate_threshold(p_gate, 2));
  const double fraction = static_cast<double>(inside.count()) / n;
  // Binomial standard deviation sqrt(0.9 * 0.1 / 20000) ~ 0.0021: allow 5 sigma.
  EXPECT_NEAR(fraction, p_gate, 0.011);
}

TEST(Gating, ValidationMatrixComparesWithThreshold) {
  RowMatrixXd d2(2, 3);
  d2 << 0.0, 1.0, 2.0, std::nan(""), 3.0, std::numeric_limits<double>::infinity();
  const RowMatrixXb v = validation_matrix(d2, 2.0);
  RowMatrixXb expected(2, 3);
  expected << true, true, true, false, false, false;
  EXPECT_EQ(v, expected);
  const RowMatrixXb all = validation_matrix(d2, std::numeric_limits<double>::infinity());
  EXPECT_EQ(all.count(), 5);
}
