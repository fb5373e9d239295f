#pragma once
// Runs a Tracker over a MOTChallenge sequence: every frame 1..F is stepped (frames without
// detections too), detections are converted from (left, top, width, height) to (x1, y1, x2, y2),
// frame k has time stamp (k - 1) / frame_rate, and the tracks chosen by ReportConfig are written
// as (frame, id, left, top, width, height, confidence). Confidence is the existence probability
// for JIPDA and 1 for GNN.
//
// SequenceRunner is the one runner: track_sequence(), the executable, the Python binding and the
// Python frame loops (camera motion from the frames, embeddings from the frames, video) all step
// it, feeding per frame what they computed (an affine camera motion, embeddings), so they write
// identical files for identical inputs. It owns the input checks, the report filtering and the
// statistics.
//
// An *open* runner (SequenceRunner::open) has no detection table and no length: each frame's
// detections are handed to step_detections() as they arrive (video, camera, stream, a detector
// run frame by frame), converted and time-stamped exactly as the table's rows are, so a video
// fed the rows of a detection file reports the rows of the sequence run.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pedtrack/camera_motion.hpp"

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/frame.hpp"
#include "pedtrack/ground_plane.hpp"
#include "pedtrack/io/mot.hpp"
#include "pedtrack/tracker.hpp"

namespace pedtrack {

/// The configuration for one sequence: image-plane area as surveillance area and the frame
/// interval as default time step.
inline TrackerConfig config_for_sequence(TrackerConfig config, const io::SequenceInfo& info) {
  config.surveillance_area = static_cast<double>(info.im_width) * info.im_height;
  config.default_dt = 1.0 / info.frame_rate;
  return config;
}

/// Statistics of a sequence run.
struct SequenceStats {
  int frames = 0;            ///< frames stepped
  long detections = 0;       ///< rows of the detection table
  long used_detections = 0;  ///< rows at or above the score threshold (in the frames stepped)
  long births = 0;
  int largest_cluster = 0;
  long approximated_clusters = 0;
};

/// (n x 4) left, top, width, height -> x1, y1, x2, y2 with x2 = left + width, y2 = top + height
/// (the one conversion of detection rows, for table and open runners alike).
inline RowMatrixXd ltwh_to_xyxy(const Eigen::Ref<const RowMatrixXd>& ltwh) {
  RowMatrixXd boxes(ltwh.rows(), 4);
  for (Eigen::Index i = 0; i < ltwh.rows(); ++i) {
    const auto row = ltwh.row(i);
    boxes.row(i) << row(0), row(1), row(0) + row(2), row(1) + row(3);
  }
  return boxes;
}

/// Whether ReportConfig writes track j of a frame's result.
inline bool reported(const FrameResult& res, std::size_t j, const ReportConfig& report,
                     bool jipda) {
  if (report.only_confirmed && !res.confirmed[j]) return false;
  if (res.misses[j] > report.max_misses) return false;
  if (jipda && res.existence(static_cast<Eigen::Index>(j)) < report.min_existence) return false;
  return true;
}

/// A Tracker stepped frame by frame over one sequence's detection table, collecting the
/// reported rows. Construction checks the table (positive box sizes, no frame beyond
/// `num_frames`; ParseError naming `source` and the line).
class SequenceRunner {
 public:
  SequenceRunner(io::DetectionTable detections, int num_frames, double frame_rate,
                 const TrackerConfig& config, std::string source = "detections")
      : detections_(std::move(detections)), frame_rate_(frame_rate), config_(config),
        source_(std::move(source)), tracker_(config) {
    PEDTRACK_CHECK(frame_rate > 0.0 && std::isfinite(frame_rate),
                   "frame_rate must be positive and finite, got ", frame_rate);
    check_table(num_frames);
    ranges_ = io::frame_ranges(detections_.frame, num_frames);
    stats_.detections = static_cast<long>(detections_.size());
  }

  /// An open runner: no table, no length; every frame's detections come with
  /// step_detections(). Frame k (1-based) has time stamp (k - 1) / frame_rate.
  static SequenceRunner open(double frame_rate, const TrackerConfig& config,
                             std::string source = "frames") {
    SequenceRunner runner(io::DetectionTable{}, 0, frame_rate, config, std::move(source));
    runner.open_ = true;
    return runner;
  }

  /// Frames of the sequence (seqLength); for an open runner the frames stepped so far.
  int num_frames() const noexcept {
    return open_ ? frames_done() : static_cast<int>(ranges_.size());
  }
  /// Frames stepped so far; the next frame to step is number frames_done() + 1.
  int frames_done() const noexcept { return stats_.frames; }
  /// Every frame stepped (never for an open runner).
  bool done() const noexcept { return !open_ && frames_done() >= num_frames(); }
  /// Whether the runner is open (SequenceRunner::open): frames come with step_detections().
  bool is_open() const noexcept { return open_; }
  /// Rows reported so far.
  std::size_t rows() const noexcept { return scores_.size(); }
  const TrackerConfig& config() const noexcept { return config_; }
  const Tracker& tracker() const noexcept { return tracker_; }
  const SequenceStats& stats() const noexcept { return stats_; }
  /// The rows reported so far (frame, id, left, top, width, height, confidence[, world x, y]):
  /// a copy. From row `first_row` on (rows reported by later frames; 0: all).
  io::ResultTable results(std::size_t first_row = 0) const {
    PEDTRACK_CHECK(first_row <= rows(), "first_row must be <= the rows reported (", rows(),
                   "), got ", first_row);
    io::ResultTable out;
    const auto first = static_cast<std::ptrdiff_t>(first_row);
    out.frame.assign(out_.frame.begin() + first, out_.frame.end());
    out.id.assign(out_.id.begin() + first, out_.id.end());
    const auto n = static_cast<Eigen::Index>(rows() - first_row);
    out.boxes = Eigen::Map<const RowMatrixXd>(flat_boxes_.data() + 4 * first_row, n, 4);
    out.scores = Eigen::Map<const VectorXd>(scores_.data() + first_row, n);
    if (ground_) out.world = Eigen::Map<const RowMatrixXd>(world_.data() + 2 * first_row, n, 2);
    return out;
  }

  /// Ground-plane tracking (call before the first step): every frame's box foot points are
  /// mapped to the ground by `plane` with covariances from `noise` (foot_points_to_ground) as
  /// the frame is stepped, the tracker runs on those positions, and the results carry each
  /// track's ground position (world x, y). `calibration` names the calibration in errors: a
  /// foot point on or above the horizon rejects its frame (nothing stepped) with a ParseError
  /// naming the detection file's line and the calibration. Throws InvalidArgument after the
  /// first step.
  void use_ground_plane(const GroundPlane& plane, const FootPointNoise& noise,
                        const std::string& calibration = "the calibration") {
    PEDTRACK_CHECK(frames_done() == 0, "use_ground_plane must be called before the first step");
    noise.validate();
    plane_ = plane;
    noise_ = noise;
    calibration_ = calibration;
    ground_ = true;
  }

  bool ground_plane() const noexcept { return ground_; }

  /// The next frame's detections: boxes (n x 4, x1, y1, x2, y2) and scores (n), in file order.
  /// Throws InvalidArgument when every frame has been stepped.
  std::pair<RowMatrixXd, VectorXd> next_detections() const {
    PEDTRACK_CHECK(!open_, "an open runner has no detection table; pass each frame's "
                   "detections to step_detections()");
    PEDTRACK_CHECK(!done(), "every frame of the sequence (", num_frames(),
                   ") has been stepped already");
    const auto range = ranges_[static_cast<std::size_t>(frames_done())];
    const Eigen::Index n = range.size();
    return {ltwh_to_xyxy(detections_.boxes.middleRows(range.begin, n)),
            detections_.scores.segment(range.begin, n)};
  }

  /// Steps the next frame. `camera_motion`, when given, maps the tracks from the previous
  /// frame's image to this one's before the step (Tracker::apply_camera_motion); `embeddings`
  /// (n x D, one row per detection of next_detections(), or 0 columns) go to Tracker::step.
  /// Throws InvalidArgument (nothing stepped, nothing reported) on bad inputs or when done.
  const FrameResult& step(const std::optional<Affine>& camera_motion = std::nullopt,
                          const Eigen::Ref<const RowMatrixXd>& embeddings = RowMatrixXd(0, 0)) {
    auto [boxes, scores] = next_detections();
    return step_boxes(boxes, scores, camera_motion, embeddings,
                      ranges_[static_cast<std::size_t>(frames_done())].begin);
  }

  /// Steps the next frame of an open runner with its detections: `ltwh` (n x 4) left, top,
  /// width, height [px] (as detection-file rows; width, height > 0) and `scores` (n); the rest
  /// as step(). Throws InvalidArgument (nothing stepped) on bad inputs or for a table runner.
  const FrameResult& step_detections(const Eigen::Ref<const RowMatrixXd>& ltwh,
                                     const Eigen::Ref<const VectorXd>& scores,
                                     const std::optional<Affine>& camera_motion = std::nullopt,
                                     const Eigen::Ref<const RowMatrixXd>& embeddings =
                                         RowMatrixXd(0, 0)) {
    PEDTRACK_CHECK(open_, "step_detections() is for open runners (SequenceRunner::open); this "
                   "runner steps its detection table with step()");
    PEDTRACK_CHECK(ltwh.cols() == 4 || (ltwh.rows() == 0 && ltwh.cols() == 0),
                   "boxes must have shape (N, 4) left, top, width, height, got (", ltwh.rows(),
                   ", ", ltwh.cols(), ")");
    const RowMatrixXd boxes = ltwh.rows() == 0 ? RowMatrixXd(0, 4) : ltwh_to_xyxy(ltwh);
    const FrameResult& res = step_boxes(boxes, scores, camera_motion, embeddings);
    stats_.detections += static_cast<long>(boxes.rows());
    return res;
  }

 private:
  /// `first_row`: the table row of the frame's first detection (error lines), -1 when the
  /// detections come from step_detections().
  const FrameResult& step_boxes(const RowMatrixXd& boxes, const VectorXd& scores,
                                const std::optional<Affine>& camera_motion,
                                const Eigen::Ref<const RowMatrixXd>& embeddings,
                                Eigen::Index first_row = -1) {
    if (camera_motion) validate_camera_motion(*camera_motion);
    PEDTRACK_CHECK(!(ground_ && camera_motion),
                   "camera motion is an image-plane correction; it cannot move ground-plane tracks");
    const RowMatrixXd none(0, 0);
    RowMatrixXd positions(0, 0);
    RowMatrixXd covariances(0, 0);
    if (ground_) map_to_ground(boxes, first_row, positions, covariances);
    const FrameView view{boxes, scores, embeddings, positions, frames_done() / frame_rate_,
                         covariances};
    // Validate before the camera motion moves the tracks, so a rejected frame changes nothing.
    validate_frame(view, tracker_.embedding_dim(), tracker_.last_timestamp());
    if (boxes.rows() > 0) {  // a crowded frame (pedtrack/limits.hpp), named by file and line
      try {
        check_detection_count(view, tracker_.config().detection);
      } catch (const InvalidArgument& e) {
        const std::string what = detail::concat("frame ", frames_done() + 1, ": ", e.what());
        if (first_row >= 0) throw ParseError(source_, line_of(first_row), what);
        throw InvalidArgument(what);
      }
    }
    if (camera_motion) tracker_.apply_camera_motion(*camera_motion);
    last_ = tracker_.step(view);
    record(last_);
    return last_;
  }

 public:
  /// Steps every remaining frame with no per-frame inputs.
  void run() {
    while (!done()) step();
  }

  /// The reported rows (moves them out; the runner keeps none).
  io::ResultTable take_results() {
    fill_matrices(out_);
    flat_boxes_.clear();
    scores_.clear();
    world_.clear();
    io::ResultTable out = std::move(out_);
    out_ = io::ResultTable{};
    return out;
  }

 private:
  void check_table(int num_frames) const {
    // Zero-size boxes are legal in the file format but cannot be tracked, nor can boxes beyond
    // kMaxBoxCoordinate (validate_frame's bound): name the line.
    for (Eigen::Index r = 0; r < detections_.size(); ++r) {
      const auto b = detections_.boxes.row(r);
      const double x2 = b(0) + b(2);
      const double y2 = b(1) + b(3);
      if (!(std::abs(b(0)) <= kMaxBoxCoordinate && std::abs(b(1)) <= kMaxBoxCoordinate &&
            std::abs(x2) <= kMaxBoxCoordinate && std::abs(y2) <= kMaxBoxCoordinate)) {
        throw ParseError(source_, line_of(r),
                         detail::concat("box corners must be within +-", kMaxBoxCoordinate,
                                        " px (kMaxBoxCoordinate), got left ", b(0), ", top ",
                                        b(1), ", width ", b(2), ", height ", b(3)));
      }
      if (!(detections_.boxes(r, 2) > 0.0 && detections_.boxes(r, 3) > 0.0)) {
        throw ParseError(source_, line_of(r),
                         detail::concat("box width and height must be > 0 to be tracked, got ",
                                        detections_.boxes(r, 2), " x ", detections_.boxes(r, 3)));
      }
    }
    if (detections_.size() > 0 && detections_.frame.back() > num_frames) {
      throw ParseError(source_, line_of(detections_.size() - 1),
                       detail::concat("frame ", detections_.frame.back(),
                                      " is beyond the sequence length ", num_frames));
    }
  }

  /// Foot points of `boxes` (x1, y1, x2, y2) on the ground: positions n x 2, covariances n x 4.
  void map_to_ground(const RowMatrixXd& boxes, Eigen::Index first_row, RowMatrixXd& positions,
                     RowMatrixXd& covariances) const {
    positions.resize(boxes.rows(), 2);
    covariances.resize(boxes.rows(), 4);
    for (Eigen::Index i = 0; i < boxes.rows(); ++i) {
      try {
        const auto [g, c] = foot_point_on_ground(plane_, boxes.row(i), noise_);
        positions.row(i) = g.transpose();
        covariances.row(i) << c(0, 0), c(0, 1), c(1, 0), c(1, 1);
      } catch (const InvalidArgument& e) {
        const std::string what = std::string(e.what()) + " of " + calibration_;
        if (first_row >= 0) throw ParseError(source_, line_of(first_row + i), what);
        throw InvalidArgument(detail::concat("detection ", i, ": ", what));
      }
    }
  }

  long line_of(Eigen::Index r) const {
    const bool has_line = static_cast<std::size_t>(r) < detections_.line.size();
    return has_line ? detections_.line[static_cast<std::size_t>(r)] : static_cast<long>(r + 1);
  }

  void record(const FrameResult& res) {
    const int frame = ++stats_.frames;
    stats_.used_detections += res.used_detections;
    stats_.births += static_cast<long>(res.births.size());
    for (const int size : res.cluster_sizes)
      stats_.largest_cluster = std::max(stats_.largest_cluster, size);
    stats_.approximated_clusters += res.approximated_clusters;
    const bool jipda = config_.method == Method::kJipda;
    for (std::size_t j = 0; j < res.ids.size(); ++j) {
      if (!reported(res, j, config_.report, jipda)) continue;
      const auto b = res.boxes.row(static_cast<Eigen::Index>(j));
      out_.frame.push_back(frame);
      out_.id.push_back(static_cast<int>(res.ids[j]));
      flat_boxes_.insert(flat_boxes_.end(), {b(0), b(1), b(2) - b(0), b(3) - b(1)});
      scores_.push_back(jipda ? res.existence(static_cast<Eigen::Index>(j)) : 1.0);
      if (ground_) {
        const auto p = res.positions.row(static_cast<Eigen::Index>(j));
        world_.insert(world_.end(), {p(0), p(1)});
      }
    }
  }

  void fill_matrices(io::ResultTable& out) const {
    const auto rows = static_cast<Eigen::Index>(scores_.size());
    out.boxes = Eigen::Map<const RowMatrixXd>(flat_boxes_.data(), rows, 4);
    out.scores = Eigen::Map<const VectorXd>(scores_.data(), rows);
    if (ground_) out.world = Eigen::Map<const RowMatrixXd>(world_.data(), rows, 2);
  }

  io::DetectionTable detections_;
  double frame_rate_;
  TrackerConfig config_;
  std::string source_;
  Tracker tracker_;
  std::vector<io::FrameRange> ranges_;
  SequenceStats stats_;
  FrameResult last_;
  io::ResultTable out_;
  std::vector<double> flat_boxes_;
  std::vector<double> scores_;
  bool open_ = false;
  bool ground_ = false;
  GroundPlane plane_;               ///< ground-plane tracking only (use_ground_plane)
  FootPointNoise noise_;
  std::string calibration_;
  std::vector<double> world_;       ///< reported world x, y (ground plane only)
};

/// Tracks a whole sequence. `num_frames` is the sequence length (seqinfo's seqLength); frames of
/// the table beyond it are an error. `source` names the detection file in error messages.
inline io::ResultTable track_sequence(const io::DetectionTable& detections, int num_frames,
                                      double frame_rate, const TrackerConfig& config,
                                      const std::string& source = "detections",
                                      SequenceStats* stats = nullptr) {
  SequenceRunner runner(detections, num_frames, frame_rate, config, source);
  runner.run();
  if (stats) *stats = runner.stats();
  return runner.take_results();
}

}  // namespace pedtrack
