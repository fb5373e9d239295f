#pragma once
// One frame of detections, validated at the boundary, and what a tracker reports back.
//
// Box convention: (x1, y1, x2, y2) in pixels, x to the right, y down, x2 > x1, y2 > y1 (the
// torchvision convention; MOTChallenge files' (left, top, width, height) are converted by the
// I/O layer). Scores are the detector's confidences. Embeddings are one row per detection, any
// scale (they are L2-normalised here). Positions, when given, replace the box anchor as the
// kinematic measurement (e.g. ground-plane metres from a camera calibration).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// Indices of the box columns.
namespace box {
inline constexpr int kX1 = 0;
inline constexpr int kY1 = 1;
inline constexpr int kX2 = 2;
inline constexpr int kY2 = 3;
}  // namespace box

/// The largest magnitude of a box coordinate [px, or position units]: 1e9. The process and
/// measurement noise of a track scale with its box height, and its covariance holds their
/// squares, which are multiplied again in the gain and the Mahalanobis distance; below 1e9 every
/// such product stays far inside a double's range (about 1e308), above it (e.g. heights of
/// 1e156) it overflows to inf or NaN and poisons every later frame.
inline constexpr double kMaxBoxCoordinate = 1e9;

/// The tracked point of a box.
inline Vector<2> box_anchor(const Eigen::Ref<const Eigen::RowVector4d>& b, Anchor anchor) {
  const double cx = 0.5 * (b(box::kX1) + b(box::kX2));
  const double y = anchor == Anchor::kFoot ? b(box::kY2) : 0.5 * (b(box::kY1) + b(box::kY2));
  return Vector<2>(cx, y);
}

/// (width, height) of a box.
inline Vector<2> box_size(const Eigen::Ref<const Eigen::RowVector4d>& b) {
  return Vector<2>(b(box::kX2) - b(box::kX1), b(box::kY2) - b(box::kY1));
}

/// The box whose anchor is `point` and whose size is (width, height).
inline Eigen::RowVector4d box_from_anchor(const Vector<2>& point, const Vector<2>& size,
                                          Anchor anchor) {
  const double half_w = 0.5 * size(0);
  const double y1 = anchor == Anchor::kFoot ? point(1) - size(1) : point(1) - 0.5 * size(1);
  return Eigen::RowVector4d(point(0) - half_w, y1, point(0) + half_w, y1 + size(1));
}

/// An empty matrix: the default of FrameView's optional inputs added after its first five.
inline const RowMatrixXd& no_frame_input() {
  static const RowMatrixXd empty(0, 0);
  return empty;
}

/// Read-only views of one frame's inputs (no copies). Optional inputs have zero columns.
struct FrameView {
  Eigen::Ref<const RowMatrixXd> boxes;       ///< N x 4 (x1, y1, x2, y2)
  Eigen::Ref<const VectorXd> scores;         ///< N
  Eigen::Ref<const RowMatrixXd> embeddings;  ///< N x D, or N x 0 / 0 x 0 when absent
  Eigen::Ref<const RowMatrixXd> positions;   ///< N x 2, or N x 0 / 0 x 0 when absent
  std::optional<double> timestamp;           ///< seconds; absent: previous + default_dt
  /// N x 4, row i the 2 x 2 covariance (c00, c01, c10, c11) of positions[i] [position unit^2],
  /// replacing the fixed measurement noise R of the track model for that measurement (e.g.
  /// propagated from pixel noise by pedtrack/geometry/ground_plane.hpp); N x 0 / 0 x 0 when absent.
  Eigen::Ref<const RowMatrixXd> position_covariances = no_frame_input();
};

/// Checks a frame's inputs; throws InvalidArgument naming the argument, the row and the value.
/// `embedding_dim` is the dimension seen in earlier frames (0 if none yet).
inline void validate_frame(const FrameView& f, Eigen::Index embedding_dim,
                           std::optional<double> last_timestamp) {
  const Eigen::Index n = f.boxes.rows();
  PEDTRACK_CHECK(f.boxes.cols() == 4 || (n == 0 && f.boxes.cols() == 0),
                 "boxes must have shape (N, 4), got (", n, ", ", f.boxes.cols(), ")");
  PEDTRACK_CHECK(f.scores.size() == n, "scores must have shape (N,) with N = ", n,
                 " boxes, got (", f.scores.size(), ",)");
  for (Eigen::Index i = 0; i < n; ++i) {
    // Every test of the row at once, without a branch per test: |v| <= kMaxBoxCoordinate is
    // false for NaN and +-inf, so it holds for finite, bounded coordinates only. A row that
    // fails is checked again test by test below, for the message.
    const double x1 = f.boxes(i, box::kX1), y1 = f.boxes(i, box::kY1);
    const double x2 = f.boxes(i, box::kX2), y2 = f.boxes(i, box::kY2);
    // (int operands: & of bools is what Clang's -Wbitwise-instead-of-logical refuses)
    const auto in_range = [](double v) {
      return static_cast<int>(std::abs(v) <= kMaxBoxCoordinate);
    };
    const int row_ok = in_range(x1) & in_range(y1) & in_range(x2) & in_range(y2) &
                       static_cast<int>(x2 > x1) & static_cast<int>(y2 > y1) &
                       static_cast<int>(std::isfinite(f.scores(i)));
    if (row_ok) continue;
    // A fixed-size block (boxes has 4 columns here): a dynamic row's reductions are loops of
    // unknown length, several times the cost of the four tests.
    const auto b = f.boxes.block<1, 4>(i, 0);
    PEDTRACK_CHECK(b.allFinite(), "boxes[", i, "] must be finite, got (", b(0), ", ", b(1), ", ",
                   b(2), ", ", b(3), ")");
    PEDTRACK_CHECK(b.cwiseAbs().maxCoeff() <= kMaxBoxCoordinate, "boxes[", i,
                   "] coordinates must be within +-", kMaxBoxCoordinate,
                   " (kMaxBoxCoordinate), got (", b(0), ", ", b(1), ", ", b(2), ", ", b(3), ")");
    PEDTRACK_CHECK(b(box::kX2) > b(box::kX1) && b(box::kY2) > b(box::kY1), "boxes[", i,
                   "] must have x2 > x1 and y2 > y1 (positive width and height), got (", b(0),
                   ", ", b(1), ", ", b(2), ", ", b(3), ")");
    PEDTRACK_CHECK(std::isfinite(f.scores(i)), "scores[", i, "] must be finite, got ",
                   f.scores(i));
  }
  const bool has_embeddings = f.embeddings.cols() > 0;
  if (has_embeddings || f.embeddings.rows() > 0) {
    PEDTRACK_CHECK(f.embeddings.rows() == n, "embeddings must have shape (N, D) with N = ", n,
                   " boxes, got (", f.embeddings.rows(), ", ", f.embeddings.cols(), ")");
  }
  if (has_embeddings && embedding_dim > 0) {
    PEDTRACK_CHECK(f.embeddings.cols() == embedding_dim, "embeddings must keep dimension ",
                   embedding_dim, " of earlier frames, got ", f.embeddings.cols());
  }
  for (Eigen::Index i = 0; i < n && has_embeddings; ++i) {
    PEDTRACK_CHECK(f.embeddings.row(i).allFinite(), "embeddings[", i, "] must be finite");
    PEDTRACK_CHECK(f.embeddings.row(i).squaredNorm() > 0.0, "embeddings[", i,
                   "] must be non-zero (it is L2-normalised)");
  }
  if (f.positions.cols() > 0 || f.positions.rows() > 0) {
    PEDTRACK_CHECK(f.positions.rows() == n && f.positions.cols() == 2,
                   "positions must have shape (N, 2) with N = ", n, " boxes, got (",
                   f.positions.rows(), ", ", f.positions.cols(), ")");
    for (Eigen::Index i = 0; i < n; ++i)
      PEDTRACK_CHECK(f.positions.row(i).allFinite(), "positions[", i, "] must be finite");
  }
  if (f.position_covariances.cols() > 0 || f.position_covariances.rows() > 0) {
    PEDTRACK_CHECK(f.positions.cols() == 2, "position_covariances need positions");
    PEDTRACK_CHECK(f.position_covariances.rows() == n && f.position_covariances.cols() == 4,
                   "position_covariances must have shape (N, 2, 2) with N = ", n,
                   " boxes, got (", f.position_covariances.rows(), ", ",
                   f.position_covariances.cols(), ") values");
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto c = f.position_covariances.row(i);
      const double scale = std::abs(c(0)) + std::abs(c(3));
      PEDTRACK_CHECK(c.allFinite() && c(0) > 0.0 && c(3) > 0.0 &&
                         std::abs(c(1) - c(2)) <= 1e-9 * scale && c(0) * c(3) - c(1) * c(2) > 0.0,
                     "position_covariances[", i,
                     "] must be a finite symmetric positive-definite 2 x 2 matrix, got ((", c(0),
                     ", ", c(1), "), (", c(2), ", ", c(3), "))");
    }
  }
  if (f.timestamp) {
    PEDTRACK_CHECK(std::isfinite(*f.timestamp), "timestamp must be finite, got ", *f.timestamp);
    PEDTRACK_CHECK(!last_timestamp || *f.timestamp >= *last_timestamp,
                   "timestamp must not decrease, got ", *f.timestamp, " after ",
                   last_timestamp.value_or(0.0));
  }
}

/// What a tracker reports for one frame: every live track (K rows), plus what happened.
struct FrameResult {
  std::int64_t frame = 0;  ///< 0-based count of step() calls since construction or reset()
  double timestamp = 0.0;  ///< [s]
  std::vector<std::int64_t> ids;
  RowMatrixXd boxes;       ///< K x 4 (x1, y1, x2, y2)
  RowMatrixXd velocities;  ///< K x 2, of the tracked point [position unit / s]
  RowMatrixXd positions;   ///< K x 2, of the tracked point in the tracker's frame [position unit]
  VectorXd existence;      ///< K; JIPDA existence probability, NaN for GNN
  std::vector<int> hits;   ///< K; frames in which the track was updated by a detection
  std::vector<int> misses; ///< K; consecutive frames without a detection
  std::vector<std::uint8_t> confirmed;      ///< K; 1 once confirmed
  std::vector<std::int64_t> detection;      ///< K; input row that updated the track, or -1
  std::vector<std::int64_t> births;         ///< ids born this frame
  std::vector<std::int64_t> deaths;         ///< ids deleted this frame
  std::vector<int> cluster_sizes;           ///< JIPDA: tracks per association cluster
  int approximated_clusters = 0;            ///< JIPDA clusters past the exactness bound
  std::size_t hypothesis_nodes = 0;         ///< JIPDA: size of the exact computation
  int used_detections = 0;                  ///< detections at or above the score threshold
};

}  // namespace pedtrack
