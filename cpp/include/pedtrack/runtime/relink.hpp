#pragma once
// Re-linking of reported ids: a track that the engine deleted during a run of misses (an
// occlusion, a gap of the detector) and a track born when the person is detected again are one
// person, so the new track is written under the old track's id.
//
// Rule (ReportConfig::link_*), decided when track n is reported for the first time, from what was
// known then (causal: the ids of rows already written never change). A candidate m:
//   - was reported at least once, and the engine then deleted it;
//   - was deleted before n was born (m's last frame result precedes n's first);
//   - its last detection (the last frame result with misses = 0, at time t_m) came at most
//     link_gap seconds before n's birth (time t_n): dt = t_n - t_m <= link_gap;
//   - the foot point of n's birth box lies near m's last detected foot point carried forward
//     with m's velocity at that time, in units of m's box height h_m:
//         d = | f_n - (f_m + v_m dt) | / h_m  <  link_distance + link_growth dt
//     (the foot point is the bottom centre of the box; the allowance grows with the gap,
//     since a constant velocity carries a person less well the longer the gap);
//   - n's birth box height is within a factor link_size_ratio of h_m (strictly).
// n takes the nearest candidate (smallest d; the smaller id on a tie), and each m is taken once.
// A linked n writes m's written id (which may itself be an earlier track's) from its first row on.
// Only written ids change: the rows, boxes and scores are the engine's.
//
// Image-plane runs only (box heights as the unit); a ground-plane run (positions in metres)
// writes the engine's ids. Measured on MOT15 (benchmarks/loso_relink.py; the rule applied to the
// default's frames, which is what this class does):
// results/loso_relink.md.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>

#include "pedtrack/config.hpp"
#include "pedtrack/frame.hpp"

namespace pedtrack {

/// The written id of every reported track under the rule above; stepped with each frame's
/// result before its rows are written.
class IdLinker {
 public:
  explicit IdLinker(const ReportConfig& report) : report_(report) {}

  bool enabled() const noexcept { return report_.link_gap > 0.0; }

  /// Takes frame result `res`, whose rows `reported[j]` says are written this frame. Call once
  /// per frame, in order, before written_id() of its rows.
  template <typename Reported>
  void observe(const FrameResult& res, const Reported& reported) {
    if (!enabled()) return;
    const double t = res.timestamp;
    for (const std::int64_t id : res.deaths) {  // their last rows were the previous frame's
      const auto alive = alive_.find(id);
      const auto written = written_.find(id);
      if (alive != alive_.end() && written != written_.end()) {
        Lost lost = alive->second;
        lost.written = written->second;
        lost_.emplace(id, lost);
      }
      if (alive != alive_.end()) alive_.erase(alive);
      if (written != written_.end()) written_.erase(written);
      pending_.erase(id);
    }
    for (std::size_t j = 0; j < res.ids.size(); ++j) {
      const std::int64_t id = res.ids[j];
      const auto row = static_cast<Eigen::Index>(j);
      const auto b = res.boxes.row(row);
      auto [at, born] = alive_.try_emplace(id);
      if (born) pending_.emplace(id, Birth{t, foot_x(b), b(3), b(3) - b(1)});
      Lost& s = at->second;
      s.seen = t;
      if (res.misses[j] == 0) {
        s.t = t;
        s.x = foot_x(b);
        s.y = b(3);
        s.h = b(3) - b(1);
        s.vx = res.velocities(row, 0);
        s.vy = res.velocities(row, 1);
      }
      if (reported[j] && !written_.count(id)) {
        const auto birth = pending_.find(id);
        const std::int64_t w = birth != pending_.end() ? link(birth->second) : kFresh;
        written_.emplace(id, w == kFresh ? id : w);
        if (birth != pending_.end()) pending_.erase(birth);
      }
    }
    expire(t);
  }

  /// The id that track `id`'s rows are written under (its own when not linked).
  std::int64_t written_id(std::int64_t id) const {
    const auto it = written_.find(id);
    return it != written_.end() ? it->second : id;
  }

 private:
  struct Birth {
    double t, x, y, h;  ///< time, foot point, box height of the first frame result
  };
  struct Lost {
    double t = 0.0, x = 0.0, y = 0.0, h = 0.0;  ///< last detection: time, foot point, height
    double vx = 0.0, vy = 0.0;                  ///< velocity at that detection [px / s]
    double seen = 0.0;                          ///< time of its last frame result
    std::int64_t written = 0;                   ///< the id its rows were written under
  };

  template <typename Row>
  static double foot_x(const Row& b) {
    return 0.5 * (b(0) + b(2));
  }

  /// The written id for a track born as `n`: the nearest candidate's (then no longer a
  /// candidate), or a fresh id (the track's own, returned by the caller's default).
  std::int64_t link(const Birth& n) {
    auto best = lost_.end();
    double best_d = std::numeric_limits<double>::infinity();
    for (auto it = lost_.begin(); it != lost_.end(); ++it) {  // ascending id
      const Lost& m = it->second;
      const double dt = n.t - m.t;
      if (!(m.h > 0.0) || !(m.seen < n.t) || dt > report_.link_gap) continue;
      const double dx = n.x - (m.x + m.vx * dt), dy = n.y - (m.y + m.vy * dt);
      const double d = std::hypot(dx, dy) / m.h;
      const double ratio = n.h / m.h;
      if (d < report_.link_distance + report_.link_growth * dt &&
          ratio > 1.0 / report_.link_size_ratio && ratio < report_.link_size_ratio &&
          d < best_d) {
        best = it;
        best_d = d;
      }
    }
    if (best == lost_.end()) return kFresh;
    const std::int64_t id = best->second.written;
    lost_.erase(best);
    return id;
  }

  /// Drops the candidates that no track born now or waiting to be reported could take.
  void expire(double now) {
    double earliest = now;
    for (const auto& [id, birth] : pending_) earliest = std::min(earliest, birth.t);
    for (auto it = lost_.begin(); it != lost_.end();) {
      if (earliest - it->second.t > report_.link_gap) {
        it = lost_.erase(it);
      } else {
        ++it;
      }
    }
  }

  static constexpr std::int64_t kFresh = -1;

  ReportConfig report_;
  std::map<std::int64_t, Birth> pending_;         ///< born, not yet reported
  /// Every live track: its last detection (a track's first frame result is its birth, which a
  /// detection made, so every entry has one).
  std::map<std::int64_t, Lost> alive_;
  std::map<std::int64_t, Lost> lost_;             ///< reported, deleted: the candidates
  std::map<std::int64_t, std::int64_t> written_;  ///< reported and alive: the id written
};

}  // namespace pedtrack
