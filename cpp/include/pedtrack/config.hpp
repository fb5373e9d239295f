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
  /// A track ends when the standard deviation of its predicted position exceeds this many
  /// times sqrt(surveillance_area) (a time gap the motion model cannot carry,
  /// pedtrack/runtime/limits.hpp). 1: from there on the track's likelihood at its own predicted
  /// position is below the clutter model's uniform density (derived there, not tuned); +inf
  /// disables.
  double max_position_sigma = 1.0;

  void validate() const {
    detail::check_positive("sigma_q", sigma_q);
    detail::check_positive("sigma_r", sigma_r);
    PEDTRACK_CHECK(max_position_sigma > 0.0, "kinematic.max_position_sigma must be positive "
                   "(+inf disables the time-gap rule), got ", max_position_sigma);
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
  /// Exactness bound of the association (pedtrack/association/jipda.hpp): a cluster whose
  /// hypothesis tree would hold more nodes than this (summed over its levels) is approximated by
  /// loopy belief propagation instead, and counted in JipdaAssociation::approximated_clusters.
  /// Reaching 2^18 nodes costs up to about 70 ms (a dense 20 x 20 cluster, measured) and some tens
  /// of MB.
  std::size_t max_exact_nodes = std::size_t{1} << 18;
  /// Exactness budget of a frame: the hypothesis-tree nodes built for all its clusters together
  /// (clusters of two or more tracks, in cluster order; a tree given up counts the nodes it had
  /// built). Each cluster's tree is limited to what the frame has left (and to
  /// max_exact_nodes); a cluster past it is approximated like one past max_exact_nodes. So a
  /// frame's exact work is bounded, not only each cluster's. Not tuned on any data: four trees
  /// of max_exact_nodes. A frame of 136 clusters just under max_exact_nodes took 5.7 s without
  /// it and 0.55 to 0.87 s with it (benchmarks/bench_pileup.py); no frame of the golden files,
  /// the MOT15 benchmarks or the crowds of benchmarks/crowds.py comes within 1/25 of it (the
  /// most: 36,259 nodes, 1,000 pedestrians at 2 per m^2 with clutter), so their results are
  /// unchanged. Not a latency knob for dense crowds: lowered there, belief propagation on their
  /// large clusters costs more than the exact trees (README "Per-frame bounds").
  std::size_t max_frame_nodes = std::size_t{1} << 20;
  /// State update of tracks that share a cluster with another track: false, the paper's PDA
  /// (every measurement weighted by beta_ij); true, a Kalman update with the measurement of the
  /// most likely joint event (or none), which cannot pull close tracks together (coalescence,
  /// Blom and Bloem, IEEE Trans. AC 45(2), 2000). Existence and the betas stay exact.
  bool hard_in_clusters = false;
  /// Duplicate tracks (pedtrack/runtime/duplicates.hpp): two confirmed tracks whose most likely
  /// detection this frame is the same, and whose kinematic states pass the chi-square(4)
  /// same-target test at this probability, are one target; the weaker ends. 0 turns the rule
  /// off (TrackerConfig{} and the fixed presets); 0.95 in image_plane() and ground_plane().
  double duplicate_test = 0.0;

  void validate() const {
    detail::check_probability_open_closed("p_detect", p_detect);
    detail::check_probability_open("p_gate", p_gate);
    detail::check_positive("clutter_count", clutter_count);
    detail::check_probability_open("birth_threshold", birth_threshold);
    PEDTRACK_CHECK(duplicate_test >= 0.0 && duplicate_test < 1.0,
                   "jipda.duplicate_test must be in [0, 1) (0: off), got ", duplicate_test);
    PEDTRACK_CHECK(max_exact_nodes >= 1, "max_exact_nodes must be at least 1, got ",
                   max_exact_nodes);
    PEDTRACK_CHECK(max_frame_nodes >= 1, "max_frame_nodes must be at least 1, got ",
                   max_frame_nodes);
  }
};

/// Detector output filtering.
struct DetectionConfig {
  /// Detections with a confidence score below this are discarded. The paper's value is for
  /// Mask R-CNN probabilities; other detectors' scores need not lie in [0, 1] (MOT15's ACF
  /// detections do not), so any finite threshold is accepted.
  double score_threshold = 0.95;
  /// A frame with more detections than this at or above the score threshold is refused before
  /// any work (pedtrack/runtime/limits.hpp): about ten times the most crowded MOTChallenge frames,
  /// and with as many tracks a frame's dense pair matrices stay at 2048^2 x 8 bytes = 34 MB each.
  std::size_t max_detections = 2048;

  /// -inf keeps every detection (the score is then evidence only, LearningConfig).
  void validate() const {
    PEDTRACK_CHECK(max_detections >= 1, "detection.max_detections must be at least 1, got ",
                   max_detections);
    PEDTRACK_CHECK(!std::isnan(score_threshold) && score_threshold < HUGE_VAL,
                   "score_threshold must be a number below +inf (-inf keeps every detection), got ",
                   score_threshold);
  }
};

/// Which point of the box the kinematic state tracks.
enum class Anchor {
  kCentre,  ///< box centre ((x1 + x2) / 2, (y1 + y2) / 2)
  kFoot,    ///< bottom centre ((x1 + x2) / 2, y2): the ground contact point
};

/// How the kinematic noise is scaled.
enum class NoiseScale {
  kFixed,      ///< sigma_q, sigma_r are in the position unit (the paper: metres)
  kBoxHeight,  ///< sigma_q, sigma_r are multiples of the track's box height (image plane)
};

/// How detections become measurements of the kinematic state.
struct MeasurementConfig {
  Anchor anchor = Anchor::kCentre;
  NoiseScale noise_scale = NoiseScale::kFixed;
  /// Ratio of the horizontal to the vertical measurement noise (1: isotropic, the paper).
  double noise_x_ratio = 1.0;

  void validate() const { detail::check_positive("noise_x_ratio", noise_x_ratio); }
};

/// Box size (width, height) smoothing: a random walk filtered beside the kinematic state.
/// Both standard deviations are relative to the current box height.
struct SizeConfig {
  /// Random-walk standard deviation of the size per sqrt(second), relative to the height.
  double sigma_q = 0.2;
  /// Measurement noise of a detected size, relative to the height.
  double sigma_r = 0.05;

  void validate() const {
    detail::check_positive("size.sigma_q", sigma_q);
    detail::check_positive("size.sigma_r", sigma_r);
  }
};

/// Track initiation shared by both trackers.
struct BirthConfig {
  /// Standard deviation of the unknown initial velocity [position unit / s], or relative to the
  /// box height when MeasurementConfig::noise_scale is kBoxHeight. The initial velocity is zero
  /// (the paper); this inflated covariance lets it converge when the next measurements arrive.
  double velocity_sigma = 1.5;

  void validate() const { detail::check_positive("birth.velocity_sigma", velocity_sigma); }
};

/// Embedding memory of a GNN track.
enum class EmbeddingMemory {
  kMovingAverage,  ///< e <- normalise(momentum e + (1 - momentum) e_new)
  kGallery,        ///< the last gallery_size embeddings; distance = the smallest over them
};

/// Global nearest neighbour association (the paper's appearance tracker and a kinematic one).
struct GnnConfig {
  /// Weight of the appearance cost (cosine distance 1 - e_t . e_d, in [0, 2]) against the
  /// kinematic cost (d^2 / gate, in [0, 1] inside the gate). 1 = appearance only (the paper's
  /// position-agnostic tracker); ignored (kinematic only) when no embeddings are given.
  double appearance_weight = 1.0;
  /// Forbid pairs outside the kinematic chi-square gate of probability p_gate.
  bool kinematic_gate = false;
  double p_gate = 0.99;
  /// A match is accepted only when its appearance distance is at most this.
  double max_appearance_distance = 0.3;
  /// A match is accepted only when its combined cost is at most this.
  double max_cost = 1.0;
  /// A tentative track is confirmed after this many hits.
  int confirm_hits = 3;
  /// A confirmed track is deleted after this many consecutive misses.
  int max_misses = 30;
  /// A tentative track is deleted after this many consecutive misses.
  int tentative_max_misses = 1;
  EmbeddingMemory memory = EmbeddingMemory::kMovingAverage;
  double ema_momentum = 0.9;
  int gallery_size = 10;

  void validate() const {
    detail::check_probability_closed("gnn.appearance_weight", appearance_weight);
    detail::check_probability_open("gnn.p_gate", p_gate);
    detail::check_non_negative("gnn.max_appearance_distance", max_appearance_distance);
    detail::check_non_negative("gnn.max_cost", max_cost);
    PEDTRACK_CHECK(confirm_hits >= 1, "gnn.confirm_hits must be >= 1, got ", confirm_hits);
    PEDTRACK_CHECK(max_misses >= 1, "gnn.max_misses must be >= 1, got ", max_misses);
    PEDTRACK_CHECK(tentative_max_misses >= 1, "gnn.tentative_max_misses must be >= 1, got ",
                   tentative_max_misses);
    detail::check_probability_open("gnn.ema_momentum", ema_momentum);
    PEDTRACK_CHECK(gallery_size >= 1, "gnn.gallery_size must be >= 1, got ", gallery_size);
  }
};

/// Appearance inside JIPDA (pedtrack/learning/appearance.hpp): each gated likelihood g_ij is
/// multiplied by rho(s_ij) = p(s_ij | kappa_same) / p(s_ij | kappa_other), s_ij the cosine
/// similarity of detection i's embedding and track j's appearance memory, p(s | k) = k e^{k s} / (2
/// sinh k) on [-1, 1]. kappa_same = kappa_other (the default 0 = 0) makes rho = 1: the paper's
/// kinematic JIPDA. Fit both from similarity samples with fit_appearance_kappa().
struct AppearanceConfig {
  /// Concentration of s for a detection of the track's own target.
  double kappa_same = 0.0;
  /// Concentration of s for clutter or another target's detection.
  double kappa_other = 0.0;
  /// m of the memory update e <- normalise(e + (1 - m) sum_i beta_ij (e_i - e)).
  double memory_momentum = 0.9;

  /// |kappa| bound: keeps |log rho| below 2 kMaxKappa + log kMaxKappa (about 405), so the
  /// likelihood g_ij rho_ij stays a finite, normal double.
  static constexpr double kMaxKappa = 200.0;

  void validate() const {
    PEDTRACK_CHECK(std::isfinite(kappa_same) && std::abs(kappa_same) <= kMaxKappa,
                   "appearance.kappa_same must be in [-", kMaxKappa, ", ", kMaxKappa,
                   "], got ", kappa_same);
    PEDTRACK_CHECK(std::isfinite(kappa_other) && std::abs(kappa_other) <= kMaxKappa,
                   "appearance.kappa_other must be in [-", kMaxKappa, ", ", kMaxKappa,
                   "], got ", kappa_other);
    PEDTRACK_CHECK(kappa_same >= kappa_other,
                   "appearance.kappa_same must be >= appearance.kappa_other (a detection of the "
                   "track's own target is at least as similar), got kappa_same = ",
                   kappa_same, " and kappa_other = ", kappa_other);
    PEDTRACK_CHECK(memory_momentum >= 0.0 && memory_momentum < 1.0,
                   "appearance.memory_momentum must be in [0, 1), got ", memory_momentum);
  }
};

/// What JIPDA learns from the stream (pedtrack/learning/detector_model.hpp): the detection score as
/// evidence (target versus clutter score densities of the score's rank) instead of a hard
/// threshold, and P_D, the clutter rate and the birth rate by online EM. Off in TrackerConfig{}
/// (the paper's fixed values); on in the image-plane default TrackerConfig::image_plane().
struct LearningConfig {
  /// Use the score's rank as evidence: g_ij *= p_T(u_i) / p_C(u_i).
  bool score_evidence = false;
  /// Learn P_D, the clutter rate and the birth rate (jipda.p_detect and jipda.clutter_count are
  /// then the priors' means).
  bool learn_rates = false;
  /// Bins of the score-rank histograms.
  int score_bins = 10;
  /// Detections whose scores define the rank (a sliding window).
  int score_window = 2048;
  /// Weight of the prior of P_D and of each score density [detections].
  double prior_weight = 50.0;
  /// Weight of the priors of the clutter and birth rates [frames].
  double prior_frames = 50.0;
  /// Time constant of the forgetting of the learned statistics [frames].
  double memory_frames = 1000.0;
  /// Prior mean of the number of new targets per frame. Set a priori (about three new
  /// pedestrians a second at 30 fps), not tuned; it matters on short sequences, where the
  /// prior's 50 frames are much of the data. Sensitivity of the default on MOT15 frcnn (HOTA /
  /// MOTA / IDF1): 0.03 -> 36.8 / 41.6 / 48.9, 0.1 -> 37.6 / 39.7 / 48.8, 0.3 -> 37.3 / 36.9 /
  /// 47.9; demo HOTA 88.0, 88.6, 88.7.
  double birth_rate = 0.1;
  /// Learn a spatial clutter density (pedtrack/learning/clutter_map.hpp): lambda(z) = lambda_bar
  /// kappa(z) from the measurements' clutter probabilities, instead of one density for the whole
  /// plane.
  bool clutter_map = false;
  /// Side of a clutter-map cell [measurement units: pixels in the image plane].
  double clutter_map_cell = 32.0;
  /// Smallest kappa(z): 1 lets the map raise the density above lambda_bar only.
  double clutter_map_floor = 1.0;
  /// Weight of the clutter map's prior, the global density, at every place [frames]. 1000, the
  /// map's memory (memory_frames): at steady state a place's own count and the global density
  /// weigh the same. Chosen leave-one-sequence-out on MOT15 frcnn from {50, 200, 500, 1000,
  /// 2000, 5000, map off} (benchmarks/loso_clutter_map.py: 8 of the 11 held-out sequences chose
  /// 1000, the others the map off); held-out results in image_plane().
  double clutter_map_prior_frames = 1000.0;

  void validate() const {
    PEDTRACK_CHECK(score_bins >= 1 && score_bins <= 1000,
                   "learning.score_bins must be in [1, 1000], got ", score_bins);
    PEDTRACK_CHECK(score_window >= 1, "learning.score_window must be >= 1, got ", score_window);
    detail::check_positive("learning.prior_weight", prior_weight);
    detail::check_positive("learning.prior_frames", prior_frames);
    PEDTRACK_CHECK(memory_frames >= 1.0 && std::isfinite(memory_frames),
                   "learning.memory_frames must be >= 1 and finite, got ", memory_frames);
    detail::check_positive("learning.birth_rate", birth_rate);
    detail::check_positive("learning.clutter_map_cell", clutter_map_cell);
    PEDTRACK_CHECK(clutter_map_floor >= 1e-6 && clutter_map_floor <= 1.0,
                   "learning.clutter_map_floor must be in [1e-6, 1], got ", clutter_map_floor);
    detail::check_positive("learning.clutter_map_prior_frames", clutter_map_prior_frames);
    PEDTRACK_CHECK(!clutter_map || score_evidence || learn_rates,
                   "learning.clutter_map needs learning.score_evidence or learning.learn_rates "
                   "(the map counts the clutter that the learned model finds)");
  }
};

/// Occlusion-aware detection probability of JIPDA (pedtrack/learning/occlusion.hpp): each track's
/// P_D is P_D,j = P_D f(v_j), v_j the expected fraction of its predicted image box that no nearer
/// track's box covers (nearer: lower bottom edge in the image; each coverer weighted by its
/// existence), f(v) = min(1, v / full_visibility). An occluded track's misses then count as little
/// evidence of its absence. Off in TrackerConfig{} and image_plane(); on in ground_plane().
struct OcclusionConfig {
  bool enabled = false;
  /// v_full: the visible fraction from which a box is detected as often as an unoccluded one.
  /// 1 (f(v) = v) is the default: no constant, and f then commutes with the expectation over the
  /// coverers' existence. MOT17-09 with a Faster R-CNN supports f(v) = v to first order
  /// (benchmarks/occlusion_detection_rate.py).
  double full_visibility = 1.0;
  /// Static occluders (pedtrack/learning/detection_map.hpp): P_D,j also times m(c_j), the detection
  /// share of the image cell of track j's predicted box centre, learned from the stream.
  bool static_map = false;
  /// Side of a map cell [pixels]: about a pedestrian box's width at PETS09-S2L1's 768 x 576 (set
  /// from that principle; 16 and 64 px, probed on PETS frcnn in-sample, gave lower IDF1).
  double map_cell = 32.0;
  /// Prior of a cell's share m = 1, worth this many expected detections.
  double map_prior_weight = 5.0;
  /// Smallest m(c): keeps P_D,j > 0 and bounds how long a track coasts in a cell.
  double map_floor = 0.1;
  /// Time constant of forgetting the map's statistics [frames].
  double map_memory_frames = 1000.0;

  void validate() const {
    detail::check_probability_open_closed("occlusion.full_visibility", full_visibility);
    detail::check_positive("occlusion.map_cell", map_cell);
    detail::check_positive("occlusion.map_prior_weight", map_prior_weight);
    detail::check_probability_open_closed("occlusion.map_floor", map_floor);
    PEDTRACK_CHECK(map_memory_frames >= 1.0 && std::isfinite(map_memory_frames),
                   "occlusion.map_memory_frames must be >= 1 and finite, got ", map_memory_frames);
  }
};

/// Which tracks a sequence run writes to its result file (pedtrack/runtime/sequence.hpp).
struct ReportConfig {
  /// Write only confirmed tracks.
  bool only_confirmed = true;
  /// Write a track in frames where it has missed at most this many consecutive detections
  /// (0: only frames in which a detection updated it).
  int max_misses = 0;
  /// JIPDA: write a track only while its existence probability is at least this.
  double min_existence = 0.0;
  /// Re-linking (pedtrack/runtime/relink.hpp; image-plane sequence runs): a newly written track
  /// takes the id of a written track that the engine deleted, when the new track was born at
  /// most this long after that track's last detection, where that track carried forward would
  /// be [s]. 0: off (every track keeps the engine's id).
  double link_gap = 0.0;
  /// Re-linking: the largest distance, at no gap, between the new track's birth foot point and
  /// the lost track's carried one, in the lost track's box heights.
  double link_distance = 0.15;
  /// Re-linking: how much link_distance grows per second of gap [box heights / s].
  double link_growth = 0.25;
  /// Re-linking: the new track's box height is within this factor of the lost track's.
  double link_size_ratio = 1.5;
  /// Learned coasting (pedtrack/runtime/coasting.hpp; image-plane sequence runs): write a row
  /// with k >= 1 misses (k <= max_misses) only while the stream's re-detections show that a
  /// prediction k frames on still overlaps the track's box (IoU >= 0.5) more often than not.
  bool learn_coasting = false;

  void validate() const {
    PEDTRACK_CHECK(max_misses >= 0, "report.max_misses must be >= 0, got ", max_misses);
    detail::check_probability_closed("report.min_existence", min_existence);
    detail::check_non_negative("report.link_gap", link_gap);
    detail::check_positive("report.link_distance", link_distance);
    detail::check_non_negative("report.link_growth", link_growth);
    PEDTRACK_CHECK(link_size_ratio > 1.0 && std::isfinite(link_size_ratio),
                   "report.link_size_ratio must be above 1 and finite, got ", link_size_ratio);
  }
};

/// The association method of a Tracker.
enum class Method { kJipda, kGnn };

/// Everything a Tracker needs. TrackerConfig{} is the paper's kinematic JIPDA on the ground
/// plane (metres, seconds); TrackerConfig::image_plane() the same method in pixels with noise
/// scaled by the box height, the score as evidence and the detector learned from the stream
/// (mot15_frcnn() and mot15_acf(): the fixed values tuned in-sample on MOT15).
struct TrackerConfig {
  Method method = Method::kJipda;
  KinematicConfig kinematic;
  ExistenceConfig existence;
  JipdaConfig jipda;
  DetectionConfig detection;
  MeasurementConfig measurement;
  SizeConfig size;
  BirthConfig birth;
  GnnConfig gnn;
  ReportConfig report;
  /// JIPDA only: appearance likelihood ratio of embeddings given to step() (off by default).
  AppearanceConfig appearance;
  /// JIPDA only: score evidence and parameters learned from the stream (off by default).
  LearningConfig learning;
  /// JIPDA only: P_D of each track lowered by the nearer tracks covering it (off by default).
  OcclusionConfig occlusion;
  /// Surveillance area V in squared position units (clutter density lambda = clutter_count / V).
  /// For image-plane tracking this is the image area in pixels^2.
  double surveillance_area = 1920.0 * 1080.0;
  /// Time step used when step() gets no time stamp [s].
  double default_dt = 1.0 / 30.0;

  void validate() const {
    kinematic.validate();
    existence.validate();
    jipda.validate();
    detection.validate();
    measurement.validate();
    size.validate();
    birth.validate();
    gnn.validate();
    report.validate();
    appearance.validate();
    learning.validate();
    occlusion.validate();
    detail::check_positive("surveillance_area", surveillance_area);
    detail::check_positive("default_dt", default_dt);
  }

  /// The image-plane default, one configuration for every detector: JIPDA in pixels with noise
  /// scaled by the box height (the kinematic values of mot15_frcnn()), every detection kept
  /// (no score threshold), the score's rank as evidence, P_D, clutter and birth rates and a
  /// spatial clutter map learned from the stream (LearningConfig,
  /// pedtrack/learning/detector_model.hpp), so no value depends on the detector's score scale or
  /// miss rate. Held-out numbers: benchmarks/default_vs_peers.py.
  static TrackerConfig image_plane() {
    TrackerConfig c = mot15_frcnn();
    // Detector-dependent values of mot15_frcnn() replaced by what is learned:
    c.detection.score_threshold = -HUGE_VAL;  // every detection; the score is evidence
    c.learning.score_evidence = true;
    c.learning.learn_rates = true;
    // jipda.p_detect 0.7 and clutter_count 4 stay as the priors' means (50 detections / frames of
    // weight): changing the P_D prior from 0.7 to 0.9 left the demo's result unchanged.
    // Chosen on the synthetic demo (pedestrians that turn: HOTA 78.5 -> 87.5, 7 -> 1 identity
    // switches) and checked on MOT15 frcnn, where 0.99 .. 0.9999999 are within 0.5 HOTA
    // (36.6 .. 37.1); MOT15 ACF, not looked at for the choice, is the held-out check.
    c.jipda.p_gate = 0.99999;
    // Chosen with the same rule (demo and frcnn; ACF held out): coast 2 frames in the report
    // (demo HOTA 87.5 -> 88.3, frcnn HOTA 36.9 both, MOTA 41.6 -> 41.2).
    c.report.max_misses = 2;
    // Same rule: with P_D learned, mot15_frcnn()'s 0.03 deleted tracks during occlusions
    // (demo HOTA 88.3 -> 88.6, identity switches 1 -> 0; frcnn HOTA 36.9 -> 37.6, MOTA
    // 41.2 -> 39.7, IDF1 48.9 -> 48.8); the paper's 0.003 lost more MOTA on frcnn (37.1).
    c.existence.w_delete = 0.01;
    // With P_D, clutter and the birth existence learned, the existence is a calibrated
    // probability: confirm and report a track once it more likely exists than not (the MAP
    // decision; adopted after checking it on the demo and frcnn, so in-sample there, and not
    // re-chosen by benchmarks/loso_default.py). Against mot15_frcnn()'s 0.85 / 0.8: demo HOTA 88.57 -> 88.66
    // (now above the kinematic GNN's 88.61), frcnn HOTA 37.6 -> 37.7, MOTA 39.7 -> 39.5.
    c.existence.w_confirm = 0.5;
    c.report.min_existence = 0.5;
    // The clutter density learned per place (pedtrack/learning/clutter_map.hpp): false boxes that
    // come back at the same places and near people stop making and keeping tracks. Its prior weight
    // was chosen leave-one-sequence-out on MOT15 frcnn (benchmarks/loso_clutter_map.py; held
    // out HOTA / MOTA / IDF1 37.6 / 39.8 / 48.6 against 37.7 / 39.5 / 48.9 without the map, in
    // sample). Held out, the map against none: MOT15 ACF 36.6 / 34.9 / 48.1 -> 37.5 / 40.7 /
    // 49.7; HOG on MOT17-09 26.9 / 26.8 / 39.9 -> 27.9 / 30.1 / 41.1; the degraded frcnn sets
    // (benchmarks/default_vs_peers.py) better on every headline metric, persistent false boxes
    // 32.5 / -4.4 / 39.7 -> 34.2 / 12.1 / 43.2. (The frcnn leave-one-sequence-out choice alone
    // picks the map; ACF, HOG and the degraded sets were looked at before it was switched on,
    // so they confirm that decision rather than hold it out; no value was chosen on them.)
    c.learning.clutter_map = true;
    // Re-linking of written ids (pedtrack/runtime/relink.hpp). The gap (4 s) and the distance
    // (0.15 box heights) were chosen leave-one-sequence-out on MOT15 frcnn by IDF1, with the rule
    // applied to this default's own frames (benchmarks/loso_relink.py; rerun with the learned
    // coasting below on, the same choice): held out HOTA / MOTA / IDF1 38.37 / 42.33 / 51.45
    // against 37.77 / 42.25 / 49.33 without it (chosen by HOTA instead, the folds disagree and
    // the held-out result is 37.53 / 42.31 / 49.56). On HOG (MOT17-09; looked at for the
    // coasting rule): 27.86 / 30.23 / 41.19 -> 27.93 / 30.29 / 42.00. link_growth and
    // link_size_ratio were set by hand in the first frcnn probes (in-sample) and not varied.
    // It costs IDF1 on a forward-moving camera in a crowd (ETH-Bahnhof frcnn -6.5), where a new
    // person often appears where a lost one would be.
    c.report.link_gap = 4.0;
    // Coasting rows only where the stream shows the predictions hold (no value: the rule is
    // the MAP decision on the re-detections' IoU >= 0.5, pedtrack/runtime/coasting.hpp).
    // Measured by benchmarks/learned_coasting.py against max_misses 2 alone: MOT15 ACF (held
    // out) HOTA / MOTA / IDF1 38.0 / 40.8 / 51.8 -> 38.1 / 41.5 / 52.0, frcnn (in-sample)
    // 38.3 / 41.9 / 51.3 -> 38.4 / 42.3 / 51.5 (KITTI-13, a moving camera, MOTA -11.3 -> 4.1),
    // HOG on MOT17-09 27.92 / 30.16 / 41.95 -> 27.93 / 30.29 / 42.00, the demo unchanged. A
    // variant that also counted a track deleted while coasting as a failed prediction was
    // dropped after its HOG result (27.32 / 29.65 / 41.48; frcnn 38.4 / 42.9 / 51.5), so HOG is
    // not held out for this choice.
    c.report.learn_coasting = true;
    // Two tracks on one person: the weaker ends (pedtrack/runtime/duplicates.hpp). 0.95 is the
    // textbook level of the same-target test and what benchmarks/loso_duplicates.py chooses
    // leave-one-sequence-out on MOT15 frcnn (9 of 11 folds). HOTA / MOTA / IDF1 against the rule
    // off: frcnn held out 38.36 / 42.38 / 51.43 against 38.37 / 42.33 / 51.45 (in-sample);
    // ACF 38.07 / 41.54 / 52.01 -> 38.13 / 42.18 / 52.69; HOG on MOT17-09 27.93 / 30.29 / 42.00
    // -> 27.89 / 30.59 / 41.39. The rule's form (same detection and a 4-D test, rather than
    // position alone or box overlap) was settled on frcnn's sequences, but ACF and HOG numbers of
    // the earlier forms were seen while it was made, so they are looked at, not held out.
    c.jipda.duplicate_test = 0.95;
    return c;
  }

  /// The ground-plane default (metres, seconds; pedtrack/geometry/ground_plane.hpp): the paper's
  /// values (TrackerConfig{}), each detection measured with its own covariance propagated from the
  /// pixel noise of its foot point (FootPointNoise, given per frame, not a field here) and, as
  /// in image_plane(), every detection kept with the score's rank as evidence and P_D, clutter
  /// and birth rates learned from the stream, so no value depends on the detector's scores.
  /// jipda.p_detect and jipda.clutter_count stay as the priors' means. A track's P_D falls with
  /// the share of its image box that nearer tracks cover (OcclusionConfig, f(v) = v) and with the
  /// detection share of its image cell learned from the stream (static occluders).
  static TrackerConfig ground_plane() {
    TrackerConfig c;
    c.detection.score_threshold = -HUGE_VAL;  // every detection; the score is evidence
    c.learning.score_evidence = true;
    c.learning.learn_rates = true;
    c.occlusion.enabled = true;
    // Static occluders: P_D,j also times the learned detection share of track j's image cell
    // (pedtrack/learning/detection_map.hpp; map values from principle, unchanged by the frcnn
    // probes). PETS09-S2L1 at 1 m: frcnn (in-sample, where it was designed) MOTA 77.6 -> 78.4, IDF1
    // 65.3 -> 77.8; ACF det.txt (held out, run once) MOTA 80.1 -> 80.1, IDF1 74.7 -> 77.1
    // (benchmarks/results/ground_plane_pets_probes.md).
    c.occlusion.static_map = true;
    // Two tracks on one person end the weaker, as in image_plane(), with image_plane()'s gate
    // probability. In-sample on the four ground cells of benchmarks/ground_plane_pets.py, where
    // the pair was checked (MOTA / IDF1 at 1 m, before -> after): PETS09-S2L1 ACF 82.35 / 78.1 ->
    // 84.09 / 85.6, frcnn 77.86 / 67.2 -> 78.46 / 72.8; TUD-Stadtmitte ACF 33.04 / 54.1 -> 33.30 /
    // 54.4, frcnn 37.20 / 59.3 -> 37.28 / 59.4. The rule alone left PETS09-S2L1 ACF one error
    // short of the image-plane default projected (83.58 against 83.60); the gate alone, 0.8
    // short. With both, any p_gate from 0.9999 to 0.999999 gives the same four cells to 0.2.
    c.jipda.duplicate_test = 0.95;
    c.jipda.p_gate = 0.99999;
    return c;
  }

  /// Image-plane preset for probability-scored detectors (tuned on MOT15 train det/frcnn.txt,
  /// Faster R-CNN scores in [0.5, 1]): noise as multiples of each track's box height, the foot
  /// point as the tracked point. In-sample for MOT15 frcnn; kept for reproducing the tuned
  /// numbers and as the kinematic base of image_plane(). Every value below was chosen by benchmarks/tune_mot15.py
  /// (coordinate descent on IDF1 + MOTA over all 11 MOT15 train sequences, from the untuned
  /// start = the paper's metre values divided by kReferencePedestrianHeight); its
  /// leave-one-sequence-out held-out numbers are in benchmarks/results/tune_mot15.md. Fields not
  /// set here keep the paper's values (the tuning kept them too).
  static TrackerConfig mot15_frcnn() {
    TrackerConfig c;
    c.measurement.noise_scale = NoiseScale::kBoxHeight;
    c.measurement.anchor = Anchor::kFoot;  // tuned: foot beat centre
    c.measurement.noise_x_ratio = 0.5;  // tuned (start 1): boxes jitter less sideways
    c.kinematic.sigma_q = 1.3;  // tuned (start 0.836 / 1.7 heights/s^2)
    c.kinematic.sigma_r = 0.141 / kReferencePedestrianHeight;  // tuned (start 0.141 / 1.7 heights)
    c.detection.score_threshold = 0.9;  // tuned (Faster R-CNN probabilities)
    c.jipda.p_detect = 0.7;  // tuned (start 0.99): public detections miss a lot
    c.jipda.clutter_count = 4.0;  // tuned (start 15)
    c.jipda.birth_threshold = 0.7;  // tuned (start 0.7)
    c.existence.w_init = 0.5;  // tuned (start 0.65)
    c.existence.w_confirm = 0.85;  // tuned (start 0.85)
    c.existence.w_delete = 0.03;  // tuned (start 0.003)
    c.birth.velocity_sigma = 1.5;  // tuned (start 1.5 heights/s)
    c.size.sigma_q = 0.1;  // tuned (start 0.2)
    c.report.min_existence = 0.8;  // tuned (start 0): write only likely tracks
    c.report.max_misses = 1;  // tuned (start 0): coast this many frames
    // Kinematic GNN (method = kGnn) on the same preset, tuned after the JIPDA fields above.
    c.gnn.p_gate = 0.99999;  // tuned (start 0.99)
    c.gnn.confirm_hits = 2;  // tuned (start 3)
    c.gnn.max_misses = 10;  // tuned (start 30)
    c.gnn.tentative_max_misses = 1;  // tuned (start 1)
    return c;
  }

  /// Image-plane preset for the MOT15 public ACF detections (det/det.txt), whose scores are not
  /// probabilities (about -1 .. 140): mot15_frcnn() with the detector-dependent fields re-tuned
  /// by benchmarks/tune_mot15.py on the 8 MOT15 train sequences that have det.txt (in-sample).
  static TrackerConfig mot15_acf() {
    TrackerConfig c = mot15_frcnn();
    c.detection.score_threshold = 30.0;  // tuned on ACF scores
    c.jipda.p_detect = 0.5;
    c.jipda.clutter_count = 1.0;
    c.jipda.birth_threshold = 0.97;
    c.existence.w_init = 0.5;
    c.existence.w_confirm = 0.95;
    c.gnn.p_gate = 0.99999;
    c.gnn.confirm_hits = 2;
    c.gnn.max_misses = 10;
    c.gnn.tentative_max_misses = 1;
    return c;
  }

  /// Height of a typical pedestrian [m], used to carry the paper's metre values to box heights.
  static constexpr double kReferencePedestrianHeight = 1.7;
};

/// A named starting configuration of the command-line tools and the Python API.
struct ConfigPreset {
  const char* name;           ///< what users type: "image"
  TrackerConfig (*make)();    ///< builds the configuration
  const char* description;    ///< one line for help texts
};

/// Every named preset, in the order help texts list them; the first is the command lines'
/// default. preset_config() and the command lines
/// (pedtrack-mot --preset, pedtrack track --preset) read the names from here.
inline constexpr ConfigPreset kConfigPresets[] = {
    {"image", &TrackerConfig::image_plane,
     "TrackerConfig::image_plane(), the default: pixels, every detection, score as evidence, "
     "P_D and clutter learned from the stream (any detector)"},
    {"mot15-frcnn", &TrackerConfig::mot15_frcnn,
     "TrackerConfig::mot15_frcnn(): fixed values tuned in-sample on MOT15 frcnn.txt "
     "(score threshold 0.9)"},
    {"mot15-acf", &TrackerConfig::mot15_acf,
     "TrackerConfig::mot15_acf(): mot15_frcnn() re-tuned in-sample on MOT15's ACF det.txt "
     "(score threshold 30)"},
    {"paper", [] { return TrackerConfig{}; },
     "TrackerConfig{}: the paper's ground-plane values (metres, seconds)"},
    {"ground", &TrackerConfig::ground_plane,
     "TrackerConfig::ground_plane(): the paper's metre values, every detection, score as "
     "evidence, P_D and clutter learned (with --calibration: per-detection ground covariance)"},
};

/// The preset called `name` (see kConfigPresets); an unknown name lists the known ones.
inline TrackerConfig preset_config(const std::string& name) {
  std::string known;
  for (const auto& preset : kConfigPresets) {
    if (name == preset.name) return preset.make();
    known += (known.empty() ? "'" : ", '") + std::string(preset.name) + "'";
  }
  throw InvalidArgument("preset must be one of " + known + ", got '" + name + "'");
}

}  // namespace pedtrack
