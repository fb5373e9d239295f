// Kalman predict/update against hand-derived closed forms of the CV model, and numerical health
// over long random runs.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "eigen_matchers.hpp"
#include "pedtrack/filter/kalman.hpp"
#include "pedtrack/filter/motion.hpp"

using namespace pedtrack;

namespace {

// Per-axis closed forms. The CV model decouples into two identical [p, v] blocks.
// Predict over dt with white acceleration q = sigma_q^2 from P = [[a, b], [b, c]]:
//   a' = a + 2 dt b + dt^2 c + q dt^4 / 4,  b' = b + dt c + q dt^3 / 2,  c' = c + q dt^2
// Update with a position measurement of variance r, S = a + r:
//   a+ = a r / S,  b+ = b r / S,  c+ = c - b^2 / S,  p+ = p + a nu / S,  v+ = v + b nu / S

StateGaussian axis_prior(double a, double b, double c) {
  StateGaussian g;
  g.mean << 1.0, 2.0, -3.0, 0.5;
  g.covariance.setZero();
  for (const int p : {state::kX, state::kY}) {
    g.covariance(p, p) = a;
    g.covariance(p, p + 1) = b;
    g.covariance(p + 1, p) = b;
    g.covariance(p + 1, p + 1) = c;
  }
  return g;
}

}  // namespace

TEST(Kalman, PredictMatchesClosedForm) {
  const double a = 2.0, b = 0.3, c = 0.7, dt = 0.4, sigma_q = 0.836;
  const double q = sigma_q * sigma_q;
  const auto prior = axis_prior(a, b, c);
  const auto out = predict<kStateDim>(prior, cv_transition(dt), cv_process_noise(sigma_q, dt));
  EXPECT_NEAR(out.mean(state::kX), 1.0 + dt * 2.0, 1e-14);
  EXPECT_NEAR(out.mean(state::kVx), 2.0, 1e-14);
  EXPECT_NEAR(out.mean(state::kY), -3.0 + dt * 0.5, 1e-14);
  EXPECT_NEAR(out.mean(state::kVy), 0.5, 1e-14);
  const auto expected = axis_prior(a + 2 * dt * b + dt * dt * c + q * std::pow(dt, 4) / 4,
                                   b + dt * c + q * std::pow(dt, 3) / 2, c + q * dt * dt);
  EXPECT_EIGEN_NEAR(out.covariance, expected.covariance, 1e-13);
}

TEST(Kalman, UpdateMatchesClosedForm) {
  const double a = 2.0, b = 0.3, c = 0.7, r = 0.141 * 0.141;
  const auto prior = axis_prior(a, b, c);
  const auto h = position_measurement_matrix();
  const auto rr = position_measurement_noise(0.141);
  const auto inn = innovate<kStateDim, kMeasurementDim>(prior, h, rr);
  const Measurement z(1.5, -2.0);
  const auto out = update<kStateDim, kMeasurementDim>(prior, inn, h, rr, z);
  const double s = a + r;
  const double nux = 0.5, nuy = 1.0;
  EXPECT_NEAR(out.posterior.mean(state::kX), 1.0 + a * nux / s, 1e-13);
  EXPECT_NEAR(out.posterior.mean(state::kVx), 2.0 + b * nux / s, 1e-13);
  EXPECT_NEAR(out.posterior.mean(state::kY), -3.0 + a * nuy / s, 1e-13);
  EXPECT_NEAR(out.posterior.mean(state::kVy), 0.5 + b * nuy / s, 1e-13);
  const auto expected = axis_prior(a * r / s, b * r / s, c - b * b / s);
  EXPECT_EIGEN_NEAR(out.posterior.covariance, expected.covariance, 1e-13);
  // d^2 = (nux^2 + nuy^2) / s, log N = -(2 log 2pi + 2 log s + d^2) / 2
  const double d2 = (nux * nux + nuy * nuy) / s;
  EXPECT_NEAR(out.mahalanobis2, d2, 1e-12);
  EXPECT_NEAR(inn.log_det, 2.0 * std::log(s), 1e-12);
  EXPECT_NEAR(out.log_likelihood, -0.5 * (2.0 * std::log(2.0 * M_PI) + 2.0 * std::log(s) + d2),
              1e-12);
  EXPECT_NEAR(log_likelihood(inn, z), out.log_likelihood, 1e-14);
  EXPECT_EIGEN_NEAR(out.residual, Measurement(nux, nuy), 1e-15);
}

TEST(Kalman, CovarianceStaysSymmetricPositiveDefiniteOverManySteps) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> dt_dist(0.0, 2.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::bernoulli_distribution detected(0.8);
  const auto h = position_measurement_matrix();
  const auto r = position_measurement_noise(0.141);
  StateGaussian g;
  g.covariance = StateCovariance::Identity() * 100.0;
  double min_eigen = 1e300;
  for (int step = 0; step < 100000; ++step) {
    const double dt = dt_dist(rng);
    g = predict<kStateDim>(g, cv_transition(dt), cv_process_noise(0.836, dt));
    if (detected(rng)) {
      const auto inn = innovate<kStateDim, kMeasurementDim>(g, h, r);
      const Measurement z = inn.predicted_measurement + Measurement(noise(rng), noise(rng));
      g = update<kStateDim, kMeasurementDim>(g, inn, h, r, z).posterior;
    }
    ASSERT_EQ(g.covariance, g.covariance.transpose()) << "step " << step;
    if (step % 97 == 0) {
      Eigen::SelfAdjointEigenSolver<StateCovariance> eig(g.covariance);
      min_eigen = std::min(min_eigen, eig.eigenvalues().minCoeff());
      ASSERT_GT(eig.eigenvalues().minCoeff(), 0.0) << "step " << step;
    }
  }
  EXPECT_GT(min_eigen, 0.0);
}

TEST(Kalman, WrittenOutFactorEqualsEigensLlt) {
  // CovarianceFactor<2>::compute against Eigen::LLT on the same matrix: L (the whole stored
  // matrix), info() and rcond() bit for bit, over random symmetric matrices of many scales and
  // conditions, indefinite and singular ones, and non-finite entries. Oracle: Eigen's general
  // factorisation.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::lognormal_distribution<double> scale(0.0, 4.0);
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int failures = 0, cases = 0;
  const auto check = [&](const Eigen::Matrix2d& s, int t) {
    const Eigen::LLT<Eigen::Matrix2d> expected(s);
    const CovarianceFactor<2> factor(s);
    ++cases;
    ASSERT_EQ(factor.info(), expected.info()) << "case " << t << "\n" << s;
    for (int i = 0; i < 4; ++i) {
      const double a = factor.matrixLLT().data()[i], b = expected.matrixLLT().data()[i];
      ASSERT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << "case " << t << " entry " << i;
    }
    if (expected.info() != Eigen::Success) {
      ++failures;
      return;
    }
    const double rc = factor.rcond(), rc_expected = expected.rcond();
    ASSERT_TRUE(rc == rc_expected || (std::isnan(rc) && std::isnan(rc_expected))) << "case " << t;
    const Eigen::Vector2d b(u(rng), u(rng));
    const Eigen::Vector2d x = factor.solve(b), x_expected = expected.solve(b);
    for (int i = 0; i < 2; ++i)
      ASSERT_TRUE(x(i) == x_expected(i) || (std::isnan(x(i)) && std::isnan(x_expected(i))))
          << "case " << t;
  };
  for (int t = 0; t < 20000; ++t) {
    Eigen::Matrix2d s;
    const double off = u(rng) * scale(rng);
    s << u(rng) * scale(rng), off, off, u(rng) * scale(rng);
    if (t % 3 == 0) s = (s * s.transpose()).eval();  // positive semi-definite
    if (t % 7 == 0) s(1, 1) = s(1, 0) * s(1, 0) / s(0, 0);  // singular to rounding
    check(s, t);
  }
  for (const double bad : {inf, -inf, nan, 0.0, -1.0})
    for (int i = 0; i < 4; ++i) {
      Eigen::Matrix2d s;
      s << 4.0, 1.0, 1.0, 3.0;
      s.data()[i] = bad;
      check(s, -1 - i);
    }
  ASSERT_GT(failures, 1000);  // both outcomes are exercised
  ASSERT_GT(cases - failures, 5000);
}

TEST(Kalman, WrittenOutGainEqualsTheGeneralCholeskySolve) {
  // The 2 x 2 gain K = P H^T S^{-1} written out (detail::gain_from_factor) against Eigen's
  // general LLT solve of S K^T = (P H^T)^T, over random S of condition numbers up to ~1e8 and
  // right-hand sides over many scales: equal to rounding (the same operations; within a few
  // ulp so that a build contracting into FMAs differently still passes), and K S = P H^T.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::lognormal_distribution<double> scale(0.0, 3.0);
  int bitwise = 0, cases = 0;
  for (int t = 0; t < 20000; ++t) {
    Eigen::Matrix2d a;
    a << u(rng), u(rng), u(rng), u(rng);
    Eigen::Matrix2d s = a * a.transpose() * scale(rng);
    s.diagonal().array() += 1e-3 * scale(rng);
    s = (0.5 * (s + s.transpose())).eval();
    const Eigen::LLT<Eigen::Matrix2d> factor(s);
    if (factor.info() != Eigen::Success) continue;
    Matrix<4, 2> b;
    for (int i = 0; i < 8; ++i) b.data()[i] = u(rng) * scale(rng);
    const KalmanGain<4, 2> expected = factor.solve(b.transpose()).transpose();
    const KalmanGain<4, 2> k = detail::gain_from_factor<4, 2>(factor, b);
    ++cases;
    bitwise += k == expected;
    for (int i = 0; i < 8; ++i)
      ASSERT_NEAR(k.data()[i], expected.data()[i], 8e-16 * std::abs(expected.data()[i]) + 1e-300)
          << "case " << t;
    ASSERT_LT((k * s - b).norm(), 1e-8 * (b.norm() + k.norm() * s.norm())) << "case " << t;
  }
  ASSERT_GT(cases, 10000);
  RecordProperty("bitwise_equal", bitwise);
  std::printf("written-out gain bitwise equal to Eigen's solve in %d of %d cases\n", bitwise, cases);
}

namespace {

/// Each coefficient of a and b equal to rounding (a few ulp: a build that contracts into FMAs
/// differently may round differently); returns whether they are equal to the bit.
template <typename A, typename B>
bool expect_equal_to_rounding(const A& a, const B& b, const char* what, int t) {
  EXPECT_EQ(a.size(), b.size());
  for (Eigen::Index i = 0; i < a.size(); ++i)
    EXPECT_NEAR(a.data()[i], b.data()[i], 8e-16 * std::abs(b.data()[i]) + 1e-300)
        << what << " coefficient " << i << ", case " << t;
  return a == b;
}

/// A random predicted density of many scales: P = A A^T + 1e-3 I (A's entries drawn first, the
/// mean's after); `a` gets A.
StateGaussian random_density(std::mt19937& rng, Eigen::Matrix4d& a) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::lognormal_distribution<double> scale(0.0, 2.0);
  for (int i = 0; i < 16; ++i) a.data()[i] = u(rng) * scale(rng);
  StateGaussian g;
  g.covariance = a * a.transpose() + 1e-3 * StateCovariance::Identity();
  for (int i = 0; i < 4; ++i) g.mean(i) = 100.0 * u(rng) * scale(rng);
  return g;
}

}  // namespace

TEST(Kalman, WrittenOutModelsEqualTheGeneralProducts) {
  // cv_predict, position_innovate, predict_identity, innovate_identity and position_update (the
  // Tracker's path) against predict(), innovate() and update() with the explicit F, H and
  // identity matrices, on random positive-definite covariances of many scales and time steps
  // (dt = 0 included).
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::lognormal_distribution<double> scale(0.0, 2.0);
  const auto h = position_measurement_matrix();
  int bitwise = 0, bitwise_update = 0;
  const int cases = 5000;
  for (int t = 0; t < cases; ++t) {
    Eigen::Matrix4d a;
    const StateGaussian g = random_density(rng, a);
    const double dt = t % 5 == 0 ? 0.0 : 0.04 * scale(rng);
    const auto q = cv_process_noise(scale(rng), dt);
    const StateGaussian p = cv_predict(g, dt, q);
    const StateGaussian p_ref = predict<kStateDim>(g, cv_transition(dt), q);
    bool same = expect_equal_to_rounding(p.mean, p_ref.mean, "cv mean", t);
    same &= expect_equal_to_rounding(p.covariance, p_ref.covariance, "cv covariance", t);
    MeasurementCovariance r;
    r << scale(rng), 0.0, 0.0, scale(rng);
    const auto inn = position_innovate(p_ref, r);
    const auto inn_ref = innovate<kStateDim, kMeasurementDim>(p_ref, h, r);
    same &= expect_equal_to_rounding(inn.predicted_measurement, inn_ref.predicted_measurement,
                                     "z^", t);
    same &= expect_equal_to_rounding(inn.covariance, inn_ref.covariance, "S", t);
    same &= expect_equal_to_rounding(inn.gain, inn_ref.gain, "K", t);
    EXPECT_NEAR(inn.log_det, inn_ref.log_det, 1e-12 * (1.0 + std::abs(inn_ref.log_det)));
    // The size model: F = H = I.
    Gaussian<2> s;
    s.mean << 40.0 * scale(rng), 100.0 * scale(rng);
    s.covariance = a.topLeftCorner<2, 2>() * a.topLeftCorner<2, 2>().transpose() +
                   1e-3 * Covariance<2>::Identity();
    const Covariance<2> qs = Covariance<2>::Identity() * scale(rng);
    const Gaussian<2> ps = predict_identity<2>(s, qs);
    const Gaussian<2> ps_ref = predict<2>(s, Matrix<2, 2>::Identity(), qs);
    same &= expect_equal_to_rounding(ps.covariance, ps_ref.covariance, "size covariance", t);
    same &= ps.mean == ps_ref.mean;
    const auto is = innovate_identity<2>(ps_ref, qs);
    const auto is_ref = innovate<2, 2>(ps_ref, Matrix<2, 2>::Identity(), qs);
    same &= expect_equal_to_rounding(is.gain, is_ref.gain, "size K", t);
    same &= expect_equal_to_rounding(is.covariance, is_ref.covariance, "size S", t);
    bitwise += same && inn.log_det == inn_ref.log_det && is.log_det == is_ref.log_det;
    // position_update (the hard update) against update() with the explicit H and the general
    // Joseph-form products, with a correlated R on every other case.
    MeasurementCovariance rc;
    const double rxy = t % 2 == 0 ? 0.0 : 0.3 * u(rng);
    rc << scale(rng), rxy, rxy, scale(rng);
    rc(1, 1) += rc(0, 1) * rc(0, 1) / rc(0, 0);  // positive definite
    const auto inn_c = innovate<kStateDim, kMeasurementDim>(g, h, rc);
    const Measurement z = inn_c.predicted_measurement + Measurement(u(rng), u(rng)) * scale(rng);
    const StateGaussian got = position_update(g, inn_c, rc, z);
    const StateGaussian expected = update<kStateDim, kMeasurementDim>(g, inn_c, h, rc, z).posterior;
    bitwise_update += expect_equal_to_rounding(got.mean, expected.mean, "updated mean", t) &&
                      expect_equal_to_rounding(got.covariance, expected.covariance,
                                               "updated covariance", t);
    if (HasFailure()) break;
  }
  std::printf("written-out models bitwise equal to the general products in %d of %d cases\n",
              bitwise, cases);
  std::printf("written-out position update bitwise equal to the general Joseph form in %d of %d\n",
              bitwise_update, cases);
  // And a time step that is not a time step is refused as by cv_transition.
  EXPECT_THROW_MSG(cv_predict(StateGaussian{}, -1.0, StateCovariance::Zero()), InvalidArgument,
                   "dt must be non-negative and finite, got -1");
}

TEST(Kalman, LogDeterminantOfTheInnovation) {
  // log|S| of a 2 x 2 innovation (one logarithm of l00 l11) against log s00 + log(s11 - s01^2 /
  // s00), the determinant's factorisation in long double, over many scales and conditions, down
  // to subnormal S; |S|^{1/2} = l00 l11 against sqrt(s00 (s11 - s01^2 / s00)).
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-0.99, 0.99);
  std::uniform_real_distribution<double> exponent(-300.0, 300.0);
  const auto check = [](double s00, double s01, double s11) {
    Innovation<2, 2> inn;
    inn.covariance << s00, s01, s01, s11;
    finish_innovation(inn, Matrix<2, 2>(inn.covariance));
    const long double a = s00, b = s01, c = s11;
    const long double expected = std::log(a) + std::log(c - b * b / a);
    EXPECT_NEAR(inn.log_det, static_cast<double>(expected),
                1e-12 * (1.0 + std::abs(static_cast<double>(expected))))
        << s00 << " " << s01 << " " << s11;
    // |S|^{1/2} (the likelihoods' normaliser), in long double's wider range, and the same value
    // without the logarithm.
    const double root = static_cast<double>(std::sqrt(a * (c - b * b / a)));
    EXPECT_NEAR(inn.sqrt_det, root, 1e-13 * root) << s00 << " " << s01 << " " << s11;
    Innovation<2, 2> no_log;
    no_log.covariance = inn.covariance;
    finish_innovation(no_log, Matrix<2, 2>(inn.covariance), /*with_log_det=*/false);
    EXPECT_EQ(no_log.sqrt_det, inn.sqrt_det);
    EXPECT_TRUE(std::isnan(no_log.log_det));
  };
  for (int t = 0; t < 5000; ++t) {
    const double s00 = std::pow(10.0, exponent(rng)), s11 = std::pow(10.0, exponent(rng));
    check(s00, u(rng) * std::sqrt(s00) * std::sqrt(s11), s11);
  }
  check(1e-310, 0.0, 1e-310);  // l00 l11 = 1e-310 is subnormal
  check(3e-308, 1e-308, 2e-308);
  check(1e300, 1e299, 1e300);
}

TEST(Kalman, NonPositiveDefiniteInnovationIsAnError) {
  StateGaussian g;
  g.covariance = -StateCovariance::Identity();
  EXPECT_THROW_MSG((innovate<kStateDim, kMeasurementDim>(g, position_measurement_matrix(),
                                                         position_measurement_noise(0.1))),
                   InvalidArgument, "innovation covariance S is not positive definite");
}

TEST(Motion, MatricesAndErrors) {
  const auto f = cv_transition(0.5);
  TransitionMatrix<4> expected;
  expected << 1, 0.5, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.5, 0, 0, 0, 1;
  EXPECT_EIGEN_NEAR(f, expected, 0.0);
  const auto q = cv_process_noise(2.0, 1.0);
  EXPECT_DOUBLE_EQ(q(0, 0), 1.0);  // 4 * 1/4
  EXPECT_DOUBLE_EQ(q(0, 1), 2.0);  // 4 * 1/2
  EXPECT_DOUBLE_EQ(q(1, 1), 4.0);
  EXPECT_DOUBLE_EQ(q(0, 2), 0.0);
  EXPECT_THROW_MSG(cv_transition(-1.0), InvalidArgument,
                   "dt must be non-negative and finite, got -1");
  EXPECT_THROW_MSG(cv_process_noise(0.0, 1.0), InvalidArgument,
                   "sigma_q must be positive and finite, got 0");
  EXPECT_THROW_MSG(position_measurement_noise(-0.5), InvalidArgument,
                   "sigma_r must be positive and finite, got -0.5");
}
