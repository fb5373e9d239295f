// pedtrack/runtime/coasting.hpp: CoastingRule on hand-built frame results, each trial and each
// decision worked out by hand (tests/python/test_coasting.py checks the rule against an
// independent implementation on MOT15 runs).
#include <gtest/gtest.h>

#include <vector>

#include "pedtrack/runtime/coasting.hpp"
#include "pedtrack/runtime/sequence.hpp"

using namespace pedtrack;

namespace {

constexpr double kFps = 10.0;

/// One track's row: a 40 x 100 box with left edge x (top 200, bottom 300), velocity (vx, 0).
struct Row {
  std::int64_t id;
  double x;
  double vx;
  int misses;
};

FrameResult frame(int k, const std::vector<Row>& rows, std::vector<std::int64_t> deaths = {}) {
  FrameResult res;
  res.timestamp = (k - 1) / kFps;
  const auto n = static_cast<Eigen::Index>(rows.size());
  res.boxes.resize(n, 4);
  res.velocities.resize(n, 2);
  res.existence = VectorXd::Ones(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const Row& r = rows[static_cast<std::size_t>(j)];
    res.ids.push_back(r.id);
    res.boxes.row(j) << r.x, 200.0, r.x + 40.0, 300.0;
    res.velocities.row(j) << r.vx, 0.0;
    res.misses.push_back(r.misses);
    res.confirmed.push_back(1);
    res.detection.push_back(r.misses == 0 ? 0 : -1);
  }
  res.deaths = std::move(deaths);
  return res;
}

ReportConfig coasting(int max_misses) {
  ReportConfig r;
  r.max_misses = max_misses;
  r.learn_coasting = true;
  return r;
}

}  // namespace

TEST(CoastingRule, IoUOfBoxes) {
  const double a[4] = {0, 0, 40, 100};
  const double b[4] = {10, 0, 50, 100};  // overlap 30 x 100 of a union 5000: 0.6
  const double c[4] = {40, 0, 80, 100};  // touching: 0
  EXPECT_DOUBLE_EQ(CoastingRule::iou(a, b), 3000.0 / 5000.0);
  EXPECT_DOUBLE_EQ(CoastingRule::iou(a, c), 0.0);
  EXPECT_DOUBLE_EQ(CoastingRule::iou(a, a), 1.0);
}

TEST(CoastingRule, TheUniformPriorWritesUntilTheReDetectionsDisagree) {
  CoastingRule rule(coasting(2));
  // Frame 1: track 1 detected at x = 100, moving 100 px/s. Frames 2-3: it coasts (its boxes the
  // predictions 110, 120). Frame 4: detected at x = 130, where the last coasted box (120) carried
  // 0.1 s at 100 px/s puts it: IoU 1, one agreeing trial at levels 1 and 2.
  rule.observe(frame(1, {{1, 100, 100, 0}}));
  EXPECT_TRUE(rule.allows(1));  // prior: a = 1/2
  EXPECT_DOUBLE_EQ(rule.agreement(1), 0.5);
  rule.observe(frame(2, {{1, 110, 100, 1}}));
  rule.observe(frame(3, {{1, 120, 100, 2}}));
  rule.observe(frame(4, {{1, 130, 100, 0}}));
  EXPECT_DOUBLE_EQ(rule.trials(1), 1.0);
  EXPECT_DOUBLE_EQ(rule.trials(2), 1.0);
  EXPECT_DOUBLE_EQ(rule.agreement(1), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(rule.agreement(2), 2.0 / 3.0);
  // Frame 5: coasts (140). Frame 6: detected at x = 200, 50 px off the prediction 150: overlap
  // 0 (boxes 40 wide): a disagreeing trial at level 1 only.
  rule.observe(frame(5, {{1, 140, 100, 1}}));
  rule.observe(frame(6, {{1, 200, 100, 0}}));
  EXPECT_DOUBLE_EQ(rule.trials(1), 2.0);
  EXPECT_DOUBLE_EQ(rule.trials(2), 1.0);
  EXPECT_DOUBLE_EQ(rule.agreement(1), 2.0 / 4.0);  // (1 + 1) / (2 + 2): still written
  EXPECT_TRUE(rule.allows(1));
  // One more miss-and-jump at level 1: (1 + 1) / (2 + 3) = 0.4 < 1/2, level 2 still 2/3.
  rule.observe(frame(7, {{1, 210, 100, 1}}));
  rule.observe(frame(8, {{1, 300, 100, 0}}));
  EXPECT_DOUBLE_EQ(rule.agreement(1), 0.4);
  EXPECT_FALSE(rule.allows(1));
  EXPECT_TRUE(rule.allows(2));
  EXPECT_TRUE(rule.allows(0));  // detected rows are always written
  EXPECT_TRUE(rule.allows(3));  // beyond max_misses: ReportConfig refuses them, not this rule
}

TEST(CoastingRule, ADeletedTrackIsNoTrialAndAPartialOverlapIsJudgedAtOneHalf) {
  CoastingRule rule(coasting(1));
  // Track 1 coasts in frame 2 and is deleted in frame 3: no trial.
  rule.observe(frame(1, {{1, 100, 0, 0}}));
  rule.observe(frame(2, {{1, 100, 0, 1}}));
  rule.observe(frame(3, {}, {1}));
  EXPECT_DOUBLE_EQ(rule.trials(1), 0.0);
  // Track 2 coasts, then is detected 13.4 px to the right of its prediction (still at x = 200):
  // overlap 26.6 of 53.4 wide, IoU 26.6 / 53.4 < 0.5: disagrees. Track 3 is detected 13.2 px
  // off: IoU 26.8 / 53.2 > 0.5: agrees.
  rule.observe(frame(4, {{2, 200, 0, 0}, {3, 500, 0, 0}}));
  rule.observe(frame(5, {{2, 200, 0, 1}, {3, 500, 0, 1}}));
  rule.observe(frame(6, {{2, 213.4, 0, 0}, {3, 513.2, 0, 0}}));
  EXPECT_DOUBLE_EQ(rule.trials(1), 2.0);
  EXPECT_DOUBLE_EQ(rule.agreement(1), (1.0 + 1.0) / (2.0 + 2.0));
  // A new track under a reused id after a deletion starts fresh (no trial on its first row).
  rule.observe(frame(7, {{1, 900, 0, 0}}));
  EXPECT_DOUBLE_EQ(rule.trials(1), 2.0);
}

TEST(CoastingRule, OffItAllowsEveryRowAndTheReportRuleUsesIt) {
  ReportConfig off = coasting(2);
  off.learn_coasting = false;
  CoastingRule idle(off);
  EXPECT_FALSE(idle.enabled());
  idle.observe(frame(1, {{1, 100, 0, 0}}));
  idle.observe(frame(2, {{1, 100, 0, 1}}));
  idle.observe(frame(3, {{1, 300, 0, 0}}));
  EXPECT_TRUE(idle.allows(1));

  // ReportRule: three disagreeing level-1 trials ((1 + 0) / (2 + 3) = 0.2), then a coasting
  // row is not written while a detected one is.
  TrackerConfig config;
  config.report = coasting(1);
  ReportRule rule(config);
  int k = 1;
  for (int trial = 0; trial < 3; ++trial) {
    rule.observe(frame(k++, {{1, 100, 0, 0}}));
    rule.observe(frame(k++, {{1, 100, 0, 1}}));
    rule.observe(frame(k++, {{1, 300, 0, 0}}));
    rule.observe(frame(k++, {{1, 100, 0, 0}}));
  }
  EXPECT_DOUBLE_EQ(rule.coasting().agreement(1), 0.2);
  rule.observe(frame(k++, {{1, 100, 0, 1}, {2, 500, 0, 0}}));
  ASSERT_EQ(rule.mask().size(), 2u);
  EXPECT_FALSE(rule.mask()[0]);
  EXPECT_TRUE(rule.mask()[1]);
  EXPECT_EQ(rule.written_id(2), 2);
}

TEST(CoastingRule, AHugeMaxMissesCostsNothingUntilTracksCoastThatLong) {
  ReportConfig report = coasting(2147483647);  // "coast until deleted"
  CoastingRule rule(report);
  EXPECT_DOUBLE_EQ(rule.agreement(1000000), 0.5);  // no trial at that level yet: the prior
  rule.observe(frame(1, {{1, 100, 0, 0}}));
  for (int k = 2; k <= 4; ++k) rule.observe(frame(k, {{1, 100, 0, k - 1}}));
  rule.observe(frame(5, {{1, 100, 0, 0}}));  // after 3 misses, on its prediction
  EXPECT_DOUBLE_EQ(rule.trials(3), 1.0);
  EXPECT_DOUBLE_EQ(rule.trials(4), 0.0);
  EXPECT_DOUBLE_EQ(rule.agreement(3), 2.0 / 3.0);
  EXPECT_TRUE(rule.allows(2147483647));
  EXPECT_THROW(rule.agreement(0), InvalidArgument);
}
