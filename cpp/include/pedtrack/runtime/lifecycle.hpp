#pragma once
// The lifecycle of tracks: prediction of existence, hits and misses, confirmation, deletion and
// the birth rule. One set of rules serves both methods; each method disables the rules it does
// not use (a threshold no track can reach).
//
//   existence   r <- P_S r before association, r <- r^+ after (JIPDA; GNN: NaN, not modelled)
//   hit / miss  a track is hit when a measurement beats "missed" in its beta row
//               (Association::best_measurement): hits += 1, misses = 0; else misses += 1
//   confirm     (sticky) r > w_confirm  or  hits >= confirm_hits
//   delete      r < w_delete  or  misses >= (confirmed ? max_misses : tentative_max_misses)
//   birth       measurement i starts a track when 1 - sum_j P(H^j, H_i^j | Z) > birth_threshold
//               (GNN: the measurement is unassigned); the newborn has existence w_init
//
//   JIPDA (the paper): P_S, w_init, w_confirm, w_delete, birth_threshold of the config; no
//                      hit/miss confirmation or deletion.
//   GNN:               existence NaN (every comparison with it is false); confirm_hits,
//                      max_misses, tentative_max_misses of GnnConfig.

#include <limits>
#include <optional>

#include "pedtrack/config.hpp"
#include "pedtrack/filter/track.hpp"

namespace pedtrack {

/// The lifecycle rules of a tracker.
struct LifecycleRules {
  double p_survival = 1.0;
  double w_init = 0.5;
  double w_confirm = 1.0;
  double w_delete = 0.0;
  double birth_threshold = 0.5;
  int confirm_hits = std::numeric_limits<int>::max();
  int max_misses = std::numeric_limits<int>::max();
  int tentative_max_misses = std::numeric_limits<int>::max();

  /// The rules of `config.method`.
  static LifecycleRules from_config(const TrackerConfig& config) {
    LifecycleRules r;
    if (config.method == Method::kJipda) {
      r.p_survival = config.existence.p_survival;
      r.w_init = config.existence.w_init;
      r.w_confirm = config.existence.w_confirm;
      r.w_delete = config.existence.w_delete;
      r.birth_threshold = config.jipda.birth_threshold;
    } else {
      r.w_init = std::numeric_limits<double>::quiet_NaN();
      r.confirm_hits = config.gnn.confirm_hits;
      r.max_misses = config.gnn.max_misses;
      r.tentative_max_misses = config.gnn.tentative_max_misses;
    }
    return r;
  }

  /// Existence prediction over one step.
  void predict(Track& track) const { track.existence *= p_survival; }

  /// Counts a hit (the track took a detection this frame) or a miss.
  static void record(Track& track, bool hit) {
    if (hit) {
      ++track.hits;
      track.misses = 0;
    } else {
      ++track.misses;
    }
  }

  /// Confirms the track when a confirmation rule holds (confirmation is sticky).
  void confirm(Track& track) const {
    if (track.existence > w_confirm || track.hits >= confirm_hits) track.confirmed = true;
  }

  bool should_delete(const Track& track) const {
    const int limit = track.confirmed ? max_misses : tentative_max_misses;
    return track.existence < w_delete || track.misses >= limit;
  }

  /// Whether a measurement with this probability of belonging to no track starts a track.
  bool should_birth(double unassigned) const { return unassigned > birth_threshold; }

  /// Lifecycle fields of a newborn track (one hit), with existence w_init or `existence`
  /// (the learned probability that the detection is a new target, detector_model.hpp).
  void initiate(Track& track, std::optional<double> existence = std::nullopt) const {
    track.existence = existence ? *existence : w_init;
    track.hits = 1;
    track.misses = 0;
    confirm(track);
  }
};

}  // namespace pedtrack
