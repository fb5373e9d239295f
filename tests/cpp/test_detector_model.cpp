// pedtrack/learning/detector_model.hpp: the rank transform against a brute-force mid-rank and its
// invariance to increasing transforms; the online EM against synthetic streams drawn from known
// target and clutter score distributions with the true origins as the E-step's evidence; and
// finite, in-range estimates on adversarial streams.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "pedtrack/learning/detector_model.hpp"

using namespace pedtrack;

namespace {

LearningConfig learning() {
  LearningConfig c;
  c.score_evidence = true;
  c.learn_rates = true;
  return c;
}

}  // namespace

TEST(ScoreRanks, MidRankOfTheWindowAndInvariantToIncreasingTransforms) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> level(0, 40);  // ties on purpose
  ScoreRanks a(50), b(50);
  std::vector<double> window;
  for (int k = 0; k < 300; ++k) {
    const double s = level(rng) / 40.0;
    a.add(s);
    b.add(100.0 * s - 50.0);
    window.push_back(s);
    if (window.size() > 50) window.erase(window.begin());
    const double probe = level(rng) / 40.0;
    double less = 0.0, equal = 0.0;
    for (const double w : window) {
      less += w < probe;
      equal += w == probe;
    }
    const double expected = (less + 0.5 * (equal + 1.0)) / (static_cast<double>(window.size()) + 1.0);
    EXPECT_DOUBLE_EQ(a.rank(probe), expected);
    EXPECT_EQ(a.rank(probe), b.rank(100.0 * probe - 50.0));
  }
  EXPECT_EQ(a.size(), 50u);
}

TEST(ScoreRanks, AddAndRankEqualsAddingThenRankingAndUndoRestoresTheWindow) {
  // add_and_rank (the Tracker's path) against a copy that adds the frame score by score and
  // then ranks it: the same ranks bit for bit and the same window after. undo_adds against a copy that never saw the frame: the
  // same ranks for probes, the same size, and the same ranks over the frames that follow (so the
  // arrival order, which decides what leaves next, is restored). Windows smaller than a frame,
  // not yet full, filling within the frame, and full; ties included.
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> level(0, 40);
  std::uniform_int_distribution<int> frame_size(0, 12);
  for (const int window : {1, 5, 50, 300}) {
    ScoreRanks ranks(window);
    for (int k = 0; k < 300; ++k) {
      const int n = k % 29 == 0 ? window + 2 : frame_size(rng);
      VectorXd s(n);
      for (int i = 0; i < n; ++i) s(i) = level(rng) / 40.0;
      VectorXd expected(n), u;
      const ScoreRanks before = ranks;
      ScoreRanks sequential = before;
      for (int i = 0; i < n; ++i) sequential.add(s(i));
      for (int i = 0; i < n; ++i) expected(i) = sequential.rank(s(i));
      if (k % 3 == 0) {  // a cancelled step: added, then taken back
        ranks.add_and_rank(s, u);
        ASSERT_EQ(u, expected) << "window " << window << " frame " << k;
        ranks.undo_adds();
        ranks.undo_adds();  // a second call does nothing
        ASSERT_EQ(ranks.size(), before.size());
        for (int q = 0; q <= 40; ++q) ASSERT_EQ(ranks.rank(q / 40.0), before.rank(q / 40.0));
        // the frames after: the same ranks as the copy that never saw the cancelled frame
        ScoreRanks a = ranks, b = before;
        for (int f = 0; f < 3; ++f) {
          VectorXd next(frame_size(rng) + 1), ua, ub;
          for (int i = 0; i < next.size(); ++i) next(i) = level(rng) / 40.0;
          a.add_and_rank(next, ua);
          b.add_and_rank(next, ub);
          ASSERT_EQ(ua, ub) << "window " << window << " frame " << k;
        }
      }
      ranks.add_and_rank(s, u);
      ASSERT_EQ(u, expected) << "window " << window << " frame " << k;
      for (int q = 0; q <= 40; ++q) ASSERT_EQ(ranks.rank(q / 40.0), sequential.rank(q / 40.0));
    }
  }
}

TEST(ScoreRanks, FramesRankedFromTheirInsertionsEqualRankingAfterwards) {
  // add_and_rank ranks a frame of up to kFusedFrame scores from its insertions (corrected for
  // the frame's later additions and removals): against a copy that adds score by score and
  // then ranks, with continuous scores (the path taken), repeats within the frame and of the
  // window, +-inf, windows smaller than a frame, and frames on both sides of kFusedFrame.
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 39);
  std::uniform_int_distribution<int> frame_size(0, static_cast<int>(ScoreRanks::kFusedFrame) + 4);
  const double inf = std::numeric_limits<double>::infinity();
  for (const int window : {1, 3, 17, 200, 2048}) {
    ScoreRanks ranks(window);
    std::vector<double> recent;
    for (int frame = 0; frame < 400; ++frame) {
      const int n = frame_size(rng);
      VectorXd s(n);
      for (int i = 0; i < n; ++i) {
        const int k = kind(rng);
        s(i) = k == 0   ? inf
               : k == 1 ? -inf
               : k < 6 && !recent.empty() ? recent[static_cast<std::size_t>(k) % recent.size()]
               : k < 8 && i > 0 ? s(i - 1)
                                : uniform(rng);
        recent.push_back(s(i));
        if (recent.size() > 50) recent.erase(recent.begin());
      }
      ScoreRanks sequential = ranks;
      for (int i = 0; i < n; ++i) sequential.add(s(i));
      VectorXd u;
      ranks.add_and_rank(s, u);
      for (int i = 0; i < n; ++i)
        ASSERT_EQ(u(i), sequential.rank(s(i))) << "window " << window << " frame " << frame
                                                 << " score " << s(i);
      ASSERT_EQ(ranks.size(), sequential.size());
    }
  }
}

TEST(ScoreRanks, LargeWindowMatchesBruteForceAcrossBlockSplits) {
  // Enough scores that the sorted window splits into many blocks (ScoreRanks::kBlock), with
  // heavy ties that straddle block boundaries.
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> level(0, 9);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int window = 3000;
  ScoreRanks ranks(window);
  std::vector<double> kept;
  for (int k = 0; k < 9000; ++k) {
    const double s = k % 3 == 0 ? level(rng) : normal(rng);
    ranks.add(s);
    kept.push_back(s);
    if (kept.size() > static_cast<std::size_t>(window)) kept.erase(kept.begin());
    if (k % 97 != 0) continue;
    for (const double probe : {s, static_cast<double>(level(rng)), normal(rng), -1e9, 1e9}) {
      double less = 0.0, equal = 0.0;
      for (const double w : kept) {
        less += w < probe;
        equal += w == probe;
      }
      ASSERT_EQ(ranks.rank(probe), (less + 0.5 * (equal + 1.0)) / (kept.size() + 1.0));
    }
  }
  EXPECT_EQ(ranks.size(), static_cast<std::size_t>(window));
  // A detector without scores (every score 1): whole blocks of ties; mid-rank 1/2 once full.
  for (int k = 0; k < 2 * window; ++k) ranks.add(1.0);
  EXPECT_EQ(ranks.rank(1.0), 0.5 * (window + 1.0) / (window + 1.0));
  EXPECT_EQ(ranks.rank(0.5), 0.5 / (window + 1.0));
  EXPECT_EQ(ranks.rank(2.0), (window + 0.5) / (window + 1.0));
}

TEST(ScoreRanks, InfiniteScoresRankAsTheirOrderSaysAgainstBruteForce) {
  // A block's unused slots hold NaN (ScoreRanks::rank_in), which no comparison counts: scores of
  // +-inf (a detector's margin or logit that overflowed) still rank by order, as brute force
  // counts them, across block splits, removals and merges.
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 5);
  const double inf = std::numeric_limits<double>::infinity();
  const int window = 400;
  ScoreRanks ranks(window);
  std::vector<double> kept;
  for (int k = 0; k < 4000; ++k) {
    const int c = kind(rng);
    const double s = c == 0 ? inf : c == 1 ? -inf : uniform(rng);
    ranks.add(s);
    kept.push_back(s);
    if (kept.size() > static_cast<std::size_t>(window)) kept.erase(kept.begin());
    for (const double probe : {s, inf, -inf, 0.0, uniform(rng)}) {
      double less = 0.0, equal = 0.0;
      for (const double w : kept) {
        less += w < probe;
        equal += w == probe;
      }
      ASSERT_EQ(ranks.rank(probe), (less + 0.5 * (equal + 1.0)) / (kept.size() + 1.0))
          << "add " << k << " probe " << probe;
    }
  }
}

TEST(ScoreRanks, DriftingScoresSplitAndMergeBlocksAndMatchBruteForce) {
  // Scores that drift up then down (a detector whose calibration changes): the window's
  // smallest values leave while new ones arrive at the top, so blocks split at one end and
  // empty or merge at the other. Every rank against counting the window by brute force, for
  // add_and_rank and for a copy that adds the frame score by score.
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::uniform_int_distribution<int> frame_size(0, 40);
  for (const int window : {64, 129, 2048}) {
    ScoreRanks ranks(window);
    std::vector<double> kept;
    for (int frame = 0; frame < 600; ++frame) {
      const double level = frame < 300 ? 0.05 * frame : 0.05 * (600 - frame);
      const int n = frame_size(rng);
      VectorXd s(n);
      for (int i = 0; i < n; ++i)
        s(i) = i % 5 == 0 ? std::round(level) : level + noise(rng);  // ties among the drift
      VectorXd u;
      ScoreRanks sequential = ranks;
      ranks.add_and_rank(s, u);
      for (int i = 0; i < n; ++i) {
        sequential.add(s(i));
        kept.push_back(s(i));
        if (kept.size() > static_cast<std::size_t>(window)) kept.erase(kept.begin());
      }
      for (int i = 0; i < n; ++i) {
        double less = 0.0, equal = 0.0;
        for (const double w : kept) {
          less += w < s(i);
          equal += w == s(i);
        }
        const double expected = (less + 0.5 * (equal + 1.0)) / (kept.size() + 1.0);
        ASSERT_EQ(sequential.rank(s(i)), expected) << "window " << window << " frame " << frame;
        ASSERT_EQ(u(i), expected) << "window " << window << " frame " << frame;
      }
      ASSERT_EQ(ranks.size(), kept.size());
    }
  }
}

TEST(DetectorModel, RecoversDetectionProbabilityClutterRateAndScoreDensities) {
  // Truth: 8 targets, P_D = 0.75, 5 clutter detections per frame; target scores N(2, 1),
  // clutter scores N(0, 1) (any scale: only ranks matter).
  std::mt19937 rng(3);
  const double p_detect = 0.75, clutter_rate = 5.0;
  const int targets = 8, frames = 3000;
  LearningConfig c = learning();
  c.memory_frames = 100000.0;  // a stationary stream: keep everything
  DetectorModel model(c, JipdaConfig{});
  std::bernoulli_distribution detected(p_detect);
  std::poisson_distribution<int> clutter(clutter_rate);
  std::normal_distribution<double> target_score(2.0, 1.0), clutter_score(0.0, 1.0);
  // Brute-force histograms of the ranks by true origin (the oracle of the densities).
  const int bins = c.score_bins;
  std::vector<double> target_hist(bins, 0.0), clutter_hist(bins, 0.0);
  for (int f = 0; f < frames; ++f) {
    std::vector<double> scores, origin;  // origin 1: target
    for (int t = 0; t < targets; ++t)
      if (detected(rng)) {
        scores.push_back(target_score(rng));
        origin.push_back(1.0);
      }
    for (int k = clutter(rng); k > 0; --k) {
      scores.push_back(clutter_score(rng));
      origin.push_back(0.0);
    }
    const VectorXd s = Eigen::Map<VectorXd>(scores.data(), static_cast<Eigen::Index>(scores.size()));
    const VectorXd u = model.rank_frame(s);
    VectorXd unassigned(u.size());
    for (Eigen::Index i = 0; i < u.size(); ++i) {
      unassigned(i) = 1.0 - origin[static_cast<std::size_t>(i)];
      if (f >= frames / 2) {
        const int b = std::min(bins - 1, static_cast<int>(u(i) * bins));
        (origin[static_cast<std::size_t>(i)] > 0 ? target_hist : clutter_hist)[b] += 1.0;
      }
    }
    model.learn({u, unassigned, 0.99 * targets});
  }
  EXPECT_NEAR(model.p_detect() * 0.99, p_detect, 0.02);
  // Clutter and new targets share the unassigned mass; with no births the split should give
  // nearly all of it to clutter. The priors (15 clutter and 0.1 births per frame, 50 frames of
  // weight) pull the estimate by (15 + 0.1 - 5) * 50 / 3050 = 0.17 after 3000 frames.
  EXPECT_NEAR(model.clutter_count() + model.birth_count(), clutter_rate + 0.17, 0.1);
  EXPECT_LT(model.birth_count(), 0.5);
  double t_total = 0.0, c_total = 0.0;
  for (int b = 0; b < bins; ++b) {
    t_total += target_hist[b];
    c_total += clutter_hist[b];
  }
  for (int b = 0; b < bins; ++b) {
    const double u = (b + 0.5) / bins;
    EXPECT_NEAR(model.target_density(u), bins * target_hist[b] / t_total, 0.25) << b;
    EXPECT_NEAR(model.clutter_density(u), bins * clutter_hist[b] / c_total, 0.25) << b;
  }
  // Evidence points the right way: high ranks favour targets.
  EXPECT_GT(model.log_score_ratio(0.95), 1.0);
  EXPECT_LT(model.log_score_ratio(0.05), -1.0);
}

TEST(DetectorModel, StaysFiniteAndInRangeOnAdversarialStreams) {
  const std::vector<int> counts = {0, 1, 30};
  for (int scenario = 0; scenario < 3; ++scenario) {
    DetectorModel model(learning(), JipdaConfig{});
    for (int f = 0; f < 1000; ++f) {
      const int n = scenario == 0 ? 0 : 25;  // 0: no detections at all
      VectorXd s = VectorXd::Constant(n, scenario == 2 ? 0.5 : 0.0);  // 2: every score equal
      if (scenario == 1)
        for (int i = 0; i < n; ++i) s(i) = (f * 7 + i * 13) % 101;  // 1: all clutter
      const VectorXd u = model.rank_frame(s);
      const VectorXd unassigned = VectorXd::Ones(n);
      model.learn({u, unassigned, scenario == 1 ? 0.0 : 3.0});
    }
    EXPECT_GE(model.p_detect(), DetectorModel::kMinDetect);
    EXPECT_LE(model.p_detect(), DetectorModel::kMaxDetect);
    EXPECT_TRUE(std::isfinite(model.clutter_count()) && model.clutter_count() > 0.0);
    EXPECT_TRUE(std::isfinite(model.birth_count()) && model.birth_count() > 0.0);
    for (int b = 0; b < 10; ++b) {
      const double u = (b + 0.5) / 10.0;
      EXPECT_TRUE(std::isfinite(model.log_score_ratio(u))) << scenario;
      const double q = model.new_target_probability(u);
      EXPECT_TRUE(q > 0.0 && q < 1.0) << scenario;
    }
  }
}

TEST(DetectorModel, OffMeansTheConfiguredValues) {
  JipdaConfig prior;
  prior.p_detect = 0.6;
  prior.clutter_count = 3.0;
  DetectorModel model(LearningConfig{}, prior);
  const VectorXd u = model.rank_frame(VectorXd::Constant(4, 1.0));
  model.learn({u, VectorXd::Ones(4), 2.0});
  EXPECT_EQ(model.p_detect(), 0.6);
  EXPECT_EQ(model.clutter_count(), 3.0);
  EXPECT_EQ(model.log_score_ratio(0.9), 0.0);
}
