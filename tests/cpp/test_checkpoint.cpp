// Tracker checkpoints (pedtrack/io/checkpoint.hpp). The oracle is the tracker that never stopped:
// a tracker saved at frame k, loaded and stepped on must return every FrameResult field equal
// bit for bit to the uninterrupted run's, for JIPDA (learning, appearance, occlusion, static
// map, image projection by a camera and by a homography) and GNN (moving average and gallery
// memories), on MOT15 ADL-Rundle-6 frcnn (when PEDTRACK_DATA is set) and synthetic scenes.
// MultiTracker checkpoints: every stream resumed bit for bit, on any thread count.
// Errors: every truncation, a flipped magic, version or byte, a value out of range and garbage
// throw InvalidArgument naming the field and byte offset.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/config_schema.hpp"
#include "pedtrack/geometry/ground_plane.hpp"
#include "pedtrack/io/checkpoint.hpp"
#include "pedtrack/io/mot.hpp"
#include "pedtrack/runtime/multi_tracker.hpp"
#include "pedtrack/runtime/tracker.hpp"

using namespace pedtrack;
namespace fs = std::filesystem;

namespace {

/// One frame's inputs, owned.
struct Frame {
  RowMatrixXd boxes = RowMatrixXd(0, 4);
  VectorXd scores = VectorXd(0);
  RowMatrixXd embeddings = RowMatrixXd(0, 0);
  RowMatrixXd positions = RowMatrixXd(0, 0);
  RowMatrixXd covariances = RowMatrixXd(0, 0);
  std::optional<double> timestamp;

  FrameView view() const { return {boxes, scores, embeddings, positions, timestamp, covariances}; }
};

/// Equal bit for bit (NaN included), shapes first.
template <typename A, typename B>
bool same_bits(const A& a, const B& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

void expect_same(const FrameResult& a, const FrameResult& b, const std::string& where) {
  EXPECT_EQ(a.frame, b.frame) << where;
  EXPECT_EQ(std::memcmp(&a.timestamp, &b.timestamp, sizeof(double)), 0) << where;
  EXPECT_EQ(a.ids, b.ids) << where;
  EXPECT_TRUE(same_bits(a.boxes, b.boxes)) << where;
  EXPECT_TRUE(same_bits(a.velocities, b.velocities)) << where;
  EXPECT_TRUE(same_bits(a.positions, b.positions)) << where;
  EXPECT_TRUE(same_bits(a.existence, b.existence)) << where;
  EXPECT_EQ(a.hits, b.hits) << where;
  EXPECT_EQ(a.misses, b.misses) << where;
  EXPECT_EQ(a.confirmed, b.confirmed) << where;
  EXPECT_EQ(a.detection, b.detection) << where;
  EXPECT_EQ(a.births, b.births) << where;
  EXPECT_EQ(a.deaths, b.deaths) << where;
  EXPECT_EQ(a.cluster_sizes, b.cluster_sizes) << where;
  EXPECT_EQ(a.approximated_clusters, b.approximated_clusters) << where;
  EXPECT_EQ(a.hypothesis_nodes, b.hypothesis_nodes) << where;
  EXPECT_EQ(a.used_detections, b.used_detections) << where;
}

/// Runs `frames` uninterrupted, saving a checkpoint before frame k for every k in `at` (and
/// after the first frame with a death); then for each checkpoint loads it, checks that saving
/// the loaded tracker gives the same bytes, steps on and compares every result.
void check_resume(const Tracker& start, const std::vector<Frame>& frames, const std::vector<int>& at) {
  Tracker oracle = start;  // a copy: the oracle never goes through a checkpoint
  std::vector<FrameResult> expected;
  std::vector<std::pair<int, std::string>> saved;
  std::optional<int> after_death;  // the frame after the first that ended a track
  for (int k = 0; k < static_cast<int>(frames.size()); ++k) {
    if (std::find(at.begin(), at.end(), k) != at.end() || after_death == k)
      saved.emplace_back(k, oracle.save_state());
    expected.push_back(oracle.step(frames[static_cast<std::size_t>(k)].view()));
    if (!after_death && !expected.back().deaths.empty()) after_death = k + 1;
  }
  ASSERT_GE(saved.size(), 2u);
  std::size_t most_tracks = 0;
  for (const auto& r : expected) most_tracks = std::max(most_tracks, r.ids.size());
  ASSERT_GT(most_tracks, 0u) << "the scene must have tracks";
  ASSERT_TRUE(after_death.has_value()) << "the scene must end a track";
  for (const auto& [k, blob] : saved) {
    Tracker resumed = Tracker::load_state(blob);
    EXPECT_EQ(resumed.save_state(), blob) << "checkpoint before frame " << k;
    EXPECT_EQ(resumed.frame(), k);
    for (int f = k; f < static_cast<int>(frames.size()); ++f) {
      const FrameResult r = resumed.step(frames[static_cast<std::size_t>(f)].view());
      expect_same(r, expected[static_cast<std::size_t>(f)],
                  "resumed before frame " + std::to_string(k) + ", frame " + std::to_string(f));
      if (::testing::Test::HasFailure()) return;
    }
    EXPECT_EQ(resumed.save_state(), oracle.save_state()) << "end state, resumed at " << k;
  }
}

/// The frames of a MOT detection file (boxes to x1, y1, x2, y2), with optional random unit
/// embeddings of dimension `dim` (a fixed seed).
std::vector<Frame> mot_frames(const fs::path& det, int dim) {
  const auto table = io::read_detections(det);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  std::vector<Frame> frames;
  for (const auto& range : io::frame_ranges(table.frame)) {
    Frame f;
    const Eigen::Index n = range.size();
    f.boxes.resize(n, 4);
    f.scores = table.scores.segment(range.begin, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto b = table.boxes.row(range.begin + i);
      f.boxes.row(i) << b(0), b(1), b(0) + b(2), b(1) + b(3);
    }
    if (dim > 0) {
      f.embeddings.resize(n, dim);
      for (Eigen::Index i = 0; i < n; ++i)
        for (int d = 0; d < dim; ++d) f.embeddings(i, d) = normal(rng);
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

std::optional<fs::path> mot15(const std::string& sequence) {
  const char* data = std::getenv("PEDTRACK_DATA");
  if (data == nullptr) return std::nullopt;
  return fs::path(data) / "MOT15/train" / sequence / "det/frcnn.txt";
}

#define REQUIRE_MOT15(path)                                                         \
  const auto path = mot15("ADL-Rundle-6");                                          \
  if (!path) GTEST_SKIP() << "PEDTRACK_DATA is not set: the MOT15 checkpoint tests " \
                             "need MOT15/train/ADL-Rundle-6/det/frcnn.txt"

// A camera 5 m above the ground looking along +y, tilted 30 degrees down (768 x 576 pixels).
PinholeCamera test_camera() {
  PinholeCamera c;
  c.K << 800, 0, 384, 0, 800, 288, 0, 0, 1;
  const double s = std::sin(M_PI / 6), co = std::cos(M_PI / 6);
  c.R << 1, 0, 0, 0, -s, -co, 0, co, -s;
  c.t = -c.R * Vector3(0, 0, 5);
  return c;
}

// Walkers on the ground seen by test_camera(): foot points and boxes (1.7 m tall), detected
// with probability 0.85, plus clutter; ground positions and covariances as pedtrack-mot's
// ground-plane runs make them (foot_points_to_ground).
std::vector<Frame> ground_frames(const GroundPlane& plane, int count, int dim) {
  const PinholeCamera camera = test_camera();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  constexpr int kWalkers = 7;
  std::vector<Eigen::Vector4d> walkers;  // x, y, vx, vy [m, m/s]
  std::vector<Eigen::VectorXd> looks;
  for (int w = 0; w < kWalkers; ++w) {
    walkers.emplace_back(-4 + 8 * uniform(rng), 6 + 10 * uniform(rng), normal(rng),
                         normal(rng));
    looks.push_back(Eigen::VectorXd::NullaryExpr(std::max(dim, 1), [&] { return normal(rng); }));
  }
  std::vector<Frame> frames;
  const double dt = 1.0 / 7.0;
  for (int k = 0; k < count; ++k) {
    std::vector<Eigen::RowVector4d> boxes;
    std::vector<double> scores;
    std::vector<Eigen::VectorXd> emb;
    auto add_box = [&](double gx, double gy, double score, const Eigen::VectorXd& look) {
      const Vector2 foot = camera_project(camera, Vector3(gx, gy, 0));
      const Vector2 head = camera_project(camera, Vector3(gx, gy, 1.7));
      const double h = foot(1) - head(1), w = 0.4 * h;
      boxes.emplace_back(foot(0) - w / 2 + normal(rng), head(1) + normal(rng),
                         foot(0) + w / 2 + normal(rng), foot(1) + normal(rng));
      scores.push_back(score);
      emb.push_back(look + 0.3 * Eigen::VectorXd::NullaryExpr(look.size(), [&] {
                      return normal(rng);
                    }));
    };
    for (auto& p : walkers) {
      p.head<2>() += p.tail<2>() * dt;
      if (p(0) < -5 || p(0) > 5) p(2) = -p(2);
      if (p(1) < 5 || p(1) > 18) p(3) = -p(3);
      if (uniform(rng) < 0.85)
        add_box(p(0), p(1), 0.5 + 0.5 * uniform(rng), looks[&p - walkers.data()]);
    }
    if (uniform(rng) < 0.4)
      add_box(-5 + 10 * uniform(rng), 5 + 13 * uniform(rng), 0.6 * uniform(rng),
              Eigen::VectorXd::NullaryExpr(std::max(dim, 1), [&] { return normal(rng); }));
    Frame f;
    const auto n = static_cast<Eigen::Index>(boxes.size());
    f.boxes.resize(n, 4);
    f.scores.resize(n);
    if (dim > 0) f.embeddings.resize(n, dim);
    for (Eigen::Index i = 0; i < n; ++i) {
      f.boxes.row(i) = boxes[static_cast<std::size_t>(i)];
      f.scores(i) = scores[static_cast<std::size_t>(i)];
      if (dim > 0) f.embeddings.row(i) = emb[static_cast<std::size_t>(i)].transpose();
    }
    foot_points_to_ground(plane, f.boxes, FootPointNoise{}, f.positions, f.covariances);
    f.timestamp = k * dt;
    frames.push_back(std::move(f));
  }
  return frames;
}

/// The image-to-ground homography of test_camera() (no distortion): the inverse of K [r1 r2 t].
Matrix3 test_homography() {
  const PinholeCamera c = test_camera();
  Matrix3 ground_to_image;
  ground_to_image.col(0) = c.R.col(0);
  ground_to_image.col(1) = c.R.col(1);
  ground_to_image.col(2) = c.t;
  return (c.K * ground_to_image).inverse();
}

TrackerConfig ground_config() {
  TrackerConfig c = TrackerConfig::ground_plane();
  c.surveillance_area = 10.0 * 13.0;
  c.default_dt = 1.0 / 7.0;
  return c;
}

/// GNN on the image plane with a gallery of `size` embeddings per track and appearance on.
TrackerConfig gnn_gallery_config(int size) {
  TrackerConfig c = TrackerConfig::image_plane();
  c.method = Method::kGnn;
  c.gnn.memory = EmbeddingMemory::kGallery;
  c.gnn.gallery_size = size;
  c.gnn.appearance_weight = 0.3;
  c.gnn.max_appearance_distance = 2.0;
  return c;
}

/// A small tracker state for the error tests: two tracks after three frames.
std::string small_blob() {
  Tracker t(TrackerConfig::image_plane());
  RowMatrixXd boxes(2, 4);
  boxes << 10, 10, 30, 60, 100, 20, 125, 80;
  const VectorXd scores = VectorXd::Constant(2, 0.99);
  const RowMatrixXd none(0, 0);
  for (int k = 0; k < 3; ++k) t.step(FrameView{boxes, scores, none, none, std::nullopt});
  return t.save_state();
}

std::string body_of(const std::string& blob) {
  return blob.substr(checkpoint::kHeaderBytes,
                     blob.size() - checkpoint::kHeaderBytes - checkpoint::kTrailerBytes);
}

/// Byte offset (in the whole checkpoint) of the track count: after the config and the counters.
std::size_t tracks_offset(const TrackerConfig& config) {
  checkpoint::Writer w;
  checkpoint::write_config(w, config);
  return checkpoint::kHeaderBytes + w.bytes().size() + 8 + 8 + 1 + 8 + 8;
}

void put_u64(std::string& s, std::size_t at, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) s[at + k] = static_cast<char>((v >> (8 * k)) & 0xff);
}

/// The message load_state throws for `blob`, or "" when it loads.
std::string load_error(const std::string& blob) {
  try {
    Tracker::load_state(blob);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// ---- Resuming gives the uninterrupted results --------------------------------------------------

TEST(Checkpoint, ImagePlaneJipdaOnAdlRundle6ResumesBitForBit) {
  REQUIRE_MOT15(det);
  check_resume(Tracker(TrackerConfig::image_plane()), mot_frames(*det, 0), {0, 1, 100, 260, 500});
}

TEST(Checkpoint, Mot15FrcnnJipdaWithAppearanceResumesBitForBit) {
  REQUIRE_MOT15(det);
  TrackerConfig c = TrackerConfig::mot15_frcnn();
  c.appearance.kappa_same = 8.0;  // appearance on: the memories enter the likelihoods
  c.appearance.kappa_other = 1.0;
  check_resume(Tracker(c), mot_frames(*det, 16), {0, 3, 150, 400});
}

TEST(Checkpoint, GnnGalleryOnAdlRundle6ResumesBitForBit) {
  REQUIRE_MOT15(det);
  TrackerConfig c = gnn_gallery_config(4);
  c.gnn.kinematic_gate = true;
  check_resume(Tracker(c), mot_frames(*det, 8), {0, 2, 120, 333});
}

TEST(Checkpoint, GnnMovingAverageOnSyntheticGroundResumesBitForBit) {
  const GroundPlane plane = GroundPlane::from_camera(test_camera());
  TrackerConfig c = ground_config();
  c.method = Method::kGnn;
  c.gnn.appearance_weight = 0.5;
  c.gnn.max_appearance_distance = 1.5;
  check_resume(Tracker(c), ground_frames(plane, 150, 6), {0, 1, 40, 97});
}

TEST(Checkpoint, GroundPlaneCameraProjectionOcclusionAndMapResumeBitForBit) {
  const GroundPlane plane = GroundPlane::from_camera(test_camera());
  Tracker t(ground_config());
  t.use_image_projection(plane);
  const auto frames = ground_frames(plane, 200, 0);
  check_resume(t, frames, {0, 1, 50, 120, 199});
  // The map learned something, so the resumed runs compared its use.
  Tracker run = Tracker::load_state(t.save_state());
  for (const auto& f : frames) run.step(f.view());
  EXPECT_GT(run.detection_map().cells(), 0u);
  EXPECT_GT(run.detector_model().p_detect(), 0.0);
}

TEST(Checkpoint, GroundPlaneHomographyProjectionWithAppearanceResumesBitForBit) {
  const GroundPlane plane = GroundPlane::from_homography(test_homography());
  TrackerConfig c = ground_config();
  c.appearance.kappa_same = 6.0;
  c.appearance.kappa_other = 1.0;
  Tracker t(c);
  t.use_image_projection(plane);
  check_resume(t, ground_frames(plane, 150, 5), {0, 10, 75});
}

TEST(Checkpoint, AFullScoreWindowResumesBitForBit) {
  // A window of 64 scores fills after a few frames: the restored window drops the same oldest
  // scores as the original's.
  const GroundPlane plane = GroundPlane::from_camera(test_camera());
  TrackerConfig c = ground_config();
  c.learning.score_window = 64;
  check_resume(Tracker(c), ground_frames(plane, 120, 0), {0, 30, 90});
}

TEST(Checkpoint, CameraMotionBeforeAndAfterACheckpoint) {
  REQUIRE_MOT15(det);
  const auto frames = mot_frames(*det, 0);
  Affine a;
  a << 1.001, 0.002, 0.5, -0.001, 0.999, -0.3;
  auto run = [&](Tracker& t, int from, std::vector<FrameResult>& out) {
    for (int k = from; k < 120; ++k) {
      t.apply_camera_motion(a);
      out.push_back(t.step(frames[static_cast<std::size_t>(k)].view()));
    }
  };
  Tracker oracle(TrackerConfig::image_plane());
  std::vector<FrameResult> expected, head;
  Tracker first(TrackerConfig::image_plane());
  for (int k = 0; k < 60; ++k) {
    first.apply_camera_motion(a);
    head.push_back(first.step(frames[static_cast<std::size_t>(k)].view()));
  }
  run(oracle, 0, expected);
  Tracker resumed = Tracker::load_state(first.save_state());
  std::vector<FrameResult> tail;
  run(resumed, 60, tail);
  for (std::size_t k = 0; k < tail.size(); ++k)
    expect_same(tail[k], expected[60 + k], "frame " + std::to_string(60 + k));
}

TEST(Checkpoint, HoldsEveryConfigFieldExactly) {
  // Every double field set to a value with a full 53-bit mantissa near its default (validate()
  // still passes), every int and size_t changed, every bool flipped where validate() allows.
  TrackerConfig c = TrackerConfig::image_plane();
  c.kinematic.sigma_q = std::nextafter(0.1, 1.0);
  c.jipda.p_detect = 0.1 + 0.7 / 3.0;
  c.existence.w_delete = 1.0 / 3.0 * 0.01;
  c.detection.max_detections = 1234;
  c.gnn.gallery_size = 7;
  c.gnn.memory = EmbeddingMemory::kGallery;
  c.measurement.anchor = Anchor::kFoot;
  c.occlusion.map_cell = std::sqrt(1000.0);
  c.surveillance_area = M_PI * 1e5;
  c.default_dt = 1.0 / 29.97;
  c.jipda.hard_in_clusters = !c.jipda.hard_in_clusters;
  const Tracker t = Tracker::load_state(Tracker(c).save_state());
  for (const auto& field : config_fields())
    EXPECT_EQ(field_text(t.config(), field.key), field_text(c, field.key)) << field.key;
  EXPECT_EQ(to_toml(t.config()), to_toml(c));
  EXPECT_EQ(t.config().default_dt, c.default_dt);
  EXPECT_EQ(t.config().kinematic.sigma_q, c.kinematic.sigma_q);
}

TEST(Checkpoint, AFreshTrackerRoundTripsToAFreshTracker) {
  const Tracker t(TrackerConfig::image_plane());
  const Tracker u = Tracker::load_state(t.save_state());
  EXPECT_EQ(u.frame(), 0);
  EXPECT_FALSE(u.last_timestamp().has_value());
  EXPECT_TRUE(u.tracks().empty());
  EXPECT_EQ(u.save_state(), t.save_state());
}

// ---- Errors ------------------------------------------------------------------------------------

TEST(CheckpointErrors, EveryTruncationThrowsANamedError) {
  const std::string blob = small_blob();
  ASSERT_GT(blob.size(), 100u);
  for (std::size_t n = 0; n < blob.size(); ++n) {
    const std::string message = load_error(blob.substr(0, n));
    ASSERT_EQ(message.rfind("checkpoint: ", 0), 0u) << n << " bytes: '" << message << "'";
  }
  EXPECT_EQ(load_error(""),
            "checkpoint: header at byte 0: truncated: a checkpoint starts with a 20-byte header, "
            "got 0 bytes");
  EXPECT_EQ(load_error(blob.substr(0, 5)),
            "checkpoint: header at byte 0: truncated: a checkpoint starts with a 20-byte header, "
            "got 5 bytes");
  EXPECT_EQ(load_error(blob.substr(0, 100)),
            "checkpoint: body length at byte 12: expected the header's body length " +
                std::to_string(blob.size() - 28) +
                " + 8 hash bytes to follow the header, got 80 bytes (truncated or extended)");
}

TEST(CheckpointErrors, EveryTruncationOfTheBodyUnderAValidHashThrowsANamedError) {
  // The parser itself (the hash would catch these first): every cut of the body, resealed.
  const std::string body = body_of(small_blob());
  for (std::size_t n = 0; n < body.size(); ++n) {
    const std::string message = load_error(checkpoint::seal(body.substr(0, n)));
    ASSERT_EQ(message.rfind("checkpoint: ", 0), 0u) << n << " bytes: '" << message << "'";
  }
  EXPECT_EQ(load_error(checkpoint::seal(body.substr(0, body.size() - 1))),
            "checkpoint: projection kind at byte " + std::to_string(20 + body.size() - 1) +
                ": truncated: needs 1 bytes, 0 remain");
  EXPECT_EQ(load_error(checkpoint::seal(body + std::string(3, '\0'))),
            "checkpoint: end of body at byte " + std::to_string(20 + body.size()) +
                ": 3 bytes left over after the last field");
}

TEST(CheckpointErrors, WrongMagicVersionOrAFlippedByte) {
  const std::string blob = small_blob();
  std::string magic = blob;
  magic[0] = 'Q';
  EXPECT_THROW_MSG(Tracker::load_state(magic), InvalidArgument,
                   "checkpoint: magic at byte 0: not a pedtrack Tracker checkpoint: expected "
                   "'PEDTRKCP', got 'QEDTRKCP'");
  std::string version = blob;
  version[8] = 1;
  EXPECT_THROW_MSG(Tracker::load_state(version), InvalidArgument,
                   "checkpoint: version at byte 8: expected format version 2, got 1 (this "
                   "build reads version 2 only)");
  // Every single flipped byte after the header is caught (by the hash or the length).
  for (std::size_t at = 12; at < blob.size(); ++at) {
    std::string flipped = blob;
    flipped[at] = static_cast<char>(flipped[at] ^ 0x10);
    ASSERT_EQ(load_error(flipped).rfind("checkpoint: ", 0), 0u) << "byte " << at;
  }
  std::string body = blob;
  body[40] = static_cast<char>(body[40] ^ 1);
  EXPECT_EQ(load_error(body).rfind("checkpoint: hash at byte " +
                                       std::to_string(blob.size() - 8) +
                                       ": corrupt checkpoint: stored FNV-1a hash ",
                                   0),
            0u)
      << load_error(body);
}

TEST(CheckpointErrors, ValuesNoTrackerCouldHoldAreNamed) {
  const TrackerConfig config = TrackerConfig::image_plane();
  const std::string blob = small_blob();
  const std::size_t tracks = tracks_offset(config);
  auto reseal = [](std::string whole) {
    return checkpoint::seal(body_of(whole));
  };
  // Track count beyond the bytes that remain: refused before allocating.
  std::string count = blob;
  put_u64(count, tracks, std::uint64_t{1} << 60);
  EXPECT_EQ(load_error(reseal(count)).rfind("checkpoint: track count at byte " +
                                                std::to_string(tracks) + ": count 1152921504606846976 of ",
                                            0),
            0u)
      << load_error(reseal(count));
  // A negative hit count of the first track: id (8) and 31 doubles precede it.
  std::string hits = blob;
  const std::size_t hits_at = tracks + 8 + 8 + 31 * 8;
  put_u64(hits, hits_at, 0xffffffffu);  // i32 -1, then a zero misses count
  hits[hits_at + 4] = 0;
  EXPECT_THROW_MSG(Tracker::load_state(reseal(hits)), InvalidArgument,
                   "checkpoint: tracks[0].hits at byte " + std::to_string(hits_at) +
                       ": must be >= 0, got -1");
  // Existence outside [0, 1].
  std::string existence = blob;
  const std::size_t existence_at = tracks + 8 + 8 + 30 * 8;
  double two = 2.0;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &two, 8);
  put_u64(existence, existence_at, bits);
  EXPECT_THROW_MSG(Tracker::load_state(reseal(existence)), InvalidArgument,
                   "checkpoint: tracks[0].existence at byte " + std::to_string(existence_at) +
                       ": must be in [0, 1] (or NaN), got 2");
  // The first track takes the second's id (2): each track without embeddings is 305 bytes.
  std::string ids = blob;
  put_u64(ids, tracks + 8, 2);
  EXPECT_THROW_MSG(Tracker::load_state(reseal(ids)), InvalidArgument,
                   "checkpoint: tracks[1].id at byte " + std::to_string(tracks + 8 + 305) +
                       ": id 2 appears twice");
}

TEST(CheckpointErrors, AConfigThatFailsValidationIsNamed) {
  const std::string blob = Tracker(TrackerConfig::image_plane()).save_state();
  const std::string key = "jipda.p_detect";
  const std::size_t key_at = blob.find(key);
  ASSERT_NE(key_at, std::string::npos);
  std::string bad = blob;
  double v = 1.5;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, 8);
  put_u64(bad, key_at + key.size() + 1, bits);
  TrackerConfig c = TrackerConfig::image_plane();
  c.jipda.p_detect = 1.5;
  std::string expected;
  try {
    c.validate();
  } catch (const InvalidArgument& e) {
    expected = e.what();
  }
  ASSERT_FALSE(expected.empty());
  EXPECT_THROW_MSG(Tracker::load_state(checkpoint::seal(body_of(bad))), InvalidArgument,
                   "checkpoint: config at byte 20: " + expected);
  // An unknown key and a wrong type tag.
  std::string unknown = blob;
  unknown[key_at + 6] = 'X';  // "jipda.X_detect"
  EXPECT_THROW_MSG(Tracker::load_state(checkpoint::seal(body_of(unknown))), InvalidArgument,
                   "checkpoint: config field 8 key at byte " + std::to_string(key_at - 4) +
                       ": unknown configuration key 'jipda.X_detect'");
  std::string tag = blob;
  tag[key_at + key.size()] = 'i';
  EXPECT_THROW_MSG(Tracker::load_state(checkpoint::seal(body_of(tag))), InvalidArgument,
                   "checkpoint: config.jipda.p_detect at byte " +
                       std::to_string(key_at + key.size()) +
                       ": expected type tag 'd', got byte 105");
}

TEST(CheckpointErrors, GarbageThrowsNamedErrors) {
  std::mt19937_64 rng(17);
  std::uniform_int_distribution<int> byte(0, 255);
  const std::string body = body_of(small_blob());
  for (int trial = 0; trial < 2000; ++trial) {
    const std::size_t n = static_cast<std::size_t>(trial % 400);
    std::string garbage(n, '\0');
    for (auto& c : garbage) c = static_cast<char>(byte(rng));
    ASSERT_EQ(load_error(garbage).rfind("checkpoint: ", 0), 0u);
    // A valid body with a few random bytes changed, resealed: loads or throws a named error.
    std::string mutated = body;
    for (int k = 0; k < 1 + trial % 4; ++k)
      mutated[static_cast<std::size_t>(rng() % mutated.size())] = static_cast<char>(byte(rng));
    const std::string message = load_error(checkpoint::seal(mutated));
    ASSERT_TRUE(message.empty() || message.rfind("checkpoint: ", 0) == 0) << message;
  }
}

// ---- MultiTracker checkpoints ----------------------------------------------------------------
// The oracle: a MultiTracker that never stopped. Its streams differ (JIPDA on the image plane,
// GNN with a gallery, JIPDA on the ground with a camera projection), so a stream swapped,
// dropped or given another's state would show.

namespace {

std::vector<Tracker> mixed_streams(const GroundPlane& plane) {
  std::vector<Tracker> streams;
  streams.emplace_back(TrackerConfig::image_plane());
  streams.emplace_back(gnn_gallery_config(3));
  streams.emplace_back(ground_config());
  streams.back().use_image_projection(plane);
  return streams;
}

/// Frames of the three mixed streams: two image-plane walker scenes (the second with
/// embeddings), seen as boxes, and the ground scene.
std::vector<std::vector<Frame>> mixed_frames(const GroundPlane& plane, int count) {
  std::vector<std::vector<Frame>> frames(3);
  const std::vector<Frame> ground = ground_frames(plane, count, 0);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  for (int k = 0; k < count; ++k) {
    for (int s = 0; s < 2; ++s) {
      Frame f;
      const int walkers = 4 + s;
      const int seen = (k % 17 == 5 && s == 0) ? walkers - 1 : walkers;  // a miss now and then
      f.boxes.resize(seen, 4);
      f.scores = VectorXd::Constant(seen, 0.9);
      if (s == 1) f.embeddings.resize(seen, 4);
      for (int w = 0; w < seen; ++w) {
        const double x = 60.0 + 140.0 * w + 2.0 * k + normal(rng);
        const double y = 300.0 + 20.0 * s + normal(rng);
        f.boxes.row(w) << x - 20, y - 90, x + 20, y;
        if (s == 1)
          for (int d = 0; d < 4; ++d) f.embeddings(w, d) = (d == w % 4 ? 1.0 : 0.1) + 0.01 * normal(rng);
      }
      f.timestamp = k / 25.0;
      frames[static_cast<std::size_t>(s)].push_back(std::move(f));
    }
    frames[2].push_back(ground[static_cast<std::size_t>(k)]);
  }
  return frames;
}

std::vector<FrameResult> step_all(MultiTracker& m, const std::vector<std::vector<Frame>>& frames,
                                  int k) {
  std::vector<FrameView> views;
  for (const auto& stream : frames) views.push_back(stream[static_cast<std::size_t>(k)].view());
  return m.step(views);
}

std::string multi_load_error(const std::string& blob) {
  try {
    MultiTracker::load_state(blob, 1);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(MultiTrackerCheckpoint, ResumesEveryStreamBitForBitOnAnyThreadCount) {
  const GroundPlane plane = GroundPlane::from_camera(test_camera());
  const auto frames = mixed_frames(plane, 120);
  MultiTracker oracle(mixed_streams(plane), 2);
  std::vector<std::vector<FrameResult>> expected;
  std::vector<std::pair<int, std::string>> saved;
  for (int k = 0; k < 120; ++k) {
    if (k == 0 || k == 1 || k == 60 || k == 119) saved.emplace_back(k, oracle.save_state());
    expected.push_back(step_all(oracle, frames, k));
  }
  std::size_t tracks = 0;
  for (const auto& r : expected.back()) tracks += r.ids.size();
  ASSERT_GT(tracks, 3u) << "the streams must have tracks";
  for (const auto& [k, blob] : saved) {
    // Each stream's part is exactly that stream's Tracker checkpoint, in stream order.
    const auto parts = checkpoint::open_streams(blob);
    ASSERT_EQ(parts.size(), 3u);
    for (const std::size_t threads : {std::size_t{1}, std::size_t{3}}) {
      MultiTracker resumed = MultiTracker::load_state(blob, threads);
      ASSERT_EQ(resumed.size(), 3u);
      EXPECT_EQ(resumed.threads(), threads);
      EXPECT_EQ(resumed.save_state(), blob) << "before frame " << k;
      for (std::size_t s = 0; s < 3; ++s) {
        EXPECT_EQ(resumed.tracker(s).frame(), k);
        EXPECT_EQ(std::string(parts[s].bytes), resumed.tracker(s).save_state());
      }
      for (int f = k; f < 120; ++f) {
        const auto got = step_all(resumed, frames, f);
        for (std::size_t s = 0; s < 3; ++s)
          expect_same(got[s], expected[static_cast<std::size_t>(f)][s],
                      "resumed before frame " + std::to_string(k) + " on " +
                          std::to_string(threads) + " threads, stream " + std::to_string(s) +
                          ", frame " + std::to_string(f));
        if (::testing::Test::HasFailure()) return;
      }
      EXPECT_EQ(resumed.save_state(), oracle.save_state());
    }
  }
}

TEST(MultiTrackerCheckpoint, ATrackerListBecomesStreamsWithTheirState) {
  // Trackers moved into a MultiTracker keep their state: the same checkpoint as the streams
  // of a MultiTracker stepped from the start.
  const GroundPlane plane = GroundPlane::from_camera(test_camera());
  const auto frames = mixed_frames(plane, 30);
  std::vector<Tracker> separate = mixed_streams(plane);
  for (int k = 0; k < 30; ++k)
    for (std::size_t s = 0; s < 3; ++s) separate[s].step(frames[s][static_cast<std::size_t>(k)].view());
  MultiTracker together(mixed_streams(plane), 1);
  for (int k = 0; k < 30; ++k) step_all(together, frames, k);
  EXPECT_EQ(MultiTracker(std::move(separate), 2).save_state(), together.save_state());
  EXPECT_THROW_MSG(MultiTracker(std::vector<Tracker>{}), InvalidArgument,
                   "MultiTracker needs at least one stream (one tracker)");
}

TEST(MultiTrackerCheckpointErrors, TruncationCorruptionAndAStreamsErrorAreNamed) {
  const std::string tracker_blob = small_blob();
  std::vector<Tracker> two;
  two.push_back(Tracker::load_state(tracker_blob));
  two.push_back(Tracker::load_state(tracker_blob));
  const std::string blob = MultiTracker(std::move(two), 1).save_state();
  ASSERT_EQ(blob.size(), checkpoint::kHeaderBytes + 8 + 2 * (8 + tracker_blob.size()) +
                             checkpoint::kTrailerBytes);
  for (std::size_t n = 0; n < blob.size(); ++n) {
    const std::string message = multi_load_error(blob.substr(0, n));
    ASSERT_EQ(message.rfind("checkpoint: ", 0), 0u) << n << " bytes: '" << message << "'";
  }
  EXPECT_EQ(multi_load_error(tracker_blob),
            "checkpoint: magic at byte 0: not a pedtrack MultiTracker checkpoint: expected "
            "'PEDTRKMT', got 'PEDTRKCP' (a Tracker checkpoint: Tracker.load_state reads it)");
  EXPECT_EQ(load_error(blob),
            "checkpoint: magic at byte 0: not a pedtrack Tracker checkpoint: expected "
            "'PEDTRKCP', got 'PEDTRKMT'");
  std::string flipped = blob;
  flipped[40] = static_cast<char>(flipped[40] ^ 4);
  EXPECT_EQ(multi_load_error(flipped).rfind("checkpoint: hash at byte ", 0), 0u);
  // The parser under a valid hash: no stream, a length past the end, bytes left over, and an
  // error inside stream 1's checkpoint (prefixed with the stream and where it starts).
  EXPECT_EQ(multi_load_error(checkpoint::seal(std::string(8, '\0'), checkpoint::kMultiMagic)),
            "checkpoint: stream count at byte 20: must be >= 1, got 0");
  std::string body = body_of(blob);
  std::string long_length = body;
  long_length[8 + 8 + tracker_blob.size() + 6] = '\x01';  // stream 1's length + 2^48
  EXPECT_EQ(multi_load_error(checkpoint::seal(long_length, checkpoint::kMultiMagic))
                .rfind("checkpoint: stream 1 length at byte " +
                           std::to_string(20 + 8 + 8 + tracker_blob.size()) + ": length ",
                       0),
            0u);
  EXPECT_EQ(multi_load_error(checkpoint::seal(body + "xy", checkpoint::kMultiMagic)),
            "checkpoint: end of body at byte " + std::to_string(20 + body.size()) +
                ": 2 bytes left over after the last field");
  std::string inner = body;
  const std::size_t stream1 = 20 + 8 + 8 + tracker_blob.size() + 8;  // where stream 1 starts
  inner[stream1 - 20] = 'Q';                                          // its magic
  EXPECT_EQ(multi_load_error(checkpoint::seal(inner, checkpoint::kMultiMagic)),
            "stream 1 (its checkpoint starts at byte " + std::to_string(stream1) +
                "): checkpoint: magic at byte 0: not a pedtrack Tracker checkpoint: expected "
                "'PEDTRKCP', got 'QEDTRKCP'");
}
