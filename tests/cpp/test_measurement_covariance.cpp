// Tests of pedtrack/association/measurement_covariance.hpp: with every R_i equal to the track
// model's R, the per-measurement path reproduces the fixed-R path (gating, PDA and a whole tracker
// run); with R_i that differ, a less certain measurement pulls the state less. And the Measurements
// themselves: filled from a frame, copied and moved, each owning its values.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/association/gating.hpp"
#include "pedtrack/association/measurement_covariance.hpp"
#include "pedtrack/filter/pda.hpp"
#include "pedtrack/runtime/tracker.hpp"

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
  RowMatrixXd z(3, 2);
  z << 1.2, 2.1, 0.7, 1.6, 1.9, 2.4;
  m.set(z, RowMatrixXd::Ones(3, 2), VectorXd::Ones(3));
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

TEST(Measurements, FilledFromAFrameAndCopiedOrMovedEachOwnTheirValues) {
  // The oracle: each kept detection's anchor, size and score written out from its box; then
  // copies and moves (views of storage the Measurements own) against those values after the
  // source is refilled with another frame.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  const auto frame = [&](int n) {
    RowMatrixXd boxes(n, 4);
    VectorXd scores(n);
    for (int i = 0; i < n; ++i) {
      const double x = u(rng), y = u(rng);
      boxes.row(i) << x, y, x + 1.0 + u(rng), y + 1.0 + u(rng);
      scores(i) = u(rng) / 100.0;
    }
    return std::make_pair(boxes, scores);
  };
  const RowMatrixXd none(0, 0);
  const auto expect_frame = [&](const Measurements& m, const RowMatrixXd& boxes,
                                const VectorXd& scores, double threshold) {
    Eigen::Index k = 0;
    for (Eigen::Index i = 0; i < boxes.rows(); ++i) {
      if (scores(i) < threshold) continue;
      ASSERT_LT(k, m.size());
      EXPECT_EQ(m.rows[static_cast<std::size_t>(k)], i);
      EXPECT_EQ(m.z(k, 0), 0.5 * (boxes(i, 0) + boxes(i, 2)));
      EXPECT_EQ(m.z(k, 1), boxes(i, 3));  // the foot
      EXPECT_EQ(m.sizes(k, 0), boxes(i, 2) - boxes(i, 0));
      EXPECT_EQ(m.sizes(k, 1), boxes(i, 3) - boxes(i, 1));
      EXPECT_EQ(m.scores(k), scores(i));
      ++k;
    }
    EXPECT_EQ(k, m.size());
  };
  Measurements m;
  EXPECT_EQ(m.size(), 0);
  const auto [b1, s1] = frame(9);
  m.assign(FrameView{b1, s1, none, none, std::nullopt}, 0.3, Anchor::kFoot);
  expect_frame(m, b1, s1, 0.3);
  Measurements copy = m;
  Measurements assigned;
  assigned = m;
  const Measurements& same = assigned;
  assigned = same;  // self-assignment keeps the values
  for (const int n : {4, 15, 0, 7}) {  // the source refilled: smaller, larger, empty
    const auto [b, s] = frame(n);
    m.assign(FrameView{b, s, none, none, std::nullopt}, 0.3, Anchor::kFoot);
    expect_frame(m, b, s, 0.3);
    expect_frame(copy, b1, s1, 0.3);
    expect_frame(assigned, b1, s1, 0.3);
  }
  Measurements moved = std::move(copy);
  expect_frame(moved, b1, s1, 0.3);
  Measurements move_assigned;
  move_assigned = std::move(assigned);
  expect_frame(move_assigned, b1, s1, 0.3);
  // set(): the given values, and a shape error names the shapes
  RowMatrixXd z(2, 2);
  z << 1.0, 2.0, 3.0, 4.0;
  m.set(z, RowMatrixXd::Constant(2, 2, 5.0), VectorXd::Constant(2, 0.5));
  EXPECT_EQ(m.z, z);
  EXPECT_EQ(m.sizes, RowMatrixXd::Constant(2, 2, 5.0));
  EXPECT_EQ(m.scores, VectorXd::Constant(2, 0.5));
  EXPECT_THROW(m.set(z, RowMatrixXd::Ones(3, 2), VectorXd::Ones(2)), InvalidArgument);
}
