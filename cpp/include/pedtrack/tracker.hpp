#pragma once
// The Tracker: composes predict, gate, associate (exact JIPDA or GNN), update, initiate and
// delete for one frame at a time. Each algorithm lives in its own header and is usable alone.
//
// Per frame (JIPDA, the paper's Sec. V):
//   1. keep detections with score >= t; measurement z_i = box anchor (or the given position)
//   2. predict every track: x, P by the CV model; existence r_j <- P_S r_j
//   3. innovate once per track (S factored once); gate d^2_ij <= gamma = chi2^-1(P_G, 2)
//   4. likelihood g_ij = N(z_i; z^_j, S_j) / P_G inside the gate, 0 outside
//   5. jipda_association -> beta_ij, beta_0j, posterior existence r_j
//   6. PDA update of state and box size with the betas
//   7. birth: a measurement starts a track (existence w_init, zero velocity, inflated
//      covariance) when 1 - sum_j P(H^j, H_i^j | Z) > birth threshold. We use the joint
//      P(H^j, H_i^j | Z) = r_j beta_ij rather than beta_ij alone: beta_ij is conditioned on track
//      j existing, so a likely-dead track would otherwise suppress a birth; the joint is the
//      probability that measurement i came from track j, and one minus the sum over j is the
//      probability that it came from clutter or a new target.
//   8. confirm when r_j > w_confirm (sticky); delete when r_j < w_delete
// With embeddings (JIPDA, pedtrack/appearance.hpp): step 4 multiplies g_ij by the appearance
// likelihood ratio rho(s_ij) = p(s_ij | kappa_same) / p(s_ij | kappa_other) of the cosine
// similarity s_ij of detection i's embedding and track j's memory e_j (in logs: log g_ij +
// log rho(s_ij), exponentiated once); after step 5 the memory takes the beta-weighted update
// e_j <- normalise((1 - (1 - m) B_j) e_j + (1 - m) sum_i beta_ij e_i), B_j = sum_i beta_ij; a
// newborn track's memory is its detection's embedding. kappa_same = kappa_other (the default)
// leaves every likelihood, and so the output, exactly as without embeddings.
//
// Moving camera (pedtrack/camera_motion.hpp): apply_camera_motion([A | t]) before step() maps
// every track from the previous frame's image coordinates to the current one's: p' = A p + t,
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
// before anything changes.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "pedtrack/appearance.hpp"
#include "pedtrack/assignment.hpp"
#include "pedtrack/camera_motion.hpp"
#include "pedtrack/config.hpp"
#include "pedtrack/frame.hpp"
#include "pedtrack/gating.hpp"
#include "pedtrack/jipda.hpp"
#include "pedtrack/kalman.hpp"
#include "pedtrack/motion.hpp"
#include "pedtrack/pda.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// One track's state.
struct Track {
  std::int64_t id = 0;
  StateGaussian state;       ///< kinematic [x, vx, y, vy]
  Gaussian<2> size;          ///< box (width, height)
  Eigen::RowVector4d last_box = Eigen::RowVector4d::Zero();  ///< last associated detection
  double existence = 1.0;    ///< JIPDA existence probability
  int hits = 0;
  int misses = 0;
  bool confirmed = false;
  std::int64_t detection = -1;
  Eigen::RowVectorXd embedding;  ///< moving average (unit norm), GNN; JIPDA appearance memory
  RowMatrixXd gallery;           ///< gallery_size x D ring buffer, GNN
  int gallery_count = 0;
  int gallery_head = 0;
};

class Tracker {
 public:
  explicit Tracker(const TrackerConfig& config = TrackerConfig{}) : config_(config) {
    config_.validate();
    gate_ = gate_threshold(config_.jipda.p_gate, kMeasurementDim);
    gnn_gate_ = gate_threshold(config_.gnn.p_gate, kMeasurementDim);
    h_ = position_measurement_matrix();
  }

  const TrackerConfig& config() const noexcept { return config_; }
  const std::vector<Track>& tracks() const noexcept { return tracks_; }
  std::int64_t frame() const noexcept { return frame_; }

  /// Forget every track, restart ids at 1 and the frame count at 0.
  void reset() {
    tracks_.clear();
    next_id_ = 1;
    frame_ = 0;
    last_timestamp_.reset();
    embedding_dim_ = 0;
  }

  /// Maps every track from the previous frame's image coordinates to the current frame's (call
  /// it before the step() of the current frame): p' = A p + t, v' = A v, P' = T P T^T, box size
  /// scaled by sqrt|det A| (pedtrack/camera_motion.hpp). Throws InvalidArgument, leaving the
  /// tracker unchanged, unless `affine` is finite with an invertible A.
  void apply_camera_motion(const Affine& affine) {
    validate_camera_motion(affine);
    for (auto& track : tracks_) {
      track.state = transform_state(track.state, affine);
      track.size = transform_size(track.size, affine);
      track.last_box = transform_box(track.last_box, affine);
    }
  }

  /// Processes one frame (call it for every frame, also with no detections).
  FrameResult step(const FrameView& f) {
    validate_frame(f, embedding_dim_, last_timestamp_);
    const double t = f.timestamp ? *f.timestamp
                                 : (last_timestamp_ ? *last_timestamp_ + config_.default_dt : 0.0);
    const double dt = last_timestamp_ ? t - *last_timestamp_ : 0.0;
    const bool has_embeddings = f.embeddings.cols() > 0;
    const bool has_positions = f.positions.cols() > 0;
    if (has_embeddings) embedding_dim_ = f.embeddings.cols();

    // Measurements: the kept detections, in input order.
    kept_.clear();
    for (Eigen::Index i = 0; i < f.boxes.rows(); ++i)
      if (f.scores(i) >= config_.detection.score_threshold) kept_.push_back(i);
    const auto n = static_cast<Eigen::Index>(kept_.size());
    z_.resize(n, kMeasurementDim);
    sizes_.resize(n, 2);
    for (Eigen::Index k = 0; k < n; ++k) {
      const auto i = kept_[k];
      z_.row(k) = has_positions ? Eigen::RowVector2d(f.positions.row(i))
                                : box_anchor(f.boxes.row(i), config_.measurement.anchor).transpose();
      sizes_.row(k) = box_size(f.boxes.row(i)).transpose();
    }

    FrameResult result;
    result.frame = frame_;
    result.timestamp = t;
    result.used_detections = static_cast<int>(n);

    for (auto& track : tracks_) predict_track(track, dt);
    innovations_.clear();
    size_innovations_.clear();
    for (const auto& track : tracks_) {
      innovations_.push_back(innovate<kStateDim, kMeasurementDim>(
          track.state, h_, measurement_noise(track)));
      size_innovations_.push_back(
          innovate<2, 2>(track.size, Matrix<2, 2>::Identity(), size_noise(track)));
    }

    if (config_.method == Method::kJipda) {
      step_jipda(f, result);
    } else {
      step_gnn(f, result);
    }

    for (const auto& track : tracks_) {
      if (track.existence < config_.existence.w_delete && config_.method == Method::kJipda)
        result.deaths.push_back(track.id);
    }
    if (config_.method == Method::kJipda) {
      tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                                   [&](const Track& tr) {
                                     return tr.existence < config_.existence.w_delete;
                                   }),
                    tracks_.end());
    }
    fill_tracks(result, has_positions);
    last_timestamp_ = t;
    ++frame_;
    return result;
  }

 private:
  /// Height used to scale noise: the filtered box height, floored so that a degenerate size
  /// estimate cannot make a covariance singular.
  static double box_height(const Track& track) {
    constexpr double kMinHeight = 1e-6;  // [position unit]; far below any real box
    return std::max(track.size.mean(1), kMinHeight);
  }

  double noise_scale(const Track& track) const {
    return config_.measurement.noise_scale == NoiseScale::kBoxHeight
               ? box_height(track)
               : 1.0;
  }

  Covariance<kMeasurementDim> measurement_noise(const Track& track) const {
    const double sr = config_.kinematic.sigma_r * noise_scale(track);
    const double sx = sr * config_.measurement.noise_x_ratio;
    Covariance<kMeasurementDim> r = Covariance<kMeasurementDim>::Zero();
    r(0, 0) = sx * sx;
    r(1, 1) = sr * sr;
    return r;
  }

  Covariance<2> size_noise(const Track& track) const {
    const double s = config_.size.sigma_r * box_height(track);
    return Covariance<2>::Identity() * (s * s);
  }

  void predict_track(Track& track, double dt) const {
    const double sq = config_.kinematic.sigma_q * noise_scale(track);
    track.state = predict<kStateDim>(track.state, cv_transition(dt), cv_process_noise(sq, dt));
    const double ss = config_.size.sigma_q * box_height(track);
    track.size = predict<2>(track.size, Matrix<2, 2>::Identity(),
                            Covariance<2>::Identity() * (ss * ss * dt));
    if (config_.method == Method::kJipda) track.existence *= config_.existence.p_survival;
    track.detection = -1;
  }

  Track new_track(Eigen::Index k, const FrameView& f) {
    Track track;
    track.id = next_id_++;
    track.size.mean = sizes_.row(k).transpose();
    const double ssr = config_.size.sigma_r * track.size.mean(1);
    track.size.covariance = Covariance<2>::Identity() * (ssr * ssr);
    const auto r = measurement_noise(track);
    track.state.mean.setZero();
    track.state.mean(state::kX) = z_(k, 0);
    track.state.mean(state::kY) = z_(k, 1);
    const double sv = config_.birth.velocity_sigma * noise_scale(track);
    track.state.covariance.setZero();
    track.state.covariance(state::kX, state::kX) = r(0, 0);
    track.state.covariance(state::kY, state::kY) = r(1, 1);
    track.state.covariance(state::kVx, state::kVx) = sv * sv;
    track.state.covariance(state::kVy, state::kVy) = sv * sv;
    track.last_box = f.boxes.row(kept_[k]);
    track.detection = kept_[k];
    track.hits = 1;
    track.existence = config_.method == Method::kJipda ? config_.existence.w_init
                                                       : std::numeric_limits<double>::quiet_NaN();
    if (config_.method == Method::kGnn) {
      track.confirmed = config_.gnn.confirm_hits <= 1;
      if (f.embeddings.cols() > 0) remember_embedding(track, f.embeddings.row(kept_[k]));
    }
    return track;
  }

  // ---- JIPDA ------------------------------------------------------------------------------------
  void step_jipda(const FrameView& f, FrameResult& result) {
    const auto t_count = static_cast<Eigen::Index>(tracks_.size());
    const auto n = z_.rows();
    likelihood_.setZero(t_count, n);
    existence_.resize(t_count);
    const double log_p_gate = std::log(config_.jipda.p_gate);
    const bool use_appearance = f.embeddings.cols() > 0;
    const AppearanceConfig& ac = config_.appearance;
    if (use_appearance) {
      unit_embeddings_.resize(n, f.embeddings.cols());
      for (Eigen::Index i = 0; i < n; ++i)
        unit_embeddings_.row(i) = f.embeddings.row(kept_[i]).normalized();
    }
    for (Eigen::Index j = 0; j < t_count; ++j) {
      existence_(j) = tracks_[j].existence;
      const bool has_memory = use_appearance && tracks_[j].embedding.size() > 0;
      for (Eigen::Index i = 0; i < n; ++i) {
        const double d2 = mahalanobis_squared(innovations_[j], Measurement(z_.row(i).transpose()));
        if (d2 <= gate_) {
          double log_g = log_likelihood_from_distance(innovations_[j], d2) - log_p_gate;
          if (has_memory) {
            const double s =
                std::clamp(tracks_[j].embedding.dot(unit_embeddings_.row(i)), -1.0, 1.0);
            log_g += appearance::detail::log_ratio_unchecked(s, ac.kappa_same, ac.kappa_other);
          }
          likelihood_(j, i) = std::exp(log_g);
        }
      }
    }
    JipdaAssociationOptions options;
    options.p_detect = config_.jipda.p_detect;
    options.p_gate = config_.jipda.p_gate;
    options.clutter_density = config_.jipda.clutter_count / config_.surveillance_area;
    options.max_exact_nodes = config_.jipda.max_exact_nodes;
    const JipdaAssociation assoc = jipda_association(likelihood_, existence_, options);
    result.cluster_sizes = assoc.cluster_sizes;
    result.approximated_clusters = assoc.approximated_clusters;
    result.hypothesis_nodes = assoc.hypothesis_nodes;

    for (Eigen::Index j = 0; j < t_count; ++j) {
      Track& track = tracks_[j];
      const auto beta = assoc.beta.row(j).tail(n);
      track.state = pda_update<kStateDim, kMeasurementDim>(track.state, innovations_[j], z_,
                                                           beta.transpose());
      track.size = pda_update<2, 2>(track.size, size_innovations_[j], sizes_, beta.transpose());
      track.existence = assoc.existence(j);
      if (use_appearance)
        appearance::update_memory(track.embedding, unit_embeddings_, beta.transpose(),
                                  ac.memory_momentum);
      Eigen::Index best = -1;
      double best_beta = assoc.beta(j, 0);
      for (Eigen::Index i = 0; i < n; ++i) {
        if (beta(i) > best_beta) {
          best_beta = beta(i);
          best = i;
        }
      }
      if (best >= 0) {
        track.detection = kept_[best];
        track.last_box = f.boxes.row(kept_[best]);
        ++track.hits;
        track.misses = 0;
      } else {
        ++track.misses;
      }
      if (track.existence > config_.existence.w_confirm) track.confirmed = true;
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      if (assoc.measurement_unassigned(i) > config_.jipda.birth_threshold) {
        tracks_.push_back(new_track(i, f));
        if (use_appearance) tracks_.back().embedding = unit_embeddings_.row(i);
        result.births.push_back(tracks_.back().id);
        if (tracks_.back().existence > config_.existence.w_confirm) tracks_.back().confirmed = true;
      }
    }
  }

  // ---- GNN --------------------------------------------------------------------------------------
  double appearance_distance(const Track& track, const Eigen::Ref<const Eigen::RowVectorXd>& e)
      const {
    if (config_.gnn.memory == EmbeddingMemory::kMovingAverage) {
      if (track.embedding.size() == 0) return std::numeric_limits<double>::infinity();
      return 1.0 - track.embedding.dot(e);
    }
    double best = std::numeric_limits<double>::infinity();
    for (int g = 0; g < track.gallery_count; ++g)
      best = std::min(best, 1.0 - track.gallery.row(g).dot(e));
    return best;
  }

  void remember_embedding(Track& track, const Eigen::Ref<const Eigen::RowVectorXd>& raw) const {
    const Eigen::RowVectorXd e = raw.normalized();
    if (config_.gnn.memory == EmbeddingMemory::kMovingAverage) {
      if (track.embedding.size() == 0) {
        track.embedding = e;
      } else {
        const double m = config_.gnn.ema_momentum;
        track.embedding = (m * track.embedding + (1.0 - m) * e).normalized();
      }
      return;
    }
    if (track.gallery.rows() == 0) track.gallery.resize(config_.gnn.gallery_size, e.size());
    track.gallery.row(track.gallery_head) = e;
    track.gallery_head = (track.gallery_head + 1) % config_.gnn.gallery_size;
    track.gallery_count = std::min(track.gallery_count + 1, config_.gnn.gallery_size);
  }

  void step_gnn(const FrameView& f, FrameResult& result) {
    const auto t_count = static_cast<Eigen::Index>(tracks_.size());
    const auto n = z_.rows();
    const bool has_embeddings = f.embeddings.cols() > 0;
    const GnnConfig& g = config_.gnn;
    const double w = has_embeddings ? g.appearance_weight : 0.0;
    const bool need_kinematics = w < 1.0 || g.kinematic_gate;
    constexpr double kForbidden = std::numeric_limits<double>::infinity();
    if (has_embeddings) {  // normalised once per frame, not once per pair
      unit_embeddings_.resize(n, f.embeddings.cols());
      for (Eigen::Index i = 0; i < n; ++i)
        unit_embeddings_.row(i) = f.embeddings.row(kept_[i]).normalized();
    }
    cost_.resize(t_count, n);
    for (Eigen::Index j = 0; j < t_count; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) {
        double cost = 0.0;
        bool allowed = true;
        if (need_kinematics) {
          const double d2 =
              mahalanobis_squared(innovations_[j], Measurement(z_.row(i).transpose()));
          // Outside the gate the kinematic cost exceeds 1; kinematic-only GNN always gates.
          if ((g.kinematic_gate || !has_embeddings) && d2 > gnn_gate_) allowed = false;
          cost += (1.0 - w) * d2 / gnn_gate_;
        }
        if (has_embeddings && w > 0.0) {
          const double a = appearance_distance(tracks_[j], unit_embeddings_.row(i));
          if (!(a <= g.max_appearance_distance)) allowed = false;
          cost += w * a;
        }
        if (!(cost <= g.max_cost)) allowed = false;
        cost_(j, i) = allowed ? cost : kForbidden;
      }
    }
    const Assignment assignment = solve_assignment(cost_);
    std::vector<bool> detection_used(static_cast<std::size_t>(n), false);
    for (Eigen::Index j = 0; j < t_count; ++j) {
      Track& track = tracks_[j];
      const int i = assignment.row_to_col[static_cast<std::size_t>(j)];
      if (i >= 0) {
        detection_used[static_cast<std::size_t>(i)] = true;
        const Measurement z = z_.row(i).transpose();
        track.state = update<kStateDim, kMeasurementDim>(track.state, innovations_[j], h_,
                                                         measurement_noise(track), z)
                          .posterior;
        track.size = update<2, 2>(track.size, size_innovations_[j], Matrix<2, 2>::Identity(),
                                  size_noise(track), Vector<2>(sizes_.row(i).transpose()))
                         .posterior;
        track.detection = kept_[i];
        track.last_box = f.boxes.row(kept_[i]);
        if (has_embeddings) remember_embedding(track, f.embeddings.row(kept_[i]));
        ++track.hits;
        track.misses = 0;
        if (track.hits >= g.confirm_hits) track.confirmed = true;
      } else {
        ++track.misses;
      }
    }
    std::vector<Track> survivors;
    survivors.reserve(tracks_.size() + static_cast<std::size_t>(n));
    for (auto& track : tracks_) {
      const int limit = track.confirmed ? g.max_misses : g.tentative_max_misses;
      if (track.misses >= limit) {
        result.deaths.push_back(track.id);
      } else {
        survivors.push_back(std::move(track));
      }
    }
    tracks_ = std::move(survivors);
    for (Eigen::Index i = 0; i < n; ++i) {
      if (detection_used[static_cast<std::size_t>(i)]) continue;
      tracks_.push_back(new_track(i, f));
      result.births.push_back(tracks_.back().id);
    }
  }

  void fill_tracks(FrameResult& result, bool has_positions) const {
    const auto k = static_cast<Eigen::Index>(tracks_.size());
    result.ids.resize(tracks_.size());
    result.boxes.resize(k, 4);
    result.velocities.resize(k, 2);
    result.existence.resize(k);
    result.hits.resize(tracks_.size());
    result.misses.resize(tracks_.size());
    result.confirmed.resize(tracks_.size());
    result.detection.resize(tracks_.size());
    for (Eigen::Index j = 0; j < k; ++j) {
      const Track& track = tracks_[static_cast<std::size_t>(j)];
      const auto u = static_cast<std::size_t>(j);
      result.ids[u] = track.id;
      const Vector<2> point(track.state.mean(state::kX), track.state.mean(state::kY));
      // With external positions (e.g. ground-plane metres) the state cannot place the image box:
      // report the last associated detection's box.
      result.boxes.row(j) = has_positions
                                ? track.last_box
                                : box_from_anchor(point, track.size.mean, config_.measurement.anchor);
      result.velocities(j, 0) = track.state.mean(state::kVx);
      result.velocities(j, 1) = track.state.mean(state::kVy);
      result.existence(j) = track.existence;
      result.hits[u] = track.hits;
      result.misses[u] = track.misses;
      result.confirmed[u] = track.confirmed ? 1 : 0;
      result.detection[u] = track.detection;
    }
  }

  TrackerConfig config_;
  double gate_ = 0.0;
  double gnn_gate_ = 0.0;
  MeasurementMatrix<kMeasurementDim, kStateDim> h_;
  std::vector<Track> tracks_;
  std::int64_t next_id_ = 1;
  std::int64_t frame_ = 0;
  std::optional<double> last_timestamp_;
  Eigen::Index embedding_dim_ = 0;
  // Per-frame scratch, kept to avoid reallocating every frame.
  std::vector<Eigen::Index> kept_;
  RowMatrixXd z_;
  RowMatrixXd sizes_;
  RowMatrixXd likelihood_;
  VectorXd existence_;
  RowMatrixXd cost_;
  RowMatrixXd unit_embeddings_;  ///< JIPDA: the kept detections' embeddings, unit norm
  std::vector<Innovation<kStateDim, kMeasurementDim>> innovations_;
  std::vector<Innovation<2, 2>> size_innovations_;
};

}  // namespace pedtrack
