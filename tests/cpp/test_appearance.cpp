// pedtrack/learning/appearance.hpp against independent oracles: long-double closed forms, numerical
// integration of the density, a derivative-free maximisation of the log-likelihood; and the
// tracker's contract that equal concentrations change nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/learning/appearance.hpp"
#include "pedtrack/runtime/tracker.hpp"

using namespace pedtrack;

namespace {

// Composite Simpson's rule of f on [-1, 1] with `intervals` (even) intervals.
template <typename F>
double simpson(F f, int intervals) {
  const double h = 2.0 / intervals;
  double sum = f(-1.0) + f(1.0);
  for (int k = 1; k < intervals; ++k) sum += (k % 2 ? 4.0 : 2.0) * f(-1.0 + k * h);
  return sum * h / 3.0;
}

// Inverse-CDF draw from p(s | k) = k e^{ks} / (2 sinh k): F(s) = (e^{k(s+1)} - 1) / (e^{2k} - 1),
// s = -1 + log1p(u (e^{2k} - 1)) / k (k > 0), written independently of the library's formulas.
double draw(double kappa, double u) {
  if (kappa == 0.0) return 2.0 * u - 1.0;
  return -1.0 + std::log1p(u * std::expm1(2.0 * kappa)) / kappa;
}

double log_likelihood(const std::vector<double>& s, double kappa) {
  long double total = 0.0L;
  for (const double v : s) {
    const long double k = kappa;
    total += k == 0.0L ? -std::log(2.0L) : k * v - std::log(2.0L * std::sinh(k) / k);
  }
  return static_cast<double>(total);
}

}  // namespace

TEST(Appearance, LogNormaliserMatchesLongDoubleClosedForm) {
  for (const double k :
       {1e-300, 1e-12, 1e-5, 0.01, 0.049, 0.05, 0.3, 1.0, 7.5, 40.0, 200.0, 700.0}) {
    const long double kl = k;
    const double expected = static_cast<double>(std::log(2.0L * std::sinh(kl) / kl));
    EXPECT_NEAR(appearance::log_normaliser(k), expected, 1e-14 * std::max(1.0, expected)) << k;
    EXPECT_EQ(appearance::log_normaliser(-k), appearance::log_normaliser(k));
  }
  EXPECT_EQ(appearance::log_normaliser(0.0), std::log(2.0));
  // No overflow where sinh itself overflows a double.
  EXPECT_NEAR(appearance::log_normaliser(1e6), 1e6 - std::log(1e6), 1e-9);
}

TEST(Appearance, DensityIntegratesToOneAndHasTheLangevinMeanAndVariance) {
  for (const double k : {-30.0, -1.0, 0.0, 1e-7, 0.02, 0.7, 5.0, 40.0, 200.0}) {
    auto p = [k](double s) { return std::exp(appearance::log_density(s, k)); };
    const int n = 400000;
    EXPECT_NEAR(simpson(p, n), 1.0, 1e-9) << k;
    const double mean = simpson([&](double s) { return s * p(s); }, n);
    EXPECT_NEAR(appearance::mean_similarity(k), mean, 1e-9) << k;
    const double var = simpson([&](double s) { return (s - mean) * (s - mean) * p(s); }, n);
    EXPECT_NEAR(appearance::similarity_variance(k), var, 1e-9) << k;
  }
}

TEST(Appearance, MeanSimilarityIsContinuousAcrossTheSeriesSwitch) {
  const double below = std::nextafter(0.05, 0.0);
  EXPECT_NEAR(appearance::mean_similarity(below), appearance::mean_similarity(0.05), 1e-14);
  // 3e-14: the series and the closed form round differently by compiler (1.4e-14 apart with
  // clang 14, the sanitizer build of scripts/test.sh), far below any jump at the switch.
  EXPECT_NEAR(appearance::similarity_variance(below), appearance::similarity_variance(0.05),
              3e-14);
  // L(k) = coth k - 1/k in long double away from the switch.
  for (const double k : {0.2, 1.0, 3.0, 30.0}) {
    const long double kl = k;
    EXPECT_NEAR(appearance::mean_similarity(k),
                static_cast<double>(1.0L / std::tanh(kl) - 1.0L / kl), 1e-15);
  }
}

TEST(Appearance, RatioIsTheQuotientOfDensities) {
  for (const double s : {-1.0, -0.3, 0.0, 0.5, 0.93, 1.0}) {
    const double direct = std::log(35.0 * std::exp(35.0 * s) / (2.0 * std::sinh(35.0))) -
                          std::log(2.0 * std::exp(2.0 * s) / (2.0 * std::sinh(2.0)));
    EXPECT_NEAR(appearance::log_likelihood_ratio(s, 35.0, 2.0), direct, 1e-12) << s;
    EXPECT_EQ(appearance::log_likelihood_ratio(s, 4.0, 4.0), 0.0);
  }
  // Rounding just outside [-1, 1] is clamped; further outside is an error.
  EXPECT_EQ(appearance::log_density(1.0 + 1e-9, 3.0), appearance::log_density(1.0, 3.0));
  EXPECT_THROW_MSG(appearance::log_density(1.5, 3.0), InvalidArgument,
                   "similarity must be in [-1, 1] (a cosine), got 1.5");
  EXPECT_THROW_MSG(appearance::log_likelihood_ratio(0.5, std::nan(""), 0.0), InvalidArgument,
                   "kappa_same must be finite, got nan");
}

TEST(Appearance, FitIsTheMaximumLikelihoodOnSamplesFromTheDensity) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const double kappa : {-4.0, 0.0, 0.3, 2.0, 12.0, 80.0}) {
    std::vector<double> s(4000);
    for (double& v : s) v = draw(std::abs(kappa), u(rng)) * (kappa < 0 ? -1.0 : 1.0);
    const Eigen::Map<const Eigen::VectorXd> view(s.data(), static_cast<Eigen::Index>(s.size()));
    const double fitted = appearance::fit_kappa(view);
    // Oracle: golden-section maximisation of the (concave) log-likelihood.
    double a = -300.0, b = 300.0;
    const double g = (std::sqrt(5.0) - 1.0) / 2.0;
    for (int it = 0; it < 200; ++it) {
      const double c = b - g * (b - a), d = a + g * (b - a);
      if (log_likelihood(s, c) > log_likelihood(s, d)) b = d; else a = c;
    }
    EXPECT_NEAR(fitted, 0.5 * (a + b), 1e-6 * std::max(1.0, std::abs(fitted))) << kappa;
    // Consistency: the estimate is near the truth (standard error ~ 1/sqrt(n Var)).
    const double se = 1.0 / std::sqrt(4000.0 * appearance::similarity_variance(kappa));
    EXPECT_NEAR(fitted, kappa, 5.0 * se) << kappa;
  }
}

TEST(Appearance, KappaFromMeanInvertsTheMeanOverAWideRange) {
  for (const double m : {-0.999999, -0.5, -1e-9, 1e-9, 1e-4, 0.2, 0.6, 0.9, 0.99, 0.999999,
                         1.0 - 1e-12}) {
    const double k = appearance::kappa_from_mean_similarity(m);
    EXPECT_NEAR(appearance::mean_similarity(k), m, 1e-14) << m;
  }
  EXPECT_EQ(appearance::kappa_from_mean_similarity(0.0), 0.0);
  EXPECT_THROW_MSG(appearance::kappa_from_mean_similarity(1.0), InvalidArgument,
                   "mean similarity must be in (-1, 1) for a finite kappa, got 1");
}

TEST(Appearance, FitRejectsBadSamples) {
  const Eigen::VectorXd empty(0);
  EXPECT_THROW_MSG(appearance::fit_kappa(empty), InvalidArgument,
                   "similarities must hold at least one sample, got 0");
  const Eigen::Vector3d outside(0.2, 1.2, 0.1);
  EXPECT_THROW_MSG(appearance::fit_kappa(outside), InvalidArgument,
                   "similarities[1] must be in [-1, 1] (a cosine), got 1.2");
  const Eigen::Vector2d ones(1.0, 1.0);
  EXPECT_THROW_MSG(appearance::fit_kappa(ones), InvalidArgument,
                   "similarities must not all be 1 (or all -1): the maximum-likelihood kappa is "
                   "infinite, got mean 1");
}

TEST(Appearance, MemoryUpdateIsTheExpectedMovingAverage) {
  RowMatrixXd e(2, 3);
  e << 1, 0, 0, 0, 1, 0;
  Eigen::RowVectorXd memory = Eigen::RowVector3d(0, 0, 1);
  const double m = 0.8;
  // A certain detection (B = 1): the GNN moving average of that detection.
  Eigen::RowVectorXd certain = memory;
  ASSERT_TRUE(appearance::update_memory(certain, e, Eigen::Vector2d(1.0, 0.0), m));
  EXPECT_EIGEN_NEAR(certain, (m * memory + (1 - m) * e.row(0)).normalized(), 1e-15);
  // Split between two detections, total B = 0.5: the expectation over the three events.
  Eigen::RowVectorXd split = memory;
  const Eigen::Vector2d beta(0.3, 0.2);
  ASSERT_TRUE(appearance::update_memory(split, e, beta, m));
  const Eigen::RowVectorXd expected = 0.5 * memory + 0.3 * (m * memory + (1 - m) * e.row(0)) +
                                      0.2 * (m * memory + (1 - m) * e.row(1));
  EXPECT_EIGEN_NEAR(split, expected.normalized(), 1e-15);
  // No detection: unchanged. No memory yet: the beta-weighted mean direction.
  Eigen::RowVectorXd kept = memory;
  EXPECT_FALSE(appearance::update_memory(kept, e, Eigen::Vector2d::Zero(), m));
  EXPECT_EQ(kept, memory);
  Eigen::RowVectorXd fresh;
  ASSERT_TRUE(appearance::update_memory(fresh, e, beta, m));
  EXPECT_EIGEN_NEAR(fresh, Eigen::RowVector3d(0.3, 0.2, 0).normalized(), 1e-15);
}

TEST(Appearance, ConfigValidation) {
  AppearanceConfig c;
  EXPECT_NO_THROW(c.validate());
  c.kappa_same = 250.0;
  EXPECT_THROW_MSG(c.validate(), InvalidArgument,
                   "appearance.kappa_same must be in [-200, 200], got 250");
  c = AppearanceConfig{};
  c.kappa_other = 3.0;
  EXPECT_THROW_MSG(c.validate(), InvalidArgument,
                   "appearance.kappa_same must be >= appearance.kappa_other (a detection of the "
                   "track's own target is at least as similar), got kappa_same = 0 and "
                   "kappa_other = 3");
  c = AppearanceConfig{};
  c.memory_momentum = 1.0;
  EXPECT_THROW_MSG(c.validate(), InvalidArgument,
                   "appearance.memory_momentum must be in [0, 1), got 1");
  TrackerConfig t;
  t.appearance.kappa_other = std::numeric_limits<double>::infinity();
  EXPECT_THROW_MSG(Tracker{t}, InvalidArgument,
                   "appearance.kappa_other must be in [-200, 200], got inf");
}

// Equal concentrations: rho = 1 exactly, so embeddings change nothing, bit for bit.
TEST(Appearance, EqualKappasReproduceTheKinematicTrackerExactly) {
  TrackerConfig config;
  config.surveillance_area = 900.0;
  config.appearance.kappa_same = 7.0;
  config.appearance.kappa_other = 7.0;
  Tracker with(config), without(config);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 30.0);
  const RowMatrixXd none(0, 0);
  for (int k = 0; k < 300; ++k) {
    const int n = 4 + static_cast<int>(uniform(rng) / 10.0);
    RowMatrixXd boxes(n, 4);
    RowMatrixXd emb(n, 8);
    for (int i = 0; i < n; ++i) {
      const double x = (i < 4 ? 5.0 * i + 0.03 * k : uniform(rng)) + 0.05 * noise(rng);
      const double y = 10.0 + 0.05 * noise(rng);
      boxes.row(i) << x - 0.25, y - 0.85, x + 0.25, y + 0.85;
      for (int d = 0; d < 8; ++d) emb(i, d) = noise(rng);
    }
    const VectorXd scores = VectorXd::Ones(n);
    const FrameResult a = with.step(FrameView{boxes, scores, emb, none, k * 0.04});
    const FrameResult b = without.step(FrameView{boxes, scores, none, none, k * 0.04});
    ASSERT_EQ(a.ids, b.ids) << k;
    ASSERT_EQ(a.boxes, b.boxes) << k;
    ASSERT_EQ(a.existence, b.existence) << k;
    ASSERT_EQ(a.detection, b.detection) << k;
    ASSERT_EQ(a.births, b.births) << k;
  }
}

// Two close tracks whose detections swap places: kinematics pair them by position, distinct
// embeddings by identity; the memories start as the birth detections' embeddings.
TEST(Appearance, DistinctEmbeddingsOverturnAnAmbiguousKinematicPairing) {
  RowMatrixXd emb(2, 3);
  emb << 1, 0, 0, 0, 1, 0;
  RowMatrixXd birth(2, 4), swapped(2, 4);
  birth << -0.25, 0.0, 0.25, 1.7, 0.05, 0.0, 0.55, 1.7;   // centres x = 0 and x = 0.3
  swapped << 0.05, 0.0, 0.55, 1.7, -0.25, 0.0, 0.25, 1.7;  // row 0 (embedding 1) at x = 0.3
  const VectorXd scores = VectorXd::Ones(2);
  const RowMatrixXd none(0, 0);
  for (const double kappa_same : {0.0, 20.0}) {
    TrackerConfig config;
    config.surveillance_area = 900.0;
    config.appearance.kappa_same = kappa_same;
    Tracker tracker(config);
    tracker.step(FrameView{birth, scores, emb, none, 0.0});
    ASSERT_EQ(tracker.tracks().size(), 2u);
    EXPECT_EIGEN_NEAR(tracker.tracks()[0].appearance.mean, emb.row(0), 0.0);
    const FrameResult r = tracker.step(FrameView{swapped, scores, emb, none, 0.04});
    ASSERT_EQ(r.ids, (std::vector<std::int64_t>{1, 2}));
    if (kappa_same == 0.0) {
      EXPECT_EQ(r.detection, (std::vector<std::int64_t>{1, 0})) << "kinematics: by position";
    } else {
      EXPECT_EQ(r.detection, (std::vector<std::int64_t>{0, 1})) << "appearance: by identity";
      EXPECT_GT(tracker.tracks()[0].appearance.mean(0), 0.99);
    }
    EXPECT_NEAR(tracker.tracks()[0].appearance.mean.norm(), 1.0, 1e-15);
  }
}
