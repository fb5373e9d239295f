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
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pedtrack/camera_motion.hpp"

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/frame.hpp"
#include "pedtrack/io/detection_stream.hpp"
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

/// Whether ReportConfig writes track j of a frame's result.
inline bool reported(const FrameResult& res, std::size_t j, const ReportConfig& report,
                     bool jipda) {
  if (report.only_confirmed && !res.confirmed[j]) return false;
  if (res.misses[j] > report.max_misses) return false;
  if (jipda && res.existence(static_cast<Eigen::Index>(j)) < report.min_existence) return false;
  return true;
}

/// What SequenceRunner needs of every detection row beyond the file format: box corners within
/// +-kMaxBoxCoordinate (validate_frame's bound) and width, height > 0 (zero-size boxes are legal
/// in the file format but cannot be tracked). Empty when the box is fine.
inline std::string tracking_box_problem(const double* b) {
  const double x2 = b[0] + b[2];
  const double y2 = b[1] + b[3];
  if (!(std::abs(b[0]) <= kMaxBoxCoordinate && std::abs(b[1]) <= kMaxBoxCoordinate &&
        std::abs(x2) <= kMaxBoxCoordinate && std::abs(y2) <= kMaxBoxCoordinate)) {
    return detail::concat("box corners must be within +-", kMaxBoxCoordinate,
                          " px (kMaxBoxCoordinate), got left ", b[0], ", top ", b[1], ", width ",
                          b[2], ", height ", b[3]);
  }
  if (!(b[2] > 0.0 && b[3] > 0.0))
    return detail::concat("box width and height must be > 0 to be tracked, got ", b[2], " x ",
                          b[3]);
  return {};
}

/// A Tracker stepped frame by frame over one sequence's detections, collecting the reported
/// rows or writing them to a ResultWriter frame by frame. The detections come from a table in
/// memory or from a file streamed frame by frame (io::DetectionSource::open: constant memory in
/// the sequence length); either way construction checks every row (positive box sizes, no
/// frame beyond `num_frames`; ParseError naming `source` and the line) before any frame is
/// stepped, and nothing is allocated per frame of the sequence.
class SequenceRunner {
 public:
  SequenceRunner(io::DetectionTable detections, int num_frames, double frame_rate,
                 const TrackerConfig& config, std::string source = "detections")
      : SequenceRunner(io::DetectionSource(std::move(detections), source, tracking_box_problem),
                       num_frames, frame_rate, config) {}

  /// Steps over `detections`, whose rows were checked with tracking_box_problem (the sources
  /// of open_detections() and of the table constructor are).
  SequenceRunner(io::DetectionSource detections, int num_frames, double frame_rate,
                 const TrackerConfig& config)
      : detections_(std::move(detections)), num_frames_(num_frames), frame_rate_(frame_rate),
        config_(config), tracker_(config) {
    PEDTRACK_CHECK(num_frames >= 0, "num_frames must be >= 0, got ", num_frames);
    PEDTRACK_CHECK(frame_rate > 0.0 && std::isfinite(frame_rate),
                   "frame_rate must be positive and finite, got ", frame_rate);
    if (detections_.size() > 0 && detections_.last_frame() > num_frames) {
      throw ParseError(detections_.source(), detections_.last_line(),
                       detail::concat("frame ", detections_.last_frame(),
                                      " is beyond the sequence length ", num_frames));
    }
    stats_.detections = detections_.size();
  }

  /// The detections of the file at `path`, streamed, with the runner's row checks.
  static io::DetectionSource open_detections(const std::filesystem::path& path) {
    return io::DetectionSource::open(path, tracking_box_problem);
  }

  /// Frames of the sequence (seqLength).
  int num_frames() const noexcept { return num_frames_; }
  /// Frames stepped so far; the next frame to step is number frames_done() + 1.
  int frames_done() const noexcept { return stats_.frames; }
  bool done() const noexcept { return frames_done() >= num_frames(); }
  const TrackerConfig& config() const noexcept { return config_; }
  const Tracker& tracker() const noexcept { return tracker_; }
  const SequenceStats& stats() const noexcept { return stats_; }
  /// Rows reported so far (collected or written).
  long rows() const noexcept { return rows_; }
  /// The rows reported so far (frame, id, left, top, width, height, confidence): a copy (empty
  /// when they go to a ResultWriter).
  io::ResultTable results() const {
    io::ResultTable out;
    out.frame = out_.frame;
    out.id = out_.id;
    fill_matrices(out);
    return out;
  }

  /// From now on the reported rows go to `writer`, frame by frame, instead of being collected
  /// (the runner keeps none). Call it before the first step; `writer` must outlive the run.
  void write_results_to(io::ResultWriter& writer) {
    PEDTRACK_CHECK(frames_done() == 0, "write_results_to() must come before the first step, ",
                   frames_done(), " frames were stepped");
    writer_ = &writer;
  }

  /// The next frame's detections: boxes (n x 4, x1, y1, x2, y2) and scores (n), in file order.
  /// Throws InvalidArgument when every frame has been stepped.
  std::pair<RowMatrixXd, VectorXd> next_detections() const {
    PEDTRACK_CHECK(!done(), "every frame of the sequence (", num_frames(),
                   ") has been stepped already");
    const auto& frame = load_next();
    const Eigen::Index n = frame.size();
    RowMatrixXd boxes(n, 4);
    VectorXd scores(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto row = frame.boxes.row(i);
      boxes.row(i) << row(0), row(1), row(0) + row(2), row(1) + row(3);
      scores(i) = frame.scores(i);
    }
    return {std::move(boxes), std::move(scores)};
  }

  /// Steps the next frame. `camera_motion`, when given, maps the tracks from the previous
  /// frame's image to this one's before the step (Tracker::apply_camera_motion); `embeddings`
  /// (n x D, one row per detection of next_detections(), or 0 columns) go to Tracker::step.
  /// Throws InvalidArgument (nothing stepped, nothing reported) on bad inputs or when done.
  const FrameResult& step(const std::optional<Affine>& camera_motion = std::nullopt,
                          const Eigen::Ref<const RowMatrixXd>& embeddings = RowMatrixXd(0, 0)) {
    auto [boxes, scores] = next_detections();
    if (camera_motion) validate_camera_motion(*camera_motion);
    const RowMatrixXd none(0, 0);
    const FrameView view{boxes, scores, embeddings, none, frames_done() / frame_rate_};
    // Validate before the camera motion moves the tracks, so a rejected frame changes nothing.
    validate_frame(view, tracker_.embedding_dim(), tracker_.last_timestamp());
    if (camera_motion) tracker_.apply_camera_motion(*camera_motion);
    last_ = tracker_.step(view);
    record(last_);
    return last_;
  }

  /// Steps every remaining frame with no per-frame inputs. Once no detection is left and no
  /// track is alive, the remaining frames cannot report anything: they count as done without
  /// being stepped (a seqLength of 2^31 - 1 with a short file ends at once).
  void run() {
    while (!done()) {
      if (frames_done() >= detections_.last_frame() && tracker_.tracks().empty()) {
        stats_.frames = num_frames();
        break;
      }
      step();
    }
  }

  /// The reported rows (moves them out; the runner keeps none).
  io::ResultTable take_results() {
    fill_matrices(out_);
    flat_boxes_.clear();
    scores_.clear();
    io::ResultTable out = std::move(out_);
    out_ = io::ResultTable{};
    return out;
  }

 private:
  /// The rows of frame frames_done() + 1, read once from the source.
  const io::DetectionFrame& load_next() const {
    const int frame = frames_done() + 1;
    if (next_.frame != frame) detections_.read(frame, next_);
    return next_;
  }

  void record(const FrameResult& res) {
    const int frame = ++stats_.frames;
    stats_.used_detections += res.used_detections;
    stats_.births += static_cast<long>(res.births.size());
    for (const int size : res.cluster_sizes)
      stats_.largest_cluster = std::max(stats_.largest_cluster, size);
    stats_.approximated_clusters += res.approximated_clusters;
    const bool jipda = config_.method == Method::kJipda;
    const std::size_t before = out_.frame.size();
    for (std::size_t j = 0; j < res.ids.size(); ++j) {
      if (!reported(res, j, config_.report, jipda)) continue;
      const auto b = res.boxes.row(static_cast<Eigen::Index>(j));
      out_.frame.push_back(frame);
      out_.id.push_back(static_cast<int>(res.ids[j]));
      flat_boxes_.insert(flat_boxes_.end(), {b(0), b(1), b(2) - b(0), b(3) - b(1)});
      scores_.push_back(jipda ? res.existence(static_cast<Eigen::Index>(j)) : 1.0);
    }
    rows_ += static_cast<long>(out_.frame.size() - before);
    if (writer_ != nullptr && !out_.frame.empty()) {  // this frame's rows, then forget them
      const auto n = static_cast<Eigen::Index>(scores_.size());
      writer_->write(out_.frame, out_.id, Eigen::Map<const RowMatrixXd>(flat_boxes_.data(), n, 4),
                     Eigen::Map<const VectorXd>(scores_.data(), n));
      out_.frame.clear();
      out_.id.clear();
      flat_boxes_.clear();
      scores_.clear();
    }
  }

  void fill_matrices(io::ResultTable& out) const {
    const auto rows = static_cast<Eigen::Index>(scores_.size());
    out.boxes = Eigen::Map<const RowMatrixXd>(flat_boxes_.data(), rows, 4);
    out.scores = Eigen::Map<const VectorXd>(scores_.data(), rows);
  }

  mutable io::DetectionSource detections_;
  mutable io::DetectionFrame next_;  // the rows of the frame to step next (read once)
  int num_frames_;
  double frame_rate_;
  TrackerConfig config_;
  Tracker tracker_;
  SequenceStats stats_;
  long rows_ = 0;
  io::ResultWriter* writer_ = nullptr;
  FrameResult last_;
  io::ResultTable out_;
  std::vector<double> flat_boxes_;
  std::vector<double> scores_;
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

/// Tracks the detection file `detections` into the result file `output`, both frame by frame:
/// constant memory in the sequence length, and the same bytes as track_sequence + write_results.
/// The output is replaced atomically when the run succeeds and left as it was when it fails
/// (its folder must exist). `camera_motion(frame)`, when set, gives the motion into each frame.
/// Returns the rows written; `stats` gets the run's statistics.
inline long track_sequence_to_file(
    const std::filesystem::path& detections, const std::filesystem::path& output,
    int num_frames, double frame_rate, const TrackerConfig& config,
    SequenceStats* stats = nullptr,
    const std::function<std::optional<Affine>(int)>& camera_motion = {}) {
  SequenceRunner runner(SequenceRunner::open_detections(detections), num_frames, frame_rate,
                        config);
  io::ResultWriter writer(output);
  runner.write_results_to(writer);
  if (camera_motion) {
    while (!runner.done()) runner.step(camera_motion(runner.frames_done() + 1));
  } else {
    runner.run();
  }
  writer.commit();
  if (stats) *stats = runner.stats();
  return writer.rows();
}

}  // namespace pedtrack
