// Tests of pedtrack/measurement_covariance.hpp: with every R_i equal to the track model's R, the
// per-measurement path reproduces the fixed-R path (gating, PDA and a whole tracker run); with
// R_i that differ, a less certain measurement pulls the state less.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/gating.hpp"
#include "pedtrack/measurement_covariance.hpp"
#include "pedtrack/pda.hpp"
#include "pedtrack/tracker.hpp"

using namespace pedtrack;

namespace {

Track sample_track() {
  Track t;
  t.state.mean << 1.0, 0.5, 2.0, -0.3;
  t.state.covariance << 0.3, 0.05, 0.02, 0.0, 0.05, 0.4, 0.0, 0.01, 0.02, 0.0, 0.25, 0.03, 0.0,
      0.01, 0.03, 0.5;
  t.size.mean << 0.5, 1.7;
  return t;
}

Measurements sample_measurements(const Covariance<2>& r) {
  Measurements m;
  m.z.resize(3, 2);
  m.z << 1.2, 2.1, 0.7, 1.6, 1.9, 2.4;
  m.sizes = RowMatrixXd::Ones(3, 2);
  m.scores = VectorXd::Ones(3);
  m.covariances.resize(3, 4);
  for (int i = 0; i < 3; ++i) m.covariances.row(i) << r(0, 0), r(0, 1), r(1, 0), r(1, 1);
  m.rows = {0, 1, 2};
  return m;
}

}  // namespace

TEST(MeasurementCovariance, EqualNoiseReproducesThePerTrackGate) {
  const TrackerConfig config;
  const TrackModel model(config);
  const std::vector<Track> tracks = {sample_track()};
  const auto r = model.measurement_noise(tracks[0]);
  const Measurements m = sample_measurements(r);
  RowMatrixXd d2, log_det;
  pairwise_gating(tracks, model.h(), m, d2, log_det);
  const std::vector<Innovation<kStateDim, kMeasurementDim>> inn = {model.innovate(tracks[0]).kinematic};
  EXPECT_EIGEN_NEAR(d2, squared_mahalanobis_matrix(inn, m.z), 1e-12);
  EXPECT_EIGEN_NEAR(log_det, RowMatrixXd::Constant(1, 3, inn[0].log_det), 1e-12);
}

TEST(MeasurementCovariance, EqualNoiseMixtureEqualsPda) {
  const TrackerConfig config;
  const TrackModel model(config);
  const Track track = sample_track();
  const auto r = model.measurement_noise(track);
  const Measurements m = sample_measurements(r);
  const auto inn = model.innovate(track).kinematic;
  const VectorXd beta = (VectorXd(3) << 0.5, 0.2, 0.1).finished();
  const auto pda = pda_update<kStateDim, kMeasurementDim>(track.state, inn, m.z, beta);
  const auto mixture = pda_update_per_measurement(track.state, model.h(), m, beta);
  EXPECT_EIGEN_NEAR(mixture.mean, pda.mean, 1e-12);
  EXPECT_EIGEN_NEAR(mixture.covariance, pda.covariance, 1e-12);
}

TEST(MeasurementCovariance, UncertainMeasurementPullsLess) {
  const TrackerConfig config;
  const TrackModel model(config);
  const Track track = sample_track();
  Measurements m = sample_measurements(Covariance<2>::Identity() * 0.02);
  const VectorXd beta = (VectorXd(3) << 1.0, 0.0, 0.0).finished();
  const auto certain = pda_update_per_measurement(track.state, model.h(), m, beta);
  m.covariances.row(0) << 2.0, 0.0, 0.0, 2.0;
  const auto uncertain = pda_update_per_measurement(track.state, model.h(), m, beta);
  const double pulled_certain = (certain.mean - track.state.mean).norm();
  const double pulled_uncertain = (uncertain.mean - track.state.mean).norm();
  EXPECT_LT(pulled_uncertain, 0.5 * pulled_certain);
}

TEST(MeasurementCovariance, TrackerWithTheModelsNoiseMatchesTheFixedPath) {
  TrackerConfig config;  // the paper's metre values, fixed sigma_r
  config.surveillance_area = 400.0;
  Tracker fixed(config), given(config);
  const double sr = config.kinematic.sigma_r;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int k = 0; k < 60; ++k) {
    const int n = 3;
    RowMatrixXd boxes(n, 4), positions(n, 2), covariances(n, 4);
    for (int i = 0; i < n; ++i) {
      positions.row(i) << 2.0 * i + 0.05 * k + noise(rng), 1.0 + i + noise(rng);
      boxes.row(i) << 10.0 * i, 0.0, 10.0 * i + 5.0, 20.0;
      covariances.row(i) << sr * sr, 0.0, 0.0, sr * sr;
    }
    const VectorXd scores = VectorXd::Ones(n);
    const RowMatrixXd none(0, 0);
    const FrameResult a = fixed.step(FrameView{boxes, scores, none, positions, k * 0.1});
    const FrameResult b =
        given.step(FrameView{boxes, scores, none, positions, k * 0.1, covariances});
    ASSERT_EQ(a.ids, b.ids) << "frame " << k;
    EXPECT_EIGEN_NEAR(a.positions, b.positions, 1e-9);
    EXPECT_EIGEN_NEAR(a.existence, b.existence, 1e-9);
  }
}

TEST(MeasurementCovariance, FrameRejectsABadCovariance) {
  Tracker tracker;
  RowMatrixXd boxes(1, 4), positions(1, 2), covariances(1, 4);
  boxes << 0, 0, 1, 2;
  positions << 0, 0;
  covariances << 1.0, 2.0, 2.0, 1.0;  // not positive definite
  const VectorXd scores = VectorXd::Ones(1);
  const RowMatrixXd none(0, 0);
  EXPECT_THROW_MSG(tracker.step(FrameView{boxes, scores, none, positions, 0.0, covariances}),
                   InvalidArgument,
                   "position_covariances[0] must be a finite symmetric positive-definite 2 x 2 "
                   "matrix, got ((1, 2), (2, 1))");
}
