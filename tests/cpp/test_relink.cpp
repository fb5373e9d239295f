// pedtrack/runtime/relink.hpp: IdLinker on hand-built frame results, where the link that the
// rule asks for is worked out by hand in each test (tests/python/test_relink.py checks it against
// an independent implementation on MOT15 runs).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <vector>

#include "pedtrack/runtime/relink.hpp"

using namespace pedtrack;

namespace {

constexpr double kFps = 10.0;
constexpr double kHeight = 100.0;

/// One track's row: a 40 x kHeight box with left edge x, bottom at y = 300, velocity (vx, 0).
struct Row {
  std::int64_t id;
  double x;
  double vx;
  int misses;
  bool reported;
  double height = kHeight;
};

/// Feeds frames 1..n (time (k - 1) / kFps) to a linker; rows[k] are frame k's rows and
/// deaths[k] the ids deleted in frame k. Returns the written id of every reported row, per id.
struct Script {
  std::map<int, std::vector<Row>> rows;
  std::map<int, std::vector<std::int64_t>> deaths;

  /// Track `id` on frames [first, last], left edge x0 + vx (k - first) / kFps, detected until
  /// frame `coast_from` (exclusive), reported on its detected frames from `report_from` on.
  void track(std::int64_t id, int first, int last, double x0, double vx, int coast_from,
             int report_from, double height = kHeight) {
    for (int k = first; k <= last; ++k) {
      const int misses = k < coast_from ? 0 : k - coast_from + 1;
      rows[k].push_back({id, x0 + vx * (k - first) / kFps, vx, misses,
                         k >= report_from && misses == 0, height});
    }
  }

  std::map<std::int64_t, std::vector<std::int64_t>> run(const ReportConfig& report) const {
    IdLinker linker(report);
    std::map<std::int64_t, std::vector<std::int64_t>> written;
    int last = 0;
    for (const auto& [k, r] : rows) last = std::max(last, k);
    for (const auto& [k, d] : deaths) last = std::max(last, k);
    for (int k = 1; k <= last; ++k) {
      FrameResult res;
      res.timestamp = (k - 1) / kFps;
      const auto it = rows.find(k);
      const std::vector<Row> none;
      const std::vector<Row>& r = it != rows.end() ? it->second : none;
      const auto n = static_cast<Eigen::Index>(r.size());
      res.boxes.resize(n, 4);
      res.velocities.resize(n, 2);
      std::vector<std::uint8_t> reported;
      for (Eigen::Index j = 0; j < n; ++j) {
        const Row& row = r[static_cast<std::size_t>(j)];
        res.ids.push_back(row.id);
        res.boxes.row(j) << row.x, 300.0 - row.height, row.x + 40.0, 300.0;
        res.velocities.row(j) << row.vx, 0.0;
        res.misses.push_back(row.misses);
        reported.push_back(row.reported);
      }
      const auto d = deaths.find(k);
      if (d != deaths.end()) res.deaths = d->second;
      linker.observe(res, reported);
      for (const Row& row : r)
        if (row.reported) written[row.id].push_back(linker.written_id(row.id));
    }
    return written;
  }
};

ReportConfig linking(double gap) {
  ReportConfig r;
  r.link_gap = gap;
  return r;
}

/// Track 1: detected on frames 1-10 at 50 px/s from x = 100 (its last detected left edge is
/// 100 + 50 * 0.9 = 145), coasting on 11-12, deleted in frame 13.
Script lost_track() {
  Script s;
  s.track(1, 1, 12, 100.0, 50.0, 11, 1);
  s.deaths[13] = {1};
  return s;
}

}  // namespace

TEST(IdLinker, ANewTrackWhereTheLostOneWouldBeTakesItsId) {
  Script s = lost_track();
  // Born in frame 20, 1 s after frame 10: carried, track 1's left edge is 145 + 50 = 195. Born
  // at 205: d = 10 / 100 = 0.1 < 0.15 + 0.25 * 1.
  s.track(2, 20, 30, 205.0, 50.0, 31, 20);
  // Born in frame 21 far away: d = (700 - 195 - 5) / 100 = 5.
  s.track(3, 21, 30, 700.0, 0.0, 31, 21);
  const auto w = s.run(linking(2.0));
  EXPECT_EQ(w.at(1), std::vector<std::int64_t>(10, 1));
  EXPECT_EQ(w.at(2), std::vector<std::int64_t>(11, 1));
  EXPECT_EQ(w.at(3), std::vector<std::int64_t>(10, 3));
  // Off: every track keeps its own id.
  const auto off = s.run(linking(0.0));
  EXPECT_EQ(off.at(2), std::vector<std::int64_t>(11, 2));
}

TEST(IdLinker, TheGapTheDistanceAndTheSizeEachRefuseALink) {
  // Born 3 s after the last detection (frame 40): carried left edge 145 + 150 = 295, born at 300
  // (d = 0.05): refused with a 2 s gap, linked with 4 s.
  Script late = lost_track();
  late.track(2, 40, 45, 300.0, 50.0, 46, 40);
  EXPECT_EQ(late.run(linking(2.0)).at(2).front(), 2);
  EXPECT_EQ(late.run(linking(4.0)).at(2).front(), 1);
  // Born 1 s later 60 px off the carried place: d = 0.6 > 0.4.
  Script far = lost_track();
  far.track(2, 20, 25, 255.0, 50.0, 26, 20);
  EXPECT_EQ(far.run(linking(2.0)).at(2).front(), 2);
  // Born at the carried place with a box twice as tall: refused by link_size_ratio 1.5.
  Script tall = lost_track();
  tall.track(2, 20, 25, 195.0, 50.0, 26, 20, 2.0 * kHeight);
  EXPECT_EQ(tall.run(linking(2.0)).at(2).front(), 2);
}

TEST(IdLinker, ALostTrackIsTakenOnceOnlyAfterItIsGoneAndChainsKeepTheFirstId) {
  // Two new tracks at the carried place: the first written takes id 1, the other keeps its own.
  Script two = lost_track();
  two.track(2, 20, 25, 195.0, 50.0, 26, 20);
  two.track(3, 21, 25, 197.0, 50.0, 26, 21);
  const auto w = two.run(linking(2.0));
  EXPECT_EQ(w.at(2).front(), 1);
  EXPECT_EQ(w.at(3).front(), 3);
  // A track born while track 1 still has frame results (frame 12) is never linked to it.
  Script early = lost_track();
  early.track(2, 12, 25, 195.0, 50.0, 26, 14);
  EXPECT_EQ(early.run(linking(2.0)).at(2).front(), 2);
  // A chain: track 2 takes id 1, is lost in turn, and track 3 takes id 1 again. Track 2 is
  // detected on 20-24 from 195 at 50 px/s (last detected left edge 195 + 20 = 215), deleted in
  // frame 27; track 3 is born in frame 30 at 215 + 50 * 0.6 = 245.
  Script chain = lost_track();
  chain.track(2, 20, 26, 195.0, 50.0, 25, 20);
  chain.deaths[27] = {2};
  chain.track(3, 30, 35, 245.0, 50.0, 36, 30);
  const auto c = chain.run(linking(2.0));
  EXPECT_EQ(c.at(2).front(), 1);
  EXPECT_EQ(c.at(3).front(), 1);
}

TEST(IdLinker, ATrackWrittenOnlyLaterUsesItsBirthBoxAndTheNearestCandidateWins) {
  // Two lost tracks; the new one is born in frame 20 at 195 and written from frame 23 on.
  // Track 1 carried: 195 (d = 0); track 5, detected on 1-10 from 110 (last edge 155), carried
  // 205 (d = 0.1): both within the gate, track 1 is nearer.
  Script s = lost_track();
  s.track(5, 1, 12, 110.0, 50.0, 11, 1);
  s.deaths[13].push_back(5);
  s.track(2, 20, 25, 195.0, 50.0, 26, 23);
  EXPECT_EQ(s.run(linking(2.0)).at(2).front(), 1);
}

TEST(ReportConfig, LinkFieldsAreValidated) {
  ReportConfig r;
  r.link_gap = -1.0;
  EXPECT_THROW(r.validate(), InvalidArgument);
  r = ReportConfig{};
  r.link_size_ratio = 1.0;
  EXPECT_THROW(r.validate(), InvalidArgument);
  r = ReportConfig{};
  r.link_distance = 0.0;
  EXPECT_THROW(r.validate(), InvalidArgument);
  EXPECT_NO_THROW(ReportConfig{}.validate());
}
