// pedtrack/runtime/duplicates.hpp: the same-target statistic against its closed form for
// independent coordinates, the threshold against the published chi-square(4) quantile, and the
// rule on hand-built tracks (which track ends, and the cases that must keep both).
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/runtime/duplicates.hpp"
#include "pedtrack/runtime/tracker.hpp"

using namespace pedtrack;

namespace {

/// A confirmed track at (x, y) moving with (vx, vy), diagonal covariance `var` on every state
/// coordinate, that took detection `detection` this frame.
Track track(std::int64_t id, double x, double vx, double y, double vy, int hits,
            std::int64_t detection, double var = 4.0) {
  Track t;
  t.id = id;
  t.state.mean << x, vx, y, vy;
  t.state.covariance = StateCovariance::Identity() * var;
  t.hits = hits;
  t.confirmed = true;
  t.detection = detection;
  return t;
}

std::vector<std::int64_t> ended_ids(const std::vector<Track>& tracks, double p = 0.95) {
  DuplicateTracks rule(p);
  std::vector<char> ends;
  rule.find(tracks, ends);
  EXPECT_EQ(ends.size(), tracks.size());
  std::vector<std::int64_t> ids;
  for (std::size_t j = 0; j < tracks.size(); ++j)
    if (ends[j]) ids.push_back(tracks[j].id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

}  // namespace

TEST(Duplicates, TheStatisticIsTheSumOfSquaredDifferencesOverSummedVariances) {
  Track a = track(1, 10.0, 2.0, 20.0, -1.0, 5, 0);
  Track b = track(2, 13.0, 1.0, 18.0, 0.0, 5, 0);
  a.state.covariance.diagonal() << 1.0, 2.0, 3.0, 4.0;
  b.state.covariance.diagonal() << 3.0, 2.0, 1.0, 0.0;
  // independent coordinates: d^2 = sum_k (a_k - b_k)^2 / (var_a,k + var_b,k)
  const double expected = 9.0 / 4.0 + 1.0 / 4.0 + 4.0 / 4.0 + 1.0 / 4.0;
  EXPECT_NEAR(same_target_distance2(a, b), expected, 1e-12);
  EXPECT_NEAR(same_target_distance2(b, a), expected, 1e-12);
}

TEST(Duplicates, TheStatisticUsesTheCorrelations) {
  Track a = track(1, 1.0, 0.0, 1.0, 0.0, 5, 0, 0.0);
  Track b = track(2, 0.0, 0.0, 0.0, 0.0, 5, 0, 0.0);
  // a's x and y errors strongly correlated: a difference along (1, 1) is likely
  a.state.covariance = StateCovariance::Identity();
  a.state.covariance(0, 2) = a.state.covariance(2, 0) = 0.9;
  // [[1, .9], [.9, 1]]^{-1} applied to (1, 1) / 2 coordinates: (1, 1) S^{-1} (1, 1)^T = 2 / 1.9
  EXPECT_NEAR(same_target_distance2(a, b), 2.0 / 1.9, 1e-12);
}

TEST(Duplicates, TheThresholdIsThePublishedChiSquareQuantileWithFourDegrees) {
  // chi-square tables (e.g. NIST/SEMATECH e-Handbook, 1.3.6.7.4): 9.488 at 0.95, 13.277 at 0.99
  EXPECT_NEAR(DuplicateTracks(0.95).threshold(), 9.488, 5e-4);
  EXPECT_NEAR(DuplicateTracks(0.99).threshold(), 13.277, 5e-4);
  EXPECT_FALSE(DuplicateTracks(0.0).enabled());
  EXPECT_THROW(DuplicateTracks(1.0), InvalidArgument);
  EXPECT_THROW(DuplicateTracks(-0.1), InvalidArgument);
}

TEST(Duplicates, TheTrackWithFewerHitsEnds) {
  EXPECT_EQ(ended_ids({track(7, 100.0, 5.0, 200.0, 0.0, 30, 3),
                       track(9, 101.0, 5.0, 200.5, 0.0, 4, 3)}),
            std::vector<std::int64_t>{9});
  EXPECT_EQ(ended_ids({track(7, 100.0, 5.0, 200.0, 0.0, 4, 3),
                       track(9, 101.0, 5.0, 200.5, 0.0, 30, 3)}),
            std::vector<std::int64_t>{7});
}

TEST(Duplicates, OnEqualHitsTheLaterBornEnds) {
  EXPECT_EQ(ended_ids({track(12, 100.0, 5.0, 200.0, 0.0, 8, 0),
                       track(5, 100.0, 5.0, 200.0, 0.0, 8, 0)}),
            std::vector<std::int64_t>{12});
}

TEST(Duplicates, TracksOnDifferentDetectionsAreKept) {
  EXPECT_TRUE(ended_ids({track(1, 100.0, 5.0, 200.0, 0.0, 8, 0),
                         track(2, 100.0, 5.0, 200.0, 0.0, 3, 1)})
                  .empty());
  // a missed track (detection -1) is never a duplicate, even of another missed track
  EXPECT_TRUE(ended_ids({track(1, 100.0, 5.0, 200.0, 0.0, 8, -1),
                         track(2, 100.0, 5.0, 200.0, 0.0, 3, -1)})
                  .empty());
}

TEST(Duplicates, PeopleWhoCrossOnOneDetectionAreKept) {
  // same place and detection, opposite velocities: d^2 = (2 * 6)^2 / 8 = 18 > 9.49
  EXPECT_TRUE(ended_ids({track(1, 100.0, 6.0, 200.0, 0.0, 8, 2),
                         track(2, 100.0, -6.0, 200.0, 0.0, 3, 2)})
                  .empty());
  // the same pair moving alike: d^2 = 0
  EXPECT_EQ(ended_ids({track(1, 100.0, 6.0, 200.0, 0.0, 8, 2),
                       track(2, 100.0, 6.0, 200.0, 0.0, 3, 2)}),
            std::vector<std::int64_t>{2});
}

TEST(Duplicates, TheTestDecidesAtItsQuantile) {
  // d^2 = dx^2 / 8 on x alone: just inside and just outside 9.488
  const double inside = std::sqrt(8.0 * 9.48), outside = std::sqrt(8.0 * 9.50);
  EXPECT_EQ(ended_ids({track(1, 0.0, 0.0, 0.0, 0.0, 8, 0), track(2, inside, 0.0, 0.0, 0.0, 3, 0)}),
            std::vector<std::int64_t>{2});
  EXPECT_TRUE(
      ended_ids({track(1, 0.0, 0.0, 0.0, 0.0, 8, 0), track(2, outside, 0.0, 0.0, 0.0, 3, 0)})
          .empty());
}

TEST(Duplicates, TentativeTracksAndTheRuleOffKeepEverything) {
  std::vector<Track> pair = {track(1, 100.0, 5.0, 200.0, 0.0, 8, 0),
                             track(2, 100.0, 5.0, 200.0, 0.0, 3, 0)};
  EXPECT_TRUE(ended_ids(pair, 0.0).empty());
  pair[1].confirmed = false;
  EXPECT_TRUE(ended_ids(pair).empty());
}

TEST(Duplicates, EveryPairEndsItsWeakerTrackWhateverTheOrder) {
  // three tracks on detection 4, all alike: the two weaker end; a fourth on detection 5 stays
  std::vector<Track> tracks = {track(3, 50.0, 1.0, 60.0, 0.0, 2, 4),
                               track(1, 50.5, 1.0, 60.0, 0.0, 9, 4),
                               track(8, 50.0, 1.0, 60.5, 0.0, 5, 5),
                               track(2, 49.5, 1.0, 60.0, 0.0, 5, 4)};
  const std::vector<std::int64_t> expected = {2, 3};
  std::sort(tracks.begin(), tracks.end(),
            [](const Track& a, const Track& b) { return a.id < b.id; });
  do {
    EXPECT_EQ(ended_ids(tracks), expected);
  } while (std::next_permutation(tracks.begin(), tracks.end(), [](const Track& a, const Track& b) {
    return a.id < b.id;
  }));
}

TEST(Duplicates, TheLearnedDefaultsHaveTheRuleAndValidationNamesTheField) {
  EXPECT_DOUBLE_EQ(TrackerConfig::image_plane().jipda.duplicate_test, 0.95);
  EXPECT_DOUBLE_EQ(TrackerConfig::ground_plane().jipda.duplicate_test, 0.95);
  EXPECT_DOUBLE_EQ(TrackerConfig{}.jipda.duplicate_test, 0.0);
  EXPECT_DOUBLE_EQ(TrackerConfig::mot15_frcnn().jipda.duplicate_test, 0.0);
  TrackerConfig c = TrackerConfig::image_plane();
  c.jipda.duplicate_test = 1.0;
  try {
    c.validate();
    FAIL() << "duplicate_test 1 validated";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("jipda.duplicate_test"), std::string::npos) << e.what();
  }
}

TEST(Duplicates, ATrackerEndsASecondTrackBornOnTheSamePerson) {
  // One person walks right at 60 px/s; the detector gives two boxes for them in frames 1-3
  // (the second 4 px to the right) and one box afterwards. Both boxes start tracks; once the
  // second box stops, both tracks take the one detection, and with the rule on the weaker ends.
  auto run = [](double p) {
    TrackerConfig c = TrackerConfig::image_plane();
    c.jipda.duplicate_test = p;
    Tracker tracker(c);
    int most_alive_after = 0;
    for (int k = 0; k < 40; ++k) {
      const double x = 100.0 + 2.0 * k;
      RowMatrixXd boxes(k < 3 ? 2 : 1, 4);
      boxes.row(0) << x, 200.0, x + 40.0, 300.0;
      if (k < 3) boxes.row(1) << x + 4.0, 200.0, x + 44.0, 300.0;
      const VectorXd scores = VectorXd::Constant(boxes.rows(), 0.9);
      const RowMatrixXd none(0, 0);
      tracker.step(FrameView{boxes, scores, none, none, k / 30.0});
      const auto confirmed = std::count_if(tracker.tracks().begin(), tracker.tracks().end(),
                                           [](const Track& t) { return t.confirmed; });
      if (k >= 20) most_alive_after = std::max(most_alive_after, static_cast<int>(confirmed));
    }
    return most_alive_after;
  };
  EXPECT_EQ(run(0.95), 1);
  EXPECT_EQ(run(0.0), 2) << "the scenario no longer makes a duplicate track; rebuild it";
}
