// Tests of pedtrack/runtime/limits.hpp and pedtrack/interrupt.hpp, and of the bounded association
// (the up-front exactness decision of detail/jipda_tree.hpp, the work budget of
// detail/jipda_bp.hpp): a time gap ends tracks instead of poisoning the state, a crowded frame is
// refused before any work, a cancelled step leaves the tracker as it was.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/association/jipda.hpp"
#include "pedtrack/config_schema.hpp"
#include "pedtrack/runtime/tracker.hpp"

using namespace pedtrack;

namespace {

/// n boxes 40 x 100 px around (x, y), a little apart.
RowMatrixXd boxes_at(double x, double y, int n, double spread = 3.0) {
  RowMatrixXd b(n, 4);
  for (int i = 0; i < n; ++i) {
    const double cx = x + spread * (i % 7) - 9.0;
    const double cy = y + spread * (i % 5) - 6.0;
    b.row(i) << cx - 20.0, cy - 50.0, cx + 20.0, cy + 50.0;
  }
  return b;
}

FrameResult step(Tracker& t, const RowMatrixXd& boxes, std::optional<double> timestamp,
                 const Interrupt& interrupt = Interrupt{}) {
  const VectorXd scores = VectorXd::Constant(boxes.rows(), 1.0);
  const RowMatrixXd none(0, 0);
  return t.step(FrameView{boxes, scores, none, none, timestamp}, interrupt);
}

/// Runs `f`, expecting InvalidArgument whose message contains `part`.
template <typename F>
void expect_invalid_containing(F f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

bool every_covariance_finite(const Tracker& t) {
  for (const auto& track : t.tracks())
    if (!track.state.covariance.allFinite() || !track.state.mean.allFinite()) return false;
  return true;
}

}  // namespace

TEST(TimeGap, AllFiniteAgreesWithIsfiniteCoefficientByCoefficient) {
  // The oracle: std::isfinite on every coefficient. Matrices of the shapes the rule tests, with
  // each special value (and extreme finite ones) at every position in turn.
  const double specials[] = {HUGE_VAL, -HUGE_VAL, std::nan(""), -std::nan("")};
  const double extremes[] = {0.0, -0.0, 1e308, -1e308, 4.9e-324, -2.2e-308, 1.0};
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, 6);
  auto check = [&](auto m) {
    for (Eigen::Index k = 0; k < m.size(); ++k) m(k) = extremes[pick(rng)];
    auto oracle = [](const auto& x) {
      for (Eigen::Index k = 0; k < x.size(); ++k)
        if (!std::isfinite(x(k))) return false;
      return true;
    };
    EXPECT_TRUE(all_finite(m));
    EXPECT_EQ(all_finite(m), oracle(m));
    for (Eigen::Index k = 0; k < m.size(); ++k) {
      for (const double v : specials) {
        auto bad = m;
        bad(k) = v;
        EXPECT_FALSE(all_finite(bad)) << "coefficient " << k << " = " << v;
        EXPECT_EQ(all_finite(bad), oracle(bad));
      }
    }
  };
  for (int round = 0; round < 20; ++round) {
    check(Eigen::Vector4d());
    check(Eigen::Matrix4d());
    check(Eigen::Vector2d());
    check(Eigen::Matrix2d());
    check(Eigen::MatrixXd(3, 5));
  }
}

// The hostile probe's repro: a first frame without time stamp, then UNIX times. The jump ends
// the old tracks (reported as deaths) and the tracker goes on with new ones.
TEST(TimeGap, AJumpEndsTracksAndTheTrackerGoesOn) {
  for (const Method method : {Method::kGnn, Method::kJipda}) {
    SCOPED_TRACE(method == Method::kGnn ? "gnn" : "jipda");
    TrackerConfig config = TrackerConfig::image_plane();
    config.method = method;
    Tracker t(config);
    const RowMatrixXd two = [] {
      RowMatrixXd b(2, 4);
      b << 100, 100, 140, 200, 600, 300, 640, 400;
      return b;
    }();
    step(t, two, std::nullopt);
    for (int k = 1; k <= 5; ++k) step(t, two, k / 30.0);
    ASSERT_EQ(t.tracks().size(), 2u);
    std::vector<std::int64_t> old_ids;
    for (const auto& track : t.tracks()) old_ids.push_back(track.id);
    const double unix_time = 1.7e9;
    const FrameResult jumped = step(t, two, unix_time);
    for (const auto id : old_ids)
      EXPECT_NE(std::find(jumped.deaths.begin(), jumped.deaths.end(), id), jumped.deaths.end());
    for (const auto& track : t.tracks())
      EXPECT_EQ(std::find(old_ids.begin(), old_ids.end(), track.id), old_ids.end());
    // Every later frame works, and the new tracks stay where the detections are.
    for (int k = 1; k <= 20; ++k) {
      const FrameResult r = step(t, two, unix_time + k / 30.0);
      EXPECT_TRUE(every_covariance_finite(t));
      for (Eigen::Index j = 0; j < r.boxes.rows(); ++j)
        EXPECT_LT(r.boxes.row(j).cwiseAbs().maxCoeff(), 1000.0);
    }
    EXPECT_EQ(t.tracks().size(), 2u);
  }
}

TEST(TimeGap, TheBoundIsTheConfiguredMultipleOfTheAreasSide) {
  // One track coasting: its position variance after dt is above sigma_max^2 = V exactly when the
  // CV model's prediction says so (computed here from motion.hpp's F and Q).
  TrackerConfig config;  // the paper's JIPDA, fixed noise: sigma_q, sigma_r in position units
  config.surveillance_area = 100.0 * 100.0;
  Tracker probe(config);
  const RowMatrixXd one = boxes_at(500.0, 500.0, 1);
  step(probe, one, 0.0);
  const Track born = probe.tracks().front();
  const TrackModel model(config);
  int ended = 0;
  for (const double dt : {1.0, 10.0, 14.0, 16.0, 20.0, 100.0}) {
    SCOPED_TRACE(dt);
    Track predicted = born;
    model.predict(predicted, dt);
    const double var = predicted.state.covariance(state::kX, state::kX);
    Tracker t(config);
    step(t, one, 0.0);
    const FrameResult r = step(t, RowMatrixXd(0, 4), dt);
    EXPECT_EQ(r.deaths.size() == 1, var > config.surveillance_area);
    ended += var > config.surveillance_area;
  }
  EXPECT_EQ(ended, 3);  // 16, 20 and 100 s
  config.kinematic.max_position_sigma = HUGE_VAL;  // disabled
  Tracker t(config);
  step(t, one, 0.0);
  EXPECT_TRUE(step(t, RowMatrixXd(0, 4), 100.0).deaths.empty());
}

TEST(TimeGap, AnInfiniteStepIsRefusedAndChangesNothing) {
  Tracker t(TrackerConfig::image_plane());
  step(t, boxes_at(300, 300, 2, 200.0), -1e308);
  const auto before = t.tracks();
  EXPECT_THROW_MSG(step(t, boxes_at(300, 300, 2, 200.0), 1e308), InvalidArgument,
                   "the time step since the previous frame must be finite and >= 0, got inf");
  ASSERT_EQ(t.tracks().size(), before.size());
  EXPECT_EQ(t.frame(), 1);
  EXPECT_EIGEN_NEAR(t.tracks()[0].state.mean, before[0].state.mean, 0.0);
}

TEST(FrameBound, AFrameAboveTheCapIsRefusedBeforeAnyWork) {
  TrackerConfig config = TrackerConfig::image_plane();
  config.detection.max_detections = 50;
  Tracker t(config);
  step(t, boxes_at(300, 300, 50), 0.0);
  const auto tracks = t.tracks().size();
  expect_invalid_containing([&] { step(t, boxes_at(300, 300, 51), 0.1); },
                            "the frame has 51 detections at or above detection.score_threshold, "
                            "more than detection.max_detections = 50");
  EXPECT_EQ(t.tracks().size(), tracks);
  EXPECT_EQ(t.frame(), 1);
  // Detections below the score threshold do not count.
  config.detection.score_threshold = 0.5;
  Tracker u(config);
  RowMatrixXd b = boxes_at(300, 300, 80);
  VectorXd s = VectorXd::Constant(80, 0.9);
  s.tail(40).setConstant(0.1);
  const RowMatrixXd none(0, 0);
  EXPECT_NO_THROW(u.step(FrameView{b, s, none, none, 0.0}));
  TrackerConfig bad;
  bad.detection.max_detections = 0;
  EXPECT_THROW_MSG(bad.validate(), InvalidArgument,
                   "detection.max_detections must be at least 1, got 0");
}

TEST(FrameBound, APileUpIsApproximatedWithValidProbabilities) {
  // 300 detections at one spot, twice: the second frame's 300 tracks form one dense cluster.
  TrackerConfig config = TrackerConfig::image_plane();
  Tracker t(config);
  step(t, boxes_at(500, 500, 300, 0.5), 0.0);
  const FrameResult r = step(t, boxes_at(500, 500, 300, 0.5), 1.0 / 30.0);
  EXPECT_GE(r.approximated_clusters, 1);
  EXPECT_TRUE((r.existence.array() >= 0.0).all() && (r.existence.array() <= 1.0).all());
  EXPECT_TRUE(every_covariance_finite(t));
}

TEST(BoundedAssociation, TheUpFrontBoundsNeverExceedTheTree) {
  // On random clusters, tree_size_lower_bound is at most the tree's node count, and
  // dense_block_exceeds(c, N) implies more than N nodes: the up-front decision is the tree's.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int decided = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + static_cast<int>(rng() % 9);
    const int m = 1 + static_cast<int>(rng() % 10);
    const double density = 0.3 + 0.7 * unit(rng);
    RowMatrixXd g = RowMatrixXd::Zero(n, m);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < m; ++i)
        if (unit(rng) < density) g(j, i) = 0.5 + 2.0 * unit(rng);
    const VectorXd r = VectorXd::Constant(n, 0.6);
    JipdaAssociationOptions o;
    o.p_detect = 0.9;
    o.clutter_density = 0.5;
    o.max_exact_nodes = std::size_t{1} << 30;
    const JipdaAssociation exact = jipda_association(g, r, o);
    ASSERT_EQ(exact.approximated_clusters, 0);
    // Rebuild the biggest cluster as the solver sees it (all weights positive).
    if (exact.largest_cluster < 2) continue;
    int cluster = 0;
    for (std::size_t k = 0; k < exact.cluster_sizes.size(); ++k)
      if (exact.cluster_sizes[k] == exact.largest_cluster) cluster = static_cast<int>(k);
    detail::AssociationCluster c;
    std::vector<int> local(static_cast<std::size_t>(m), -1);
    c.edge_begin = {0};
    for (int j = 0; j < n; ++j) {
      if (exact.cluster_of_track[static_cast<std::size_t>(j)] != cluster) continue;
      c.miss_weight.push_back(0.5);
      for (int i = 0; i < m; ++i) {
        if (g(j, i) <= 0.0) continue;
        if (local[static_cast<std::size_t>(i)] < 0) local[static_cast<std::size_t>(i)] = c.num_measurements++;
        c.edge_measurement.push_back(local[static_cast<std::size_t>(i)]);
        c.assign_weight.push_back(0.5);
      }
      c.edge_begin.push_back(static_cast<int>(c.edge_measurement.size()));
      ++c.num_tracks;
    }
    detail::ClusterFactors f;
    std::size_t nodes = 0;
    ASSERT_TRUE(detail::tree_factors(c, std::size_t{1} << 30, f, nodes));
    const auto layout = detail::tree_layout(c);
    EXPECT_LE(detail::tree_size_lower_bound(c, layout), nodes);
    EXPECT_FALSE(detail::dense_block_exceeds(c, nodes));
    if (nodes > 1 && detail::dense_block_exceeds(c, nodes / 2)) ++decided;
  }
  EXPECT_GT(decided, 10);  // the block bound is not vacuous on dense clusters
}

TEST(BoundedAssociation, ACompleteClusterPastTheBoundIsRecognisedUpFront) {
  // n tracks x n measurements, all gated: for n = 15 the tree fits 2^18 nodes (exact), for
  // n = 16 it does not (built with a larger bound to check), and the block bound says so
  // without building it.
  const auto complete = [](int n) {
    detail::AssociationCluster c;
    c.num_tracks = n;
    c.num_measurements = n;
    c.edge_begin = {0};
    for (int j = 0; j < n; ++j) {
      c.miss_weight.push_back(0.5);
      for (int i = 0; i < n; ++i) {
        c.edge_measurement.push_back(i);
        c.assign_weight.push_back(0.5);
      }
      c.edge_begin.push_back(static_cast<int>(c.edge_measurement.size()));
    }
    return c;
  };
  const std::size_t bound = JipdaConfig{}.max_exact_nodes;
  detail::ClusterFactors f;
  std::size_t nodes = 0;
  ASSERT_TRUE(detail::tree_factors(complete(15), bound, f, nodes));
  EXPECT_EQ(nodes, 245761u);
  EXPECT_FALSE(detail::dense_block_exceeds(complete(15), bound));
  EXPECT_TRUE(detail::dense_block_exceeds(complete(16), bound));
  EXPECT_FALSE(detail::tree_factors(complete(16), bound, f, nodes));
  EXPECT_TRUE(detail::tree_factors(complete(16), std::size_t{1} << 20, f, nodes));
  EXPECT_GT(nodes, bound);
}

TEST(BoundedAssociation, ADensePileUpReturnsNormalisedRows) {
  const int n = 300;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.2, 5.0);
  RowMatrixXd g(n, n);
  for (Eigen::Index k = 0; k < g.size(); ++k) g.data()[k] = u(rng) * 1e-3;
  const VectorXd r = VectorXd::Constant(n, 0.6);
  JipdaAssociationOptions o;
  o.p_detect = 0.7;
  o.clutter_density = 4e-6;
  const JipdaAssociation a = jipda_association(g, r, o);
  EXPECT_EQ(a.approximated_clusters, 1);
  EXPECT_EQ(a.hypothesis_nodes, 0u);
  for (int j = 0; j < n; ++j) EXPECT_NEAR(a.beta.row(j).sum(), 1.0, 1e-12);
  EXPECT_TRUE((a.beta.array() >= 0.0).all() && (a.beta.array() <= 1.0).all());
  EXPECT_TRUE((a.measurement_unassigned.array() >= 0.0).all());
  EXPECT_EQ(detail::belief_propagation_iterations(static_cast<std::size_t>(n) * n),
            detail::kBeliefPropagationMinIterations);
  EXPECT_EQ(detail::belief_propagation_iterations(10), detail::kBeliefPropagationMaxIterations);
}

TEST(Interrupt, ACancelledStepLeavesTheTrackerAsItWas) {
  TrackerConfig config = TrackerConfig::image_plane();
  Tracker t(config);
  step(t, boxes_at(500, 500, 200, 0.5), 0.0);
  const auto tracks = t.tracks();
  const auto ranks_before = t.detector_model().p_detect();
  int calls = 0;
  const Interrupt cancel([&calls] {
    ++calls;
    throw std::runtime_error("cancelled");
  });
  EXPECT_THROW_MSG(step(t, boxes_at(500, 500, 200, 0.5), 1.0 / 30.0, cancel), std::runtime_error,
                   "cancelled");
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(t.frame(), 1);
  ASSERT_EQ(t.tracks().size(), tracks.size());
  for (std::size_t j = 0; j < tracks.size(); ++j) {
    EXPECT_EQ(t.tracks()[j].id, tracks[j].id);
    EXPECT_EQ(t.tracks()[j].existence, tracks[j].existence);
    EXPECT_EIGEN_NEAR(t.tracks()[j].state.covariance, tracks[j].state.covariance, 0.0);
  }
  EXPECT_EQ(t.detector_model().p_detect(), ranks_before);
  // The same frame without the interrupt gives what a tracker that never saw the cancel gives.
  Tracker fresh(config);
  step(fresh, boxes_at(500, 500, 200, 0.5), 0.0);
  const FrameResult a = step(t, boxes_at(500, 500, 200, 0.5), 1.0 / 30.0);
  const FrameResult b = step(fresh, boxes_at(500, 500, 200, 0.5), 1.0 / 30.0);
  EXPECT_EQ(a.ids, b.ids);
  EXPECT_EIGEN_NEAR(a.existence, b.existence, 0.0);
}

TEST(Interrupt, ACancelledStepPutsBackEndedTracksAndEveryField) {
  // A cancelled step restores what prediction changed (PredictUndo) instead of copying the
  // tracks: the tracker's checkpoint (every field of every track, appearance memories included)
  // is byte-identical before and after the cancelled step, also when the step's time gap ends
  // some of the tracks, all of them, or none; and the step repeated without the interrupt gives
  // what a copy that never saw the cancel gives. JIPDA and GNN, with embeddings.
  for (const Method method : {Method::kJipda, Method::kGnn}) {
    TrackerConfig config = TrackerConfig::image_plane();
    config.method = method;
    config.kinematic.max_position_sigma = 0.05;  // a few seconds' gap ends a track
    Tracker t(config);
    std::mt19937 rng(17);
    std::normal_distribution<double> noise(0.0, 1.0);
    const RowMatrixXd none(0, 0);
    // Six walkers with 8-d embeddings; the last three go unseen for the final 3 frames, so
    // their covariances grow and a smaller gap ends them first.
    const auto frame = [&](int k, int seen) {
      RowMatrixXd boxes(seen, 4), emb(seen, 8);
      for (int w = 0; w < seen; ++w) {
        const double x = 100.0 + 150.0 * w + 2.0 * k + noise(rng), y = 300.0 + noise(rng);
        boxes.row(w) << x - 20.0, y - 100.0, x + 20.0, y;
        for (int d = 0; d < 8; ++d) emb(w, d) = (d == w ? 1.0 : 0.1) + 0.01 * noise(rng);
      }
      return std::make_pair(boxes, emb);
    };
    for (int k = 0; k < 40; ++k) {
      const auto [boxes, emb] = frame(k, k < 37 ? 6 : 3);
      const VectorXd s = VectorXd::Ones(boxes.rows());
      t.step(FrameView{boxes, s, emb, none, k / 25.0});
    }
    ASSERT_EQ(t.tracks().size(), 6u);
    // Gaps that end none, some and all of the tracks (found on copies of the tracker).
    std::vector<double> gaps;
    std::vector<std::size_t> ended;
    for (double gap = 0.04; gap < 1e6 && ended.size() < 3; gap *= 1.02) {
      Tracker probe = t;
      const auto [boxes, emb] = frame(40, 3);
      const VectorXd s = VectorXd::Ones(boxes.rows());
      const std::size_t d = probe.step(FrameView{boxes, s, emb, none, 39 / 25.0 + gap}).deaths.size();
      const std::size_t kind = d == 0 ? 0 : (d < 6 ? 1 : 2);
      if (kind == ended.size()) gaps.push_back(gap), ended.push_back(d);
    }
    ASSERT_EQ(gaps.size(), 3u) << "no gap ends some but not all tracks";
    EXPECT_EQ(ended[0], 0u);
    EXPECT_GT(ended[1], 0u);
    EXPECT_LT(ended[1], 6u);
    EXPECT_EQ(ended[2], 6u);
    const Interrupt cancel([] { throw std::runtime_error("cancelled"); });
    for (std::size_t g = 0; g < gaps.size(); ++g) {
      SCOPED_TRACE("method " + std::to_string(static_cast<int>(method)) + " gap " +
                   std::to_string(gaps[g]));
      const std::string before = t.save_state();
      const Tracker fresh = t;
      const auto [boxes, emb] = frame(40, 3);
      const VectorXd s = VectorXd::Ones(boxes.rows());
      const FrameView f{boxes, s, emb, none, 39 / 25.0 + gaps[g]};
      EXPECT_THROW(t.step(f, cancel), std::runtime_error);
      EXPECT_EQ(t.save_state(), before);
      EXPECT_THROW(t.step(f, cancel), std::runtime_error);  // twice: the undo storage is reused
      EXPECT_EQ(t.save_state(), before);
      Tracker a = t, b = fresh;
      const FrameResult ra = a.step(f), rb = b.step(f);
      EXPECT_EQ(ra.ids, rb.ids);
      EXPECT_EQ(ra.deaths, rb.deaths);
      EXPECT_EQ(ra.deaths.size(), ended[g]);
      EXPECT_EQ(a.save_state(), b.save_state());
    }
  }
}

TEST(Settings, AnIntegerOutOfRangeIsAnErrorNotASaturation) {
  TrackerConfig c;
  EXPECT_THROW_MSG(set_field(c, "jipda.max_exact_nodes", "99999999999999999999999"),
                   InvalidArgument,
                   "jipda.max_exact_nodes must be an integer in [0, 18446744073709551615], got "
                   "'99999999999999999999999'");
  EXPECT_EQ(c.jipda.max_exact_nodes, JipdaConfig{}.max_exact_nodes);
  EXPECT_THROW_MSG(set_field(c, "detection.max_detections", "1e3"), InvalidArgument,
                   "detection.max_detections must be an integer, got '1e3'");
  set_field(c, "detection.max_detections", "4096");
  EXPECT_EQ(c.detection.max_detections, 4096u);
  set_field(c, "kinematic.max_position_sigma", "inf");
  EXPECT_NO_THROW(c.validate());
}
