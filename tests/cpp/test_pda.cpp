// pedtrack/filter/pda.hpp against an independent oracle: the PDA posterior is the moment-matched
// Gaussian of the mixture beta_0 N(x-, P-) + sum_i beta_i N(x_i+, P+) whose components are the
// standard Kalman posteriors with each measurement (Bar-Shalom and Li, 1995, eq. 6.2.3-7).
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/filter/kalman.hpp"
#include "pedtrack/filter/motion.hpp"
#include "pedtrack/filter/pda.hpp"
#include "pedtrack/filter/track.hpp"

using namespace pedtrack;

namespace {

StateGaussian random_prior(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  StateGaussian g;
  for (int i = 0; i < kStateDim; ++i) g.mean(i) = 10.0 * n(rng);
  Matrix<kStateDim, kStateDim> a;
  for (int r = 0; r < kStateDim; ++r)
    for (int c = 0; c < kStateDim; ++c) a(r, c) = n(rng);
  g.covariance = a * a.transpose() + Matrix<kStateDim, kStateDim>::Identity();
  return g;
}

}  // namespace

TEST(Pda, SeveralMeasurementsEqualTheMomentMatchedMixtureOfKalmanPosteriors) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.05, 1.0);
  const auto h = position_measurement_matrix();
  for (int trial = 0; trial < 50; ++trial) {
    const StateGaussian prior = random_prior(rng);
    const Covariance<2> r = Covariance<2>::Identity() * (0.5 + u(rng));
    const auto inn = innovate<kStateDim, kMeasurementDim>(prior, h, r);
    const int m = 1 + trial % 5;
    RowMatrixXd z(m, 2);
    Eigen::VectorXd w(m + 1);
    for (int i = 0; i < m; ++i) {
      z(i, 0) = prior.mean(state::kX) + 3.0 * n(rng);
      z(i, 1) = prior.mean(state::kY) + 3.0 * n(rng);
    }
    for (int i = 0; i <= m; ++i) w(i) = u(rng);
    w /= w.sum();  // w(0) = beta_0
    const Eigen::VectorXd beta = w.tail(m);
    const StateGaussian got = pda_update<kStateDim, kMeasurementDim>(prior, inn, z, beta);

    // Oracle: the components, then the mixture's first two moments.
    const Matrix<kStateDim, kStateDim> p_plus =
        prior.covariance - inn.gain * inn.covariance * inn.gain.transpose();
    Vector<kStateDim> mean = w(0) * prior.mean;
    std::vector<Vector<kStateDim>> means{prior.mean};
    for (int i = 0; i < m; ++i) {
      const Vector<kStateDim> xi =
          prior.mean + inn.gain * (Vector<2>(z.row(i).transpose()) - h * prior.mean);
      means.push_back(xi);
      mean += w(i + 1) * xi;
    }
    Matrix<kStateDim, kStateDim> cov = w(0) * prior.covariance;
    for (int i = 0; i < m; ++i) cov += w(i + 1) * p_plus;
    for (int i = 0; i <= m; ++i) {
      const Vector<kStateDim> d = means[static_cast<std::size_t>(i)] - mean;
      cov += w(i) * d * d.transpose();
    }
    EXPECT_EIGEN_NEAR(got.mean, mean, 1e-9 * (1.0 + mean.norm()));
    EXPECT_EIGEN_NEAR(got.covariance, cov, 1e-9 * (1.0 + cov.norm()));
  }
}

TEST(Pda, SparseRowOfBetasEqualsTheDenseVectorBitForBit) {
  // The Tracker's form (beta on the gated pairs only) adds the same terms in the same order.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const TrackerConfig config;
  const TrackModel model(config);
  for (int trial = 0; trial < 50; ++trial) {
    Track track;
    track.state.mean << 10 * u(rng), u(rng), 10 * u(rng), u(rng);
    const auto inn = model.innovate(track).kinematic;
    const int n = 1 + trial % 7;
    RowMatrixXd z(n, 2);
    for (int i = 0; i < n; ++i) z.row(i) << 10 * u(rng), 10 * u(rng);
    Eigen::VectorXd dense = Eigen::VectorXd::Zero(n);
    SparseRows rows;
    rows.reset(n);
    for (int i = 0; i < n; ++i)
      if (u(rng) < 0.6) {
        dense(i) = u(rng) / n;
        rows.push(i, dense(i));
      }
    rows.end_row();
    const StateGaussian a = pda_update<kStateDim, kMeasurementDim>(track.state, inn, z, dense);
    const StateGaussian b = pda_update<kStateDim, kMeasurementDim>(track.state, inn, z, rows.row(0));
    EXPECT_EQ(a.mean, b.mean);
    EXPECT_EQ(a.covariance, b.covariance);
  }
}

TEST(Pda, AllWeightOnOneMeasurementIsTheStandardKalmanUpdate) {
  std::mt19937 rng(11);
  const auto h = position_measurement_matrix();
  const StateGaussian prior = random_prior(rng);
  const Covariance<2> r = Covariance<2>::Identity() * 0.7;
  const auto inn = innovate<kStateDim, kMeasurementDim>(prior, h, r);
  RowMatrixXd z(3, 2);
  z << 1.0, 2.0, -3.0, 0.5, 4.0, 4.0;
  const Eigen::Vector3d beta(0.0, 1.0, 0.0);
  const StateGaussian got = pda_update<kStateDim, kMeasurementDim>(prior, inn, z, beta);
  const auto kf = update<kStateDim, kMeasurementDim>(prior, inn, h, r, Vector<2>(-3.0, 0.5));
  EXPECT_EIGEN_NEAR(got.mean, kf.posterior.mean, 1e-9);
  EXPECT_EIGEN_NEAR(got.covariance, kf.posterior.covariance, 1e-9);
}

TEST(Pda, NoWeightLeavesThePrediction) {
  std::mt19937 rng(3);
  const StateGaussian prior = random_prior(rng);
  const auto inn = innovate<kStateDim, kMeasurementDim>(prior, position_measurement_matrix(),
                                                        Covariance<2>::Identity());
  RowMatrixXd z(2, 2);
  z << 1.0, 2.0, 3.0, 4.0;
  const StateGaussian got =
      pda_update<kStateDim, kMeasurementDim>(prior, inn, z, Eigen::Vector2d::Zero());
  EXPECT_EIGEN_NEAR(got.mean, prior.mean, 0.0);
  EXPECT_EIGEN_NEAR(got.covariance, prior.covariance, 1e-12);
}
