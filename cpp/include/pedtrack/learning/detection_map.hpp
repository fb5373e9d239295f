#pragma once
// A detection-probability map over image cells, learned online from the stream: the static
// occluders (lamp posts, sign boards, parked cars) that the person-occlusion model
// (pedtrack/learning/occlusion.hpp) does not see.
//
// Why. A pedestrian walking behind a lamp post is missed for several frames in a row; with one
// P_D everywhere each miss multiplies its existence odds by 1 - P_D P_G and the track dies there
// (benchmarks/results/ground_plane_pets_probes.md: on PETS09-S2L1 frcnn most tracks that still
// end early end at image x ~ 400-450 px). The misses of a track in such a place are weaker
// evidence of its absence than elsewhere, by as much as detections are rarer there.
//
// Model. The image is cut into square cells of side s pixels (OcclusionConfig::map_cell; cell
// (floor(x / s), floor(y / s)) of a point, unbounded, so no image size is needed). Track j,
// whose predicted image box has its centre in cell c_j, is detected with
//     P_D,j = P_D f(v_j) m(c_j),          m(c) in [m_min, 1],
// P_D the base (unoccluded, unobstructed) rate, f(v_j) the person-occlusion factor (1 when that
// model is off) and m(c) the cell's share of the base rate.
//
// Estimator (the exposure-weighted rate of detector_model.hpp, step 4, per cell). From each
// frame's JIPDA marginals, with r_j^+ the posterior existence and beta_0j the probability that
// track j took no measurement:
//     d_j = r_j^+ (1 - beta_0j) = sum_i P(H^j, H_i^j | Z)   detections attributed to track j
//     e_j = P_D f(v_j) P_G r_j^+                           detections expected of it if m = 1
// With m(c) the true share, E[d_j] = m(c_j) e_j, so per cell the statistics
//     D_c <- gamma D_c + sum_{j : c_j = c} d_j,    E_c <- gamma E_c + sum_{j : c_j = c} e_j,
// gamma = 1 - 1 / map_memory_frames (exponential forgetting, applied every frame to every cell),
// give the moment estimate D_c / E_c of m(c). A prior worth a = map_prior_weight expected
// detections at m = 1 pulls a cell seen little towards "no obstruction":
//     m(c) = clamp((D_c + a) / (E_c + a), m_min, 1).
// A cell never visited has D_c = E_c = 0 and m(c) = 1 exactly. The clamp at 1: a cell with more
// detections than the base rate predicts is not "more visible than unobstructed" (the base P_D
// absorbs that); m_min = map_floor keeps P_D,j > 0 (JIPDA's range) and bounds how long a track
// can coast on a cell's say-so.
// The base P_D is learned with the same factors (Tracker: expected targets P_G sum_j f_j m_j
// r_j^+), so the misses inside an obstructed cell pull neither the base P_D nor m elsewhere.
// e_j uses the base P_D and f(v_j), not m: m is what D_c / E_c estimates.
//
// Causality. m for frame k is learned from frames 1..k-1 (the Tracker reads the map before the
// association and adds the frame after the step's last cancellation point, so a cancelled step
// leaves the map unchanged). Forgetting is lazy: each cell stores the frame of its last update
// and is scaled by gamma^(frames since) when it is read or updated, which equals scaling every
// cell every frame.

#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "pedtrack/config.hpp"
#include "pedtrack/detail/grid.hpp"
#include "pedtrack/errors.hpp"

namespace pedtrack {

/// The learned per-cell detection share m(c) (see the header).
class DetectionMap {
 public:
  explicit DetectionMap(const OcclusionConfig& config = OcclusionConfig{})
      : cell_(config.map_cell),
        prior_(config.map_prior_weight),
        floor_(config.map_floor),
        gamma_(1.0 - 1.0 / config.map_memory_frames) {
    config.validate();
  }

  /// Cell of an image point (pixels).
  struct Cell {
    std::int64_t cx = 0, cy = 0;
    bool operator==(const Cell& o) const noexcept { return cx == o.cx && cy == o.cy; }
  };

  /// The cell of image point (x, y); throws InvalidArgument for a non-finite point.
  Cell cell_of(double x, double y) const {
    PEDTRACK_CHECK(std::isfinite(x) && std::isfinite(y), "detection map: image point (", x, ", ",
                   y, ") must be finite");
    return {static_cast<std::int64_t>(std::floor(x / cell_)),
            static_cast<std::int64_t>(std::floor(y / cell_))};
  }

  /// m(c) at the current frame: clamp((D_c + a) / (E_c + a), floor, 1); 1 for an unseen cell.
  double share(const Cell& c) const {
    const auto it = cells_.find(key(c));
    if (it == cells_.end()) return 1.0;
    const double g = decay(it->second.frame);
    return clamp_share((g * it->second.detected + prior_) / (g * it->second.expected + prior_));
  }
  double share_at(double x, double y) const { return share(cell_of(x, y)); }

  /// Adds one track's d_j (detections attributed) and e_j (expected at m = 1) to cell c in the
  /// current frame. Throws InvalidArgument (map unchanged) for a negative or non-finite value.
  void add(const Cell& c, double detected, double expected) {
    PEDTRACK_CHECK(std::isfinite(detected) && detected >= 0.0,
                   "detection map: detected must be finite and >= 0, got ", detected);
    PEDTRACK_CHECK(std::isfinite(expected) && expected >= 0.0,
                   "detection map: expected must be finite and >= 0, got ", expected);
    Stats& s = cells_[key(c)];
    const double g = decay(s.frame);
    s.detected = g * s.detected + detected;
    s.expected = g * s.expected + expected;
    s.frame = frame_;
  }

  /// Ends the current frame: the next add() and share() see one more frame of forgetting.
  void next_frame() noexcept { ++frame_; }

  /// Forgets everything (every cell back to the prior, m = 1).
  void reset() noexcept {
    cells_.clear();
    frame_ = 0;
  }

  /// Cells with statistics.
  std::size_t cells() const noexcept { return cells_.size(); }

 private:
  friend struct CheckpointAccess;  // pedtrack/io/checkpoint.hpp: saves and restores the cells

  struct Stats {
    double detected = 0.0, expected = 0.0;
    std::int64_t frame = 0;
  };

  static std::uint64_t key(const Cell& c) noexcept { return detail::grid_key(c.cx, c.cy); }
  double decay(std::int64_t since) const { return detail::forgetting(gamma_, frame_, since); }
  double clamp_share(double m) const { return m < floor_ ? floor_ : (m > 1.0 ? 1.0 : m); }

  double cell_, prior_, floor_, gamma_;
  std::int64_t frame_ = 0;
  std::unordered_map<std::uint64_t, Stats> cells_;
};

}  // namespace pedtrack
