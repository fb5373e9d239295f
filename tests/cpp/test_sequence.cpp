// pedtrack/runtime/sequence.hpp: the runner against a hand-written loop over Tracker::step (the
// reference: every frame stepped, ltwh -> xyxy, time stamps, ReportConfig filtering), per-frame
// camera motion and embeddings, and the checks of the table and of each frame.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <sstream>

#include "eigen_matchers.hpp"
#include "pedtrack/io/mot.hpp"
#include "pedtrack/runtime/sequence.hpp"

using namespace pedtrack;

namespace {

/// Two pedestrians walking right, one detection missing in frame 4, frame 6 empty; 8 frames.
io::DetectionTable walkers() {
  std::ostringstream text;
  for (int f = 1; f <= 8; ++f) {
    if (f == 6) continue;
    text << f << ",-1," << 100 + 5 * f << ",200,40,100,0.99,-1,-1,-1\n";
    if (f != 4) text << f << ",-1," << 400 - 4 * f << ",210,42,104,0.97,-1,-1,-1\n";
  }
  std::istringstream in(text.str());
  return io::parse_detections(in, "walkers.txt");
}

TrackerConfig config(Method method) {
  TrackerConfig c = TrackerConfig::mot15_frcnn();
  c.method = method;
  c.surveillance_area = 640.0 * 480.0;
  c.default_dt = 0.1;
  return c;
}

/// The reference loop, written out.
io::ResultTable reference(const io::DetectionTable& t, int frames, double rate,
                          const TrackerConfig& c) {
  Tracker tracker(c);
  io::ResultTable out;
  std::vector<double> boxes, scores;
  const RowMatrixXd none(0, 0);
  for (int f = 1; f <= frames; ++f) {
    std::vector<Eigen::Index> rows;
    for (Eigen::Index r = 0; r < t.size(); ++r)
      if (t.frame[static_cast<std::size_t>(r)] == f) rows.push_back(r);
    RowMatrixXd b(static_cast<Eigen::Index>(rows.size()), 4);
    VectorXd s(static_cast<Eigen::Index>(rows.size()));
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const auto r = t.boxes.row(rows[k]);
      b.row(static_cast<Eigen::Index>(k)) << r(0), r(1), r(0) + r(2), r(1) + r(3);
      s(static_cast<Eigen::Index>(k)) = t.scores(rows[k]);
    }
    const FrameResult res = tracker.step(FrameView{b, s, none, none, (f - 1) / rate});
    for (std::size_t j = 0; j < res.ids.size(); ++j) {
      if (!res.confirmed[j] || res.misses[j] > c.report.max_misses) continue;
      const bool jipda = c.method == Method::kJipda;
      if (jipda && res.existence(static_cast<Eigen::Index>(j)) < c.report.min_existence) continue;
      const auto x = res.boxes.row(static_cast<Eigen::Index>(j));
      out.frame.push_back(f);
      out.id.push_back(static_cast<int>(res.ids[j]));
      boxes.insert(boxes.end(), {x(0), x(1), x(2) - x(0), x(3) - x(1)});
      scores.push_back(jipda ? res.existence(static_cast<Eigen::Index>(j)) : 1.0);
    }
  }
  out.boxes = Eigen::Map<RowMatrixXd>(boxes.data(), static_cast<Eigen::Index>(scores.size()), 4);
  out.scores = Eigen::Map<VectorXd>(scores.data(), static_cast<Eigen::Index>(scores.size()));
  return out;
}

void expect_same(const io::ResultTable& a, const io::ResultTable& b) {
  EXPECT_EQ(a.frame, b.frame);
  EXPECT_EQ(a.id, b.id);
  EXPECT_EIGEN_NEAR(a.boxes, b.boxes, 0.0);
  EXPECT_EIGEN_NEAR(a.scores, b.scores, 0.0);
}

}  // namespace

TEST(SequenceRunner, EqualsTheReferenceLoopForBothMethods) {
  const auto table = walkers();
  for (const Method m : {Method::kJipda, Method::kGnn}) {
    const TrackerConfig c = config(m);
    SequenceStats stats;
    const auto got = track_sequence(table, 10, 10.0, c, "walkers.txt", &stats);
    const auto want = reference(table, 10, 10.0, c);
    ASSERT_GT(want.size(), 0);
    expect_same(got, want);
    EXPECT_EQ(stats.frames, 10);
    EXPECT_EQ(stats.detections, table.size());
    EXPECT_EQ(stats.used_detections, table.size());
  }
}

TEST(SequenceRunner, FrameByFrameWithIdentityMotionAndNoEmbeddingsEqualsTheWholeRun) {
  const auto table = walkers();
  const TrackerConfig c = config(Method::kJipda);
  SequenceRunner runner(table, 10, 10.0, c, "walkers.txt");
  EXPECT_EQ(runner.num_frames(), 10);
  Affine identity = Affine::Zero();
  identity(0, 0) = identity(1, 1) = 1.0;
  while (!runner.done()) {
    const auto [boxes, scores] = runner.next_detections();
    EXPECT_EQ(boxes.rows(), scores.size());
    runner.step(identity);
  }
  expect_same(runner.results(), track_sequence(table, 10, 10.0, c));
  EXPECT_THROW_MSG(runner.step(), InvalidArgument,
                   "every frame of the sequence (10) has been stepped already");
}

TEST(SequenceRunner, CameraMotionMovesTheTracksBeforeTheStep) {
  // The same walkers seen by a camera panning 150 px/frame: with the motion given, the tracks
  // stay those of the static camera (shifted); without it they break.
  auto table = walkers();
  for (Eigen::Index r = 0; r < table.size(); ++r) table.boxes(r, 0) += 150.0 * table.frame[static_cast<std::size_t>(r)];
  const TrackerConfig c = config(Method::kJipda);
  SequenceRunner with(table, 10, 10.0, c), without(table, 10, 10.0, c);
  Affine pan = Affine::Zero();
  pan(0, 0) = pan(1, 1) = 1.0;
  pan(0, 2) = 150.0;
  for (int f = 0; f < 10; ++f) {
    with.step(f == 0 ? std::nullopt : std::optional<Affine>(pan));
    without.step();
  }
  const auto still = track_sequence(walkers(), 10, 10.0, c);
  const auto moved = with.results();
  EXPECT_EQ(moved.id, still.id);
  EXPECT_EQ(moved.frame, still.frame);
  EXPECT_EQ(with.stats().births, 2);
  EXPECT_GT(without.stats().births, with.stats().births);
}

TEST(SequenceRunner, EmbeddingsReachTheTracker) {
  const auto table = walkers();
  TrackerConfig c = config(Method::kGnn);
  c.gnn.appearance_weight = 1.0;
  SequenceRunner runner(table, 10, 10.0, c);
  while (!runner.done()) {
    const auto [boxes, scores] = runner.next_detections();
    RowMatrixXd e = RowMatrixXd::Zero(boxes.rows(), 2);
    for (Eigen::Index i = 0; i < boxes.rows(); ++i)  // left walker (1, 0), right walker (0, 1)
      e(i, boxes(i, 0) < 250.0 ? 0 : 1) = 1.0;
    runner.step(std::nullopt, e);
  }
  // Appearance-only GNN: two identities, never swapped.
  const auto out = runner.results();
  ASSERT_GT(out.size(), 0);
  for (Eigen::Index r = 0; r < out.size(); ++r) {
    const bool left = out.boxes(r, 0) < 250.0;
    EXPECT_EQ(out.id[static_cast<std::size_t>(r)], left ? 1 : 2);
  }
}

TEST(SequenceRunner, RejectedFrameChangesNothing) {
  const auto table = walkers();
  SequenceRunner runner(table, 10, 10.0, config(Method::kJipda));
  runner.step();
  const auto before = runner.results();
  const RowMatrixXd wrong(5, 3);  // frame 2 has 2 detections
  EXPECT_THROW_MSG(runner.step(std::nullopt, wrong), InvalidArgument,
                   "embeddings must have shape (N, D) with N = 2 boxes, got (5, 3)");
  Affine singular = Affine::Zero();
  EXPECT_THROW(runner.step(singular), InvalidArgument);
  EXPECT_EQ(runner.frames_done(), 1);
  expect_same(runner.results(), before);
  runner.step();
  EXPECT_EQ(runner.frames_done(), 2);
}

TEST(SequenceRunner, TableChecksNameTheFileAndLine) {
  auto table = walkers();
  EXPECT_THROW_MSG(SequenceRunner(table, 7, 10.0, TrackerConfig{}, "walkers.txt"), ParseError,
                   "walkers.txt:13: frame 8 is beyond the sequence length 7");
  table.boxes(2, 3) = 0.0;
  EXPECT_THROW_MSG(SequenceRunner(table, 10, 10.0, TrackerConfig{}, "walkers.txt"), ParseError,
                   "walkers.txt:3: box width and height must be > 0 to be tracked, got 40 x 0");
  EXPECT_THROW_MSG(SequenceRunner(walkers(), 10, 0.0, TrackerConfig{}), InvalidArgument,
                   "frame_rate must be positive and finite, got 0");
}

TEST(SequenceRunner, HugeBoxesNameTheFileAndLine) {
  auto table = walkers();
  table.boxes(2, 3) = 1e300;
  EXPECT_THROW_MSG(SequenceRunner(table, 10, 10.0, TrackerConfig{}, "walkers.txt"), ParseError,
                   "walkers.txt:3: box corners must be within +-1e+09 px (kMaxBoxCoordinate), "
                   "got left " + detail::format_double(table.boxes(2, 0)) + ", top " +
                       detail::format_double(table.boxes(2, 1)) + ", width " +
                       detail::format_double(table.boxes(2, 2)) + ", height 1e+300");
  table = walkers();
  table.boxes(0, 0) = -2e9;
  EXPECT_THROW(SequenceRunner(table, 10, 10.0, TrackerConfig{}, "walkers.txt"), ParseError);
  table.boxes(0, 0) = -1e8;  // within the bound: tracked
  EXPECT_NO_THROW(track_sequence(table, 10, 10.0, TrackerConfig{}));
}

TEST(ValidateFrame, RejectsCoordinatesBeyondTheBoundAndKeepsTheTrackerUsable) {
  Tracker tracker(TrackerConfig::image_plane());
  RowMatrixXd huge(1, 4);
  huge << 0.0, 0.0, 10.0, 1e156;
  const VectorXd score = VectorXd::Ones(1);
  EXPECT_THROW_MSG(tracker.step(FrameView{huge, score, RowMatrixXd(0, 0), RowMatrixXd(0, 0), {}}),
                   InvalidArgument,
                   "boxes[0] coordinates must be within +-1e+09 (kMaxBoxCoordinate), got (0, 0, "
                   "10, 1e+156)");
  RowMatrixXd ok(1, 4);
  ok << 0.0, 0.0, 10.0, kMaxBoxCoordinate;
  for (int k = 0; k < 3; ++k)
    EXPECT_NO_THROW(tracker.step(FrameView{ok, score, RowMatrixXd(0, 0), RowMatrixXd(0, 0), {}}));
}

TEST(SequenceRunner, AnOpenRunnerFedEachFramesRowsEqualsTheReferenceLoop) {
  // The open runner (no table: video, camera, detector) gets each frame's ltwh rows as they
  // arrive; it must report the rows of the reference loop and count the same statistics.
  const auto table = walkers();
  const auto ranges = io::frame_ranges(table.frame, 10);
  for (const Method m : {Method::kJipda, Method::kGnn}) {
    const TrackerConfig c = config(m);
    SequenceRunner open = SequenceRunner::open(10.0, c, "camera");
    EXPECT_TRUE(open.is_open());
    std::size_t first = 0;
    io::ResultTable pieces;
    for (const auto& range : ranges) {
      const RowMatrixXd ltwh = table.boxes.middleRows(range.begin, range.size());
      const VectorXd scores = table.scores.segment(range.begin, range.size());
      open.step_detections(ltwh, scores);
      const auto rows = open.results(first);  // this frame's reported rows
      pieces.frame.insert(pieces.frame.end(), rows.frame.begin(), rows.frame.end());
      first = open.rows();
    }
    EXPECT_FALSE(open.done());
    EXPECT_EQ(open.num_frames(), 10);
    const auto want = reference(table, 10, 10.0, c);
    expect_same(open.results(), want);
    EXPECT_EQ(pieces.frame, want.frame);
    EXPECT_EQ(open.stats().detections, table.size());
    EXPECT_EQ(open.stats().used_detections, table.size());
  }
}

TEST(SequenceRunner, AnOpenRunnerRejectsTableCallsAndBadRowsWithoutStepping) {
  SequenceRunner open = SequenceRunner::open(10.0, config(Method::kJipda));
  EXPECT_THROW(open.next_detections(), InvalidArgument);
  EXPECT_THROW(open.step(), InvalidArgument);
  RowMatrixXd flat(1, 4);
  flat << 10.0, 10.0, 0.0, 5.0;  // zero width
  EXPECT_THROW(open.step_detections(flat, VectorXd::Constant(1, 0.9)), InvalidArgument);
  EXPECT_EQ(open.frames_done(), 0);
  EXPECT_THROW(open.results(1), InvalidArgument);
  SequenceRunner table(walkers(), 10, 10.0, config(Method::kJipda));
  EXPECT_FALSE(table.is_open());
  EXPECT_THROW(table.step_detections(RowMatrixXd(0, 4), VectorXd(0)), InvalidArgument);
}

TEST(SequenceRunner, GroundPlaneLeavesOutFootPointsAboveTheHorizonAndStepsTheFrame) {
  // A camera 5 m up looking along +y, pitched down 0.1 rad: the horizon is row
  // 240 - 810 tan(0.1) = 158.7 of a 640 x 480 image. Two walkers below it, and in frames 2 and 5
  // a box whose foot (row 100) is above it. The run must equal the run without those boxes,
  // frame for frame (every frame stepped), and count them.
  PinholeCamera cam;
  cam.K << 800.0, 0.0, 320.0, 0.0, 810.0, 240.0, 0.0, 0.0, 1.0;
  const double pitch = 0.1;
  const Vector3 forward(0.0, std::cos(pitch), -std::sin(pitch)), right(1.0, 0.0, 0.0);
  cam.R.row(0) = right.transpose();
  cam.R.row(1) = forward.cross(right).transpose();
  cam.R.row(2) = forward.transpose();
  cam.t = -cam.R * Vector3(0.0, 0.0, 5.0);
  const GroundPlane plane = GroundPlane::from_camera(cam);
  std::ostringstream with, without;
  for (int f = 1; f <= 8; ++f) {
    const std::string a = std::to_string(f) + ",-1," + std::to_string(100 + 5 * f) +
                          ",300,40,100,0.99,-1,-1,-1\n";
    const std::string b = std::to_string(f) + ",-1," + std::to_string(400 - 4 * f) +
                          ",280,30,80,0.97,-1,-1,-1\n";
    with << a << b;
    without << a << b;
    if (f == 2 || f == 5) with << f << ",-1,300,40,20,60,0.9,-1,-1,-1\n";
  }
  const auto run = [&](const std::string& text, SequenceStats* stats) {
    std::istringstream in(text);
    TrackerConfig c = TrackerConfig::ground_plane();
    c.surveillance_area = plane.clutter_area(640.0, 480.0);
    c.default_dt = 0.1;
    SequenceRunner runner(io::parse_detections(in, "d.txt"), 8, 10.0, c);
    runner.use_ground_plane(plane, FootPointNoise{});
    runner.run();
    *stats = runner.stats();
    return runner.take_results();
  };
  SequenceStats s_with, s_without;
  const io::ResultTable a = run(with.str(), &s_with);
  const io::ResultTable b = run(without.str(), &s_without);
  EXPECT_EQ(s_with.frames, 8);
  EXPECT_EQ(s_with.detections, 18);
  EXPECT_EQ(s_with.off_ground, 2);
  EXPECT_EQ(s_without.off_ground, 0);
  expect_same(a, b);
  EXPECT_EIGEN_NEAR(a.world, b.world, 0.0);
}
