// Long-run health of the Tracker: 10^5 frames of a synthetic scene keep every covariance
// symmetric positive definite and the memory flat; and the C++ API's basic contract.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#ifdef PEDTRACK_SANITIZED
#include <sanitizer/allocator_interface.h>
#endif

#include "eigen_matchers.hpp"
#include "pedtrack/io/mot.hpp"
#include "pedtrack/runtime/tracker.hpp"

using namespace pedtrack;

namespace {

// The memory the flat-memory check reads, in KiB. Release: the resident set (VmRSS). Under
// AddressSanitizer (PEDTRACK_SANITIZE=ON defines PEDTRACK_SANITIZED) freed blocks sit in the
// quarantine (256 MiB by default) before they are reused, so the resident set grows by up to
// that much in a healthy run; the check then reads the heap still allocated by the program,
// __sanitizer_get_current_allocated_bytes() (blocks freed into the quarantine are not counted),
// against the same 4 MiB bound.
#ifdef PEDTRACK_SANITIZED
long resident_kib() {
  return static_cast<long>(__sanitizer_get_current_allocated_bytes() / 1024);
}
#else
long resident_kib() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}
#endif

// Walkers bouncing inside a 30 m x 30 m area, detected with P_D = 0.9, plus Poisson clutter.
void run_scene(Method method, int frames) {
  TrackerConfig config;
  config.method = method;
  config.surveillance_area = 900.0;
  Tracker tracker(config);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::uniform_real_distribution<double> uniform(0.0, 30.0);
  std::bernoulli_distribution detected(0.9);
  std::poisson_distribution<int> clutter(0.5);
  constexpr int kWalkers = 6;
  Eigen::Matrix<double, kWalkers, 4> walkers;  // x, y, vx, vy
  for (int w = 0; w < kWalkers; ++w)
    walkers.row(w) << uniform(rng), uniform(rng), noise(rng) * 10, noise(rng) * 10;
  const double dt = 0.04;
  long rss_early = 0;
  std::size_t max_tracks = 0;
  for (int k = 0; k < frames; ++k) {
    std::vector<Eigen::RowVector4d> rows;
    for (int w = 0; w < kWalkers; ++w) {
      for (int axis = 0; axis < 2; ++axis) {
        walkers(w, axis) += walkers(w, 2 + axis) * dt;
        if (walkers(w, axis) < 0.0 || walkers(w, axis) > 30.0) walkers(w, 2 + axis) *= -1.0;
      }
      if (detected(rng)) {
        const double x = walkers(w, 0) + noise(rng), y = walkers(w, 1) + noise(rng);
        rows.emplace_back(x - 0.25, y - 0.85, x + 0.25, y + 0.85);
      }
    }
    for (int c = clutter(rng); c > 0; --c) {
      const double x = uniform(rng), y = uniform(rng);
      rows.emplace_back(x - 0.25, y - 0.85, x + 0.25, y + 0.85);
    }
    RowMatrixXd boxes(static_cast<Eigen::Index>(rows.size()), 4);
    for (std::size_t i = 0; i < rows.size(); ++i) boxes.row(static_cast<Eigen::Index>(i)) = rows[i];
    const VectorXd scores = VectorXd::Ones(boxes.rows());
    const RowMatrixXd none(0, 0);
    tracker.step(FrameView{boxes, scores, none, none, k * dt});
    max_tracks = std::max(max_tracks, tracker.tracks().size());
    if (k % 101 == 0) {
      for (const auto& track : tracker.tracks()) {
        const auto& p = track.state.covariance;
        ASSERT_EQ(p, p.transpose()) << "frame " << k << " track " << track.id;
        Eigen::LLT<StateCovariance> llt(p);
        ASSERT_EQ(llt.info(), Eigen::Success) << "frame " << k << " track " << track.id << "\n" << p;
        Eigen::LLT<Covariance<2>> llt_size(track.size.covariance);
        ASSERT_EQ(llt_size.info(), Eigen::Success) << "frame " << k;
      }
    }
    if (k == frames / 10) rss_early = resident_kib();
  }
  const long rss_late = resident_kib();
  EXPECT_LT(max_tracks, 200u) << "tracks must not pile up";
  // Flat memory: no growth beyond allocator noise between 10% and 100% of the run.
  EXPECT_LT(rss_late - rss_early, 4096) << "RSS grew from " << rss_early << " to " << rss_late
                                        << " KiB";
}

}  // namespace

TEST(Tracker, JipdaHundredThousandFramesStayHealthy) { run_scene(Method::kJipda, 100000); }

TEST(Tracker, GnnHundredThousandFramesStayHealthy) { run_scene(Method::kGnn, 100000); }

TEST(Tracker, RejectsTimeGoingBackwardsWithoutChangingState) {
  Tracker tracker;
  RowMatrixXd boxes(1, 4);
  boxes << 0, 0, 1, 2;
  const VectorXd scores = VectorXd::Ones(1);
  const RowMatrixXd none(0, 0);
  tracker.step(FrameView{boxes, scores, none, none, 1.0});
  EXPECT_THROW_MSG(tracker.step(FrameView{boxes, scores, none, none, 0.5}), InvalidArgument,
                   "timestamp must not decrease, got 0.5 after 1");
  EXPECT_EQ(tracker.frame(), 1);
  EXPECT_EQ(tracker.tracks().size(), 1u);
}

TEST(Tracker, SteppingIntoAReusedResultEqualsFreshResults) {
  // step(f, interrupt, out) overwrites every field of out: one FrameResult, passed back and
  // forth between two trackers of different scenes (its arrays then hold another tracker's
  // tracks, births and deaths), gives each tracker exactly the results step(f) returns.
  TrackerConfig config;
  config.surveillance_area = 900.0;
  Tracker fresh_a(config), fresh_b(config), reused_a(config), reused_b(config);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uniform(0.0, 30.0);
  std::bernoulli_distribution detected(0.8);
  std::vector<Eigen::RowVector2d> walkers_a(7), walkers_b(2);
  for (auto& w : walkers_a) w << uniform(rng), uniform(rng);
  for (auto& w : walkers_b) w << uniform(rng), uniform(rng);
  const auto frame_of = [&](std::vector<Eigen::RowVector2d>& walkers, int k) {
    std::vector<Eigen::RowVector4d> rows;
    for (auto& w : walkers) {
      w(0) += 0.05;
      if (detected(rng) && k % 17 != 16) rows.emplace_back(w(0) - 0.25, w(1) - 0.85, w(0) + 0.25, w(1) + 0.85);
    }
    RowMatrixXd boxes(static_cast<Eigen::Index>(rows.size()), 4);
    for (std::size_t i = 0; i < rows.size(); ++i) boxes.row(static_cast<Eigen::Index>(i)) = rows[i];
    return boxes;
  };
  const auto expect_same = [](const FrameResult& got, const FrameResult& want, int k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(got.frame, want.frame);
    EXPECT_EQ(got.timestamp, want.timestamp);
    EXPECT_EQ(got.ids, want.ids);
    EXPECT_EQ(got.boxes, want.boxes);
    EXPECT_EQ(got.velocities, want.velocities);
    EXPECT_EQ(got.positions, want.positions);
    EXPECT_EQ(got.existence, want.existence);
    EXPECT_EQ(got.hits, want.hits);
    EXPECT_EQ(got.misses, want.misses);
    EXPECT_EQ(got.confirmed, want.confirmed);
    EXPECT_EQ(got.detection, want.detection);
    EXPECT_EQ(got.births, want.births);
    EXPECT_EQ(got.deaths, want.deaths);
    EXPECT_EQ(got.cluster_sizes, want.cluster_sizes);
    EXPECT_EQ(got.approximated_clusters, want.approximated_clusters);
    EXPECT_EQ(got.hypothesis_nodes, want.hypothesis_nodes);
    EXPECT_EQ(got.used_detections, want.used_detections);
  };
  const Interrupt never([] {});  // the cancellable path too
  FrameResult out;
  int births = 0, deaths = 0;
  for (int k = 0; k < 120; ++k) {
    const RowMatrixXd a = frame_of(walkers_a, k), b = frame_of(walkers_b, k);
    const VectorXd sa = VectorXd::Ones(a.rows()), sb = VectorXd::Ones(b.rows());
    const RowMatrixXd none(0, 0);
    const FrameView fa{a, sa, none, none, k * 0.04}, fb{b, sb, none, none, k * 0.04};
    const FrameResult want_a = fresh_a.step(fa), want_b = fresh_b.step(fb);
    reused_a.step(fa, k % 2 == 0 ? never : Interrupt{}, out);
    expect_same(out, want_a, k);
    reused_b.step(fb, Interrupt{}, out);
    expect_same(out, want_b, k);
    births += static_cast<int>(want_a.births.size() + want_b.births.size());
    deaths += static_cast<int>(want_a.deaths.size() + want_b.deaths.size());
  }
  EXPECT_GT(births, 0);
  EXPECT_GT(deaths, 0);  // the walkers leave the 30 m area; deaths and births were both reused
}

// P_S = 1 (accepted by validation): a track detected every frame reaches r_j = 1, where the sum
// of JIPDA's posterior terms rounded one ulp above 1 and a later check (occlusion's existence
// in [0, 1]) refused the frame: on MOT15 Venice-2 frcnn at frame 10. Every reported existence
// stays a probability over the whole sequence.
TEST(Tracker, SurvivalOneKeepsExistenceAProbabilityOnVenice2) {
  const char* data = std::getenv("PEDTRACK_DATA");
  if (data == nullptr) GTEST_SKIP() << "PEDTRACK_DATA is not set";
  const auto d = io::read_detections(std::string(data) + "/MOT15/train/Venice-2/det/frcnn.txt");
  TrackerConfig c = TrackerConfig::image_plane();
  c.existence.p_survival = 1.0;
  c.occlusion.enabled = true;  // checks every existence it reads
  c.surveillance_area = 1920.0 * 1080.0;
  c.default_dt = 1.0 / 30.0;
  Tracker tracker(c);
  int max_frame = 0;
  for (int f : d.frame) max_frame = std::max(max_frame, f);
  for (int f = 1; f <= max_frame; ++f) {
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = 0; i < d.size(); ++i)
      if (d.frame[static_cast<std::size_t>(i)] == f) rows.push_back(i);
    RowMatrixXd b(static_cast<Eigen::Index>(rows.size()), 4);
    VectorXd s(static_cast<Eigen::Index>(rows.size()));
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const auto r = d.boxes.row(rows[k]);
      b.row(static_cast<Eigen::Index>(k)) << r(0), r(1), r(0) + r(2), r(1) + r(3);
      s(static_cast<Eigen::Index>(k)) = d.scores(rows[k]);
    }
    FrameResult out;
    ASSERT_NO_THROW(out = tracker.step(FrameView{b, s, no_frame_input(), no_frame_input(),
                                                 std::nullopt}))
        << "frame " << f;
    for (Eigen::Index j = 0; j < out.existence.size(); ++j) {
      ASSERT_GE(out.existence(j), 0.0);
      ASSERT_LE(out.existence(j), 1.0) << "frame " << f;
    }
  }
}
