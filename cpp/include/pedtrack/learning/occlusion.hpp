#pragma once
// Occlusion-aware detection probability: how much of a track's image box the tracks nearer to
// the camera hide, and the detection probability that leaves.
//
// Why. With one P_D for every track, a pedestrian walking behind another is "not detected" and
// each of its misses multiplies its existence odds by 1 - P_D P_G: the track dies during the
// occlusion and a new one is born after it (benchmarks/results/ground_plane_pets_probes.md).
// Its misses are evidence of absence only in proportion to how visible it was.
//
// Visible fraction. Track j's predicted image box B_j = [x1, x2] x [y1, y2] (pixels, y down),
// area |B_j|. Track k is nearer to the camera than j when its box's bottom edge is lower in the
// image, y2_k > y2_j: pedestrians stand on the ground and a camera above it without roll sees a
// nearer foot point lower in the image. Only a nearer track hides j (a tie hides neither). Track k
// exists with probability r_k (its predicted existence), independently of the others. For a set
// E of existing tracks the visible fraction of j is
//     v_j(E) = |B_j \ U_{k in E, y2_k > y2_j} B_k| / |B_j|,
// and its expectation over E is
//     v_j = E[v_j(E)] = (1 / |B_j|) integral_{B_j} prod_{k : y2_k > y2_j, x in B_k} (1 - r_k) dx
// (a point x of B_j is uncovered when none of the nearer tracks whose boxes contain x exists).
// The integrand is constant on each cell of the grid cut by the x and y edges of B_j and of the
// nearer boxes clipped to B_j, so the integral is an exact finite sum over the cells: with K
// nearer boxes overlapping B_j, at most (2K + 1)^2 cells of K tests each, O(K^3) per track (K is
// the overlapping nearer tracks, a handful in pedestrian scenes). A box without area (x2 <= x1
// or y2 <= y1) is fully visible and hides nothing.
//
// Detection probability. P_D,j = P_D f(v_j), f the share of a detector's unoccluded detection
// rate that remains at visible fraction v:
//     f(v) = min(1, v / v_full),   floored at kMinDetectFactor,
// v_full = OcclusionConfig::full_visibility, the visible fraction from which a box is detected
// as often as an unoccluded one. v_full = 1 gives f(v) = v, the default: no constant, and since f
// is then linear, f(v_j) = E[f(v_j(E))] exactly (the expectation over the nearer tracks'
// existence commutes with f). For v_full < 1, f(E[v]) >= E[f(v)] (f concave, Jensen).
// Measured, not assumed: on MOT17-09 (ground truth with each box's visibility) with MOT15
// ADL-Rundle-6 frcnn.txt (a Faster R-CNN on the same footage; no ACF data), the detection rate
// relative to boxes at visibility >= 0.9 rises about linearly from 0.11 at v < 0.1 to 0.98 at
// v 0.8-0.9 (benchmarks/occlusion_detection_rate.py, results in
// benchmarks/results/ground_plane_pets_probes.md). The floor kMinDetectFactor keeps P_D,j in
// (0, 1] (JIPDA's range): a hidden track's miss then changes its existence odds by a factor of at
// least 1 - 1e-3, which is numerically "no evidence" without a division by zero anywhere.
//
// Image boxes of the tracks (Tracker): image-plane tracks, the box of the predicted state and
// size (box_from_anchor); ground-plane tracks, the predicted ground position mapped to the image
// by the tracker's image projection (Tracker::use_image_projection, set by
// SequenceRunner::use_ground_plane) as the foot point of a box of the track's filtered pixel
// size, or, without a projection, the box of the last detection that updated the track.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/frame.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// Smallest f(v): keeps P_D,j = P_D f(v_j) in (0, 1] (see the header; numerical, not tuned).
inline constexpr double kMinDetectFactor = 1e-3;

/// v_j = E[visible fraction of box j] for the boxes (T x 4, x1, y1, x2, y2; pixels, y down) of
/// tracks that exist with probabilities `existence` (T, in [0, 1]); see the header. Throws
/// InvalidArgument for a non-finite box or an existence outside [0, 1].
inline VectorXd expected_visible_fractions(const Eigen::Ref<const RowMatrixXd>& boxes,
                                           const Eigen::Ref<const VectorXd>& existence) {
  PEDTRACK_CHECK(boxes.cols() == 4, "boxes must have 4 columns (x1, y1, x2, y2), got ",
                 boxes.cols());
  PEDTRACK_CHECK(existence.size() == boxes.rows(), "existence must have ", boxes.rows(),
                 " entries (one per box), got ", existence.size());
  const Eigen::Index t = boxes.rows();
  for (Eigen::Index j = 0; j < t; ++j) {
    for (int c = 0; c < 4; ++c)
      PEDTRACK_CHECK(std::isfinite(boxes(j, c)), "boxes[", j, ", ", c, "] must be finite, got ",
                     boxes(j, c));
    PEDTRACK_CHECK(existence(j) >= 0.0 && existence(j) <= 1.0, "existence[", j,
                   "] must be in [0, 1], got ", existence(j));
  }
  const auto has_area = [&](Eigen::Index j) {
    return boxes(j, box::kX2) > boxes(j, box::kX1) && boxes(j, box::kY2) > boxes(j, box::kY1);
  };
  VectorXd out = VectorXd::Ones(t);
  std::vector<Eigen::RowVector4d> cover;  // nearer boxes clipped to B_j
  std::vector<double> keep;               // 1 - r_k of each
  std::vector<double> xs, ys;
  for (Eigen::Index j = 0; j < t; ++j) {
    if (!has_area(j)) continue;
    const Eigen::RowVector4d b = boxes.row(j);
    cover.clear();
    keep.clear();
    for (Eigen::Index k = 0; k < t; ++k) {
      if (k == j || !(boxes(k, box::kY2) > b(box::kY2)) || !has_area(k) || existence(k) == 0.0)
        continue;
      const Eigen::RowVector4d c(std::max(boxes(k, box::kX1), b(box::kX1)),
                                 std::max(boxes(k, box::kY1), b(box::kY1)),
                                 std::min(boxes(k, box::kX2), b(box::kX2)),
                                 std::min(boxes(k, box::kY2), b(box::kY2)));
      if (!(c(box::kX2) > c(box::kX1) && c(box::kY2) > c(box::kY1))) continue;
      cover.push_back(c);
      keep.push_back(1.0 - existence(k));
    }
    if (cover.empty()) continue;
    xs.assign({b(box::kX1), b(box::kX2)});
    ys.assign({b(box::kY1), b(box::kY2)});
    for (const auto& c : cover) {
      xs.push_back(c(box::kX1));
      xs.push_back(c(box::kX2));
      ys.push_back(c(box::kY1));
      ys.push_back(c(box::kY2));
    }
    std::sort(xs.begin(), xs.end());
    xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
    std::sort(ys.begin(), ys.end());
    ys.erase(std::unique(ys.begin(), ys.end()), ys.end());
    // Every grid edge lies in B_j (the clipped boxes do), so the cells tile B_j exactly; a cell
    // is inside a clipped box iff its centre is.
    double visible = 0.0;
    for (std::size_t a = 0; a + 1 < xs.size(); ++a) {
      const double cx = 0.5 * (xs[a] + xs[a + 1]);
      for (std::size_t e = 0; e + 1 < ys.size(); ++e) {
        const double cy = 0.5 * (ys[e] + ys[e + 1]);
        double uncovered = 1.0;
        for (std::size_t k = 0; k < cover.size(); ++k) {
          const auto& c = cover[k];
          if (cx > c(box::kX1) && cx < c(box::kX2) && cy > c(box::kY1) && cy < c(box::kY2))
            uncovered *= keep[k];
        }
        visible += (xs[a + 1] - xs[a]) * (ys[e + 1] - ys[e]) * uncovered;
      }
    }
    const double area = (b(box::kX2) - b(box::kX1)) * (b(box::kY2) - b(box::kY1));
    out(j) = std::clamp(visible / area, 0.0, 1.0);
  }
  return out;
}

/// f(v) = max(min(1, v / full_visibility), kMinDetectFactor): the share of the unoccluded
/// detection probability at visible fraction v (see the header). full_visibility in (0, 1].
inline double visible_detect_factor(double visible, double full_visibility) {
  return std::max(std::min(1.0, visible / full_visibility), kMinDetectFactor);
}

/// The factors f(v_j) of every track: P_D,j = P_D f(v_j) (OcclusionConfig).
inline VectorXd occlusion_detect_factors(const Eigen::Ref<const RowMatrixXd>& boxes,
                                         const Eigen::Ref<const VectorXd>& existence,
                                         const OcclusionConfig& config) {
  config.validate();
  VectorXd f = expected_visible_fractions(boxes, existence);
  for (Eigen::Index j = 0; j < f.size(); ++j)
    f(j) = visible_detect_factor(f(j), config.full_visibility);
  return f;
}

}  // namespace pedtrack
