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
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pedtrack/camera_motion.hpp"

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/frame.hpp"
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

  /// Frames of the sequence (seqLength).
  int num_frames() const noexcept { return static_cast<int>(ranges_.size()); }
  /// Frames stepped so far; the next frame to step is number frames_done() + 1.
  int frames_done() const noexcept { return stats_.frames; }
  bool done() const noexcept { return frames_done() >= num_frames(); }
  const TrackerConfig& config() const noexcept { return config_; }
  const Tracker& tracker() const noexcept { return tracker_; }
  const SequenceStats& stats() const noexcept { return stats_; }
  /// The rows reported so far (frame, id, left, top, width, height, confidence): a copy.
  io::ResultTable results() const {
    io::ResultTable out;
    out.frame = out_.frame;
    out.id = out_.id;
    fill_matrices(out);
    return out;
  }

  /// The next frame's detections: boxes (n x 4, x1, y1, x2, y2) and scores (n), in file order.
  /// Throws InvalidArgument when every frame has been stepped.
  std::pair<RowMatrixXd, VectorXd> next_detections() const {
    PEDTRACK_CHECK(!done(), "every frame of the sequence (", num_frames(),
                   ") has been stepped already");
    const auto range = ranges_[static_cast<std::size_t>(frames_done())];
    const Eigen::Index n = range.size();
    RowMatrixXd boxes(n, 4);
    VectorXd scores(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto row = detections_.boxes.row(range.begin + i);
      boxes.row(i) << row(0), row(1), row(0) + row(2), row(1) + row(3);
      scores(i) = detections_.scores(range.begin + i);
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
    if (boxes.rows() > 0) {  // a crowded frame (pedtrack/limits.hpp), named by file and line
      try {
        check_detection_count(view, tracker_.config().detection);
      } catch (const InvalidArgument& e) {
        const auto first = ranges_[static_cast<std::size_t>(frames_done())].begin;
        throw ParseError(source_, line_of(first),
                         detail::concat("frame ", frames_done() + 1, ": ", e.what()));
      }
    }
    if (camera_motion) tracker_.apply_camera_motion(*camera_motion);
    last_ = tracker_.step(view);
    record(last_);
    return last_;
  }

  /// Steps every remaining frame with no per-frame inputs.
  void run() {
    while (!done()) step();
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
    }
  }

  void fill_matrices(io::ResultTable& out) const {
    const auto rows = static_cast<Eigen::Index>(scores_.size());
    out.boxes = Eigen::Map<const RowMatrixXd>(flat_boxes_.data(), rows, 4);
    out.scores = Eigen::Map<const VectorXd>(scores_.data(), rows);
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
