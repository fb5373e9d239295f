#pragma once
// Duplicate tracks: two JIPDA tracks on one person, and which of them ends.
//
// Why. JIPDA lets each track exist on its own. A second track can be born on a person who
// already has one: on a part or duplicate box of a detector without strong non-maximum
// suppression, or on a box between two people that drifts onto one of them. After that both
// tracks are updated from the same person's detections, and every frame offers one of them a
// detection and the other a nearby false box or a miss that the learned P_D forgives. So neither
// existence falls. The pair writes two rows a frame for one person, one of them a false
// positive. When people cross, the spare track often leaves with the other person, and that is
// an identity switch.
//
// Rule, after each frame's state update. Confirmed tracks a and b are taken as one target when
// both of these hold:
//   (1) both took the same detection as their most likely one this frame
//       (Association::best_measurement, the Track's `detection`);
//   (2) the same-target test on their kinematic states x = [x, vx, y, vy] passes:
//           d^2 = (x_a - x_b)^T (P_a + P_b)^{-1} (x_a - x_b)  <=  F_chi2^{-1}(p; 4),
//       with p = JipdaConfig::duplicate_test. This is the track-to-track association test of
//       Bar-Shalom ("On the track-to-track correlation problem", IEEE Trans. AC 26(2), 1981).
//       If the tracks follow one target with independent errors, d^2 ~ chi2(4). The errors of
//       two tracks fed by the same detections are positively correlated, and P_a + P_b leaves
//       that out: it overstates the variance of the difference, so the test accepts a little
//       more readily than the exact one.
// Then the weaker of the two ends. That is the one with fewer hits, or on equal hits the later
// born (the larger id). Every pair that passes ends its weaker track, so the result does not
// depend on the order of the tracks. Tentative tracks take no part: they have not been written.
// Condition (1) alone would end one of two people who cross, since the detector reports one box
// for both while they overlap. The velocities in (2) keep them apart: people who cross move
// differently, and a duplicate moves with its person. Condition (2) alone would end one of two
// people walking side by side whose detections are both seen.
//
// Cost: tracks are grouped by their detection (a sort of the T tracks), and only tracks in the
// same group are compared. So the cost is O(T log T) plus the pairs that share a detection.

#include <algorithm>
#include <cstdint>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "pedtrack/association/gating.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/filter/track.hpp"

namespace pedtrack {

/// d^2 of the same-target test of tracks a and b (see the header): the Mahalanobis distance of
/// their kinematic means under P_a + P_b.
inline double same_target_distance2(const Track& a, const Track& b) {
  const State d = a.state.mean - b.state.mean;
  const StateCovariance s = a.state.covariance + b.state.covariance;
  const Eigen::LDLT<StateCovariance> ldlt(s);
  return d.dot(ldlt.solve(d));
}

/// Whether track `a` is the one kept of a duplicate pair (a, b): more hits, or on equal hits the
/// earlier born (smaller id).
inline bool stronger_track(const Track& a, const Track& b) {
  if (a.hits != b.hits) return a.hits > b.hits;
  return a.id < b.id;
}

/// The duplicate rule of the header with test probability `p` in (0, 1): `ends[j]` is set for
/// every track j that is the weaker of a pair that passes. `ends` gets one entry per track;
/// `order` is scratch space.
class DuplicateTracks {
 public:
  explicit DuplicateTracks(double p) : threshold_(p > 0.0 ? chi2_quantile(p, kStateDim) : -1.0) {
    PEDTRACK_CHECK(p >= 0.0 && p < 1.0, "jipda.duplicate_test must be in [0, 1), got ", p);
  }

  bool enabled() const noexcept { return threshold_ >= 0.0; }
  /// F_chi2^{-1}(p; 4), or -1 when the rule is off.
  double threshold() const noexcept { return threshold_; }

  /// Marks in `ends` (resized to tracks.size(), all false first) the weaker track of every
  /// duplicate pair.
  void find(const std::vector<Track>& tracks, std::vector<char>& ends) {
    ends.assign(tracks.size(), 0);
    if (!enabled()) return;
    order_.clear();
    for (std::size_t j = 0; j < tracks.size(); ++j)
      if (tracks[j].confirmed && tracks[j].detection >= 0) order_.push_back(j);
    std::sort(order_.begin(), order_.end(), [&](std::size_t a, std::size_t b) {
      return tracks[a].detection != tracks[b].detection ? tracks[a].detection < tracks[b].detection
                                                        : a < b;
    });
    for (std::size_t lo = 0; lo < order_.size();) {
      std::size_t hi = lo + 1;
      while (hi < order_.size() && tracks[order_[hi]].detection == tracks[order_[lo]].detection)
        ++hi;
      for (std::size_t u = lo; u < hi; ++u)
        for (std::size_t v = u + 1; v < hi; ++v) {
          const Track& a = tracks[order_[u]];
          const Track& b = tracks[order_[v]];
          if (same_target_distance2(a, b) > threshold_) continue;
          ends[stronger_track(a, b) ? order_[v] : order_[u]] = 1;
        }
      lo = hi;
    }
  }

 private:
  double threshold_;
  std::vector<std::size_t> order_;
};

}  // namespace pedtrack
