#pragma once
// One track, the measurements of one frame, and the track model: how a track is predicted,
// innovated against the frame's measurements, updated and initiated.
//
// State. The kinematic state x = [x, vx, y, vy] of the tracked point (box centre or foot, or an
// external position) follows the constant-velocity model (pedtrack/filter/motion.hpp) with white
// acceleration noise sigma_q; the measurement is the point, z = H x + w, w ~ N(0, R),
// R = diag((rho sigma_r)^2, sigma_r^2) with rho = noise_x_ratio. The box size s = (w, h) is a
// random walk beside it: s_k = s_{k-1} + q, q ~ N(0, (size.sigma_q h)^2 dt I), measured with
// noise N(0, (size.sigma_r h)^2 I).
//
// Noise scale. With NoiseScale::kBoxHeight, sigma_q, sigma_r and the birth velocity sigma are
// multiples of the track's filtered box height h (floored at kMinHeight), so one S per track
// serves every measurement; with kFixed they are in the position unit (the paper: metres).
//
// Birth. A measurement z starts a track at x = [z_x, 0, z_y, 0] with P = diag(R_xx, sv^2, R_yy,
// sv^2), sv = birth.velocity_sigma (times h with kBoxHeight): the paper's zero initial velocity
// with an inflated covariance.

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <new>
#include <utility>
#include <vector>

#include "pedtrack/config.hpp"
#include "pedtrack/filter/kalman.hpp"
#include "pedtrack/filter/motion.hpp"
#include "pedtrack/frame.hpp"
#include "pedtrack/learning/embedding_memory.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// One track's state.
struct Track {
  std::int64_t id = 0;
  StateGaussian state;  ///< kinematic [x, vx, y, vy]
  Gaussian<2> size;     ///< box (width, height)
  Eigen::RowVector4d last_box = Eigen::RowVector4d::Zero();  ///< last associated detection
  double existence = 1.0;  ///< JIPDA existence probability (NaN: not modelled, GNN)
  int hits = 0;            ///< frames in which a detection updated the track
  int misses = 0;          ///< consecutive frames without one
  bool confirmed = false;
  std::int64_t detection = -1;  ///< input row that updated the track this frame, or -1
  AppearanceMemory appearance;  ///< embeddings seen (empty without embeddings)
};

/// The kept detections of one frame as measurements, in input order.
///
/// z, sizes and scores view storage of the Measurements that only grows (3 Eigen arrays would
/// be freed and allocated on every change of the detection count, most frames): assign() or
/// set() fills them; a copy gets its own storage.
struct Measurements {
  std::vector<Eigen::Index> rows;  ///< input row of each measurement
  /// n x 2 tracked points (box anchor, or the given position)
  Eigen::Map<const RowMatrixXd> z{nullptr, 0, kMeasurementDim};
  Eigen::Map<const RowMatrixXd> sizes{nullptr, 0, 2};  ///< n x 2 box (width, height)
  RowMatrixXd embeddings;  ///< n x D unit-norm embeddings, n x 0 without embeddings
  Eigen::Map<const VectorXd> scores{nullptr, 0};  ///< n detector scores
  /// n x 4 per-measurement noise R_i (row-major 2 x 2), n x 0 when the track model's R is used
  RowMatrixXd covariances;

  Measurements() = default;
  // The owning members are listed once, in the assignments; the constructors start empty and
  // assign.
  Measurements(const Measurements& o) { *this = o; }
  Measurements(Measurements&& o) noexcept { *this = std::move(o); }
  Measurements& operator=(const Measurements& o) {
    if (this == &o) return *this;
    rows = o.rows;
    embeddings = o.embeddings;
    covariances = o.covariances;
    storage_ = o.storage_;
    seat(o.size());
    return *this;
  }
  Measurements& operator=(Measurements&& o) noexcept {
    if (this == &o) return *this;
    const Eigen::Index n = o.size();
    rows = std::move(o.rows);
    embeddings = std::move(o.embeddings);
    covariances = std::move(o.covariances);
    storage_ = std::move(o.storage_);
    seat(n);
    o.seat(0);
    return *this;
  }

  /// n measurements given directly (tests, callers without a FrameView): points (n x 2),
  /// sizes (n x 2) and scores (n); rows, embeddings and covariances are left as they are.
  void set(const Eigen::Ref<const RowMatrixXd>& points, const Eigen::Ref<const RowMatrixXd>& box,
           const Eigen::Ref<const VectorXd>& detector_scores) {
    const Eigen::Index n = points.rows();
    PEDTRACK_CHECK(points.cols() == kMeasurementDim && box.rows() == n && box.cols() == 2 &&
                       detector_scores.size() == n,
                   "measurements need n x 2 points, n x 2 sizes and n scores, got ", n, " x ",
                   points.cols(), ", ", box.rows(), " x ", box.cols(), " and ",
                   detector_scores.size());
    resize_storage(n);
    writable_z() = points;
    writable_sizes() = box;
    writable_scores() = detector_scores;
  }

  Eigen::Index size() const noexcept { return z.rows(); }
  bool has_embeddings() const noexcept { return embeddings.cols() > 0; }
  bool has_covariances() const noexcept { return covariances.cols() > 0; }

  /// R_i of measurement k (has_covariances() only).
  Covariance<kMeasurementDim> covariance(Eigen::Index k) const {
    Covariance<kMeasurementDim> r;
    r << covariances(k, 0), covariances(k, 1), covariances(k, 2), covariances(k, 3);
    return r;
  }

  /// Fills from a validated frame: the detections scoring at least `score_threshold`; their
  /// anchor (or position) and size; their embeddings normalised once.
  void assign(const FrameView& f, double score_threshold, Anchor anchor) {
    rows.clear();
    for (Eigen::Index i = 0; i < f.boxes.rows(); ++i)
      if (f.scores(i) >= score_threshold) rows.push_back(i);
    const auto n = static_cast<Eigen::Index>(rows.size());
    const bool has_positions = f.positions.cols() > 0;
    resize_storage(n);
    auto points = writable_z();
    auto box_sizes = writable_sizes();
    auto detector_scores = writable_scores();
    for (Eigen::Index k = 0; k < n; ++k) {
      const auto i = rows[static_cast<std::size_t>(k)];
      detector_scores(k) = f.scores(i);
      // Fixed-size blocks: a row of a dynamic matrix is a dynamic-size copy, which GCC turns into
      // a call of memcpy (twice per measurement, with its size dispatch).
      points.block<1, kMeasurementDim>(k, 0) = has_positions
                                              ? Eigen::RowVector2d(f.positions.row(i))
                                              : box_anchor(f.boxes.row(i), anchor).transpose();
      box_sizes.block<1, 2>(k, 0) = box_size(f.boxes.row(i)).transpose();
    }
    const bool has_covariances = f.position_covariances.cols() > 0;
    covariances.resize(n, has_covariances ? 4 : 0);
    for (Eigen::Index k = 0; k < n && has_covariances; ++k)
      covariances.block<1, 4>(k, 0) =
          f.position_covariances.block<1, 4>(rows[static_cast<std::size_t>(k)], 0);
    embeddings.resize(n, f.embeddings.cols());
    if (f.embeddings.cols() > 0)
      for (Eigen::Index k = 0; k < n; ++k)
        embeddings.row(k) = f.embeddings.row(rows[static_cast<std::size_t>(k)]).normalized();
  }

 private:
  /// storage_ holds z (2 n values), then sizes (2 n), then scores (n): the offsets of sizes and
  /// scores, in multiples of n, and the values a measurement takes.
  static constexpr Eigen::Index kSizesAt = kMeasurementDim;
  static constexpr Eigen::Index kScoresAt = kSizesAt + 2;
  static constexpr Eigen::Index kValuesPerRow = kScoresAt + 1;
  void resize_storage(Eigen::Index n) {
    const auto needed = static_cast<std::size_t>(kValuesPerRow * n);
    if (storage_.size() < needed) storage_.resize(needed);
    seat(n);
  }
  /// Points the views at storage_ for n measurements.
  void seat(Eigen::Index n) {
    const double* p = storage_.data();
    new (&z) Eigen::Map<const RowMatrixXd>(p, n, kMeasurementDim);
    new (&sizes) Eigen::Map<const RowMatrixXd>(p + kSizesAt * n, n, 2);
    new (&scores) Eigen::Map<const VectorXd>(p + kScoresAt * n, n);
  }
  Eigen::Map<RowMatrixXd> writable_z() { return {storage_.data(), size(), kMeasurementDim}; }
  Eigen::Map<RowMatrixXd> writable_sizes() {
    return {storage_.data() + kSizesAt * size(), size(), 2};
  }
  Eigen::Map<VectorXd> writable_scores() {
    return {storage_.data() + kScoresAt * size(), size()};
  }
  std::vector<double> storage_;
};

/// A track's innovation statistics for the frame: kinematic and box size, each factored once.
struct TrackInnovation {
  Innovation<kStateDim, kMeasurementDim> kinematic;
  Innovation<2, 2> size;
};

/// The motion, measurement and birth models of a track (the kinematic, measurement, size and
/// birth sections of TrackerConfig).
class TrackModel {
 public:
  /// Floor of the box height used to scale noise [position unit]: far below any real box, it
  /// keeps a degenerate size estimate from making a covariance singular.
  static constexpr double kMinHeight = 1e-6;

  explicit TrackModel(const TrackerConfig& c)
      : kinematic_(c.kinematic), measurement_(c.measurement), size_(c.size), birth_(c.birth),
        h_(position_measurement_matrix()) {}

  const MeasurementMatrix<kMeasurementDim, kStateDim>& h() const noexcept { return h_; }

  /// Prediction over dt seconds of the state and the box size.
  void predict(Track& track, double dt) const {
    const double sq = kinematic_.sigma_q * noise_scale(track);
    cv_predict_into(track.state, dt, cv_process_noise(sq, dt), track.state);
    const double ss = size_.sigma_q * box_height(track);
    track.size = predict_identity<2>(track.size, Covariance<2>::Identity() * (ss * ss * dt));
  }

  /// Innovation statistics of the predicted track (throws InvalidArgument when S is not
  /// positive definite). The size's log|S| is left NaN: no likelihood reads it (the size enters
  /// only its own Kalman update). So is the position's with `position_log_det` false, for an
  /// associator that reads no likelihood (GNN's costs are distances).
  TrackInnovation innovate(const Track& track, bool position_log_det = true) const {
    TrackInnovation inn;
    innovate_into(track, position_log_det, inn.kinematic, inn.size);
    return inn;
  }
  /// innovate() into the two innovations (every field written; no copy of returned ones).
  void innovate_into(const Track& track, bool position_log_det,
                     Innovation<kStateDim, kMeasurementDim>& kinematic,
                     Innovation<2, 2>& size) const {
    position_innovate_into(track.state, measurement_noise(track), position_log_det, kinematic);
    innovate_identity_into<2>(track.size, size_noise(track), /*with_log_det=*/false, size);
  }

  /// R of the tracked point.
  Covariance<kMeasurementDim> measurement_noise(const Track& track) const {
    const double sr = kinematic_.sigma_r * noise_scale(track);
    const double sx = sr * measurement_.noise_x_ratio;
    Covariance<kMeasurementDim> r = Covariance<kMeasurementDim>::Zero();
    r(0, 0) = sx * sx;
    r(1, 1) = sr * sr;
    return r;
  }

  /// R of measurement k: its own covariance when the frame gave one, else measurement_noise().
  Covariance<kMeasurementDim> measurement_noise(const Track& track, const Measurements& m,
                                                Eigen::Index k) const {
    return m.has_covariances() ? m.covariance(k) : measurement_noise(track);
  }

  /// Measurement noise of a detected box size.
  Covariance<2> size_noise(const Track& track) const {
    const double s = size_.sigma_r * box_height(track);
    return Covariance<2>::Identity() * (s * s);
  }

  /// Kalman update with measurement k (state and size; Joseph form).
  void update_hard(Track& track, const Innovation<kStateDim, kMeasurementDim>& kinematic,
                   const Innovation<2, 2>& size, const Measurements& m, Eigen::Index k) const {
    const Measurement z = m.z.row(k).transpose();
    if (m.has_covariances()) {  // S_k = H P H^T + R_k: the innovation of this measurement
      const auto r = m.covariance(k);
      const auto own = pedtrack::innovate<kStateDim, kMeasurementDim>(track.state, h_, r);
      track.state = position_update(track.state, own, r, z);
    } else {
      track.state = position_update(track.state, kinematic, measurement_noise(track), z);
    }
    track.size = update<2, 2>(track.size, size, Matrix<2, 2>::Identity(), size_noise(track),
                              Vector<2>(m.sizes.row(k).transpose()))
                     .posterior;
  }

  /// The state of a track born from measurement k (id, lifecycle and memory are the caller's).
  Track initiate(const Measurements& m, Eigen::Index k) const {
    Track track;
    track.size.mean = m.sizes.row(k).transpose();
    const double ssr = size_.sigma_r * track.size.mean(1);
    track.size.covariance = Covariance<2>::Identity() * (ssr * ssr);
    const auto r = measurement_noise(track, m, k);
    track.state.mean.setZero();
    track.state.mean(state::kX) = m.z(k, 0);
    track.state.mean(state::kY) = m.z(k, 1);
    const double sv = birth_.velocity_sigma * noise_scale(track);
    track.state.covariance.setZero();
    track.state.covariance(state::kX, state::kX) = r(0, 0);
    track.state.covariance(state::kY, state::kY) = r(1, 1);
    track.state.covariance(state::kX, state::kY) = r(0, 1);  // 0 unless R_k was given
    track.state.covariance(state::kY, state::kX) = r(1, 0);
    track.state.covariance(state::kVx, state::kVx) = sv * sv;
    track.state.covariance(state::kVy, state::kVy) = sv * sv;
    return track;
  }

 private:
  static double box_height(const Track& track) { return std::max(track.size.mean(1), kMinHeight); }

  double noise_scale(const Track& track) const {
    return measurement_.noise_scale == NoiseScale::kBoxHeight ? box_height(track) : 1.0;
  }

  KinematicConfig kinematic_;
  MeasurementConfig measurement_;
  SizeConfig size_;
  BirthConfig birth_;
  MeasurementMatrix<kMeasurementDim, kStateDim> h_;
};

}  // namespace pedtrack
