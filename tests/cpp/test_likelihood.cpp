// pedtrack/association/likelihood.hpp: gated likelihoods against the Gaussian density written out
// with an explicit inverse and determinant, and the appearance ratio against appearance.hpp's
// checked functions.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

#include "eigen_matchers.hpp"
#include "pedtrack/association/gating.hpp"
#include "pedtrack/association/likelihood.hpp"
#include "pedtrack/filter/motion.hpp"

using namespace pedtrack;

TEST(Likelihood, GatedLikelihoodIsTheDensityOverPGateInsideTheGate) {
  std::mt19937 rng(6);
  std::normal_distribution<double> n(0.0, 1.0);
  const auto h = position_measurement_matrix();
  std::vector<Innovation<kStateDim, kMeasurementDim>> inns;
  for (int j = 0; j < 4; ++j) {
    StateGaussian g;
    g.mean << 5.0 * n(rng), 0.0, 5.0 * n(rng), 0.0;
    g.covariance = StateCovariance::Identity() * (0.5 + j);
    inns.push_back(innovate<kStateDim, kMeasurementDim>(g, h, Covariance<2>::Identity()));
  }
  RowMatrixXd z(6, 2);
  for (int i = 0; i < 6; ++i) z.row(i) << 5.0 * n(rng), 5.0 * n(rng);
  const double p_gate = 0.95;
  const double gate = gate_threshold(p_gate, 2);
  const RowMatrixXd d2 = squared_mahalanobis_matrix(inns, z);
  const RowMatrixXd none(0, 0);
  const RowMatrixXd g = gated_likelihoods(inns, d2, gate, p_gate, none);
  int inside = 0;
  for (int j = 0; j < 4; ++j) {
    const Covariance<2> s = inns[static_cast<std::size_t>(j)].covariance;
    for (int i = 0; i < 6; ++i) {
      const Vector<2> nu = Vector<2>(z.row(i).transpose()) -
                           inns[static_cast<std::size_t>(j)].predicted_measurement;
      const double m2 = nu.dot(s.inverse() * nu);
      EXPECT_NEAR(d2(j, i), m2, 1e-10 * (1.0 + m2));
      const double density = std::exp(-0.5 * m2) / (2.0 * M_PI * std::sqrt(s.determinant()));
      if (m2 <= gate) {
        ++inside;
        EXPECT_NEAR(g(j, i), density / p_gate, 1e-12 + 1e-10 * density);
      } else {
        EXPECT_EQ(g(j, i), 0.0);
      }
    }
  }
  EXPECT_GT(inside, 0);
}

TEST(Likelihood, AppearanceRatioMultipliesTheLikelihood) {
  const auto h = position_measurement_matrix();
  StateGaussian g;
  std::vector<Innovation<kStateDim, kMeasurementDim>> inns{
      innovate<kStateDim, kMeasurementDim>(g, h, Covariance<2>::Identity()),
      innovate<kStateDim, kMeasurementDim>(g, h, Covariance<2>::Identity())};
  RowMatrixXd z(2, 2);
  z << 0.1, 0.2, -0.3, 0.1;
  RowMatrixXd emb(2, 3);
  emb.row(0) = Eigen::RowVector3d(1.0, 0.0, 0.0);
  emb.row(1) = Eigen::RowVector3d(0.6, 0.8, 0.0);
  AppearanceMemory with, without;
  with.mean = Eigen::RowVector3d(0.0, 1.0, 0.0);
  AppearanceConfig ac;
  ac.kappa_same = 12.0;
  ac.kappa_other = 2.0;
  const RowMatrixXd log_ratio = appearance_log_ratios({&with, &without}, emb, ac);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(log_ratio(0, i),
                appearance::log_likelihood_ratio(emb.row(i).dot(with.mean), 12.0, 2.0), 1e-12);
    EXPECT_EQ(log_ratio(1, i), 0.0);  // no memory: no evidence
  }
  const RowMatrixXd d2 = squared_mahalanobis_matrix(inns, z);
  const double gate = gate_threshold(0.99, 2);
  const RowMatrixXd none(0, 0);
  const RowMatrixXd plain = gated_likelihoods(inns, d2, gate, 0.99, none);
  const RowMatrixXd scaled = gated_likelihoods(inns, d2, gate, 0.99, log_ratio);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i)
      EXPECT_NEAR(scaled(j, i), plain(j, i) * std::exp(log_ratio(j, i)), 1e-12 * scaled(j, i));
}

TEST(Likelihood, RejectsMismatchedShapes) {
  std::vector<Innovation<kStateDim, kMeasurementDim>> inns(1);
  const RowMatrixXd d2(2, 3);
  const RowMatrixXd none(0, 0);
  EXPECT_THROW_MSG(gated_likelihoods(inns, d2, 1.0, 0.9, none), InvalidArgument,
                   "d2 must have one row per innovation (1), got 2");
}

TEST(Likelihood, ColumnRatioMultipliesTheLikelihoodBitForBit) {
  // The Tracker's score evidence is a per-measurement factor rho_i > 0; passing it as a vector
  // must give the bits of the plain likelihood times rho_i (one product, done last), and every
  // entry of a reused (garbage-filled) output is written.
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  const auto h = position_measurement_matrix();
  std::vector<Innovation<kStateDim, kMeasurementDim>> inns;
  for (int j = 0; j < 5; ++j) {
    StateGaussian g;
    g.mean << 2.0 * n(rng), 0.0, 2.0 * n(rng), 0.0;
    g.covariance = StateCovariance::Identity() * (0.5 + j);
    inns.push_back(innovate<kStateDim, kMeasurementDim>(g, h, Covariance<2>::Identity()));
  }
  RowMatrixXd z(8, 2);
  for (int i = 0; i < 8; ++i) z.row(i) << 2.0 * n(rng), 2.0 * n(rng);
  VectorXd c(8);
  for (int i = 0; i < 8; ++i) c(i) = std::exp(3.0 * n(rng));
  const double p_gate = 0.99;
  const double gate = gate_threshold(p_gate, 2);
  const RowMatrixXd d2 = squared_mahalanobis_matrix(inns, z);
  const RowMatrixXd plain = gated_likelihoods(inns, d2, gate, p_gate, RowMatrixXd(0, 0));
  RowMatrixXd got = RowMatrixXd::Constant(5, 8, std::nan(""));
  const Eigen::Ref<const VectorXd> ratio(c);
  gated_likelihoods_into(inns, d2, gate, p_gate, RowMatrixXd(0, 0), nullptr, got, &ratio);
  int inside = 0;
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 8; ++i) {
      EXPECT_EQ(got(j, i), plain(j, i) * c(i)) << j << ", " << i;
      inside += plain(j, i) > 0.0;
    }
  EXPECT_GT(inside, 5);
  const VectorXd short_c = VectorXd::Ones(3);
  const Eigen::Ref<const VectorXd> short_ratio(short_c);
  EXPECT_THROW(gated_likelihoods_into(inns, d2, gate, p_gate, RowMatrixXd(0, 0), nullptr, got,
                                      &short_ratio),
               InvalidArgument);
}

TEST(Likelihood, AnInfiniteLikelihoodIsRefusedNamingThePair) {
  // |S_j| near the smallest double makes c_j = 1 / (2 pi |S_j|^{1/2} P_G) overflow: JIPDA needs
  // finite g, so the pair is refused (the message names track, measurement and |S_j|^{1/2}),
  // while the same pair with an ordinary S gives the finite density written out.
  const auto h = position_measurement_matrix();
  StateGaussian tiny;
  tiny.mean << 1.0, 0.0, 2.0, 0.0;
  tiny.covariance = StateCovariance::Identity() * 1e-310;
  StateGaussian plain = tiny;
  plain.covariance = StateCovariance::Identity();
  const std::vector<Innovation<kStateDim, kMeasurementDim>> tiny_inn = {
      innovate<kStateDim, kMeasurementDim>(tiny, h, Covariance<2>::Identity() * 1e-310)};
  const std::vector<Innovation<kStateDim, kMeasurementDim>> plain_inn = {
      innovate<kStateDim, kMeasurementDim>(plain, h, Covariance<2>::Identity())};
  ASSERT_GT(tiny_inn[0].sqrt_det, 0.0);
  SparseRows d2;
  d2.reset(1);
  d2.push(0, 0.0);  // the measurement at the predicted point
  d2.end_row();
  SparseRows g;
  EXPECT_THROW_MSG(gated_likelihood_pairs(tiny_inn, d2, 0.99, RowMatrixXd(0, 0), nullptr, g),
                   InvalidArgument,
                   "likelihood of track 0 and measurement 0 must be finite, got inf "
                   "(|S_j|^1/2 = 2e-310)");
  gated_likelihood_pairs(plain_inn, d2, 0.99, RowMatrixXd(0, 0), nullptr, g);
  ASSERT_EQ(g.nonzeros(), 1u);
  // N(z; z, S) / P_G with S = 2 I: 1 / (2 pi 2 0.99)
  EXPECT_NEAR(g.value[0], 1.0 / (2.0 * 3.141592653589793 * 2.0 * 0.99), 1e-15);
}
