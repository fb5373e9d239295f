#pragma once
// Many calibrated cameras, one ground plane: a JIPDA tracker whose measurements are the foot
// points of every camera's detections, with one identity per person across the cameras.
//
// Model. Cameras c = 1..C see the ground plane z = 0 (pedtrack/geometry/ground_plane.hpp: a pinhole camera
// or a homography each). At frame k camera c gives detections whose foot points map to ground
// positions z_i^c with covariances R_i^c = J Sigma_px J^T (the projection Jacobian of that
// camera at that pixel). Track j (state x_j on the ground, existence r_j) is detected by camera
// c with probability
//     P_D,j^c = P_D^c a_j^c f(v_j^c),
// P_D^c that camera's base rate (learned per camera with learning.learn_rates,
// pedtrack/learning/detector_model.hpp), a_j^c the share of the track's predicted image box inside that
// camera's image (0 outside its field of view or behind it), v_j^c the expected visible fraction
// of that box behind the boxes of the tracks nearer to that camera (pedtrack/learning/occlusion.hpp; the
// box of a ground position is the foot pixel and the pixel of a head kPersonHeight above it,
// kPersonAspect wide), f the occlusion factor of OcclusionConfig, floored at kMinDetectFactor
// (a track no camera sees then keeps its state and, in effect, its existence). Camera c's
// clutter is uniform over its image pixels that see the ground; on the ground its density is
// lambda^c = clutter_count^c / V^c, V^c = GroundPlane::clutter_area of that camera's image
// (the density at its false alarms, ground_plane.hpp), clutter_count^c learned per camera. The
// cameras' measurements are independent given the targets.
//
// The joint multi-sensor update. A joint event theta = (theta^1, ..., theta^C) is one feasible
// JIPDA event per camera (each of camera c's measurements from at most one track, each track at
// most one measurement of camera c). Given the prior N(x^_j, P_j), r_j of each track,
//     P(theta | Z) ∝ prod_c prod_{i clutter in theta^c} lambda^c
//                  * prod_j [ tracks missed by every camera: (1 - r_j) + r_j prod_c (1 - P_D,j^c P_G)
//                             otherwise: r_j prod_{c: missed} (1 - P_D,j^c P_G)
//                                        prod_{c: detected} P_D,j^c
//                                        N(z_j^theta; H~ x^_j, H~ P_j H~^T + R~_j^theta) ],
// where z_j^theta stacks the measurements theta assigns to j (one per detecting camera),
// H~ = [H; ...; H] and R~ = blkdiag of their R_i^c (the product over the cameras of the
// measurement likelihoods, integrated over x_j: N(z; H~ x^, H~ P H~^T + R~)). The stacked
// likelihood does not factor over the cameras (two cameras' measurements of one target are
// correlated through x_j), so the joint events couple the cameras: a cluster with events
// N_c in camera c has prod_c N_c joint events, exponential in C.
//
// The sequential update (what FusedTracker does). Bayes' rule one camera at a time is exact,
//     p(X | Z^1..Z^c) ∝ p(Z^c | X) p(X | Z^1..Z^{c-1}),
// because the cameras' measurements are independent given the states X. JIPDA approximates each
// camera's posterior before the next camera: every track's mixture over its hypotheses is
// collapsed to one Gaussian (the PDA moments) with one existence probability, and the tracks are
// taken independent again. The result is therefore exact, equal to the joint update, when that
// collapse loses nothing the later cameras need: when every track has gated measurements in at
// most one camera, and the tracks of a cluster of several tracks get no further evidence after
// their cluster's camera. A camera in whose gate a track has no measurement only multiplies its
// existence odds by (1 - P_D,j^c P_G) and leaves its state one Gaussian, which is exact before
// the track's association camera, and after it for a track alone in its cluster; after a
// cluster's association, though, the collapse to independent tracks has dropped how one track's
// association depended on another's existence, which a later miss of that other track would
// change (a second-order effect: 1e-6 in existence in tests/cpp/test_fusion.cpp, which checks
// the exact cases against a brute-force enumeration of the joint events and measures the gaps).
// Where a track is gated in several cameras the sequential update conditions each
// camera's association on the previous cameras' collapsed posterior (a narrower gate, so less
// ambiguity later): the approximation of iterated-corrector multi-sensor JPDA (Pao and Frei;
// Frank, Willett and Bar-Shalom), whose accuracy is close to the joint update's at a cost
// linear in C: sum_c (cost of one camera's JIPDA), against prod_c N_c joint events per cluster.
// Births: a measurement of camera c that no track explains starts a track (the single-camera
// rule); the cameras after c then see it and can confirm it in the same frame. The cameras are
// taken in the order given.
//
// Frames. step() takes the cameras that have a frame at this time (a camera absent from a frame,
// e.g. with another frame rate, is no evidence: its tracks are not "missed" by it); one
// prediction per frame, then the cameras in the order given. A detection whose foot point sees no
// ground in its camera is left out as clutter and counted (FusedFrameResult::off_ground).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/frame.hpp"
#include "pedtrack/geometry/ground_plane.hpp"
#include "pedtrack/learning/detector_model.hpp"
#include "pedtrack/learning/occlusion.hpp"
#include "pedtrack/runtime/sequence.hpp"
#include "pedtrack/runtime/tracker.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// A calibrated camera of a fused scene: its name, its ground plane and its image size [px].
struct FusedCamera {
  std::string name;
  GroundPlane plane;
  double width = 0.0;
  double height = 0.0;
};

/// One camera's detections of one frame: image boxes (N x 4, x1, y1, x2, y2) and scores (N).
struct CameraFrame {
  std::size_t camera = 0;  ///< index into FusedTracker::cameras()
  Eigen::Ref<const RowMatrixXd> boxes;
  Eigen::Ref<const VectorXd> scores;
};

/// What one camera saw of the fused tracks in one frame (rows as FrameResult's tracks).
struct CameraReport {
  bool present = false;          ///< the camera had a frame at this time
  RowMatrixXd boxes;             ///< K x 4: the detection that updated the track in this camera,
                                 ///< else its predicted box there; NaN where it sees no ground
  std::vector<Eigen::Index> detection;  ///< row of this camera's frame that updated it, or -1
  VectorXd detect_factor;        ///< a_j f(v_j) at this camera's update (0 for a track born later)
  int off_ground = 0;            ///< detections left out: their foot point sees no ground
};

/// The fused tracks of one frame and each camera's view of them.
struct FusedFrameResult {
  FrameResult tracks;                ///< world tracks: positions [m], ids across the cameras
  std::vector<char> reported;        ///< per track: written to results (config.report)
  std::vector<CameraReport> cameras;  ///< one per camera of the tracker
};

/// The image box of a person standing at ground position `ground` [m] in `plane`'s camera: the
/// foot pixel and the pixel of a head kPersonHeight above it give the height, the width is
/// kPersonAspect of it. With a homography (no camera) the box has no height: (u, v, u, v) at
/// the foot pixel. Nothing when the position is behind the camera or not finite.
inline std::optional<Eigen::RowVector4d> person_box(const GroundPlane& plane,
                                                    const Vector2& ground);

class FusedTracker {
 public:
  /// Height [m] of the person whose box places a track in a camera (the reference pedestrian of
  /// the presets; not tuned).
  static constexpr double kPersonHeight = TrackerConfig::kReferencePedestrianHeight;
  /// Box width over height of that person (a standing pedestrian's; not tuned).
  static constexpr double kPersonAspect = 0.4;

  /// A tracker on the ground plane of `cameras` (at least one, distinct names, positive image
  /// sizes, each camera seeing some ground). `config` is a ground-plane configuration (method
  /// JIPDA); its occlusion settings apply per camera, its static map and clutter map are not
  /// used, its surveillance_area is replaced by the largest camera's V^c.
  FusedTracker(TrackerConfig config, std::vector<FusedCamera> cameras,
               FootPointNoise noise = FootPointNoise{})
      : cameras_(std::move(cameras)), noise_(noise), occlusion_(config.occlusion) {
    PEDTRACK_CHECK(!cameras_.empty(), "a fused tracker needs at least one camera");
    PEDTRACK_CHECK(config.method == Method::kJipda, "a fused tracker needs method = jipda");
    noise_.validate();
    for (std::size_t c = 0; c < cameras_.size(); ++c) {
      const FusedCamera& cam = cameras_[c];
      for (std::size_t d = 0; d < c; ++d)
        PEDTRACK_CHECK(cameras_[d].name != cam.name, "camera name '", cam.name,
                       "' is given twice");
      try {
        areas_.push_back(cam.plane.clutter_area(cam.width, cam.height));
      } catch (const InvalidArgument& e) {
        throw InvalidArgument(detail::concat("camera '", cam.name, "': ", e.what()));
      }
    }
    double largest = 0.0;
    for (double a : areas_) largest = std::max(largest, a);
    config.surveillance_area = largest;
    config.occlusion.enabled = false;  // per camera, here
    config.occlusion.static_map = false;
    config.learning.clutter_map = false;
    tracker_ = Tracker(config);
    detectors_.assign(cameras_.size(), DetectorModel(config.learning, config.jipda));
  }

  const std::vector<FusedCamera>& cameras() const noexcept { return cameras_; }
  /// V^c of each camera [m^2] (GroundPlane::clutter_area of its image).
  const std::vector<double>& camera_areas() const noexcept { return areas_; }
  /// The ground-plane tracker (its config: the fused one, occlusion off).
  const Tracker& tracker() const noexcept { return tracker_; }
  /// What camera c's detector model has learned.
  const DetectorModel& detector_model(std::size_t c) const { return detectors_.at(c); }

  /// Forget every track and everything learned.
  void reset() {
    tracker_.reset();
    for (auto& d : detectors_) d = DetectorModel(tracker_.config().learning, tracker_.config().jipda);
  }

  /// One frame: the cameras that have a frame at this time, each at most once (the order given
  /// is the order of the sequential update), at `timestamp` [s] (absent: previous +
  /// default_dt). A rejected frame (InvalidArgument, naming the camera and the row) leaves the
  /// tracker as it was.
  FusedFrameResult step(const std::vector<CameraFrame>& frames,
                        std::optional<double> timestamp = std::nullopt) {
    FusedFrameResult out;
    out.cameras.resize(cameras_.size());
    std::vector<Tracker::ViewInput> views;
    views.reserve(frames.size());
    std::vector<std::size_t> order;
    // ground positions of each given frame (kept alive for the FrameViews)
    positions_.resize(frames.size());
    covariances_.resize(frames.size());
    kept_boxes_.resize(frames.size());
    kept_scores_.resize(frames.size());
    kept_rows_.resize(frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const CameraFrame& f = frames[k];
      PEDTRACK_CHECK(f.camera < cameras_.size(), "frames[", k, "]: camera index ", f.camera,
                     " out of range (", cameras_.size(), " cameras)");
      PEDTRACK_CHECK(!out.cameras[f.camera].present, "camera '", cameras_[f.camera].name,
                     "' is given twice in one frame");
      out.cameras[f.camera].present = true;
      to_ground(k, f, out.cameras[f.camera].off_ground);
      order.push_back(f.camera);
    }
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const std::size_t c = order[k];
      views.push_back(Tracker::ViewInput{
          FrameView{kept_boxes_[k], kept_scores_[k], no_frame_input(), positions_[k],
                    std::nullopt, covariances_[k]},
          &detectors_[c], tracker_.config().surveillance_area / areas_[c]});
    }
    // the state before the step, restored if it throws (assigned into storage kept between
    // frames)
    saved_tracker_ = tracker_;
    saved_detectors_ = detectors_;
    std::vector<std::vector<std::pair<std::int64_t, Eigen::Index>>> detections;
    std::vector<std::vector<std::pair<std::int64_t, double>>> factors_by_camera(frames.size());
    try {
      tracker_.step_views(
          views, timestamp,
          [&](std::size_t k, const std::vector<Track>& tracks) -> const VectorXd* {
            factors_ = camera_detect_factors(order[k], tracks);
            for (std::size_t j = 0; j < tracks.size(); ++j)
              factors_by_camera[k].emplace_back(tracks[j].id, factors_(static_cast<Eigen::Index>(j)));
            return &factors_;
          },
          out.tracks, detections);
    } catch (const InvalidArgument& e) {
      tracker_ = saved_tracker_;
      detectors_ = saved_detectors_;
      const std::string what = e.what();  // "camera k: ..." -> the camera's name
      if (what.rfind("camera ", 0) == 0) {
        const auto colon = what.find(": ");
        const std::size_t k = std::stoul(what.substr(7, colon - 7));
        if (k < order.size())
          throw InvalidArgument("camera '" + cameras_[order[k]].name + "'" + what.substr(colon));
      }
      throw;
    } catch (...) {
      tracker_ = saved_tracker_;
      detectors_ = saved_detectors_;
      throw;
    }
    report_cameras(frames, order, detections, factors_by_camera, out);
    out.reported.resize(out.tracks.ids.size());
    for (std::size_t j = 0; j < out.tracks.ids.size(); ++j)
      out.reported[j] = reported(out.tracks, j, tracker_.config().report, /*jipda=*/true) ? 1 : 0;
    return out;
  }

  /// a_j^c f(v_j^c) of every track in camera c (see the header): the share of the track's
  /// predicted person box inside the image times the occlusion factor of its expected visible
  /// fraction behind the nearer tracks' boxes, floored at kMinDetectFactor.
  VectorXd camera_detect_factors(std::size_t c, const std::vector<Track>& tracks) const {
    const FusedCamera& cam = cameras_.at(c);
    const auto t = static_cast<Eigen::Index>(tracks.size());
    VectorXd inside = VectorXd::Zero(t);
    RowMatrixXd boxes(t, 4);
    VectorXd existence(t);
    for (Eigen::Index j = 0; j < t; ++j) {
      const Track& track = tracks[static_cast<std::size_t>(j)];
      existence(j) = std::clamp(track.existence, 0.0, 1.0);
      boxes.row(j) << 0.0, 0.0, 0.0, 0.0;  // no area: hides nothing
      const auto box = person_box(cam.plane, track_position(track));
      if (!box) continue;
      inside(j) = inside_share(*box, cam.width, cam.height);
      if (inside(j) > 0.0) boxes.row(j) = *box;
    }
    VectorXd f = VectorXd::Ones(t);
    if (occlusion_.enabled && t > 0) {
      // tracks outside the image hide nothing: their boxes have no area (set above)
      f = occlusion_detect_factors(boxes, existence, occlusion_);
    }
    for (Eigen::Index j = 0; j < t; ++j)
      f(j) = std::max(kMinDetectFactor, std::min(1.0, inside(j) * f(j)));
    return f;
  }

  /// Share of a box's area inside a width x height image (a box without area: 1 when its
  /// point is inside, else 0).
  static double inside_share(const Eigen::RowVector4d& b, double width, double height) {
    const double w = b(2) - b(0), h = b(3) - b(1);
    if (!(w > 0.0 && h > 0.0)) {
      const double u = b(0), v = b(3);
      return (u >= 0.0 && u <= width && v >= 0.0 && v <= height) ? 1.0 : 0.0;
    }
    const double iw = std::max(0.0, std::min(b(2), width) - std::max(b(0), 0.0));
    const double ih = std::max(0.0, std::min(b(3), height) - std::max(b(1), 0.0));
    return iw * ih / (w * h);
  }

 private:
  static Vector2 track_position(const Track& track) {
    return Vector2(track.state.mean(state::kX), track.state.mean(state::kY));
  }

  /// Camera frame k's boxes whose foot points see the ground, their ground positions and
  /// covariances (rows kept in kept_rows_[k]); the others counted in `off_ground`.
  void to_ground(std::size_t k, const CameraFrame& f, int& off_ground) {
    const FusedCamera& cam = cameras_[f.camera];
    const Eigen::Index n = f.boxes.rows();
    PEDTRACK_CHECK(f.boxes.cols() == 4 || (n == 0 && f.boxes.cols() == 0), "camera '", cam.name,
                   "': boxes must have shape (N, 4), got (", n, ", ", f.boxes.cols(), ")");
    PEDTRACK_CHECK(f.scores.size() == n, "camera '", cam.name, "': scores must have shape (N,) "
                   "with N = ", n, " boxes, got (", f.scores.size(), ",)");
    std::vector<Eigen::Index>& rows = kept_rows_[k];
    rows.clear();
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto b = f.boxes.row(i);
      PEDTRACK_CHECK(b.allFinite() && b(2) > b(0) && b(3) > b(1), "camera '", cam.name,
                     "': boxes[", i, "] must be finite with x2 > x1 and y2 > y1, got (", b(0),
                     ", ", b(1), ", ", b(2), ", ", b(3), ")");
      if (cam.plane.try_to_ground(Vector2(0.5 * (b(0) + b(2)), b(3)))) {
        rows.push_back(i);
      } else {
        ++off_ground;
      }
    }
    const auto m = static_cast<Eigen::Index>(rows.size());
    kept_boxes_[k].resize(m, 4);
    kept_scores_[k].resize(m);
    for (Eigen::Index r = 0; r < m; ++r) {
      kept_boxes_[k].row(r) = f.boxes.row(rows[static_cast<std::size_t>(r)]);
      kept_scores_[k](r) = f.scores(rows[static_cast<std::size_t>(r)]);
    }
    try {
      foot_points_to_ground(cam.plane, kept_boxes_[k], noise_, positions_[k], covariances_[k]);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(detail::concat("camera '", cam.name, "': ", e.what()));
    }
  }

  void report_cameras(const std::vector<CameraFrame>& frames, const std::vector<std::size_t>& order,
                      const std::vector<std::vector<std::pair<std::int64_t, Eigen::Index>>>& detections,
                      const std::vector<std::vector<std::pair<std::int64_t, double>>>& factors,
                      FusedFrameResult& out) const {
    const FrameResult& r = out.tracks;
    const auto kk = static_cast<Eigen::Index>(r.ids.size());
    for (std::size_t c = 0; c < cameras_.size(); ++c) {
      CameraReport& rep = out.cameras[c];
      rep.boxes.setConstant(kk, 4, std::numeric_limits<double>::quiet_NaN());
      rep.detection.assign(r.ids.size(), -1);
      rep.detect_factor.setZero(kk);
      if (!rep.present) continue;
      for (Eigen::Index j = 0; j < kk; ++j) {
        const auto box = person_box(cameras_[c].plane, Vector2(r.positions(j, 0), r.positions(j, 1)));
        if (box && inside_share(*box, cameras_[c].width, cameras_[c].height) > 0.0)
          rep.boxes.row(j) = *box;
      }
    }
    for (std::size_t k = 0; k < order.size(); ++k) {
      CameraReport& rep = out.cameras[order[k]];
      for (Eigen::Index j = 0; j < kk; ++j) {
        const std::int64_t id = r.ids[static_cast<std::size_t>(j)];
        for (const auto& [tid, row] : detections[k]) {
          if (tid != id) continue;
          const Eigen::Index original = kept_rows_[k][static_cast<std::size_t>(row)];
          rep.detection[static_cast<std::size_t>(j)] = original;
          rep.boxes.row(j) = frames[k].boxes.row(original);
        }
        for (const auto& [tid, value] : factors[k])
          if (tid == id) rep.detect_factor(j) = value;
      }
    }
  }

  std::vector<FusedCamera> cameras_;
  FootPointNoise noise_;
  OcclusionConfig occlusion_;
  std::vector<double> areas_;
  Tracker tracker_;
  std::vector<DetectorModel> detectors_;
  Tracker saved_tracker_;                       ///< tracker_ before the current step
  std::vector<DetectorModel> saved_detectors_;  ///< detectors_ before the current step
  // per-frame storage
  std::vector<RowMatrixXd> positions_, covariances_, kept_boxes_;
  std::vector<VectorXd> kept_scores_;
  std::vector<std::vector<Eigen::Index>> kept_rows_;
  VectorXd factors_;
};

inline std::optional<Eigen::RowVector4d> person_box(const GroundPlane& plane,
                                                    const Vector2& ground) {
  if (!ground.allFinite()) return std::nullopt;
  if (plane.has_camera()) {
    const PinholeCamera& cam = plane.camera();
    const Vector3 foot_c = cam.R * Vector3(ground(0), ground(1), 0.0) + cam.t;
    const Vector3 head_c =
        cam.R * Vector3(ground(0), ground(1), FusedTracker::kPersonHeight) + cam.t;
    if (!(foot_c(2) > 0.0 && head_c(2) > 0.0)) return std::nullopt;
    const Vector2 foot = camera_project(cam, Vector3(ground(0), ground(1), 0.0));
    const Vector2 head = camera_project(cam, Vector3(ground(0), ground(1), FusedTracker::kPersonHeight));
    if (!foot.allFinite() || !head.allFinite()) return std::nullopt;
    const double h = std::abs(foot(1) - head(1));
    const double half = 0.5 * FusedTracker::kPersonAspect * h;
    return Eigen::RowVector4d(foot(0) - half, foot(1) - h, foot(0) + half, foot(1));
  }
  try {
    const Vector2 foot = plane.to_image(ground);
    if (!foot.allFinite() || !plane.try_to_ground(foot)) return std::nullopt;
    return Eigen::RowVector4d(foot(0), foot(1), foot(0), foot(1));
  } catch (const InvalidArgument&) {
    return std::nullopt;
  }
}

}  // namespace pedtrack
