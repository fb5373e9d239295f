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

#include "pedtrack/geometry/camera_motion.hpp"

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/frame.hpp"
#include "pedtrack/geometry/ground_plane.hpp"
#include "pedtrack/io/detection_stream.hpp"
#include "pedtrack/io/mot.hpp"
#include "pedtrack/runtime/coasting.hpp"
#include "pedtrack/runtime/relink.hpp"
#include "pedtrack/runtime/tracker.hpp"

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
  /// Ground-plane runs: detections left out as clutter because their foot point sees no ground
  /// (on or above the horizon, or where the distortion cannot be inverted) or lands outside the
  /// calibration's surveillance polygon (SequenceRunner::use_ground_plane).
  long off_ground = 0;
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

/// Whether ReportConfig writes track j of a frame's result; `coasting` (or nullptr: every
/// row within max_misses) has taken the frame (pedtrack/runtime/coasting.hpp).
inline bool reported(const FrameResult& res, std::size_t j, const ReportConfig& report,
                     bool jipda, const CoastingRule* coasting = nullptr) {
  if (report.only_confirmed && !res.confirmed[j]) return false;
  if (res.misses[j] > report.max_misses) return false;
  if (jipda && res.existence(static_cast<Eigen::Index>(j)) < report.min_existence) return false;
  if (coasting != nullptr && !coasting->allows(res.misses[j])) return false;
  return true;
}

/// reported() of every row of `res` into `mask` (resized).
inline void report_rows(const FrameResult& res, const TrackerConfig& config,
                        std::vector<std::uint8_t>& mask,
                        const CoastingRule* coasting = nullptr) {
  const bool jipda = config.method == Method::kJipda;
  mask.resize(res.ids.size());
  for (std::size_t j = 0; j < res.ids.size(); ++j)
    mask[j] = reported(res, j, config.report, jipda, coasting);
}

/// What an image-plane sequence run writes of each frame: which rows (ReportConfig with the
/// learned coasting rule) and under which ids (IdLinker). Stepped with every frame's result in
/// order; what a frame loop over Tracker::step needs to write the rows of pedtrack track.
class ReportRule {
 public:
  explicit ReportRule(const TrackerConfig& config)
      : config_(config), coasting_(config.report), linker_(config.report) {}

  /// Takes frame result `res`: afterwards mask()[j] says whether row j is written and
  /// written_id(res.ids[j]) its id.
  void observe(const FrameResult& res) {
    coasting_.observe(res);
    report_rows(res, config_, mask_, coasting_.enabled() ? &coasting_ : nullptr);
    linker_.observe(res, mask_);
  }
  const std::vector<std::uint8_t>& mask() const noexcept { return mask_; }
  std::int64_t written_id(std::int64_t id) const { return linker_.written_id(id); }
  const CoastingRule& coasting() const noexcept { return coasting_; }

 private:
  TrackerConfig config_;
  CoastingRule coasting_;
  IdLinker linker_;
  std::vector<std::uint8_t> mask_;
};

/// The ids that a sequence run writes for each row of `res` (reported or not), after `rule`
/// has taken the frame (pedtrack/runtime/relink.hpp; image-plane configurations), into `out`
/// (res.ids.size() values: a frame loop's output array, no copy).
inline void written_ids(ReportRule& rule, const FrameResult& res, std::int64_t* out) {
  rule.observe(res);
  for (std::size_t j = 0; j < res.ids.size(); ++j) out[j] = rule.written_id(res.ids[j]);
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

  /// An open runner: no table, no length; every frame's detections come with
  /// step_detections(). Frame k (1-based) has time stamp (k - 1) / frame_rate.
  static SequenceRunner open(double frame_rate, const TrackerConfig& config,
                             std::string source = "frames") {
    io::DetectionTable none;
    none.boxes.resize(0, 4);
    none.scores.resize(0);
    SequenceRunner runner(std::move(none), 0, frame_rate, config, std::move(source));
    runner.open_ = true;
    return runner;
  }

  /// The detections of the file at `path`, streamed, with the runner's row checks.
  static io::DetectionSource open_detections(const std::filesystem::path& path) {
    return io::DetectionSource::open(path, tracking_box_problem);
  }

  /// Frames of the sequence (seqLength); for an open runner the frames stepped so far.
  int num_frames() const noexcept { return open_ ? frames_done() : num_frames_; }
  /// Frames stepped so far; the next frame to step is number frames_done() + 1.
  int frames_done() const noexcept { return stats_.frames; }
  /// Every frame stepped (never for an open runner).
  bool done() const noexcept { return !open_ && frames_done() >= num_frames(); }
  /// Whether the runner is open (SequenceRunner::open): frames come with step_detections().
  bool is_open() const noexcept { return open_; }
  const TrackerConfig& config() const noexcept { return config_; }
  const Tracker& tracker() const noexcept { return tracker_; }
  const SequenceStats& stats() const noexcept { return stats_; }
  /// Rows reported so far (collected or written).
  long rows() const noexcept { return rows_; }
  /// The rows reported so far (frame, id, left, top, width, height, confidence[, world x, y]):
  /// a copy (empty when they go to a ResultWriter). From collected row `first_row` on (rows
  /// reported by later frames; 0: all).
  io::ResultTable results(std::size_t first_row = 0) const {
    PEDTRACK_CHECK(first_row <= scores_.size(), "first_row must be <= the rows collected (",
                   scores_.size(), "), got ", first_row);
    io::ResultTable out;
    const auto first = static_cast<std::ptrdiff_t>(first_row);
    out.frame.assign(out_.frame.begin() + first, out_.frame.end());
    out.id.assign(out_.id.begin() + first, out_.id.end());
    const auto n = static_cast<Eigen::Index>(scores_.size() - first_row);
    out.boxes = Eigen::Map<const RowMatrixXd>(flat_boxes_.data() + 4 * first_row, n, 4);
    out.scores = Eigen::Map<const VectorXd>(scores_.data() + first_row, n);
    if (ground_) out.world = Eigen::Map<const RowMatrixXd>(world_.data() + 2 * first_row, n, 2);
    return out;
  }

  /// Ground-plane tracking (call before the first step): every frame's box foot points are
  /// mapped to the ground by `plane` with covariances from `noise` (foot_points_to_ground) as
  /// the frame is stepped, the tracker runs on those positions, and the results carry each
  /// track's ground position (world x, y). A detection whose foot point sees no ground (on or
  /// above the horizon, or where the distortion cannot be inverted; GroundPlane::try_to_ground)
  /// has no ground position: it is left out of the frame's measurements (the frame is still
  /// stepped with the others) and counted in SequenceStats::off_ground. Every detection that
  /// sees the ground is kept, inside the calibration's surveillance polygon or not: the polygon
  /// only sizes the clutter density (a person just outside a polygon drawn round the gt, as
  /// `pedtrack calibrate --from-gt` does, is still a person; leaving those out cost 5 MOTA on
  /// TUD-Stadtmitte frcnn.txt, benchmarks/results/ground_plane.md). `calibration` names the
  /// calibration in errors. Throws InvalidArgument after the first step.
  void use_ground_plane(const GroundPlane& plane, const FootPointNoise& noise,
                        const std::string& calibration = "the calibration") {
    PEDTRACK_CHECK(frames_done() == 0, "use_ground_plane must be called before the first step");
    noise.validate();
    plane_ = plane;
    tracker_.use_image_projection(plane);  // image boxes of the ground tracks (occlusion model)
    noise_ = noise;
    calibration_ = calibration;
    ground_ = true;
    // A ground track's box is its last detection's and its unit metres: neither the coasting
    // rule (predicted boxes) nor the re-linking (box heights) applies.
    TrackerConfig report = config_;
    report.report.link_gap = 0.0;
    report.report.learn_coasting = false;
    rule_ = ReportRule(report);
  }

  bool ground_plane() const noexcept { return ground_; }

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
    PEDTRACK_CHECK(!open_, "an open runner has no detection table; pass each frame's "
                   "detections to step_detections()");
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
    return step_boxes(boxes, scores, camera_motion, embeddings, &next_.line);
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
    const FrameResult& res = step_boxes(boxes, scores, camera_motion, embeddings, nullptr);
    stats_.detections += static_cast<long>(boxes.rows());
    return res;
  }

  /// Steps every remaining frame with no per-frame inputs. Once no detection is left and no
  /// track is alive, the remaining frames cannot report anything: they count as done without
  /// being stepped (a seqLength of 2^31 - 1 with a short file ends at once). `interrupt` is
  /// polled once per frame and inside each step (pedtrack/interrupt.hpp): a cancelled run
  /// throws the check's exception after the last whole frame (the cancelled frame is not
  /// stepped).
  void run(const Interrupt& interrupt = Interrupt{}) {
    while (!done()) {
      if (frames_done() >= detections_.last_frame() && tracker_.tracks().empty() && !open_) {
        stats_.frames = num_frames();
        break;
      }
      interrupt.poll();
      auto [boxes, scores] = next_detections();
      step_boxes(boxes, scores, std::nullopt, RowMatrixXd(0, 0), &next_.line, interrupt);
    }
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
  /// `lines`: the source line of each detection (error messages), null when the detections
  /// come from step_detections().
  const FrameResult& step_boxes(const RowMatrixXd& boxes, const VectorXd& scores,
                                const std::optional<Affine>& camera_motion,
                                const Eigen::Ref<const RowMatrixXd>& embeddings,
                                const std::vector<long>* lines,
                                const Interrupt& interrupt = Interrupt{}) {
    if (camera_motion) validate_camera_motion(*camera_motion);
    PEDTRACK_CHECK(!(ground_ && camera_motion),
                   "camera motion is an image-plane correction; it cannot move ground-plane tracks");
    if (ground_) {
      // Detections whose foot point sees no ground are left out (see use_ground_plane).
      std::vector<Eigen::Index> kept;
      RowMatrixXd positions, covariances;
      map_to_ground(boxes, lines, kept, positions, covariances);
      if (kept.size() != static_cast<std::size_t>(boxes.rows())) {
        PEDTRACK_CHECK(scores.size() == boxes.rows(), "scores must have one value per box, got ",
                       scores.size(), " for ", boxes.rows(), " boxes");
        PEDTRACK_CHECK(embeddings.cols() == 0 || embeddings.rows() == boxes.rows(),
                       "embeddings must have one row per box, got ", embeddings.rows(), " for ",
                       boxes.rows(), " boxes");
        const auto n = static_cast<Eigen::Index>(kept.size());
        RowMatrixXd b(n, 4);
        VectorXd sc(n);
        RowMatrixXd emb(embeddings.cols() > 0 ? n : 0, embeddings.cols());
        std::vector<long> kept_lines;
        for (Eigen::Index k = 0; k < n; ++k) {
          const Eigen::Index i = kept[static_cast<std::size_t>(k)];
          b.row(k) = boxes.row(i);
          sc(k) = scores(i);
          if (emb.rows() > 0) emb.row(k) = embeddings.row(i);
          if (lines != nullptr && static_cast<std::size_t>(i) < lines->size())
            kept_lines.push_back((*lines)[static_cast<std::size_t>(i)]);
        }
        return step_view(b, sc, camera_motion, emb, lines != nullptr ? &kept_lines : nullptr,
                         interrupt, positions, covariances, boxes.rows() - n);
      }
      return step_view(boxes, scores, camera_motion, embeddings, lines, interrupt, positions,
                       covariances, 0);
    }
    return step_view(boxes, scores, camera_motion, embeddings, lines, interrupt, RowMatrixXd(0, 0),
                     RowMatrixXd(0, 0), 0);
  }

  /// step_boxes' second half: one frame's (kept) detections, their ground positions, and the
  /// number of detections left out (counted once the frame has been stepped).
  const FrameResult& step_view(const RowMatrixXd& boxes, const VectorXd& scores,
                               const std::optional<Affine>& camera_motion,
                               const Eigen::Ref<const RowMatrixXd>& embeddings,
                               const std::vector<long>* lines, const Interrupt& interrupt,
                               const RowMatrixXd& positions, const RowMatrixXd& covariances,
                               long left_out) {
    const FrameView view{boxes, scores, embeddings, positions, frames_done() / frame_rate_,
                         covariances};
    // Validate before the camera motion moves the tracks, so a rejected frame changes nothing.
    validate_frame(view, tracker_.embedding_dim(), tracker_.last_timestamp());
    // a crowded frame (pedtrack/runtime/limits.hpp), named by file and line
    if (boxes.rows() > 0) {
      try {
        check_detection_count(view, tracker_.config().detection);
      } catch (const InvalidArgument& e) {
        const std::string what = detail::concat("frame ", frames_done() + 1, ": ", e.what());
        if (lines != nullptr && !lines->empty())
          throw ParseError(detections_.source(), lines->front(), what);
        throw InvalidArgument(what);
      }
    }
    if (camera_motion) tracker_.apply_camera_motion(*camera_motion);
    last_ = tracker_.step(view, interrupt);
    stats_.off_ground += left_out;
    record(last_);
    return last_;
  }

  /// Foot points of `boxes` (x1, y1, x2, y2) on the ground: the indices `kept` of the boxes
  /// whose foot point sees the ground, their positions (kept x 2) and covariances (kept x 4).
  void map_to_ground(const RowMatrixXd& boxes, const std::vector<long>* lines,
                     std::vector<Eigen::Index>& kept, RowMatrixXd& positions,
                     RowMatrixXd& covariances) const {
    kept.clear();
    positions.resize(boxes.rows(), 2);
    covariances.resize(boxes.rows(), 4);
    for (Eigen::Index i = 0; i < boxes.rows(); ++i) {
      try {
        const Vector2 foot(0.5 * (boxes(i, 0) + boxes(i, 2)), boxes(i, 3));
        const auto g = plane_.try_to_ground(foot);
        if (!g) continue;
        const auto [p, c] = foot_point_on_ground(plane_, boxes.row(i), noise_);
        const auto k = static_cast<Eigen::Index>(kept.size());
        positions.row(k) = p.transpose();
        covariances.row(k) << c(0, 0), c(0, 1), c(1, 0), c(1, 1);
        kept.push_back(i);
      } catch (const InvalidArgument& e) {
        const std::string what = std::string(e.what()) + " of " + calibration_;
        const auto k = static_cast<std::size_t>(i);
        if (lines != nullptr && k < lines->size())
          throw ParseError(detections_.source(), (*lines)[k], what);
        throw InvalidArgument(detail::concat("detection ", i, ": ", what));
      }
    }
    positions.conservativeResize(static_cast<Eigen::Index>(kept.size()), 2);
    covariances.conservativeResize(static_cast<Eigen::Index>(kept.size()), 4);
  }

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
    rule_.observe(res);
    for (std::size_t j = 0; j < res.ids.size(); ++j) {
      if (!rule_.mask()[j]) continue;
      const auto b = res.boxes.row(static_cast<Eigen::Index>(j));
      out_.frame.push_back(frame);
      out_.id.push_back(static_cast<int>(rule_.written_id(res.ids[j])));
      flat_boxes_.insert(flat_boxes_.end(), {b(0), b(1), b(2) - b(0), b(3) - b(1)});
      scores_.push_back(jipda ? res.existence(static_cast<Eigen::Index>(j)) : 1.0);
      if (ground_) {
        const auto p = res.positions.row(static_cast<Eigen::Index>(j));
        world_.insert(world_.end(), {p(0), p(1)});
      }
    }
    rows_ += static_cast<long>(out_.frame.size() - before);
    if (writer_ != nullptr && !out_.frame.empty()) {  // this frame's rows, then forget them
      const auto n = static_cast<Eigen::Index>(scores_.size());
      writer_->write(out_.frame, out_.id, Eigen::Map<const RowMatrixXd>(flat_boxes_.data(), n, 4),
                     Eigen::Map<const VectorXd>(scores_.data(), n),
                     Eigen::Map<const RowMatrixXd>(world_.data(), ground_ ? n : 0, 2));
      out_.frame.clear();
      out_.id.clear();
      flat_boxes_.clear();
      scores_.clear();
      world_.clear();
    }
  }

  void fill_matrices(io::ResultTable& out) const {
    const auto rows = static_cast<Eigen::Index>(scores_.size());
    out.boxes = Eigen::Map<const RowMatrixXd>(flat_boxes_.data(), rows, 4);
    out.scores = Eigen::Map<const VectorXd>(scores_.data(), rows);
    if (ground_) out.world = Eigen::Map<const RowMatrixXd>(world_.data(), rows, 2);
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
  bool open_ = false;
  bool ground_ = false;
  ReportRule rule_{config_};  ///< the rows written and their ids (coasting.hpp, relink.hpp)
  GroundPlane plane_;          ///< ground-plane tracking only (use_ground_plane)
  FootPointNoise noise_;
  std::string calibration_;
  std::vector<double> world_;  ///< reported world x, y (ground plane only)
};

/// Tracks a whole sequence. `num_frames` is the sequence length (seqinfo's seqLength); frames of
/// the table beyond it are an error. `source` names the detection file in error messages;
/// `interrupt` as SequenceRunner::run.
inline io::ResultTable track_sequence(const io::DetectionTable& detections, int num_frames,
                                      double frame_rate, const TrackerConfig& config,
                                      const std::string& source = "detections",
                                      SequenceStats* stats = nullptr,
                                      const Interrupt& interrupt = Interrupt{}) {
  SequenceRunner runner(detections, num_frames, frame_rate, config, source);
  runner.run(interrupt);
  if (stats) *stats = runner.stats();
  return runner.take_results();
}

/// Tracks the detection file `detections` into the result file `output`, both frame by frame:
/// constant memory in the sequence length, and the same bytes as track_sequence + write_results.
/// The output is replaced atomically when the run succeeds and left as it was when it fails
/// (its folder must exist). `camera_motion(frame)`, when set, gives the motion into each frame.
/// Returns the rows written; `stats` gets the run's statistics. `interrupt` as
/// SequenceRunner::run (a cancelled run leaves the output as it was).
inline long track_sequence_to_file(
    const std::filesystem::path& detections, const std::filesystem::path& output,
    int num_frames, double frame_rate, const TrackerConfig& config,
    SequenceStats* stats = nullptr,
    const std::function<std::optional<Affine>(int)>& camera_motion = {},
    const Interrupt& interrupt = Interrupt{}) {
  SequenceRunner runner(SequenceRunner::open_detections(detections), num_frames, frame_rate,
                        config);
  io::ResultWriter writer(output);
  runner.write_results_to(writer);
  if (camera_motion) {
    while (!runner.done()) {
      interrupt.poll();
      runner.step(camera_motion(runner.frames_done() + 1));
    }
  } else {
    runner.run(interrupt);
  }
  writer.commit();
  if (stats) *stats = runner.stats();
  return writer.rows();
}

}  // namespace pedtrack
