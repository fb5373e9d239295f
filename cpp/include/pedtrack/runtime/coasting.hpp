#pragma once
// Learned coasting: whether a track's predicted box in a frame without its detection is worth
// writing, learned from the stream.
//
// A track that misses its detection is written for up to ReportConfig::max_misses frames at its
// predicted box (coasting). Such a row is a true positive only where the prediction still covers
// the person. On a static camera it mostly does; on a moving camera (the image motion is not in
// the constant-velocity model) it mostly does not, and the rows are false positives. The stream
// tells which: when a track that has coasted k frames is detected again, its prediction for that
// frame (its last coasted box carried forward with its velocity) either overlaps the box it is
// updated to by IoU >= 0.5 (the match criterion of CLEAR MOT and of the scoring of a written row)
// or it does not. Each re-detection after a run of k misses is one trial, agreeing or not, of
// every level 1..min(k, max_misses).
//
// Rule (ReportConfig::learn_coasting): with A_k agreeing trials of N_k at level k so far, a row
// with k >= 1 misses is written only while the posterior mean of the agreement under a uniform
// prior, a_k = (1 + A_k) / (2 + N_k), is at least 1/2: the row is more likely right than wrong
// (the MAP decision, as for confirming a track). The prior writes rows until the stream shows
// otherwise; no value is tuned. A track deleted while coasting is no trial (whether its person
// left or was hidden is not known).
//
// Causal: a frame's trials are counted first, then its rows decided. Image-plane runs only (a
// ground-plane track's box is its last detection's, not a prediction).

#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

#include "pedtrack/config.hpp"
#include "pedtrack/frame.hpp"

namespace pedtrack {

/// The learned coasting rule above, stepped with each frame's result before its rows are
/// written.
class CoastingRule {
 public:
  explicit CoastingRule(const ReportConfig& report)
      : enabled_(report.learn_coasting), max_misses_(std::max(report.max_misses, 0)) {}

  /// IoU at which a prediction agrees with the re-detected box: CLEAR MOT's match criterion.
  static constexpr double kMatchIoU = 0.5;

  bool enabled() const noexcept { return enabled_; }

  /// Takes frame result `res` (call once per frame, in order, before allows()).
  void observe(const FrameResult& res) {
    if (!enabled_) return;
    for (const std::int64_t id : res.deaths) last_.erase(id);
    const double t = res.timestamp;
    for (std::size_t j = 0; j < res.ids.size(); ++j) {
      const auto row = static_cast<Eigen::Index>(j);
      const auto b = res.boxes.row(row);
      auto [it, born] = last_.try_emplace(res.ids[j]);
      Last& s = it->second;
      if (!born && res.misses[j] == 0 && s.misses >= 1) {
        const double dt = t - s.t;
        const double sx = s.vx * dt, sy = s.vy * dt;
        const double predicted[4] = {s.box[0] + sx, s.box[1] + sy, s.box[2] + sx, s.box[3] + sy};
        const double current[4] = {b(0), b(1), b(2), b(3)};
        const bool agrees = iou(predicted, current) >= kMatchIoU;
        // Levels 1..min(k, max_misses), grown as runs that long are seen (a large max_misses
        // costs nothing until tracks coast that long).
        const auto levels = static_cast<std::size_t>(std::min(s.misses, max_misses_));
        if (trials_.size() < levels + 1) {
          trials_.resize(levels + 1, 0.0);
          agree_.resize(levels + 1, 0.0);
        }
        for (std::size_t k = 1; k <= levels; ++k) {
          trials_[k] += 1.0;
          if (agrees) agree_[k] += 1.0;
        }
      }
      s.misses = res.misses[j];
      s.t = t;
      for (int c = 0; c < 4; ++c) s.box[c] = b(c);
      s.vx = res.velocities(row, 0);
      s.vy = res.velocities(row, 1);
    }
  }

  /// Whether a row with `misses` consecutive misses may be written (rows with 0 always; rows
  /// beyond max_misses are for ReportConfig to refuse).
  bool allows(int misses) const {
    if (!enabled_ || misses <= 0 || misses > max_misses_) return true;
    return agreement(misses) >= 0.5;  // more likely right than wrong
  }

  /// a_k = (1 + A_k) / (2 + N_k) at level k in 1..max_misses (1/2 before any trial there).
  double agreement(int misses) const {
    return (1.0 + count(agree_, misses)) / (2.0 + trials(misses));
  }

  /// N_k: trials counted at level k (re-detections after at least k misses).
  double trials(int misses) const { return count(trials_, misses); }

  /// IoU of two boxes x1, y1, x2, y2 (0 when either has no area).
  static double iou(const double* a, const double* b) {
    const double iw = std::max(0.0, std::min(a[2], b[2]) - std::max(a[0], b[0]));
    const double ih = std::max(0.0, std::min(a[3], b[3]) - std::max(a[1], b[1]));
    const double inter = iw * ih;
    const double uni = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter;
    return uni > 0.0 ? inter / uni : 0.0;
  }

 private:
  struct Last {
    int misses = 0;
    double t = 0.0;
    double box[4] = {0.0, 0.0, 0.0, 0.0};
    double vx = 0.0, vy = 0.0;  ///< [px / s]
  };

  double count(const std::vector<double>& counts, int misses) const {
    PEDTRACK_CHECK(misses >= 1 && misses <= max_misses_, "coasting level must be in 1..",
                   max_misses_, ", got ", misses);
    const auto k = static_cast<std::size_t>(misses);
    return k < counts.size() ? counts[k] : 0.0;
  }

  bool enabled_;
  int max_misses_;
  std::vector<double> agree_;   ///< A_k, index k = 0.. the longest level seen (0 unused)
  std::vector<double> trials_;  ///< N_k
  std::map<std::int64_t, Last> last_;  ///< every live track's last frame result
};

}  // namespace pedtrack
