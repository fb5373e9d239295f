// pedtrack/learning/detection_map.hpp: the per-cell estimator against its closed form and a random
// stream with known shares, lazy forgetting against eager per-frame accumulators, the prior of
// unseen cells, the messages, and the Tracker: a track crossing a static occluder survives with the
// map (each miss the IPDA update at P_D m(c)) where it dies without.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/learning/detection_map.hpp"
#include "pedtrack/runtime/tracker.hpp"

using namespace pedtrack;

namespace {

OcclusionConfig map_config(double prior, double floor, double memory) {
  OcclusionConfig c;
  c.static_map = true;
  c.map_prior_weight = prior;
  c.map_floor = floor;
  c.map_memory_frames = memory;
  return c;
}

}  // namespace

TEST(DetectionMap, CellsAreFloorsOfTheCellSideAndUnseenCellsStayAtThePrior) {
  OcclusionConfig c = map_config(5.0, 0.1, 100.0);
  c.map_cell = 32.0;
  DetectionMap map(c);
  EXPECT_EQ(map.cell_of(0.0, 0.0), (DetectionMap::Cell{0, 0}));
  EXPECT_EQ(map.cell_of(31.9, 64.0), (DetectionMap::Cell{0, 2}));
  EXPECT_EQ(map.cell_of(-0.5, -32.0), (DetectionMap::Cell{-1, -1}));
  map.add(map.cell_of(10.0, 10.0), 0.0, 3.0);
  map.next_frame();
  EXPECT_EQ(map.cells(), 1u);
  EXPECT_NEAR(map.share_at(10.0, 10.0), 5.0 / (0.99 * 3.0 + 5.0), 1e-15);  // one frame forgotten
  for (double x : {40.0, -10.0, 1000.0}) EXPECT_EQ(map.share_at(x, 10.0), 1.0) << x;
  EXPECT_EQ(map.share_at(10.0, 40.0), 1.0);
  map.reset();
  EXPECT_EQ(map.cells(), 0u);
  EXPECT_EQ(map.share_at(10.0, 10.0), 1.0);
}

TEST(DetectionMap, DeterministicStreamMatchesTheClosedForm) {
  // Every frame cell c gets d = m_c e and e: D = m_c e S, E = e S with S = sum_{k<N} gamma^k, so
  // the share is clamp((m_c e S + a) / (e S + a), floor, 1).
  const double a = 5.0, memory = 50.0, gamma = 1.0 - 1.0 / memory, e = 0.9;
  DetectionMap map(map_config(a, 0.1, memory));
  const std::vector<double> truth = {0.0, 0.3, 0.7, 1.0};
  const int frames = 120;
  for (int k = 0; k < frames; ++k) {
    for (std::size_t c = 0; c < truth.size(); ++c)
      map.add({static_cast<std::int64_t>(c), 0}, truth[c] * e, e);
    map.next_frame();
  }
  double s = 0.0;
  for (int k = 1; k <= frames; ++k) s += std::pow(gamma, k);  // read one frame after the last add
  for (std::size_t c = 0; c < truth.size(); ++c) {
    const double expected = std::clamp((truth[c] * e * s + a) / (e * s + a), 0.1, 1.0);
    EXPECT_NEAR(map.share({static_cast<std::int64_t>(c), 0}), expected, 1e-12) << c;
  }
}

TEST(DetectionMap, RandomStreamRecoversTheKnownShares) {
  // Tracks with random existence r and P_D P_G = 0.9 in cells of known share m: each frame a
  // track is detected (d = r) with probability m, else d = 0; e = 0.9 r. Long memory, weak prior.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  DetectionMap map(map_config(1.0, 0.05, 1e6));
  const std::vector<double> truth = {0.2, 0.5, 0.8};
  for (int k = 0; k < 20000; ++k) {
    for (std::size_t c = 0; c < truth.size(); ++c) {
      const double r = 0.5 + 0.5 * unit(rng);
      const bool detected = unit(rng) < truth[c] * 0.9;
      map.add({static_cast<std::int64_t>(c), 3}, detected ? r : 0.0, 0.9 * r);
    }
    map.next_frame();
  }
  for (std::size_t c = 0; c < truth.size(); ++c)
    EXPECT_NEAR(map.share({static_cast<std::int64_t>(c), 3}), truth[c], 0.02) << c;
  EXPECT_EQ(map.share({0, 0}), 1.0);  // never visited
}

TEST(DetectionMap, LazyForgettingEqualsForgettingEveryCellEveryFrame) {
  const double a = 2.0, memory = 20.0, gamma = 1.0 - 1.0 / memory;
  DetectionMap map(map_config(a, 1e-3, memory));
  std::map<int, std::pair<double, double>> eager;  // cell -> (D, E), scaled every frame
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> cell(0, 5);
  for (int k = 0; k < 300; ++k) {
    for (auto& [c, de] : eager) {
      de.first *= gamma;
      de.second *= gamma;
    }
    if (k % 3 != 0) {  // frames with no track at all still forget
      const int c = cell(rng);
      const double e = unit(rng), d = e * unit(rng);
      map.add({c, -c}, d, e);
      eager[c].first += d;
      eager[c].second += e;
    }
    map.next_frame();
    for (const auto& [c, de] : eager) {
      const double expected =
          std::clamp((de.first * gamma + a) / (de.second * gamma + a), 1e-3, 1.0);
      ASSERT_NEAR(map.share({c, -c}), expected, 1e-12) << k << " " << c;
    }
  }
}

TEST(DetectionMap, FloorAndCap) {
  DetectionMap map(map_config(1.0, 0.25, 1e6));
  map.add({0, 0}, 0.0, 1000.0);  // never detected: (0 + 1) / (1000 + 1) < floor
  map.add({1, 0}, 50.0, 10.0);   // more than expected: capped at 1
  EXPECT_EQ(map.share({0, 0}), 0.25);
  EXPECT_EQ(map.share({1, 0}), 1.0);
}

TEST(DetectionMap, MessagesNameTheField) {
  OcclusionConfig c;
  c.map_cell = 0.0;
  EXPECT_THROW_MSG(c.validate(), InvalidArgument,
                   "occlusion.map_cell must be positive and finite, got 0");
  c = OcclusionConfig{};
  c.map_prior_weight = -1.0;
  EXPECT_THROW_MSG(c.validate(), InvalidArgument,
                   "occlusion.map_prior_weight must be positive and finite, got -1");
  c = OcclusionConfig{};
  c.map_floor = 0.0;
  EXPECT_THROW_MSG(c.validate(), InvalidArgument, "occlusion.map_floor must be in (0, 1], got 0");
  c = OcclusionConfig{};
  c.map_memory_frames = 0.5;
  EXPECT_THROW_MSG(c.validate(), InvalidArgument,
                   "occlusion.map_memory_frames must be >= 1 and finite, got 0.5");
  EXPECT_THROW_MSG(DetectionMap{c}, InvalidArgument,
                   "occlusion.map_memory_frames must be >= 1 and finite, got 0.5");
  DetectionMap map;
  EXPECT_THROW_MSG(map.cell_of(std::nan(""), 1.0), InvalidArgument,
                   "detection map: image point (nan, 1) must be finite");
  EXPECT_THROW_MSG(map.add({0, 0}, -1.0, 1.0), InvalidArgument,
                   "detection map: detected must be finite and >= 0, got -1");
  EXPECT_THROW_MSG(map.add({0, 0}, 1.0, HUGE_VAL), InvalidArgument,
                   "detection map: expected must be finite and >= 0, got inf");
  EXPECT_EQ(map.cells(), 0u);
}

namespace {

// Pedestrians walk one after the other along y = 200 from x = 20 to the right at 4 px per frame
// (image plane, centre anchor, fixed pixel noise). A static occluder hides every box whose centre
// is in x in [288, 320) (one map cell of 32 px): 8 frames without a detection.
TrackerConfig walkers(bool map) {
  TrackerConfig c;
  c.measurement.anchor = Anchor::kCentre;
  c.kinematic.sigma_r = 1.0;
  c.kinematic.sigma_q = 1.0;
  c.birth.velocity_sigma = 8.0;
  c.surveillance_area = 640.0 * 480.0;
  c.default_dt = 1.0;
  c.detection.score_threshold = 0.0;
  c.existence.w_confirm = 0.5;
  c.occlusion.static_map = map;
  return c;
}

constexpr double kSpeed = 4.0, kOccluderX1 = 288.0, kOccluderX2 = 320.0;
constexpr int kWalk = 150;  // frames per pedestrian (x from 20 to 616), then 20 empty frames

struct Crossing {
  bool survived = true;           // one track id from before the occluder to after it
  double min_existence = 1.0;     // of that track inside the occluder
  double worst_ipda_error = 0.0;  // |r+ - IPDA formula| over the misses (map on)
};

// Steps one pedestrian through `tracker`; with `check`, compares every miss with the IPDA miss
// update r+ = (1 - P_D m P_G) r / (1 - P_D m P_G r), r = P_S r_prev, m the map's share at the
// track's predicted centre before the step.
Crossing walk(Tracker& tracker, bool check) {
  const TrackerConfig& c = tracker.config();
  const RowMatrixXd none(0, 0);
  Crossing out;
  std::optional<std::int64_t> id_before;
  for (int k = 0; k < kWalk + 20; ++k) {
    const double x = 20.0 + kSpeed * k;
    const bool visible = k < kWalk && !(x >= kOccluderX1 && x < kOccluderX2);
    RowMatrixXd boxes(visible ? 1 : 0, 4);
    if (visible) boxes.row(0) << x - 15.0, 160.0, x + 15.0, 240.0;
    const VectorXd scores = VectorXd::Ones(boxes.rows());
    const bool inside = k < kWalk && !visible;
    std::optional<double> predicted;
    if (check && inside && tracker.tracks().size() == 1) {
      const Track& t = tracker.tracks()[0];
      const double m = tracker.detection_map().share_at(
          t.state.mean(state::kX) + t.state.mean(state::kVx) * c.default_dt,
          t.state.mean(state::kY) + t.state.mean(state::kVy) * c.default_dt);
      const double pdg = c.jipda.p_detect * m * c.jipda.p_gate;
      const double r = c.existence.p_survival * t.existence;
      predicted = (1.0 - pdg) * r / (1.0 - pdg * r);
    }
    if (x >= kOccluderX1 - kSpeed && x < kOccluderX1 && tracker.tracks().size() == 1)
      id_before = tracker.tracks()[0].id;
    tracker.step(FrameView{boxes, scores, none, none, std::nullopt});
    if (inside) {
      const bool alive = tracker.tracks().size() == 1 && id_before &&
                         tracker.tracks()[0].id == *id_before;
      if (!alive) out.survived = false;
      out.min_existence =
          alive ? std::min(out.min_existence, tracker.tracks()[0].existence) : 0.0;
      if (predicted && alive)
        out.worst_ipda_error =
            std::max(out.worst_ipda_error, std::abs(tracker.tracks()[0].existence - *predicted));
    }
    if (k == kWalk - 1 && !(tracker.tracks().size() == 1 && id_before &&
                            tracker.tracks()[0].id == *id_before))
      out.survived = false;
  }
  return out;
}

}  // namespace

TEST(DetectionMap, TrackerKeepsATrackThroughAStaticOccluderOnlyWithTheMap) {
  Tracker off(walkers(false)), on(walkers(true));
  Crossing last_off, last_on;
  for (int p = 0; p < 12; ++p) {
    last_off = walk(off, false);
    last_on = walk(on, true);
    EXPECT_FALSE(last_off.survived) << p;  // 8 misses at P_D P_G = 0.98: gone
    EXPECT_LT(last_on.worst_ipda_error, 1e-9) << p;
    // The first walker meets an unlearned map (every share 1) and dies as without it; its misses
    // teach the map, and every later walker crosses.
    if (p >= 1) {
      EXPECT_TRUE(last_on.survived) << p;
    }
  }
  EXPECT_TRUE(last_on.survived);
  EXPECT_GT(last_on.min_existence, walkers(true).existence.w_delete);
  // The occluder's cells learned a low share; the cells before it none (every track detected).
  EXPECT_LT(on.detection_map().share_at(300.0, 200.0), 0.3);
  EXPECT_GT(on.detection_map().share_at(200.0, 200.0), 0.9);
  EXPECT_EQ(on.detection_map().share_at(300.0, 400.0), 1.0);  // never visited
  EXPECT_EQ(off.detection_map().cells(), 0u);                  // map off: nothing learned
}

TEST(DetectionMap, CancelledStepLeavesTheMapUnchanged) {
  // Tracker a sees every frame first in a step cancelled by its interrupt (the check throws at
  // the latest at the last poll, before the map learns), then uncancelled; b only uncancelled.
  // A cancelled step that had added the frame to the map would make a's shares and existences
  // differ from b's inside the occluder.
  struct Cancelled {};
  const Interrupt cancel([] { throw Cancelled{}; });
  Tracker a(walkers(true)), b(walkers(true));
  const RowMatrixXd none(0, 0);
  for (int p = 0; p < 3; ++p) {
    for (int k = 0; k < kWalk + 20; ++k) {
      const double x = 20.0 + kSpeed * k;
      const bool visible = k < kWalk && !(x >= kOccluderX1 && x < kOccluderX2);
      RowMatrixXd boxes(visible ? 1 : 0, 4);
      if (visible) boxes.row(0) << x - 15.0, 160.0, x + 15.0, 240.0;
      const VectorXd s = VectorXd::Ones(boxes.rows());
      const FrameView f{boxes, s, none, none, std::nullopt};
      EXPECT_THROW(a.step(f, cancel), Cancelled);
      const FrameResult ra = a.step(f);
      const FrameResult rb = b.step(f);
      ASSERT_EQ(ra.ids, rb.ids) << p << " " << k;
      EXPECT_EIGEN_NEAR(ra.existence, rb.existence, 0.0);
    }
  }
  ASSERT_GT(b.detection_map().cells(), 0u);
  EXPECT_EQ(a.detection_map().cells(), b.detection_map().cells());
  for (double x = 0.0; x < 640.0; x += 32.0)
    EXPECT_EQ(a.detection_map().share_at(x, 200.0), b.detection_map().share_at(x, 200.0)) << x;
}
