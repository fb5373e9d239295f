#pragma once
// The Tracker: composes predict, gate, associate (exact JIPDA or GNN), update, lifecycle and
// report for one frame at a time. It holds no algorithm itself; each part lives in its own
// header and is usable alone:
//   measurements   Measurements::assign                       pedtrack/filter/track.hpp
//   predict        TrackModel::predict, LifecycleRules::predict  track.hpp, lifecycle.hpp
//   gate           TrackModel::innovate, sparse_gate_pairs (JIPDA and gated GNN: the pairs
//                  inside the gate, sparse_rows.hpp)                             track.hpp,
//                  sparse_gating.hpp (dense squared_mahalanobis_matrix, gating.hpp, where d^2
//                  outside the gate is read: GNN with appearance and no kinematic gate)
//   associate      JipdaAssociator | GnnAssociator -> Association   associator.hpp
//   update         update_track (PDA or hard, appearance memory)    update.hpp
//   lifecycle      LifecycleRules: hit/miss, confirm, birth, delete lifecycle.hpp
//   learn          DetectorModel: score ranks, P_D, clutter, births   detector_model.hpp
//   occlusion      occlusion_detect_factors: P_D,j = P_D f(v_j)      occlusion.hpp
//   static map     DetectionMap: P_D,j *= m(cell of j's box centre)   detection_map.hpp
//   report         FrameResult                                      frame.hpp
//
// Per frame (JIPDA, the paper's Sec. V):
//   1. keep detections with score >= t; measurement z_i = box anchor (or the given position)
//   2. predict every track: x, P by the CV model; existence r_j <- P_S r_j
//   3. innovate once per track (S factored once); gate d^2_ij <= gamma = chi2^-1(P_G, 2)
//   4. likelihood g_ij = N(z_i; z^_j, S_j) / P_G inside the gate, 0 outside
//   4b. with occlusion.enabled: each track's P_D,j = P_D f(v_j), v_j the expected visible
//      fraction of its predicted image box behind the nearer tracks' boxes (occlusion.hpp; the
//      boxes: box_from_anchor of the predicted state for image-plane tracks; for ground-plane
//      tracks the predicted position mapped by use_image_projection(), else the last detection's
//      box)
//   4c. with occlusion.static_map: P_D,j also times m(c_j), the learned detection share of the
//      image cell of that box's centre (detection_map.hpp); the map learns from the frame after
//      the step's last cancellation point
//   5. jipda_association -> beta_ij, beta_0j, posterior existence r_j
//   6. PDA update of state and box size with the betas
//   7. birth: a measurement starts a track (existence w_init, zero velocity, inflated
//      covariance) when 1 - sum_j P(H^j, H_i^j | Z) > birth threshold. We use the joint
//      P(H^j, H_i^j | Z) = r_j beta_ij rather than beta_ij alone: beta_ij is conditioned on track
//      j existing, so a likely-dead track would otherwise suppress a birth; the joint is the
//      probability that measurement i came from track j, and one minus the sum over j is the
//      probability that it came from clutter or a new target.
//   8. confirm when r_j > w_confirm (sticky); delete when r_j < w_delete
// With embeddings (JIPDA, pedtrack/learning/appearance.hpp): step 4 multiplies g_ij by the
// appearance likelihood ratio rho(s_ij) = p(s_ij | kappa_same) / p(s_ij | kappa_other) of the
// cosine similarity s_ij of detection i's embedding and track j's memory e_j (in logs: log g_ij +
// log rho(s_ij), exponentiated once); after step 5 the memory takes the beta-weighted update
// e_j <- normalise((1 - (1 - m) B_j) e_j + (1 - m) sum_i beta_ij e_i), B_j = sum_i beta_ij; a
// newborn track's memory is its detection's embedding. kappa_same = kappa_other (the default)
// leaves every likelihood, and so the output, exactly as without embeddings.
//
// Moving camera (pedtrack/geometry/camera_motion.hpp): apply_camera_motion([A | t]) before step()
// maps every track from the previous frame's image coordinates to the current one's: p' = A p + t,
// v' = A v, P' = T P T^T, box size scaled by sqrt|det A|.
//
// Per frame (GNN, the paper's appearance tracker, generalised):
//   cost_ij = w (1 - e_j . e_i) + (1 - w) d^2_ij / gamma, forbidden (+inf) outside the accepted
//   ranges; linear assignment; matched tracks get a Kalman update, unmatched detections start
//   tentative tracks, confirmed after n hits and deleted after m consecutive misses.
//
// Noise: with NoiseScale::kBoxHeight, sigma_q and sigma_r are multiples of each track's
// predicted box height h_j (one S per track, so the factorisation is shared by all measurements).
// Box size (w, h) is a random walk filtered beside the kinematic state (SizeConfig).
//
// A rejected step() (InvalidArgument) leaves the tracker exactly as it was: inputs are validated
// before anything changes. Limits (pedtrack/runtime/limits.hpp): a frame with more than
// detection.max_detections used detections is refused; a time step that is not finite or
// negative is refused; a track the motion model cannot carry over the time gap (position
// standard deviation above kinematic.max_position_sigma sqrt(V), or a non-finite prediction)
// ends, reported in FrameResult::deaths. A step given an Interrupt (pedtrack/interrupt.hpp) polls
// it in the gating and association loops; a cancelled step rethrows the check's exception and
// leaves the tracker exactly as it was.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "pedtrack/association/association.hpp"
#include "pedtrack/association/associator.hpp"
#include "pedtrack/association/gating.hpp"
#include "pedtrack/association/measurement_covariance.hpp"
#include "pedtrack/association/sparse_gating.hpp"
#include "pedtrack/config.hpp"
#include "pedtrack/filter/track.hpp"
#include "pedtrack/frame.hpp"
#include "pedtrack/geometry/camera_motion.hpp"
#include "pedtrack/geometry/ground_plane.hpp"
#include "pedtrack/interrupt.hpp"
#include "pedtrack/io/checkpoint.hpp"
#include "pedtrack/learning/clutter_map.hpp"
#include "pedtrack/learning/detection_map.hpp"
#include "pedtrack/learning/detector_model.hpp"
#include "pedtrack/learning/occlusion.hpp"
#include "pedtrack/runtime/duplicates.hpp"
#include "pedtrack/runtime/lifecycle.hpp"
#include "pedtrack/runtime/limits.hpp"
#include "pedtrack/runtime/update.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

class Tracker {
 public:
  explicit Tracker(const TrackerConfig& config = TrackerConfig{})
      : config_(validated(config)),
        model_(config_),
        associator_(make_associator(config_)),
        lifecycle_(LifecycleRules::from_config(config_)),
        gap_rule_(TimeGapRule::from_config(config_)),
        memory_(memory_rules(config_)),
        learning_(config_.method == Method::kJipda &&
                  (config_.learning.score_evidence || config_.learning.learn_rates)),
        detector_(config_.learning, config_.jipda),
        map_(config_.occlusion),
        clutter_map_(config_.learning),
        duplicates_(config_.method == Method::kJipda ? config_.jipda.duplicate_test : 0.0) {}

  const TrackerConfig& config() const noexcept { return config_; }
  const std::vector<Track>& tracks() const noexcept { return tracks_; }
  std::int64_t frame() const noexcept { return frame_; }
  /// Embedding dimension of the frames seen so far (0 before the first embeddings).
  Eigen::Index embedding_dim() const noexcept { return embedding_dim_; }
  /// Time stamp of the last frame stepped (none before the first).
  std::optional<double> last_timestamp() const noexcept { return last_timestamp_; }

  /// What JIPDA has learned about the detector (LearningConfig).
  const DetectorModel& detector_model() const noexcept { return detector_; }
  /// The learned detection map of static occluders (OcclusionConfig::static_map).
  const DetectionMap& detection_map() const noexcept { return map_; }
  /// The learned clutter map (learning.clutter_map).
  const ClutterMap& clutter_map() const noexcept { return clutter_map_; }

  /// Forget every track and everything learned, restart ids at 1 and the frame count at 0.
  void reset() {
    detector_ = DetectorModel(config_.learning, config_.jipda);
    map_.reset();
    clutter_map_.reset();
    tracks_.clear();
    next_id_ = 1;
    frame_ = 0;
    last_timestamp_.reset();
    embedding_dim_ = 0;
  }

  /// Maps every track from the previous frame's image coordinates to the current frame's (call
  /// it before the step() of the current frame): p' = A p + t, v' = A v, P' = T P T^T, box size
  /// scaled by sqrt|det A| (pedtrack/geometry/camera_motion.hpp). Throws InvalidArgument, leaving
  /// the tracker unchanged, unless `affine` is finite with an invertible A.
  void apply_camera_motion(const Affine& affine) {
    validate_camera_motion(affine);
    for (auto& track : tracks_) {
      track.state = transform_state(track.state, affine);
      track.size = transform_size(track.size, affine);
      track.last_box = transform_box(track.last_box, affine);
    }
  }

  /// Ground-plane tracks (frames with positions) are placed in the image by `plane` for the
  /// occlusion model (OcclusionConfig): the predicted ground position is the foot point of a box
  /// of the track's filtered size. Without it (or where the position does not map to the image)
  /// a ground track's image box is the last detection that updated it. Kept by reset().
  void use_image_projection(const GroundPlane& plane) { image_projection_ = plane; }

  /// A versioned binary checkpoint of everything that changes what later steps return: the
  /// config, the tracks, the counters, the detector model, the detection map and the image
  /// projection (the format: pedtrack/io/checkpoint.hpp). load_state() of it steps bit for bit as
  /// this tracker does.
  std::string save_state() const { return CheckpointAccess::save_tracker(*this); }

  /// The tracker a save_state() checkpoint holds. A truncated, corrupt, foreign or other-version
  /// blob, or one whose values no tracker could hold, throws InvalidArgument naming the field,
  /// its byte offset and what was expected against what was found.
  static Tracker load_state(std::string_view bytes) {
    return CheckpointAccess::load_tracker<Tracker>(bytes);
  }

  /// Processes one frame (call it for every frame, also with no detections). A rejected frame
  /// (InvalidArgument) leaves the tracker exactly as it was, and so does a step cancelled by
  /// `interrupt` (its check's exception is rethrown).
  FrameResult step(const FrameView& f, const Interrupt& interrupt = Interrupt{}) {
    FrameResult result;
    step(f, interrupt, result);
    return result;
  }

  /// step() into `out`, whose storage is reused (a caller stepping many frames keeps one
  /// FrameResult, or a pool of them, and allocates nothing once their arrays are large enough).
  /// Every field of `out` is overwritten; when step throws, `out` is unspecified (the tracker is
  /// as it was).
  void step(const FrameView& f, const Interrupt& interrupt, FrameResult& out) {
    validate_frame(f, embedding_dim_, last_timestamp_);
    check_detection_count(f, config_.detection);
    const double t = f.timestamp ? *f.timestamp
                                 : (last_timestamp_ ? *last_timestamp_ + config_.default_dt : 0.0);
    const double dt = last_timestamp_ ? t - *last_timestamp_ : 0.0;
    check_frame_time(t, dt);
    out.births.clear();
    out.deaths.clear();
    // A step that throws leaves the tracker as it was, cancelled or refused (e.g. a prediction
    // whose innovation covariance is not positive definite, found in gating).
    // What the steps before the last poll change is the prediction (PredictUndo records it),
    // the detector model's score window (the frame's scores, added to rank them) and the
    // embedding dimension; all are restored when a poll cancels. The rest of the detector model,
    // the detection map and the rest of every track change only after the last poll.
    undo_.start();
    const Eigen::Index embedding_dim = embedding_dim_;
    try {
      advance(f, t, dt, interrupt.active() ? &interrupt : nullptr, out);
    } catch (...) {
      undo_predict();
      if (undo_.ranked) detector_.undo_rank_frame();
      undo_.ranked = false;
      embedding_dim_ = embedding_dim;
      throw;
    }
    undo_.ranked = false;
    undo_.recording = false;
  }

  /// One camera's part of a fused frame (step_views; pedtrack/runtime/fusion.hpp).
  struct ViewInput {
    FrameView frame;                  ///< that camera's ground positions and covariances
    DetectorModel* detector;          ///< that camera's detector model (used with learning)
    double clutter_factor = 1.0;      ///< kappa_c: that camera's clutter density / the tracker's
  };

  /// One frame seen by several cameras: one prediction to the frame's time, then one JIPDA
  /// update per camera in the given order (the sequential multi-sensor update, derived in
  /// pedtrack/runtime/fusion.hpp), each with that camera's measurements, its detector model (swapped in
  /// for the update: its score ranks, P_D, clutter and birth rates), its clutter density
  /// lambda_bar kappa_c, and per-track detection factors `detect_factors(c, tracks())` (a
  /// const VectorXd* of one factor per track, or nullptr for 1: field of view and occlusion in
  /// that camera), then that camera's births and deletions. A track's hit (and so its miss
  /// count) is recorded once per frame: a hit in any camera. `detections[c]` gets (track id,
  /// row of camera c's frame) of every track that camera c's measurements updated. Needs JIPDA
  /// with ground positions in every non-empty frame, and neither the tracker's own occlusion
  /// model, static map nor clutter map (the caller models each camera). Frames are validated
  /// first; a step that throws after that leaves the tracker in an unspecified state (FusedTracker
  /// keeps a copy and restores it).
  template <class DetectFactors>
  void step_views(const std::vector<ViewInput>& views, std::optional<double> timestamp,
                  DetectFactors&& detect_factors, FrameResult& out,
                  std::vector<std::vector<std::pair<std::int64_t, Eigen::Index>>>& detections) {
    PEDTRACK_CHECK(config_.method == Method::kJipda, "fused cameras need method = jipda");
    PEDTRACK_CHECK(!config_.occlusion.enabled && !config_.occlusion.static_map &&
                       !clutter_map_on(),
                   "step_views models occlusion per camera: the tracker's own occlusion, static "
                   "map and clutter map must be off");
    for (std::size_t c = 0; c < views.size(); ++c) {
      const FrameView& f = views[c].frame;
      try {
        validate_frame(f, embedding_dim_, last_timestamp_);
        check_detection_count(f, config_.detection);
        PEDTRACK_CHECK(f.boxes.rows() == 0 || f.positions.cols() == 2,
                       "a camera's frame needs ground positions (N, 2)");
        PEDTRACK_CHECK(std::isfinite(views[c].clutter_factor) && views[c].clutter_factor > 0.0,
                       "clutter_factor must be positive and finite, got ",
                       views[c].clutter_factor);
        PEDTRACK_CHECK(!learning_ || views[c].detector != nullptr,
                       "a detector model per camera is needed with learning");
      } catch (const InvalidArgument& e) {
        throw InvalidArgument(detail::concat("camera ", c, ": ", e.what()));
      }
    }
    if (timestamp)
      PEDTRACK_CHECK(std::isfinite(*timestamp) && (!last_timestamp_ || *timestamp >= *last_timestamp_),
                     "timestamp must be finite and not decrease, got ", *timestamp);
    const double t = timestamp ? *timestamp
                               : (last_timestamp_ ? *last_timestamp_ + config_.default_dt : 0.0);
    const double dt = last_timestamp_ ? t - *last_timestamp_ : 0.0;
    check_frame_time(t, dt);
    out.births.clear();
    out.deaths.clear();
    detections.assign(views.size(), {});
    undo_.recording = false;
    predict(dt, out.deaths);
    hit_ids_.clear();
    int used = 0;
    for (std::size_t c = 0; c < views.size(); ++c) {
      const FrameView& f = views[c].frame;
      if (learning_) std::swap(detector_, *views[c].detector);
      struct SwapBack {  // the camera's model goes back to the caller also when a step throws
        Tracker* self;
        DetectorModel* other;
        ~SwapBack() {
          if (other != nullptr) std::swap(self->detector_, *other);
        }
      } swap_back{this, learning_ ? views[c].detector : nullptr};
      if (f.embeddings.cols() > 0) embedding_dim_ = f.embeddings.cols();
      measurements_.assign(f, config_.detection.score_threshold, config_.measurement.anchor);
      used += static_cast<int>(measurements_.size());
      if (learning_) detector_.rank_frame(measurements_.scores, ranks_);
      for (auto& track : tracks_) track.detection = -1;
      gate(nullptr);
      const VectorXd* factors = detect_factors(c, static_cast<const std::vector<Track>&>(tracks_));
      PEDTRACK_CHECK(factors == nullptr ||
                         factors->size() == static_cast<Eigen::Index>(tracks_.size()),
                     "camera ", c, ": detect_factors must give one factor per track");
      view_clutter_.setConstant(measurements_.size(), views[c].clutter_factor);
      const VectorXd* clutter = &view_clutter_;
      associate(nullptr, factors, clutter);
      const Association& association = association_;
      for (std::size_t j = 0; j < tracks_.size(); ++j) {
        Track& track = tracks_[j];
        if (update_track(track, kinematic_innovations_[j], size_innovations_[j], measurements_,
                         association, static_cast<Eigen::Index>(j), model_, memory_, f))
          hit_ids_.push_back(track.id);
        lifecycle_.confirm(track);
      }
      const double expected_targets = learn_expected_targets(association, factors);
      lifecycle(association, f, out, clutter);
      if (learning_)
        detector_.learn({ranks_.view(), association.measurement_unassigned, expected_targets,
                         clutter});
      for (const Track& track : tracks_)
        if (track.detection >= 0) detections[c].emplace_back(track.id, track.detection);
    }
    std::sort(hit_ids_.begin(), hit_ids_.end());
    for (Track& track : tracks_) {
      const bool born = std::find(out.births.begin(), out.births.end(), track.id) !=
                        out.births.end();
      if (born) continue;  // a newborn track starts with its first hit counted (initiate)
      LifecycleRules::record(track, std::binary_search(hit_ids_.begin(), hit_ids_.end(), track.id));
    }
    report(association_, t, /*has_positions=*/true, out);
    out.used_detections = used;
    last_timestamp_ = t;
    ++frame_;
  }

 private:
  friend struct CheckpointAccess;  // pedtrack/io/checkpoint.hpp: save_state, load_state

  /// The step of a validated frame at time t, dt after the previous one, into `result` (births
  /// and deaths empty).
  void advance(const FrameView& f, double t, double dt, const Interrupt* interrupt,
               FrameResult& result) {
    if (f.embeddings.cols() > 0) embedding_dim_ = f.embeddings.cols();
    measurements_.assign(f, config_.detection.score_threshold, config_.measurement.anchor);
    if (learning_) {
      detector_.rank_frame(measurements_.scores, ranks_);  // adds the scores (undone if cancelled)
      undo_.ranked = true;
    }

    predict(dt, result.deaths);
    gate(interrupt);
    const VectorXd* detect_factors = occlusion(f.positions.cols() > 0);
    const VectorXd* clutter_factors = clutter_map_factors();
    associate(interrupt, detect_factors, clutter_factors);
    const Association& association = association_;
    if (interrupt != nullptr) interrupt->check_now();  // the last point a step can be cancelled
    learn_map(association);
    update(association, f);
    const double expected_targets = learn_expected_targets(association, detect_factors);
    learn_clutter_map(association, clutter_factors);
    lifecycle(association, f, result, clutter_factors);
    if (learning_)
      detector_.learn({ranks_.view(), association.measurement_unassigned, expected_targets,
                       clutter_factors});
    report(association, t, f.positions.cols() > 0, result);
    last_timestamp_ = t;
    ++frame_;
  }

  /// This frame's association (JIPDA or GNN) into association_, from the gating's d^2, with
  /// per-track detection factors and per-measurement clutter factors (either may be nullptr).
  void associate(const Interrupt* interrupt, const VectorXd* detect_factors,
                 const VectorXd* clutter_factors) {
    std::visit(
        [&](const auto& associator) {
          associator(tracks_, kinematic_innovations_, d2(), use_pairs_ ? &d2_pairs_ : nullptr,
                     measurements_, learning_ ? &detector_ : nullptr, ranks_.view(),
                     measurements_.has_covariances() ? &pair_log_det_ : nullptr, interrupt,
                     detect_factors, clutter_factors, association_);
        },
        associator_);
  }

  static const TrackerConfig& validated(const TrackerConfig& config) {
    config.validate();
    return config;
  }

  /// Every track (and its existence) to the current time; the tracks the motion model cannot
  /// carry over dt (TimeGapRule) end, their ids appended to `ended`.
  void predict(double dt, std::vector<std::int64_t>& ended) {
    std::size_t kept = 0;
    for (std::size_t j = 0; j < tracks_.size(); ++j) {
      Track& track = tracks_[j];
      if (undo_.recording)
        undo_.fields.push_back({track.state, track.size, track.existence, track.detection});
      model_.predict(track, dt);
      lifecycle_.predict(track);
      track.detection = -1;
      if (!gap_rule_.carries(track)) {
        ended.push_back(track.id);
        if (undo_.recording) {
          undo_.ended.push_back(std::move(track));
          undo_.ended_at.push_back(j);
        }
        continue;
      }
      if (kept != j) tracks_[kept] = std::move(track);
      ++kept;
    }
    tracks_.resize(kept);
    undo_.predicted = undo_.recording;
  }

  /// The tracks as they were before predict() of a cancelled step: the ended ones back at their
  /// places, every track's predicted fields restored (the same values bit for bit).
  void undo_predict() {
    undo_.recording = false;
    if (!undo_.predicted) return;  // cancelled before predict(): the tracks did not change
    const std::size_t total = tracks_.size() + undo_.ended.size();
    PEDTRACK_ASSERT(undo_.fields.size() == total);
    undo_.restored.clear();
    undo_.restored.reserve(total);
    std::size_t kept = 0, gone = 0;
    for (std::size_t j = 0; j < total; ++j) {
      if (gone < undo_.ended_at.size() && undo_.ended_at[gone] == j) {
        undo_.restored.push_back(std::move(undo_.ended[gone++]));
      } else {
        undo_.restored.push_back(std::move(tracks_[kept++]));
      }
      Track& track = undo_.restored.back();
      const PredictUndo::Fields& before = undo_.fields[j];
      track.state = before.state;
      track.size = before.size;
      track.existence = before.existence;
      track.detection = before.detection;
    }
    tracks_.swap(undo_.restored);
  }

  /// Innovation statistics of every track and the squared distances to every measurement.
  void gate(const Interrupt* interrupt) {
    // No log|S_j|: JIPDA's likelihoods take |S_j|^{1/2} (pedtrack/association/likelihood.hpp),
    // GNN's costs are distances.
    kinematic_innovations_.resize(tracks_.size());
    size_innovations_.resize(tracks_.size());
    for (std::size_t j = 0; j < tracks_.size(); ++j)
      model_.innovate_into(tracks_[j], /*position_log_det=*/false, kinematic_innovations_[j],
                           size_innovations_[j]);
    // Sparse gating (pedtrack/association/sparse_gating.hpp) wherever d^2 outside the gate is never
    // read: the same gate decisions and in-gate values, +inf for the pairs left out.
    const std::optional<double> gate = sparse_gate();
    use_pairs_ = false;
    if (measurements_.has_covariances()) {  // S_ij = H P_j H^T + R_i per pair
      if (gate) {
        sparse_pairwise_gating(tracks_, model_.h(), measurements_, *gate, d2_, pair_log_det_,
                               sweep_);
      } else {
        pairwise_gating(tracks_, model_.h(), measurements_, d2_, pair_log_det_);
      }
    } else if (gate) {
      // JIPDA, and GNN when pairs outside the gate are forbidden, read the pairs inside the
      // gate only: no T x n matrix.
      sparse_gate_pairs(kinematic_innovations_, measurements_.z, *gate, d2_pairs_, sweep_,
                        interrupt);
      d2_buffer_.shape(0, 0);
      use_pairs_ = true;
    } else {
      const RowMatrixXd dense =
          squared_mahalanobis_matrix(kinematic_innovations_, measurements_.z, interrupt);
      d2_buffer_.shape(dense.rows(), dense.cols()) = dense;
    }
  }

  /// This frame's d^2 (T x n): pair-wise with per-measurement noise, else the reused buffer.
  Eigen::Map<const RowMatrixXd> d2() const {
    if (measurements_.has_covariances()) return {d2_.data(), d2_.rows(), d2_.cols()};
    return d2_buffer_.view();
  }

  /// The gate gamma when the associator reads d^2 only inside it (JIPDA: g_ij = 0 outside; GNN
  /// when it gates kinematically), none when it needs d^2 everywhere (GNN with appearance and no
  /// kinematic gate).
  std::optional<double> sparse_gate() const {
    if (const auto* jipda = std::get_if<JipdaAssociator>(&associator_)) return jipda->gate();
    const auto& gnn = std::get<GnnAssociator>(associator_);
    if (config_.gnn.kinematic_gate || !measurements_.has_embeddings()) return gnn.gate();
    return std::nullopt;
  }

  void update(const Association& association, const FrameView& f) {
    for (std::size_t j = 0; j < tracks_.size(); ++j) {
      Track& track = tracks_[j];
      const bool hit = update_track(track, kinematic_innovations_[j], size_innovations_[j],
                                    measurements_, association, static_cast<Eigen::Index>(j),
                                    model_, memory_, f);
      LifecycleRules::record(track, hit);
      lifecycle_.confirm(track);
    }
  }

  /// P_G sum_j f_j r_j^+ over the tracks of the association (f_j = 1 without occlusion): the
  /// expected detectable targets in units of the base P_D. E[detections of track j] =
  /// P_D f_j P_G r_j, so D / (P_G sum_j f_j r_j^+) estimates the base P_D
  /// (pedtrack/learning/detector_model.hpp, step 4).
  double learn_expected_targets(const Association& association,
                                const VectorXd* detect_factors) const {
    if (!learning_) return 0.0;
    if (detect_factors == nullptr) return config_.jipda.p_gate * association.existence.sum();
    return config_.jipda.p_gate * association.existence.dot(*detect_factors);
  }

  /// f_j of every predicted track (pedtrack/learning/occlusion.hpp), times m(c_j) with the static
  /// map (pedtrack/learning/detection_map.hpp), or nullptr when both are off (or the method is
  /// GNN).
  const VectorXd* occlusion(bool has_positions) {
    const OcclusionConfig& oc = config_.occlusion;
    if (!(oc.enabled || oc.static_map) || config_.method != Method::kJipda) return nullptr;
    const auto t = static_cast<Eigen::Index>(tracks_.size());
    occlusion_boxes_.resize(t, 4);
    occlusion_existence_.resize(t);
    for (Eigen::Index j = 0; j < t; ++j) {
      const Track& track = tracks_[static_cast<std::size_t>(j)];
      occlusion_boxes_.row(j) = predicted_box(track, has_positions);
      occlusion_existence_(j) = track.existence;
    }
    if (oc.enabled) {
      visibility_factors_ = occlusion_detect_factors(occlusion_boxes_, occlusion_existence_, oc);
    } else {
      visibility_factors_.setOnes(t);
    }
    detect_factors_ = visibility_factors_;
    if (oc.static_map) {
      for (Eigen::Index j = 0; j < t; ++j) {
        const auto centre = box_centre(j);
        if (centre) detect_factors_(j) *= map_.share_at(centre->first, centre->second);
      }
    }
    return &detect_factors_;
  }

  /// Centre of occlusion_boxes_ row j, none when it is not finite.
  std::optional<std::pair<double, double>> box_centre(Eigen::Index j) const {
    const double x = 0.5 * (occlusion_boxes_(j, box::kX1) + occlusion_boxes_(j, box::kX2));
    const double y = 0.5 * (occlusion_boxes_(j, box::kY1) + occlusion_boxes_(j, box::kY2));
    if (!std::isfinite(x) || !std::isfinite(y)) return std::nullopt;
    return std::make_pair(x, y);
  }

  /// Adds this frame to the static map (detection_map.hpp): per track, d_j = r_j^+ (1 -
  /// beta_0j) and e_j = P_D f_j P_G r_j^+ in the cell of its predicted box centre, P_D the base
  /// rate this frame used. Runs after the last cancellation point.
  void learn_map(const Association& association) {
    if (!config_.occlusion.static_map || config_.method != Method::kJipda) return;
    const double p_detect = learning_ ? detector_.p_detect() : config_.jipda.p_detect;
    for (Eigen::Index j = 0; j < association.existence.size(); ++j) {
      const auto centre = box_centre(j);
      if (!centre) continue;
      const double r = association.existence(j);
      map_.add(map_.cell_of(centre->first, centre->second),
               std::max(0.0, r * (1.0 - association.missed(j))),
               p_detect * visibility_factors_(j) * config_.jipda.p_gate * r);
    }
    map_.next_frame();
  }

  /// The image box of a predicted track (see use_image_projection()).
  Eigen::RowVector4d predicted_box(const Track& track, bool has_positions) const {
    const Vector<2> point(track.state.mean(state::kX), track.state.mean(state::kY));
    if (!has_positions) return box_from_anchor(point, track.size.mean, config_.measurement.anchor);
    if (image_projection_ && point.allFinite()) {
      try {
        const Vector<2> foot = image_projection_->to_image(point);
        if (foot.allFinite()) return box_from_anchor(foot, track.size.mean, Anchor::kFoot);
      } catch (const InvalidArgument&) {
        // behind the camera or at infinity: fall back on the last detection's box
      }
    }
    return track.last_box;
  }

  /// kappa_i of this frame's measurements (pedtrack/learning/clutter_map.hpp), read before the
  /// association from the frames before; nullptr when the map is off (or the method is GNN).
  const VectorXd* clutter_map_factors() {
    if (!clutter_map_on()) return nullptr;
    const double global = detector_.clutter_count() / config_.surveillance_area;
    clutter_ratios_.resize(measurements_.size());
    clutter_factors_.resize(measurements_.size());
    for (Eigen::Index i = 0; i < measurements_.size(); ++i) {
      clutter_ratios_(i) =
          clutter_map_.map_ratio_at(measurements_.z(i, 0), measurements_.z(i, 1), global);
      clutter_factors_(i) = clutter_map_.factor_of_ratio(clutter_ratios_(i));
    }
    return &clutter_factors_;
  }
  bool clutter_map_on() const {
    return learning_ && config_.learning.clutter_map && config_.method == Method::kJipda;
  }

  /// Adds this frame's clutter masses c_i = u_i (1 - q_i) to the clutter map (the E-step of
  /// pedtrack/learning/detector_model.hpp with the rates this frame used). Runs after the last
  /// cancellation point, before the detector model learns the frame.
  void learn_clutter_map(const Association& association, const VectorXd* clutter_factors) {
    if (clutter_factors == nullptr) return;
    clutter_mass_.resize(measurements_.size());
    for (Eigen::Index i = 0; i < measurements_.size(); ++i) {
      const double un = std::clamp(association.measurement_unassigned(i), 0.0, 1.0);
      const double q = detector_.new_target_probability(ranks_(i), (*clutter_factors)(i));
      clutter_mass_(i) = un * (1.0 - q);
    }
    clutter_map_.learn_frame(measurements_.z, clutter_mass_, clutter_ratios_);
  }

  /// Births from the unassigned measurements, then deletions.
  void lifecycle(const Association& association, const FrameView& f, FrameResult& result,
                 const VectorXd* clutter_factors) {
    for (Eigen::Index k = 0; k < measurements_.size(); ++k) {
      if (!lifecycle_.should_birth(association.measurement_unassigned(k))) continue;
      Track track = model_.initiate(measurements_, k);
      track.id = next_id_++;
      const auto row = measurements_.rows[static_cast<std::size_t>(k)];
      track.last_box = f.boxes.row(row);
      track.detection = row;
      if (learning_ && config_.learning.score_evidence) {
        lifecycle_.initiate(track, clutter_factors != nullptr
                                       ? detector_.new_target_probability(
                                             ranks_(k), (*clutter_factors)(k))
                                       : detector_.new_target_probability(ranks_(k)));
      } else {
        lifecycle_.initiate(track);
      }
      if (measurements_.has_embeddings())
        track.appearance.remember(measurements_.embeddings.row(k), memory_);

      result.births.push_back(track.id);
      tracks_.push_back(std::move(track));
    }
    duplicates_.find(tracks_, duplicate_);
    std::size_t kept = 0;
    for (std::size_t j = 0; j < tracks_.size(); ++j) {
      if (duplicate_[j] || lifecycle_.should_delete(tracks_[j])) {
        result.deaths.push_back(tracks_[j].id);
      } else {
        if (kept != j) tracks_[kept] = std::move(tracks_[j]);
        ++kept;
      }
    }
    tracks_.resize(kept);
  }

  void report(const Association& association, double t, bool has_positions,
              FrameResult& result) const {
    result.frame = frame_;
    result.timestamp = t;
    result.used_detections = static_cast<int>(measurements_.size());
    result.cluster_sizes = association.cluster_sizes;
    result.approximated_clusters = association.approximated_clusters;
    result.hypothesis_nodes = association.hypothesis_nodes;
    const auto k = static_cast<Eigen::Index>(tracks_.size());
    result.ids.resize(tracks_.size());
    result.boxes.resize(k, 4);
    result.velocities.resize(k, 2);
    result.positions.resize(k, 2);
    result.existence.resize(k);
    result.hits.resize(tracks_.size());
    result.misses.resize(tracks_.size());
    result.confirmed.resize(tracks_.size());
    result.detection.resize(tracks_.size());
    for (Eigen::Index j = 0; j < k; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const Track& track = tracks_[u];
      result.ids[u] = track.id;
      const Vector<2> point(track.state.mean(state::kX), track.state.mean(state::kY));
      // With external positions (e.g. ground-plane metres) the state cannot place the image box:
      // report the last associated detection's box.
      // (fixed-size blocks: a dynamic row copy is a call of memcpy, see Measurements::assign)
      result.boxes.block<1, 4>(j, 0) =
          has_positions ? track.last_box
                        : box_from_anchor(point, track.size.mean, config_.measurement.anchor);
      result.velocities(j, 0) = track.state.mean(state::kVx);
      result.velocities(j, 1) = track.state.mean(state::kVy);
      result.positions(j, 0) = point(0);
      result.positions(j, 1) = point(1);
      result.existence(j) = track.existence;
      result.hits[u] = track.hits;
      result.misses[u] = track.misses;
      result.confirmed[u] = track.confirmed ? 1 : 0;
      result.detection[u] = track.detection;
    }
  }

  TrackerConfig config_;
  TrackModel model_;
  Associator associator_;
  LifecycleRules lifecycle_;
  TimeGapRule gap_rule_;
  MemoryRules memory_;
  bool learning_;
  DetectorModel detector_;
  VectorBuffer ranks_;  ///< score ranks u_i of this frame's measurements (learning only)
  std::vector<Track> tracks_;
  std::int64_t next_id_ = 1;
  std::int64_t frame_ = 0;
  std::optional<double> last_timestamp_;
  Eigen::Index embedding_dim_ = 0;
  // Per-frame scratch, kept to avoid reallocating every frame.
  Measurements measurements_;
  std::vector<Innovation<kStateDim, kMeasurementDim>> kinematic_innovations_;
  std::vector<Innovation<2, 2>> size_innovations_;
  RowMatrixXd d2_;            ///< d^2 with per-measurement noise
  MatrixBuffer d2_buffer_;    ///< d^2 otherwise (storage kept between frames)
  RowMatrixXd pair_log_det_;  ///< log|S_ij| with per-measurement noise
  GateSweep sweep_;           ///< measurements sorted for sparse gating
  SparseRows d2_pairs_;       ///< d^2 of the pairs inside the gate (JIPDA, gated GNN)
  bool use_pairs_ = false;    ///< this frame's d^2 is d2_pairs_
  Association association_;  ///< this frame's association
  /// What predict() changed in a cancellable step (recording only then): every track's predicted
  /// fields as they were, and the tracks it ended (moved out, with their index), so that a
  /// cancelled step puts them back instead of copying every track before each step.
  struct PredictUndo {
    struct Fields {
      StateGaussian state;
      Gaussian<2> size;
      double existence;
      std::int64_t detection;
    };
    bool recording = false;  ///< this step is cancellable: predict() records
    bool predicted = false;  ///< predict() ran in this step (it does not throw)
    bool ranked = false;     ///< the detector model added this step's scores (rank_frame)
    std::vector<Fields> fields;
    std::vector<Track> ended, restored;
    std::vector<std::size_t> ended_at;
    /// A cancellable step begins (storage kept between steps).
    void start() {
      recording = true;
      predicted = false;
      ranked = false;
      fields.clear();
      ended.clear();
      ended_at.clear();
    }
  };
  PredictUndo undo_;
  std::optional<GroundPlane> image_projection_;  ///< ground -> image, for the occlusion model
  RowMatrixXd occlusion_boxes_;   ///< predicted image boxes (occlusion model)
  VectorXd occlusion_existence_;  ///< predicted existence of each track (occlusion model)
  VectorXd visibility_factors_;   ///< f(v_j) of this frame (1 without the occlusion model)
  VectorXd detect_factors_;       ///< f_j m(c_j) of this frame (occlusion model, static map)
  DetectionMap map_;              ///< learned detection shares of image cells (static map)
  ClutterMap clutter_map_;        ///< learned clutter density factors (learning.clutter_map)
  DuplicateTracks duplicates_;    ///< the duplicate-track rule (jipda.duplicate_test)
  std::vector<char> duplicate_;   ///< this frame's tracks that the rule ends
  VectorXd clutter_ratios_;       ///< k_i of this frame's measurements (clutter map)
  VectorXd clutter_factors_;      ///< kappa_i of this frame's measurements (clutter map)
  VectorXd clutter_mass_;         ///< c_i of this frame's measurements (clutter map)
  VectorXd view_clutter_;         ///< kappa_c of one camera's measurements (step_views)
  std::vector<std::int64_t> hit_ids_;  ///< tracks a camera's measurements updated (step_views)
};

}  // namespace pedtrack
