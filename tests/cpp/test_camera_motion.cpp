// pedtrack/geometry/camera_motion.hpp against an independent oracle (sigma points of the Gaussian
// carried point by point: a position p -> A p + t, a velocity as the difference of two carried
// points), and the Tracker's apply_camera_motion: a panning camera over a static scene.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/geometry/camera_motion.hpp"
#include "pedtrack/runtime/tracker.hpp"

using namespace pedtrack;

namespace {

Affine example_affine() {
  const double a = 0.03, zoom = 1.02;  // 1.7 degrees, 2 % zoom, then a shift
  Affine m;
  m << zoom * std::cos(a), -zoom * std::sin(a), 15.0, zoom * std::sin(a), zoom * std::cos(a), -4.0;
  return m;
}

// A state carried the way a point and its velocity move: p' = A p + t, v' = (A (p + v) + t) - p'.
State carry(const State& x, const Affine& m) {
  const Vector<2> p(x(state::kX), x(state::kY));
  const Vector<2> v(x(state::kVx), x(state::kVy));
  const Vector<2> p2 = m.leftCols<2>() * p + m.col(2);
  const Vector<2> q2 = m.leftCols<2>() * (p + v) + m.col(2);
  State out;
  out << p2(0), q2(0) - p2(0), p2(1), q2(1) - p2(1);
  return out;
}

}  // namespace

TEST(CameraMotion, StateMatchesSigmaPointsCarriedPointByPoint) {
  StateGaussian g;
  g.mean << 300.0, 12.0, 540.0, -3.0;
  Eigen::Matrix4d l;
  l << 4, 0, 0, 0, 0.5, 2, 0, 0, 1, 0.3, 5, 0, -0.2, 0.1, 0.4, 3;
  g.covariance = l * l.transpose();
  const Affine m = example_affine();
  const StateGaussian out = transform_state(g, m);
  // Sigma points mean +- sqrt(n) L e_k: exact first and second moments under a linear map.
  const Eigen::Matrix4d chol = Eigen::LLT<Eigen::Matrix4d>(g.covariance).matrixL();
  std::vector<State> pts;
  for (int k = 0; k < 4; ++k) {
    pts.push_back(carry(g.mean + 2.0 * chol.col(k), m));
    pts.push_back(carry(g.mean - 2.0 * chol.col(k), m));
  }
  State mean = State::Zero();
  for (const auto& p : pts) mean += p / 8.0;
  Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose() / 8.0;
  EXPECT_EIGEN_NEAR(out.mean, carry(g.mean, m), 1e-10);
  EXPECT_EIGEN_NEAR(out.mean, mean, 1e-10);
  EXPECT_EIGEN_NEAR(out.covariance, cov, 1e-9);
  EXPECT_EQ(out.covariance, out.covariance.transpose());
}

TEST(CameraMotion, SizeAndBoxScaleBySqrtDet) {
  const Affine m = example_affine();
  const double s = 1.02;  // sqrt|det| of a similarity with zoom 1.02
  Gaussian<2> size;
  size.mean << 40.0, 100.0;
  size.covariance << 4.0, 1.0, 1.0, 9.0;
  const Gaussian<2> out = transform_size(size, m);
  EXPECT_EIGEN_NEAR(out.mean, s * size.mean, 1e-12);
  EXPECT_EIGEN_NEAR(out.covariance, s * s * size.covariance, 1e-12);
  const Eigen::RowVector4d box(100.0, 200.0, 140.0, 300.0);
  const Eigen::RowVector4d moved = transform_box(box, m);
  const Vector<2> centre = m.leftCols<2>() * Vector<2>(120.0, 250.0) + m.col(2);
  EXPECT_NEAR(0.5 * (moved(0) + moved(2)), centre(0), 1e-12);
  EXPECT_NEAR(0.5 * (moved(1) + moved(3)), centre(1), 1e-12);
  EXPECT_NEAR(moved(2) - moved(0), 40.0 * s, 1e-12);
  EXPECT_NEAR(moved(3) - moved(1), 100.0 * s, 1e-12);
}

TEST(CameraMotion, RejectsNonFiniteAndSingularAffines) {
  Affine bad = Affine::Identity();
  bad(0, 2) = std::nan("");
  EXPECT_THROW_MSG(validate_camera_motion(bad), InvalidArgument,
                   "affine must be finite, got [[1, 0, nan], [0, 1, 0]]");
  Affine singular;
  singular << 1, 2, 0, 2, 4, 0;
  EXPECT_THROW_MSG(validate_camera_motion(singular), InvalidArgument,
                   "affine must be invertible: its 2 x 2 part has det 0 and singular values 5, 0");
  Matrix<3, 3> h = Matrix<3, 3>::Identity();
  h(2, 0) = 1e-4;
  EXPECT_THROW_MSG(affine_from_homogeneous(h), InvalidArgument,
                   "a 3 x 3 affine must have last row (0, 0, 1) (no perspective), got "
                   "(1e-04, 0, 1)");
}

namespace {

// A static scene of standing people seen by a camera that shakes and pans: per-frame image
// shifts of up to 60 px. Returns the number of distinct ids reported over the run.
struct PanRun {
  std::size_t ids = 0;
  std::size_t confirmed_at_end = 0;
};

PanRun run_panning(bool compensate) {
  TrackerConfig config = TrackerConfig::mot15_frcnn();
  config.surveillance_area = 1920.0 * 1080.0;
  Tracker tracker(config);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, 2.0);
  const double dt = 1.0 / 30.0;
  std::vector<Vector<2>> people;  // foot points in the world (= the first frame's image)
  for (int i = 0; i < 6; ++i) people.emplace_back(300.0 + 250.0 * i, 700.0 + 20.0 * (i % 2));
  Vector<2> camera = Vector<2>::Zero();
  std::vector<std::int64_t> seen;
  FrameResult last;
  const RowMatrixXd none(0, 0);
  for (int k = 0; k < 120; ++k) {
    // Smooth pan right for 30 frames at 40 px/frame, then a shaky stop.
    Vector<2> shift = Vector<2>::Zero();
    if (k >= 20 && k < 50) shift << 40.0, 0.0;
    if (k >= 50 && k < 80) shift << (k % 2 ? 25.0 : -25.0), (k % 3 ? 10.0 : -20.0);
    camera += shift;
    if (compensate && k > 0) {
      Affine m = Affine::Identity();
      m.col(2) = -shift;  // image point of a static world point moves by -shift
      tracker.apply_camera_motion(m);
    }
    RowMatrixXd boxes(static_cast<Eigen::Index>(people.size()), 4);
    for (std::size_t i = 0; i < people.size(); ++i) {
      const Vector<2> foot = people[i] - camera + Vector<2>(noise(rng), noise(rng));
      boxes.row(static_cast<Eigen::Index>(i)) = box_from_anchor(foot, Vector<2>(60.0, 150.0),
                                                                Anchor::kFoot);
    }
    const VectorXd scores = VectorXd::Ones(boxes.rows());
    last = tracker.step(FrameView{boxes, scores, none, none, k * dt});
    for (std::size_t j = 0; j < last.ids.size(); ++j)
      if (last.confirmed[j] && std::find(seen.begin(), seen.end(), last.ids[j]) == seen.end())
        seen.push_back(last.ids[j]);
  }
  PanRun run;
  run.ids = seen.size();
  for (std::size_t j = 0; j < last.ids.size(); ++j) run.confirmed_at_end += last.confirmed[j];
  return run;
}

}  // namespace

TEST(CameraMotion, PanningCameraKeepsIdsOnlyWithCompensation) {
  const PanRun with = run_panning(true);
  EXPECT_EQ(with.ids, 6u);
  EXPECT_EQ(with.confirmed_at_end, 6u);
  const PanRun without = run_panning(false);
  EXPECT_GT(without.ids, 6u) << "without compensation the pan breaks tracks";
}

TEST(CameraMotion, TrackerIsUnchangedWhenTheAffineIsRejected) {
  Tracker tracker(TrackerConfig::mot15_frcnn());
  RowMatrixXd boxes(1, 4);
  boxes << 100, 100, 140, 200;
  const VectorXd scores = VectorXd::Ones(1);
  const RowMatrixXd none(0, 0);
  tracker.step(FrameView{boxes, scores, none, none, 0.0});
  const Track before = tracker.tracks()[0];
  Affine singular = Affine::Zero();
  EXPECT_THROW(tracker.apply_camera_motion(singular), InvalidArgument);
  EXPECT_EQ(tracker.tracks()[0].state.mean, before.state.mean);
  EXPECT_EQ(tracker.tracks()[0].state.covariance, before.state.covariance);
  EXPECT_EQ(tracker.tracks()[0].size.mean, before.size.mean);
  const Affine m = example_affine();
  tracker.apply_camera_motion(m);
  EXPECT_EIGEN_NEAR(tracker.tracks()[0].state.mean, transform_state(before.state, m).mean, 0.0);
  EXPECT_EIGEN_NEAR(tracker.tracks()[0].last_box, transform_box(before.last_box, m), 0.0);
}
