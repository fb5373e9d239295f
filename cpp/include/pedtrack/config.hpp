#pragma once
// Configuration of the engine: every default lives here and nowhere else.
//
// The defaults are the paper's values (Bicanic et al., "Pedestrian Tracking by Probabilistic
// Data Association and Correspondence Embeddings", Sec. IV-B):
//   sigma_q = 0.836 m/s^2   process noise (white acceleration) standard deviation
//   sigma_r = 0.141 m       measurement noise standard deviation
//   P_S = 0.999             survival probability per step
//   P_D = 0.99              detection probability
//   P_G = 0.99              gating probability
//   lambda = 15 / V         clutter density: 15 false alarms per frame over the surveillance area V
//   1 - sum_j beta_ij > 0.7 birth threshold
//   w_init = 0.65, w_confirm = 0.85, w_delete = 0.003   existence thresholds
//   t = 0.95                detection score threshold
// Python and the CLIs read these defaults from the bound structs; they never restate them.
// Each struct has a validate() that throws InvalidArgument naming the field and the value.

#include <cmath>
#include <cstddef>
#include <string>

#include "pedtrack/errors.hpp"

namespace pedtrack {

namespace detail {

inline void check_finite(const char* field, double value) {
  PEDTRACK_CHECK(std::isfinite(value), field, " must be finite, got ", value);
}
/// value in (0, 1]
inline void check_probability_open_closed(const char* field, double value) {
  PEDTRACK_CHECK(value > 0.0 && value <= 1.0, field, " must be in (0, 1], got ", value);
}
/// value in (0, 1)
inline void check_probability_open(const char* field, double value) {
  PEDTRACK_CHECK(value > 0.0 && value < 1.0, field, " must be in (0, 1), got ", value);
}
/// value in [0, 1]
inline void check_probability_closed(const char* field, double value) {
  PEDTRACK_CHECK(value >= 0.0 && value <= 1.0, field, " must be in [0, 1], got ", value);
}
inline void check_positive(const char* field, double value) {
  PEDTRACK_CHECK(value > 0.0 && std::isfinite(value), field, " must be positive and finite, got ",
                 value);
}
inline void check_non_negative(const char* field, double value) {
  PEDTRACK_CHECK(value >= 0.0 && std::isfinite(value), field,
                 " must be non-negative and finite, got ", value);
}

}  // namespace detail

/// Constant-velocity motion and position measurement noise.
struct KinematicConfig {
  /// Standard deviation of the white acceleration noise [position unit / s^2].
  double sigma_q = 0.836;
  /// Standard deviation of the position measurement noise [position unit].
  double sigma_r = 0.141;

  void validate() const {
    detail::check_positive("sigma_q", sigma_q);
    detail::check_positive("sigma_r", sigma_r);
  }
};

/// Track existence: survival, and the thresholds that initiate, confirm and delete tracks.
struct ExistenceConfig {
  /// P_S: probability that an existing target survives one step.
  double p_survival = 0.999;
  /// w_init: existence probability of a newborn track.
  double w_init = 0.65;
  /// w_confirm: a track is confirmed (reported) once its existence exceeds this.
  double w_confirm = 0.85;
  /// w_delete: a track is deleted once its existence falls below this.
  double w_delete = 0.003;

  void validate() const {
    detail::check_probability_open_closed("p_survival", p_survival);
    detail::check_probability_open("w_init", w_init);
    detail::check_probability_open("w_confirm", w_confirm);
    detail::check_probability_open("w_delete", w_delete);
    PEDTRACK_CHECK(w_delete < w_confirm, "w_delete must be below w_confirm, got w_delete = ",
                   w_delete, " and w_confirm = ", w_confirm);
  }
};

/// Data association of JIPDA: detection, gating, clutter and birth.
struct JipdaConfig {
  /// P_D: probability that an existing target is detected.
  double p_detect = 0.99;
  /// P_G: probability that a target's measurement falls inside its gate.
  double p_gate = 0.99;
  /// Expected number of clutter (false) measurements per frame over the surveillance area V;
  /// the clutter density is lambda = clutter_count / V.
  double clutter_count = 15.0;
  /// A measurement starts a track when 1 - sum_j beta_ij exceeds this.
  double birth_threshold = 0.7;
  /// Exactness bound of the association (pedtrack/jipda.hpp): a cluster whose hypothesis tree
  /// would hold more nodes than this (summed over its levels) is approximated by loopy belief
  /// propagation instead, and counted in JipdaAssociation::approximated_clusters. Reaching 2^18
  /// nodes costs up to about 70 ms (a dense 20 x 20 cluster, measured) and some tens of MB.
  std::size_t max_exact_nodes = std::size_t{1} << 18;

  void validate() const {
    detail::check_probability_open_closed("p_detect", p_detect);
    detail::check_probability_open("p_gate", p_gate);
    detail::check_positive("clutter_count", clutter_count);
    detail::check_probability_open("birth_threshold", birth_threshold);
    PEDTRACK_CHECK(max_exact_nodes >= 1, "max_exact_nodes must be at least 1, got ",
                   max_exact_nodes);
  }
};

/// Detector output filtering.
struct DetectionConfig {
  /// Detections with a confidence score below this are discarded.
  double score_threshold = 0.95;

  void validate() const { detail::check_probability_closed("score_threshold", score_threshold); }
};

}  // namespace pedtrack
