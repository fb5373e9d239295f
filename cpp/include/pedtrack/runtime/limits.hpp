#pragma once
// Limits of one frame, checked by Tracker::step: what the motion model can carry over a time gap,
// and how many detections one frame may bring.
//
// Time gap. Over a step of dt the CV model (pedtrack/filter/motion.hpp) grows a track's position
// variance by sigma_q^2 dt^4 / 4 + dt^2 P_vv + ..., so a long enough gap (a camera paused, a
// first frame without time stamp followed by UNIX times) leaves the track with no information
// about where its target is, and, far enough (about 5.6e7 s in pixels), with a covariance whose
// entries differ by more than a double's precision: its Cholesky factor fails, or the Joseph
// update returns a matrix that is no longer positive definite, and every later step fails (the
// hostile probe's repro: a first frame without time stamp, then UNIX times). The rule: after
// the prediction, a track ends (reported in FrameResult::deaths, never associated)
// when its state or covariance is not finite, or when the standard deviation of its predicted
// position, on either axis, exceeds
//     sigma_max = kinematic.max_position_sigma * sqrt(V),   V = surveillance_area.
// The default 1 is the point where the track says less than the clutter model: a target
// predicted with standard deviation sigma has likelihood at most 1 / (2 pi sigma_x sigma_y) at
// its own predicted position, which for sigma >= sqrt(V) is below 1 / (2 pi V), a 2 pi-th of the
// uniform density 1 / V of a detection anywhere in the surveillance area. Such a track can only
// steal detections from new tracks. On normal data the bound is far away: at 30 fps a
// 100-pixel-tall pedestrian coasting for a second (GNN's 30 misses) has a position standard
// deviation of about sigma_q h dt^2 / 2 = 65 px against sqrt(1920 x 1080) = 1440 px. The next
// detections start new tracks.
//
// Detections per frame. A frame's work and memory grow with tracks x detections (the gating,
// likelihood and association matrices are dense T x n), so a frame bringing more than
// detection.max_detections detections at or above the score threshold is refused
// (InvalidArgument naming the count and the setting; the tracker unchanged) before any work.
// The default 2048 is about ten times the most crowded MOTChallenge frames (MOT20: a few hundred
// pedestrians); with as many tracks, a frame's pair matrices are 2048^2 x 8 bytes = 34 MB each.
// The association itself is bounded too (pedtrack/association/jipda.hpp: exactness decided up
// front, belief propagation within a work budget).

#include <Eigen/Core>

#include <cmath>
#include <cstddef>

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/filter/track.hpp"
#include "pedtrack/frame.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// Whether every coefficient of m is finite, without a branch: x * 0 is (+-)0 for finite x and
/// NaN for +-inf and NaN, and a sum with a NaN term is NaN, so the sum is 0 exactly when every
/// coefficient is finite (no term is nonzero, so nothing overflows). Eigen's allFinite() tests
/// x - x == x - x coefficient by coefficient with an exit after each: about 100 of a MOT15
/// frame's instructions a track in TimeGapRule::carries. (Needs IEEE arithmetic, which
/// -ffast-math would give up; the project never builds with it.)
template <typename Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  return (m.array() * 0.0).sum() == 0.0;
}

/// The time-gap rule (see the header comment).
struct TimeGapRule {
  /// sigma_max^2 [squared position units].
  double max_position_variance = HUGE_VAL;

  static TimeGapRule from_config(const TrackerConfig& c) {
    const double sigma = c.kinematic.max_position_sigma;
    return TimeGapRule{sigma * sigma * c.surveillance_area};
  }

  /// Whether the motion model carried `track` through its last prediction.
  bool carries(const Track& track) const {
    if (!(all_finite(track.state.mean) && all_finite(track.state.covariance) &&
          all_finite(track.size.mean) && all_finite(track.size.covariance)))
      return false;
    return track.state.covariance(state::kX, state::kX) <= max_position_variance &&
           track.state.covariance(state::kY, state::kY) <= max_position_variance;
  }
};

/// Throws InvalidArgument, before any work, when the frame has more than `max_detections`
/// detections scoring at least `score_threshold` (the ones a step would use).
inline void check_detection_count(const FrameView& f, const DetectionConfig& detection) {
  std::size_t used = 0;
  for (Eigen::Index i = 0; i < f.scores.size(); ++i)
    if (f.scores(i) >= detection.score_threshold) ++used;
  PEDTRACK_CHECK(used <= detection.max_detections, "the frame has ", used,
                 " detections at or above detection.score_threshold, more than "
                 "detection.max_detections = ",
                 detection.max_detections,
                 " (a frame's work grows with tracks x detections); raise "
                 "detection.max_detections or the score threshold");
}

/// Throws InvalidArgument unless the frame's time t and step dt are finite and dt >= 0.
inline void check_frame_time(double t, double dt) {
  PEDTRACK_CHECK(std::isfinite(t), "the frame's time must be finite, got ", t,
                 " (previous time stamp + default_dt)");
  PEDTRACK_CHECK(std::isfinite(dt) && dt >= 0.0,
                 "the time step since the previous frame must be finite and >= 0, got ", dt);
}

}  // namespace pedtrack
