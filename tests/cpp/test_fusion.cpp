// pedtrack/runtime/fusion.hpp: the sequential multi-camera JIPDA update against a brute-force enumeration
// of the joint multi-sensor events (stacked measurement likelihoods, exact Gaussian posteriors):
// equal where every track is gated in at most one camera, in either camera order, and the gap
// where a track is gated in two; the per-camera detection factors (field of view, occlusion)
// against an explicit pinhole projection and a pixel raster; the fused tracker on two cameras
// that see one walking person (one identity); an absent camera is no evidence; errors name the
// camera and a rejected frame changes nothing.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <functional>
#include <set>
#include <vector>

#include "pedtrack/runtime/fusion.hpp"

using namespace pedtrack;

namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- brute force: the joint multi-sensor JIPDA posterior of every track ----------------------

struct Meas {
  Vector2 z;
  Matrix<2, 2> r;
};

struct Prior {
  State mean;
  StateCovariance cov;
  double existence;
};

struct Posterior {
  double existence = 0.0;
  State mean = State::Zero();
  StateCovariance cov = StateCovariance::Zero();
};

Matrix<2, 4> position_h() {
  Matrix<2, 4> h = Matrix<2, 4>::Zero();
  h(0, state::kX) = 1.0;
  h(1, state::kY) = 1.0;
  return h;
}

double gaussian(const Eigen::VectorXd& x, const Eigen::MatrixXd& s) {
  const Eigen::LLT<Eigen::MatrixXd> llt(s);
  const Eigen::VectorXd w = llt.matrixL().solve(x);
  const double log_det = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  return std::exp(-0.5 * w.squaredNorm() - 0.5 * log_det -
                  0.5 * static_cast<double>(x.size()) * std::log(2.0 * kPi));
}

// The Gaussian posterior of a track given the measurements `z` (one per detecting camera),
// stacked: H~ = [H; H; ...], R~ = blkdiag(R_i), and the marginal likelihood N(z; H~ m, H~ P H~^T + R~).
double stacked_update(const Prior& p, const std::vector<Meas>& z, State& mean,
                      StateCovariance& cov) {
  const auto k = static_cast<Eigen::Index>(z.size());
  if (k == 0) {
    mean = p.mean;
    cov = p.cov;
    return 1.0;
  }
  Eigen::MatrixXd h(2 * k, 4), r = Eigen::MatrixXd::Zero(2 * k, 2 * k);
  Eigen::VectorXd y(2 * k);
  for (Eigen::Index i = 0; i < k; ++i) {
    h.block(2 * i, 0, 2, 4) = position_h();
    r.block(2 * i, 2 * i, 2, 2) = z[static_cast<std::size_t>(i)].r;
    y.segment(2 * i, 2) = z[static_cast<std::size_t>(i)].z - position_h() * p.mean;
  }
  const Eigen::MatrixXd s = h * p.cov * h.transpose() + r;
  const Eigen::MatrixXd gain = p.cov * h.transpose() * s.inverse();
  mean = p.mean + gain * y;
  cov = p.cov - gain * s * gain.transpose();
  return gaussian(y, s);
}

// Every joint event theta = (theta^1, ..., theta^C): each camera's measurements to distinct
// tracks or clutter; weight (relative to all measurements being clutter)
//   prod_j [ r_j prod_{c missed} (1 - P_D,jc P_G) prod_{c detected} P_D,jc / lambda_c
//            N(stacked) ]  for detected tracks,  (1 - r_j) + r_j prod_c (1 - P_D,jc P_G) else;
// a pair outside the single-camera gate against the prior is not feasible (the engine gates).
std::vector<Posterior> brute_force(const std::vector<Prior>& tracks,
                                   const std::vector<std::vector<Meas>>& cameras,
                                   const std::vector<std::vector<double>>& p_detect,
                                   const std::vector<double>& lambda, double p_gate,
                                   double gamma) {
  const std::size_t t = tracks.size(), nc = cameras.size();
  std::vector<std::vector<int>> assign(nc, std::vector<int>(t, -1));
  std::vector<double> total_exist(t, 0.0);
  std::vector<State> mean_sum(t, State::Zero());
  std::vector<StateCovariance> second_sum(t, StateCovariance::Zero());
  double total = 0.0;
  const Matrix<2, 4> h = position_h();
  auto gated = [&](std::size_t j, std::size_t c, int i) {
    const Meas& m = cameras[c][static_cast<std::size_t>(i)];
    const Matrix<2, 2> s = h * tracks[j].cov * h.transpose() + m.r;
    const Vector2 y = m.z - h * tracks[j].mean;
    return y.dot(s.inverse() * y) <= gamma;
  };
  std::function<void(std::size_t, std::size_t)> visit = [&](std::size_t c, std::size_t j) {
    if (c == nc) {
      double w = 1.0;
      std::vector<double> exist_w(t);
      std::vector<State> means(t);
      std::vector<StateCovariance> covs(t);
      for (std::size_t k = 0; k < t; ++k) {
        std::vector<Meas> z;
        double detected = 1.0, missed = 1.0;
        for (std::size_t cc = 0; cc < nc; ++cc) {
          if (assign[cc][k] >= 0) {
            z.push_back(cameras[cc][static_cast<std::size_t>(assign[cc][k])]);
            detected *= p_detect[cc][k] / lambda[cc];
          } else {
            missed *= 1.0 - p_detect[cc][k] * p_gate;
          }
        }
        const double like = stacked_update(tracks[k], z, means[k], covs[k]);
        const double r = tracks[k].existence;
        if (z.empty()) {
          const double wk = (1.0 - r) + r * missed;
          exist_w[k] = r * missed / wk;  // P(exists | this event)
          w *= wk;
        } else {
          exist_w[k] = 1.0;
          w *= r * missed * detected * like;
        }
      }
      total += w;
      for (std::size_t k = 0; k < t; ++k) {
        const double we = w * exist_w[k];
        total_exist[k] += we;
        mean_sum[k] += we * means[k];
        second_sum[k] += we * (covs[k] + means[k] * means[k].transpose());
      }
      return;
    }
    if (j == t) {
      visit(c + 1, 0);
      return;
    }
    assign[c][j] = -1;
    visit(c, j + 1);
    for (int i = 0; i < static_cast<int>(cameras[c].size()); ++i) {
      bool used = false;
      for (std::size_t k = 0; k < j; ++k) used = used || assign[c][k] == i;
      if (used || !gated(j, c, i)) continue;
      assign[c][j] = i;
      visit(c, j + 1);
      assign[c][j] = -1;
    }
  };
  visit(0, 0);
  std::vector<Posterior> out(t);
  for (std::size_t k = 0; k < t; ++k) {
    out[k].existence = total_exist[k] / total;
    out[k].mean = mean_sum[k] / total_exist[k];
    out[k].cov = second_sum[k] / total_exist[k] - out[k].mean * out[k].mean.transpose();
  }
  return out;
}

// ---- the engine: tracks born at known places, then one fused frame at dt = 0 ------------------

TrackerConfig fixed_config() {
  TrackerConfig c = TrackerConfig::ground_plane();
  c.learning.score_evidence = false;
  c.learning.learn_rates = false;
  c.occlusion.enabled = false;
  c.occlusion.static_map = false;
  c.existence.p_survival = 1.0;
  c.existence.w_init = 0.6;
  c.existence.w_delete = 1e-9;
  c.jipda.birth_threshold = 1.0 - 1e-9;
  c.jipda.p_detect = 0.8;
  c.jipda.clutter_count = 2.0;
  c.surveillance_area = 400.0;
  return c;
}

RowMatrixXd covariances_of(const std::vector<Meas>& m) {
  RowMatrixXd c(static_cast<Eigen::Index>(m.size()), 4);
  for (std::size_t i = 0; i < m.size(); ++i)
    c.row(static_cast<Eigen::Index>(i)) << m[i].r(0, 0), m[i].r(0, 1), m[i].r(1, 0), m[i].r(1, 1);
  return c;
}

RowMatrixXd positions_of(const std::vector<Meas>& m) {
  RowMatrixXd p(static_cast<Eigen::Index>(m.size()), 2);
  for (std::size_t i = 0; i < m.size(); ++i) p.row(static_cast<Eigen::Index>(i)) = m[i].z.transpose();
  return p;
}

RowMatrixXd dummy_boxes(std::size_t n) {
  RowMatrixXd b(static_cast<Eigen::Index>(n), 4);
  for (Eigen::Index i = 0; i < b.rows(); ++i) b.row(i) << 10.0 * i, 0.0, 10.0 * i + 5.0, 20.0;
  return b;
}

Meas meas(double x, double y, double sx, double sy, double rho) {
  Matrix<2, 2> r;
  r << sx * sx, rho * sx * sy, rho * sx * sy, sy * sy;
  return Meas{Vector2(x, y), r};
}

struct FusedCase {
  std::vector<Meas> births;                // frame 1: one track each
  std::vector<std::vector<Meas>> cameras;  // frame 2
  std::vector<std::vector<double>> factors;  // P_D factor per camera and track
  std::vector<double> clutter_factor;       // kappa_c per camera
};

// The engine's posterior (track order = birth order) and the brute force's.
std::pair<std::vector<Posterior>, std::vector<Posterior>> run_case(const FusedCase& fc,
                                                                   const std::vector<std::size_t>& order) {
  const TrackerConfig config = fixed_config();
  Tracker tracker(config);
  {
    const RowMatrixXd b = dummy_boxes(fc.births.size());
    const VectorXd s = VectorXd::Ones(b.rows());
    const RowMatrixXd p = positions_of(fc.births), c = covariances_of(fc.births);
    tracker.step(FrameView{b, s, no_frame_input(), p, 0.0, c});
  }
  std::vector<Prior> priors;
  for (const Track& t : tracker.tracks())
    priors.push_back(Prior{t.state.mean, t.state.covariance, t.existence});
  // storage for the views
  std::vector<RowMatrixXd> boxes, pos, cov;
  std::vector<VectorXd> scores;
  for (std::size_t k : order) {
    boxes.push_back(dummy_boxes(fc.cameras[k].size()));
    pos.push_back(positions_of(fc.cameras[k]));
    cov.push_back(covariances_of(fc.cameras[k]));
    scores.push_back(VectorXd::Ones(boxes.back().rows()));
  }
  std::vector<DetectorModel> models(order.size(), DetectorModel(config.learning, config.jipda));
  std::vector<Tracker::ViewInput> views;
  for (std::size_t v = 0; v < order.size(); ++v)
    views.push_back(Tracker::ViewInput{
        FrameView{boxes[v], scores[v], no_frame_input(), pos[v], std::nullopt, cov[v]},
        &models[v], fc.clutter_factor[order[v]]});
  VectorXd factors;
  FrameResult out;
  std::vector<std::vector<std::pair<std::int64_t, Eigen::Index>>> det;
  tracker.step_views(
      views, 0.0,
      [&](std::size_t v, const std::vector<Track>& tracks) -> const VectorXd* {
        factors.resize(static_cast<Eigen::Index>(tracks.size()));
        for (std::size_t j = 0; j < tracks.size(); ++j)
          factors(static_cast<Eigen::Index>(j)) =
              j < priors.size() ? fc.factors[order[v]][j] : 1.0;  // newborns last
        return &factors;
      },
      out, det);
  std::vector<Posterior> engine;
  for (std::size_t j = 0; j < priors.size(); ++j) {
    const Track& t = tracker.tracks()[j];
    EXPECT_EQ(t.id, static_cast<std::int64_t>(j + 1));
    engine.push_back(Posterior{t.existence, t.state.mean, t.state.covariance});
  }
  std::vector<std::vector<double>> pd(fc.cameras.size());
  std::vector<double> lambda(fc.cameras.size());
  for (std::size_t c = 0; c < fc.cameras.size(); ++c) {
    for (double f : fc.factors[c]) pd[c].push_back(config.jipda.p_detect * f);
    lambda[c] = config.jipda.clutter_count / config.surveillance_area * fc.clutter_factor[c];
  }
  const double gamma = -2.0 * std::log(1.0 - config.jipda.p_gate);  // chi2^-1(P_G, 2)
  return {engine, brute_force(priors, fc.cameras, pd, lambda, config.jipda.p_gate, gamma)};
}

// Tracks A and B (close) are gated in camera 0 only, sharing a measurement; C in camera 1 only,
// which also has a far measurement (clutter, born after the update).
FusedCase disjoint_case() {
  FusedCase fc;
  fc.births = {meas(0.0, 0.0, 0.3, 0.3, 0.0), meas(1.0, 0.2, 0.3, 0.4, 0.2),
               meas(10.0, 5.0, 0.3, 0.3, 0.0)};
  fc.cameras = {{meas(0.5, 0.1, 0.3, 0.5, 0.3), meas(1.2, 0.4, 0.4, 0.3, -0.2),
                 meas(-0.3, -0.2, 0.2, 0.2, 0.0)},
                {meas(10.4, 5.3, 0.5, 0.3, 0.1), meas(40.0, 40.0, 0.3, 0.3, 0.0)}};
  fc.factors = {{0.9, 0.6, 0.3}, {0.2, 1e-3, 0.95}};
  fc.clutter_factor = {1.0, 2.5};
  return fc;
}

}  // namespace

TEST(FusedJipda, SequentialEqualsTheJointEventsWhenEachTrackIsGatedInOneCamera) {
  // Camera 1 first: A and B (one cluster in camera 0) are only missed by camera 1, before
  // their association; C (alone in its cluster) is missed by camera 0 after its own.
  const FusedCase fc = disjoint_case();
  const auto [engine, brute] = run_case(fc, {1, 0});
  ASSERT_EQ(engine.size(), 3u);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_NEAR(engine[j].existence, brute[j].existence, 1e-10) << "track " << j;
    EXPECT_LT((engine[j].mean - brute[j].mean).cwiseAbs().maxCoeff(), 1e-9) << "track " << j;
    EXPECT_LT((engine[j].cov - brute[j].cov).cwiseAbs().maxCoeff(), 1e-9) << "track " << j;
  }
  EXPECT_GT(std::abs(engine[2].existence - 0.6), 0.05);  // the cameras did change the tracks
  // One camera alone: the single-camera JIPDA, equal to the enumeration too.
  FusedCase one = fc;
  one.cameras.resize(1);
  one.factors.resize(1);
  one.clutter_factor.resize(1);
  const auto [e1, b1] = run_case(one, {0});
  for (std::size_t j = 0; j < 3; ++j) EXPECT_NEAR(e1[j].existence, b1[j].existence, 1e-10);
}

TEST(FusedJipda, AClusterMissedByALaterCameraIsApproximated) {
  // Camera 0 first: after A and B's association the collapse to independent tracks drops the
  // dependence of B's association on A's existence, which camera 1's miss of A then changes
  // (see the header): a second-order gap; C stays exact.
  const FusedCase fc = disjoint_case();
  const auto [engine, brute] = run_case(fc, {0, 1});
  const double gap = std::max(std::abs(engine[0].existence - brute[0].existence),
                              std::abs(engine[1].existence - brute[1].existence));
  RecordProperty("existence_gap", std::to_string(gap));
  EXPECT_GT(gap, 1e-12);
  EXPECT_LT(gap, 1e-4);
  EXPECT_NEAR(engine[2].existence, brute[2].existence, 1e-10);
}

TEST(FusedJipda, ATrackGatedInTwoCamerasIsApproximatedSequentially) {
  FusedCase fc = disjoint_case();
  fc.cameras[1].push_back(meas(0.2, 0.3, 0.4, 0.4, 0.0));  // A (and B) now gated in camera 1 too
  fc.factors[1] = {0.8, 0.7, 0.95};
  const auto [engine, brute] = run_case(fc, {1, 0});
  double gap = 0.0;
  for (std::size_t j = 0; j < 2; ++j)
    gap = std::max(gap, std::abs(engine[j].existence - brute[j].existence));
  RecordProperty("existence_gap", std::to_string(gap));
  // the collapse after camera 0 loses information (not exact) but stays close
  EXPECT_GT(gap, 1e-6);
  EXPECT_LT(gap, 0.1);
  for (std::size_t j = 0; j < 2; ++j)
    EXPECT_LT(std::hypot(engine[j].mean(state::kX) - brute[j].mean(state::kX),
                         engine[j].mean(state::kY) - brute[j].mean(state::kY)),
              0.25)
        << "track " << j;
}

// ---- per-camera detection factors -------------------------------------------------------------

namespace {

// A camera 5 m above the ground at (0, -10), looking along +y and tilted down by 20 degrees,
// no distortion, 640 x 480, f = 500 px.
FusedCamera test_camera(const std::string& name) {
  PinholeCamera cam;
  cam.K << 500.0, 0.0, 320.0, 0.0, 500.0, 240.0, 0.0, 0.0, 1.0;
  const double tilt = 20.0 * kPi / 180.0;
  // camera axes in world: x_c = (1, 0, 0), z_c (forward) = (0, cos, -sin), y_c = z_c x x_c
  const Vector3 xc(1.0, 0.0, 0.0), zc(0.0, std::cos(tilt), -std::sin(tilt));
  const Vector3 yc = zc.cross(xc);
  cam.R.row(0) = xc.transpose();
  cam.R.row(1) = yc.transpose();
  cam.R.row(2) = zc.transpose();
  const Vector3 centre(0.0, -10.0, 5.0);
  cam.t = -cam.R * centre;
  return FusedCamera{name, GroundPlane::from_camera(cam), 640.0, 480.0};
}

// The pixel of a world point by the pinhole formula written out (no distortion).
Vector2 pinhole(const PinholeCamera& c, const Vector3& w) {
  const Vector3 x = c.R * w + c.t;
  return Vector2(c.K(0, 0) * x(0) / x(2) + c.K(0, 2), c.K(1, 1) * x(1) / x(2) + c.K(1, 2));
}

Track track_at(double x, double y, double existence, std::int64_t id) {
  Track t;
  t.id = id;
  t.state.mean << x, 0.0, y, 0.0;
  t.existence = existence;
  return t;
}

// Visible share of box b behind the nearer (lower bottom edge) boxes, expected over their
// existence, by a 1/8 px raster.
double raster_visible(const RowMatrixXd& boxes, const VectorXd& existence, Eigen::Index j) {
  const double step = 0.125;
  double sum = 0.0;
  long cells = 0;
  for (double x = boxes(j, 0) + step / 2; x < boxes(j, 2); x += step)
    for (double y = boxes(j, 1) + step / 2; y < boxes(j, 3); y += step) {
      double p = 1.0;
      for (Eigen::Index k = 0; k < boxes.rows(); ++k)
        if (k != j && boxes(k, 3) > boxes(j, 3) && x > boxes(k, 0) && x < boxes(k, 2) &&
            y > boxes(k, 1) && y < boxes(k, 3))
          p *= 1.0 - existence(k);
      sum += p;
      ++cells;
    }
  return sum / static_cast<double>(cells);
}

}  // namespace

TEST(FusedCameras, PersonBoxIsTheProjectedFootAndHead) {
  const FusedCamera cam = test_camera("a");
  const auto box = person_box(cam.plane, Vector2(1.0, 5.0));
  ASSERT_TRUE(box.has_value());
  const Vector2 foot = pinhole(cam.plane.camera(), Vector3(1.0, 5.0, 0.0));
  const Vector2 head = pinhole(cam.plane.camera(), Vector3(1.0, 5.0, FusedTracker::kPersonHeight));
  const double h = foot(1) - head(1);
  EXPECT_NEAR((*box)(3), foot(1), 1e-9);
  EXPECT_NEAR((*box)(1), foot(1) - h, 1e-9);
  const double half = 0.5 * FusedTracker::kPersonAspect * h;
  EXPECT_NEAR((*box)(0), foot(0) - half, 1e-9);
  EXPECT_NEAR((*box)(2), foot(0) + half, 1e-9);
  EXPECT_FALSE(person_box(cam.plane, Vector2(0.0, -20.0)).has_value());  // behind the camera
}

TEST(FusedCameras, DetectFactorsAreFieldOfViewTimesExpectedVisibility) {
  FusedCamera cam = test_camera("a");
  TrackerConfig config = TrackerConfig::ground_plane();
  config.occlusion.enabled = true;
  FusedTracker fused(config, {cam});
  // near (lower foot) person in front of a farther one, one at the image's left edge, one behind
  std::vector<Track> tracks = {track_at(0.0, 8.0, 0.9, 1), track_at(0.3, 6.0, 0.7, 2),
                               track_at(0.0, -30.0, 0.9, 3), track_at(-10.5, 6.0, 1.0, 4)};
  // the left-edge track: its box straddles u = 0
  const auto edge = person_box(cam.plane, Vector2(-10.5, 6.0));
  ASSERT_TRUE(edge.has_value());
  ASSERT_LT((*edge)(0), 0.0);
  ASSERT_GT((*edge)(2), 0.0);
  const VectorXd f = fused.camera_detect_factors(0, tracks);
  RowMatrixXd boxes(4, 4);
  VectorXd existence(4);
  for (Eigen::Index j = 0; j < 4; ++j) {
    const auto b = person_box(cam.plane, Vector2(tracks[static_cast<std::size_t>(j)].state.mean(0),
                                                 tracks[static_cast<std::size_t>(j)].state.mean(2)));
    boxes.row(j) = b ? *b : Eigen::RowVector4d::Zero();
    existence(j) = tracks[static_cast<std::size_t>(j)].existence;
  }
  boxes.row(2).setZero();
  EXPECT_NEAR(f(0), raster_visible(boxes, existence, 0), 2e-3);  // partly behind track 2
  EXPECT_LT(f(0), 0.95);
  EXPECT_NEAR(f(1), 1.0, 1e-12);                                  // the nearest: fully visible
  EXPECT_EQ(f(2), kMinDetectFactor);                              // behind the camera
  const double share = (*edge)(2) / ((*edge)(2) - (*edge)(0));    // the part with u >= 0
  EXPECT_NEAR(f(3), share * raster_visible(boxes, existence, 3), 2e-3);
}

// ---- the fused tracker -----------------------------------------------------------------------

namespace {

// Camera b: the mirror of test_camera across y = 0 (at (0, 20), looking along -y).
FusedCamera mirrored_camera(const std::string& name) {
  FusedCamera a = test_camera(name);
  PinholeCamera cam = a.plane.camera();
  const double tilt = 20.0 * kPi / 180.0;
  const Vector3 xc(-1.0, 0.0, 0.0), zc(0.0, -std::cos(tilt), -std::sin(tilt));
  const Vector3 yc = zc.cross(xc);
  cam.R.row(0) = xc.transpose();
  cam.R.row(1) = yc.transpose();
  cam.R.row(2) = zc.transpose();
  cam.t = -cam.R * Vector3(0.0, 20.0, 5.0);
  return FusedCamera{name, GroundPlane::from_camera(cam), 640.0, 480.0};
}

RowMatrixXd box_row(const Eigen::RowVector4d& b) {
  RowMatrixXd m(1, 4);
  m.row(0) = b;
  return m;
}

}  // namespace

TEST(FusedTracker, TwoCamerasSeeOnePersonAsOneTrack) {
  const std::vector<FusedCamera> cams = {test_camera("a"), mirrored_camera("b")};
  FusedTracker fused(TrackerConfig::ground_plane(), cams);
  std::set<std::int64_t> confirmed_ids;
  double worst = 0.0;
  for (int k = 0; k < 60; ++k) {
    const Vector2 p(-2.0 + 0.07 * k, 5.0 + 0.02 * k);  // 0.5 m/s at 7 fps
    const RowMatrixXd ba = box_row(*person_box(cams[0].plane, p));
    const RowMatrixXd bb = box_row(*person_box(cams[1].plane, p));
    const VectorXd s = VectorXd::Constant(1, 0.9);
    const auto out = fused.step({CameraFrame{0, ba, s}, CameraFrame{1, bb, s}}, k / 7.0);
    for (std::size_t j = 0; j < out.tracks.ids.size(); ++j) {
      if (!out.tracks.confirmed[j]) continue;
      confirmed_ids.insert(out.tracks.ids[j]);
      if (k > 10)
        worst = std::max(worst, (out.tracks.positions.row(static_cast<Eigen::Index>(j)).transpose() - p).norm());
      EXPECT_EQ(out.cameras[0].detection[j], 0);
      EXPECT_EQ(out.cameras[1].detection[j], 0);
      EXPECT_TRUE(out.cameras[1].boxes.row(static_cast<Eigen::Index>(j)).isApprox(bb.row(0)));
    }
  }
  EXPECT_EQ(confirmed_ids.size(), 1u);
  EXPECT_LT(worst, 0.05);
}

TEST(FusedTracker, AnAbsentCameraIsNoEvidenceAnEmptyOneIsAMiss) {
  const std::vector<FusedCamera> cams = {test_camera("a"), mirrored_camera("b")};
  TrackerConfig config = TrackerConfig::ground_plane();
  config.learning.learn_rates = false;
  config.learning.score_evidence = false;
  // fixed P_D 0.99 and the paper's gate: one miss of camera b lowers the existence but keeps
  // the track (with the default's 0.99999 gate, P_D P_G = 0.99 ends it at once)
  config.jipda.p_gate = 0.99;
  FusedTracker one(config, cams), two(config, cams);
  const Vector2 p(0.0, 5.0);
  const RowMatrixXd ba = box_row(*person_box(cams[0].plane, p));
  const VectorXd s = VectorXd::Constant(1, 0.9);
  const RowMatrixXd none(0, 4);
  const VectorXd no_scores(0);
  for (int k = 0; k < 2; ++k) {  // a birth, then one frame
    one.step({CameraFrame{0, ba, s}}, k / 7.0);
    two.step({CameraFrame{0, ba, s}, CameraFrame{1, none, no_scores}}, k / 7.0);
  }
  ASSERT_EQ(one.tracker().tracks().size(), 1u);
  ASSERT_FALSE(two.tracker().tracks().empty());
  ASSERT_EQ(two.tracker().tracks()[0].id, 1);
  // camera b sees the person and reports nothing: lower existence than without camera b
  EXPECT_LT(two.tracker().tracks()[0].existence, one.tracker().tracks()[0].existence - 1e-3);
}

TEST(FusedTracker, ErrorsNameTheCameraAndARejectedFrameChangesNothing) {
  const std::vector<FusedCamera> cams = {test_camera("a"), mirrored_camera("b")};
  EXPECT_THROW(FusedTracker(TrackerConfig::ground_plane(), {}), InvalidArgument);
  try {
    FusedTracker(TrackerConfig::ground_plane(), {cams[0], test_camera("a")});
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("camera name 'a' is given twice"), std::string::npos);
  }
  FusedTracker fused(TrackerConfig::ground_plane(), cams);
  const RowMatrixXd ba = box_row(*person_box(cams[0].plane, Vector2(0.0, 5.0)));
  const VectorXd s = VectorXd::Constant(1, 0.9);
  for (int k = 0; k < 3; ++k) fused.step({CameraFrame{0, ba, s}, CameraFrame{1, ba, s}}, k / 7.0);
  const std::vector<Track> before = fused.tracker().tracks();
  RowMatrixXd bad = ba;
  bad(0, 2) = bad(0, 0) - 1.0;
  try {
    fused.step({CameraFrame{0, ba, s}, CameraFrame{1, bad, s}}, 3 / 7.0);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("camera 'b': boxes[0]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(fused.step({CameraFrame{0, ba, s}, CameraFrame{0, ba, s}}, 3 / 7.0),
               InvalidArgument);
  EXPECT_THROW(fused.step({CameraFrame{2, ba, s}}, 3 / 7.0), InvalidArgument);
  ASSERT_EQ(fused.tracker().tracks().size(), before.size());
  for (std::size_t j = 0; j < before.size(); ++j) {
    EXPECT_EQ(fused.tracker().tracks()[j].state.mean, before[j].state.mean);
    EXPECT_EQ(fused.tracker().tracks()[j].existence, before[j].existence);
  }
  EXPECT_EQ(fused.tracker().frame(), 3);
}
