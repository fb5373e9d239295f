// pedtrack/learning/occlusion.hpp: the expected visible fractions against two independent oracles
// (a pixel grid, and an enumeration of which nearer tracks exist with the union area counted on the
// pixel grid), the detection factor f(v), the Tracker's use of the model and the messages.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/learning/occlusion.hpp"
#include "pedtrack/runtime/tracker.hpp"

using namespace pedtrack;

namespace {

// Integer boxes in [0, 40)^2 so that unit pixels (centres at k + 0.5) tile every box exactly.
RowMatrixXd random_boxes(std::mt19937& rng, int n) {
  std::uniform_int_distribution<int> corner(0, 36), extent(0, 14);
  RowMatrixXd b(n, 4);
  for (int k = 0; k < n; ++k) {
    const int x1 = corner(rng), y1 = corner(rng);
    b.row(k) << x1, y1, x1 + extent(rng), y1 + extent(rng);  // extent 0: a box without area
  }
  return b;
}

bool contains(const RowMatrixXd& b, Eigen::Index k, double x, double y) {
  return x > b(k, 0) && x < b(k, 2) && y > b(k, 1) && y < b(k, 3);
}

bool nearer(const RowMatrixXd& b, Eigen::Index k, Eigen::Index j) { return b(k, 3) > b(j, 3); }

// Oracle 1: per pixel of box j, the probability that no nearer track covering it exists.
double pixel_expectation(const RowMatrixXd& b, const VectorXd& r, Eigen::Index j) {
  double sum = 0.0, area = 0.0;
  for (int x = static_cast<int>(b(j, 0)); x < static_cast<int>(b(j, 2)); ++x)
    for (int y = static_cast<int>(b(j, 1)); y < static_cast<int>(b(j, 3)); ++y) {
      double p = 1.0;
      for (Eigen::Index k = 0; k < b.rows(); ++k)
        if (k != j && nearer(b, k, j) && contains(b, k, x + 0.5, y + 0.5) &&
            b(k, 2) > b(k, 0) && b(k, 3) > b(k, 1))
          p *= 1.0 - r(k);
      sum += p;
      area += 1.0;
    }
  return area > 0.0 ? sum / area : 1.0;
}

// Oracle 2: the definition, E over the 2^K sets E of existing nearer tracks of the uncovered
// pixel count of box j, each set weighted by prod r_k prod (1 - r_k).
double subset_expectation(const RowMatrixXd& b, const VectorXd& r, Eigen::Index j) {
  std::vector<Eigen::Index> near;
  for (Eigen::Index k = 0; k < b.rows(); ++k)
    if (k != j && nearer(b, k, j)) near.push_back(k);
  double area = (b(j, 2) - b(j, 0)) * (b(j, 3) - b(j, 1));
  if (!(b(j, 2) > b(j, 0) && b(j, 3) > b(j, 1))) return 1.0;
  double expectation = 0.0;
  for (unsigned mask = 0; mask < (1u << near.size()); ++mask) {
    double weight = 1.0;
    for (std::size_t q = 0; q < near.size(); ++q)
      weight *= (mask >> q) & 1u ? r(near[q]) : 1.0 - r(near[q]);
    if (weight == 0.0) continue;
    double uncovered = 0.0;
    for (int x = static_cast<int>(b(j, 0)); x < static_cast<int>(b(j, 2)); ++x)
      for (int y = static_cast<int>(b(j, 1)); y < static_cast<int>(b(j, 3)); ++y) {
        bool covered = false;
        for (std::size_t q = 0; q < near.size() && !covered; ++q)
          covered = ((mask >> q) & 1u) && contains(b, near[q], x + 0.5, y + 0.5);
        uncovered += covered ? 0.0 : 1.0;
      }
    expectation += weight * uncovered / area;
  }
  return expectation;
}

}  // namespace

TEST(Occlusion, ExpectedVisibleFractionsMatchThePixelGridAndTheSubsetEnumeration) {
  std::mt19937 rng(20261215);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int scene = 0; scene < 300; ++scene) {
    const int n = 1 + static_cast<int>(u(rng) * 7);
    const RowMatrixXd b = random_boxes(rng, n);
    VectorXd r(n);
    for (int k = 0; k < n; ++k) {
      const double x = u(rng);
      r(k) = x < 0.15 ? 1.0 : (x < 0.25 ? 0.0 : u(rng));
    }
    const VectorXd v = expected_visible_fractions(b, r);
    SCOPED_TRACE(scene);
    for (int j = 0; j < n; ++j) {
      EXPECT_NEAR(v(j), pixel_expectation(b, r, j), 1e-12) << j;
      EXPECT_NEAR(v(j), subset_expectation(b, r, j), 1e-12) << j;
      EXPECT_GE(v(j), 0.0);
      EXPECT_LE(v(j), 1.0);
    }
  }
}

TEST(Occlusion, OnlyNearerBoxesHide) {
  RowMatrixXd b(3, 4);
  b << 0, 0, 10, 20,   // far (bottom at 20)
      5, 5, 15, 30,    // nearer than 0: covers x 5..10, y 5..20 of it, half its width
      -5, 0, 25, 30;   // as near as 1 (a tie hides neither), covers all of box 0
  const VectorXd v = expected_visible_fractions(b, VectorXd::Ones(3));
  EXPECT_DOUBLE_EQ(v(0), 0.0);  // covered by box 2 (nearer than 0)
  EXPECT_DOUBLE_EQ(v(1), 1.0);  // box 2 ties with it, box 0 is farther
  EXPECT_DOUBLE_EQ(v(2), 1.0);
  VectorXd r(3);
  r << 1.0, 1.0, 0.0;  // box 2 does not exist: only box 1 hides box 0, a 5 x 15 part of 10 x 20
  EXPECT_DOUBLE_EQ(expected_visible_fractions(b, r)(0), 1.0 - 75.0 / 200.0);
  r << 1.0, 0.5, 0.5;  // E = 1/4 * 1 (neither) + 1/4 * 0.625 (only box 1) + 1/2 * 0 (box 2)
  EXPECT_DOUBLE_EQ(expected_visible_fractions(b, r)(0), 0.25 + 0.25 * 0.625);
}

TEST(Occlusion, DetectFactorIsTheVisibleShareFlooredAndCapped) {
  EXPECT_DOUBLE_EQ(visible_detect_factor(0.4, 1.0), 0.4);
  EXPECT_DOUBLE_EQ(visible_detect_factor(0.4, 0.8), 0.5);
  EXPECT_DOUBLE_EQ(visible_detect_factor(0.9, 0.8), 1.0);
  EXPECT_DOUBLE_EQ(visible_detect_factor(0.0, 1.0), kMinDetectFactor);
  RowMatrixXd b(2, 4);
  b << 0, 0, 10, 10,  //
      0, 0, 10, 20;
  OcclusionConfig config;
  config.full_visibility = 0.5;
  VectorXd r(2);
  r << 0.3, 0.6;  // box 0 lies inside the nearer box 1: v_0 = 0.4, f = 0.8
  const VectorXd f = occlusion_detect_factors(b, r, config);
  EXPECT_NEAR(f(0), 0.8, 1e-15);
  EXPECT_DOUBLE_EQ(f(1), 1.0);
}

TEST(Occlusion, MessagesNameTheEntry) {
  RowMatrixXd b = RowMatrixXd::Zero(2, 4);
  EXPECT_THROW_MSG(expected_visible_fractions(b, VectorXd::Ones(3)), InvalidArgument,
                   "existence must have 2 entries (one per box), got 3");
  EXPECT_THROW_MSG(expected_visible_fractions(RowMatrixXd::Zero(2, 3), VectorXd::Ones(2)),
                   InvalidArgument, "boxes must have 4 columns (x1, y1, x2, y2), got 3");
  b(1, 2) = std::nan("");
  EXPECT_THROW_MSG(expected_visible_fractions(b, VectorXd::Ones(2)), InvalidArgument,
                   "boxes[1, 2] must be finite, got nan");
  b(1, 2) = 0.0;
  VectorXd r = VectorXd::Ones(2);
  r(0) = -0.5;
  EXPECT_THROW_MSG(expected_visible_fractions(b, r), InvalidArgument,
                   "existence[0] must be in [0, 1], got -0.5");
  OcclusionConfig config;
  config.full_visibility = 0.0;
  EXPECT_THROW_MSG(config.validate(), InvalidArgument,
                   "occlusion.full_visibility must be in (0, 1], got 0");
}

namespace {

// Two pedestrians in the image plane (foot anchor, fixed noise in pixels): A stands in front
// (bottom edge lower) and covers all of B's box. Frame 0 detects both, later frames only A.
TrackerConfig two_pedestrians(bool occlusion) {
  TrackerConfig c;
  c.measurement.anchor = Anchor::kFoot;
  c.kinematic.sigma_r = 1.0;
  c.kinematic.sigma_q = 1.0;
  c.surveillance_area = 640.0 * 480.0;
  c.default_dt = 0.1;
  c.detection.score_threshold = 0.0;
  c.existence.w_confirm = 0.5;
  c.occlusion.enabled = occlusion;
  return c;
}

}  // namespace

TEST(Occlusion, TrackerKeepsAnOccludedTrackAndIsUnchangedWithoutOcclusion) {
  const Eigen::RowVector4d a(100, 100, 160, 300), b(110, 120, 150, 280);  // b inside a, behind
  RowMatrixXd both(2, 4);
  both << a, b;
  const RowMatrixXd only_a = a;
  const VectorXd scores2 = VectorXd::Ones(2), scores1 = VectorXd::Ones(1);
  const RowMatrixXd none(0, 0);
  // Without the model B's first miss is evidence of absence at the full P_D.
  Tracker off(two_pedestrians(false));
  off.step(FrameView{both, scores2, none, none, std::nullopt});
  off.step(FrameView{only_a, scores1, none, none, std::nullopt});
  const double off_b = off.tracks().size() == 2 ? off.tracks()[1].existence : 0.0;
  // With it, B (isolated: A's detection is far outside its gate) gets the IPDA miss update with
  // P_D,B = P_D f, f = max(1 - r_A, kMinDetectFactor), r_A A's predicted existence (B's box lies
  // inside A's): r+ = (1 - P_D f P_G) r / (1 - P_D f P_G r) after r <- P_S r.
  const TrackerConfig c = two_pedestrians(true);
  Tracker on(c);
  on.step(FrameView{both, scores2, none, none, std::nullopt});
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(on.tracks().size(), 2u);
    const double r_a = c.existence.p_survival * on.tracks()[0].existence;
    const double r_b = c.existence.p_survival * on.tracks()[1].existence;
    const double f = std::max(1.0 - r_a, kMinDetectFactor);
    const double pdg = c.jipda.p_detect * f * c.jipda.p_gate;
    on.step(FrameView{only_a, scores1, none, none, std::nullopt});
    ASSERT_EQ(on.tracks().size(), 2u);
    EXPECT_NEAR(on.tracks()[1].existence, (1.0 - pdg) * r_b / (1.0 - pdg * r_b), 1e-12) << k;
    if (k == 0) {
      EXPECT_LT(off_b, on.tracks()[1].existence - 0.1);
    }
  }
  // Boxes that do not overlap: the model changes nothing (f = 1 for every track).
  RowMatrixXd apart(2, 4);
  apart << 100, 100, 160, 300, 400, 120, 440, 280;
  Tracker x_tracker(two_pedestrians(false)), y_tracker(two_pedestrians(true));
  for (int k = 0; k < 6; ++k) {
    const RowMatrixXd frame = k % 3 == 2 ? RowMatrixXd(apart.topRows(1)) : apart;
    const VectorXd s = VectorXd::Ones(frame.rows());
    const FrameResult x = x_tracker.step(FrameView{frame, s, none, none, std::nullopt});
    const FrameResult y = y_tracker.step(FrameView{frame, s, none, none, std::nullopt});
    EXPECT_EQ(x.ids, y.ids);
    EXPECT_EIGEN_NEAR(x.existence, y.existence, 0.0);
    EXPECT_EIGEN_NEAR(x.positions, y.positions, 0.0);
  }
}

TEST(Occlusion, LearnedDetectionProbabilityCountsTheExposureOfTheVisibleShare) {
  // Frame 0 births A and B (B inside A's box, behind it), frame 1 detects only A. Each track gates
  // only its own detection, so A's association, and with it the frame's detected mass D, is the
  // same with and without the model. The base P_D learned after frame 1 is
  // (D + P_D0 w) / (R + w), R = P_G sum_j f_j r_j^+: f_B = max(1 - r_A, kMinDetectFactor) with the
  // model, 1 without. So p_on (R_on + w) = p_off (R_off + w) = D + P_D0 w.
  const Eigen::RowVector4d a(100, 100, 160, 300), b(110, 120, 150, 280);
  RowMatrixXd both(2, 4);
  both << a, b;
  const RowMatrixXd only_a = a;
  const VectorXd scores2 = VectorXd::Ones(2), scores1 = VectorXd::Ones(1);
  const RowMatrixXd none(0, 0);
  double p[2], exposure[2];
  for (const bool occlusion : {false, true}) {
    TrackerConfig c = two_pedestrians(occlusion);
    c.learning.learn_rates = true;
    c.jipda.p_detect = 0.8;  // the prior's mean, away from the clamps
    Tracker tracker(c);
    tracker.step(FrameView{both, scores2, none, none, std::nullopt});
    const double r_a = c.existence.p_survival * tracker.tracks()[0].existence;
    tracker.step(FrameView{only_a, scores1, none, none, std::nullopt});
    ASSERT_EQ(tracker.tracks().size(), 2u);
    const double f_b = occlusion ? std::max(1.0 - r_a, kMinDetectFactor) : 1.0;
    exposure[occlusion] = c.jipda.p_gate * (tracker.tracks()[0].existence +
                                            f_b * tracker.tracks()[1].existence);
    p[occlusion] = tracker.detector_model().p_detect();
  }
  const double w = LearningConfig{}.prior_weight;
  EXPECT_NEAR(p[1] * (exposure[1] + w), p[0] * (exposure[0] + w), 1e-12);
  EXPECT_GT(std::abs(exposure[1] - exposure[0]), 0.05);  // the exposures do differ
}
