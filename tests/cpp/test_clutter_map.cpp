// pedtrack/learning/clutter_map.hpp: the interpolated mass against a tent-function sum written out,
// the lazy forgetting and the mixture weight against an eager replay of the formulas, the empty
// map, JIPDA with a non-homogeneous clutter density (columns scaled by 1 / kappa_i) against a
// brute-force enumeration with lambda_i per measurement, the messages, and the Tracker: a false
// box that comes back at one place is reported for fewer frames with the map, a cancelled step
// leaves the map unchanged, and a checkpoint restores it exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/association/jipda.hpp"
#include "pedtrack/learning/clutter_map.hpp"
#include "pedtrack/runtime/tracker.hpp"

using namespace pedtrack;

namespace {

LearningConfig map_config(double cell, double floor, double memory, double prior) {
  LearningConfig c;
  c.score_evidence = true;
  c.learn_rates = true;
  c.clutter_map = true;
  c.clutter_map_cell = cell;
  c.clutter_map_floor = floor;
  c.memory_frames = memory;
  c.clutter_map_prior_frames = prior;
  return c;
}

// The bilinear weight of node (a, b) for point (x, y) as a product of tent functions:
// max(0, 1 - |x / s - 1/2 - a|) max(0, 1 - |y / s - 1/2 - b|).
double tent(double x, double y, double s, long a, long b) {
  const double du = std::abs(x / s - 0.5 - static_cast<double>(a));
  const double dv = std::abs(y / s - 0.5 - static_cast<double>(b));
  return std::max(0.0, 1.0 - du) * std::max(0.0, 1.0 - dv);
}

struct Point {
  double x, y, mass;
  long frame;
};

// C(z) = sum_points gamma^(now - frame) m_p sum_nodes tent_n(p) tent_n(z), over every node near
// z (all others have tent_n(z) = 0).
double brute_mass(const std::vector<Point>& points, double x, double y, double s, double gamma,
                  long now) {
  double c = 0.0;
  const long a0 = static_cast<long>(std::floor(x / s)) - 2, b0 = static_cast<long>(std::floor(y / s)) - 2;
  for (const Point& p : points)
    for (long a = a0; a <= a0 + 4; ++a)
      for (long b = b0; b <= b0 + 4; ++b)
        c += std::pow(gamma, static_cast<double>(now - p.frame)) * p.mass *
             tent(p.x, p.y, s, a, b) * tent(x, y, s, a, b);
  return c;
}

}  // namespace

TEST(ClutterMap, AnEmptyMapIsTheHomogeneousDensity) {
  ClutterMap map(map_config(32.0, 1.0, 100.0, 50.0));
  EXPECT_EQ(map.factor_at(100.0, 200.0, 1e-6), 1.0);
  EXPECT_EQ(map.map_ratio_at(-5.0, 3.0, 1e-6), 1.0);
  EXPECT_EQ(map.weight(), ClutterMap::kWeightPrior);
  ClutterMap low(map_config(32.0, 0.2, 100.0, 50.0));
  EXPECT_EQ(low.factor_at(100.0, 200.0, 1e-6), 1.0);
  // Frames without clutter: k = w / (F + w) below 1, kept at the floor.
  for (int k = 0; k < 10; ++k) low.learn_frame(RowMatrixXd(0, 2), VectorXd(0), VectorXd(0));
  EXPECT_GE(low.factor_at(100.0, 200.0, 1e-6), 0.2);
  EXPECT_LT(low.factor_at(100.0, 200.0, 1e-6), 1.0);
}

TEST(ClutterMap, MassAndFactorMatchAnEagerReplayOfTheFormulas) {
  const double s = 20.0, memory = 30.0, prior = 7.0, gamma = 1.0 - 1.0 / memory;
  ClutterMap map(map_config(s, 1e-6, memory, prior));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(-50.0, 150.0), mass(0.0, 1.0);
  std::vector<Point> points;
  double frames = 0.0, weighted = 0.0, clutter = 0.0;
  const double a0 = ClutterMap::kWeightPrior, m0 = ClutterMap::kWeightPriorMass;
  const double lambda = 2e-5;  // about the clutter mass per frame over the 200 x 200 region
  for (long f = 0; f < 60; ++f) {
    const int n = static_cast<int>(rng() % 4);
    RowMatrixXd z(n, 2);
    VectorXd m(n);
    for (int i = 0; i < n; ++i) {
      // a hot spot near (60, 60) every other point, the rest spread out
      z(i, 0) = i % 2 == 0 ? 60.0 + 3.0 * mass(rng) : pos(rng);
      z(i, 1) = i % 2 == 0 ? 60.0 - 3.0 * mass(rng) : pos(rng);
      m(i) = mass(rng);
    }
    // the mixture weight's E-step, written out with the brute-force mass
    const double alpha = (weighted + a0 * m0) / (clutter + m0);
    EXPECT_NEAR(map.weight(), alpha, 1e-12) << f;
    double w_frame = 0.0, c_frame = 0.0;
    VectorXd ratio(n);  // what the association read: the map's own ratios, checked here
    for (int i = 0; i < n; ++i) {
      const double k =
          (brute_mass(points, z(i, 0), z(i, 1), s, gamma, f) / (s * s * lambda) + prior) /
          (frames + prior);
      ratio(i) = map.map_ratio_at(z(i, 0), z(i, 1), lambda);
      EXPECT_NEAR(ratio(i), k, 1e-9 * (1.0 + k)) << f;
      w_frame += m(i) * alpha * k / (alpha * k + 1.0 - alpha);
      c_frame += m(i);
    }
    weighted = gamma * weighted + w_frame;
    clutter = gamma * clutter + c_frame;
    map.learn_frame(z, m, ratio);
    for (int i = 0; i < n; ++i) points.push_back({z(i, 0), z(i, 1), m(i), f});
    frames = gamma * frames + 1.0;
    EXPECT_NEAR(map.frames(), frames, 1e-12);
    // probe points: the hot spot, a cell edge, a node centre, far away
    for (const auto& [x, y] : {std::pair{61.0, 59.0}, std::pair{40.0, 40.0}, std::pair{10.0, 10.0},
                               std::pair{-33.3, 127.0}, std::pair{500.0, 500.0}}) {
      const double c = brute_mass(points, x, y, s, gamma, f + 1);
      EXPECT_NEAR(map.mass_at(x, y), c, 1e-9 * (1.0 + c)) << f << " " << x << " " << y;
      const double k = (c / (s * s * lambda) + prior) / (frames + prior);
      const double a = (weighted + a0 * m0) / (clutter + m0);
      EXPECT_NEAR(map.factor_at(x, y, lambda), std::max(1e-6, a * k + 1.0 - a),
                  1e-9 * (1.0 + k))
          << f;
    }
  }
  // The hot spot explains most of the clutter: its factor is far above 1, far away is not.
  EXPECT_GT(map.factor_at(61.0, 59.0, lambda), 5.0);
  EXPECT_LT(map.factor_at(500.0, 500.0, lambda), 1.0);
}

TEST(ClutterMap, JipdaWithColumnsOverKappaIsJipdaWithClutterDensityPerMeasurement) {
  // Brute force: every joint event's weight prod_{assigned (i, j)} P_D P_G r_j g_ij /
  // lambda_i prod_{missed j} (1 - P_D P_G r_j), lambda_i = lambda kappa_i.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const int t = 1 + static_cast<int>(rng() % 3), n = 1 + static_cast<int>(rng() % 4);
    RowMatrixXd g(t, n);
    for (int j = 0; j < t; ++j)
      for (int i = 0; i < n; ++i) g(j, i) = u(rng) < 0.25 ? 0.0 : 0.5 * u(rng);
    VectorXd r(t), kappa(n);
    for (int j = 0; j < t; ++j) r(j) = 0.05 + 0.9 * u(rng);
    for (int i = 0; i < n; ++i) kappa(i) = 0.5 + 20.0 * u(rng);
    const double pd = 0.8, pg = 0.97, lambda = 0.03;
    long double total = 0.0L;
    std::vector<long double> taken(static_cast<std::size_t>(n), 0.0L);
    std::vector<long double> alive(static_cast<std::size_t>(t), 0.0L);
    std::vector<int> choice(static_cast<std::size_t>(t), -1);
    std::vector<bool> used(static_cast<std::size_t>(n), false);
    auto visit = [&](auto&& self, int j, long double w) -> void {
      if (j == t) {
        total += w;
        for (int k = 0; k < t; ++k) {
          if (choice[k] >= 0) {
            taken[static_cast<std::size_t>(choice[k])] += w;
            alive[static_cast<std::size_t>(k)] += w;
          } else {
            const long double q = pd * pg;
            alive[static_cast<std::size_t>(k)] += w * (1.0L - q) * r(k) / (1.0L - q * r(k));
          }
        }
        return;
      }
      choice[j] = -1;
      self(self, j + 1, w * (1.0L - pd * pg * r(j)));
      for (int i = 0; i < n; ++i) {
        if (used[i] || g(j, i) <= 0.0) continue;
        used[i] = true;
        choice[j] = i;
        self(self, j + 1, w * pd * pg * r(j) * g(j, i) / (lambda * kappa(i)));
        used[i] = false;
      }
      choice[j] = -1;
    };
    visit(visit, 0, 1.0L);
    RowMatrixXd scaled = g;
    for (int i = 0; i < n; ++i) scaled.col(i) /= kappa(i);
    JipdaAssociationOptions o;
    o.p_detect = pd;
    o.p_gate = pg;
    o.clutter_density = lambda;
    const JipdaAssociation a = jipda_association(scaled, r, o);
    for (int i = 0; i < n; ++i)
      EXPECT_NEAR(a.measurement_unassigned(i),
                  static_cast<double>(1.0L - taken[static_cast<std::size_t>(i)] / total), 1e-12)
          << trial;
    for (int j = 0; j < t; ++j)
      EXPECT_NEAR(a.existence(j), static_cast<double>(alive[static_cast<std::size_t>(j)] / total),
                  1e-12)
          << trial;
  }
}

TEST(ClutterMap, MessagesNameTheField) {
  ClutterMap map(map_config(32.0, 1.0, 100.0, 50.0));
  EXPECT_THROW(map.add(NAN, 1.0, 1.0), InvalidArgument);
  EXPECT_THROW(map.add(1.0, 1.0, -1.0), InvalidArgument);
  EXPECT_EQ(map.nodes(), 0u);
  LearningConfig c = map_config(0.0, 1.0, 100.0, 50.0);
  try {
    c.validate();
    FAIL() << "validated";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("learning.clutter_map_cell"), std::string::npos)
        << e.what();
  }
  c = map_config(32.0, 1.0, 100.0, 50.0);
  c.score_evidence = c.learn_rates = false;
  try {
    c.validate();
    FAIL() << "validated";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("learning.clutter_map needs"), std::string::npos)
        << e.what();
  }
}

namespace {

// Two pedestrians walking across a 640 x 480 image with high scores, and a false box at one
// place in 70 % of the frames with a low score (seeded).
std::vector<std::pair<RowMatrixXd, VectorXd>> scene() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::pair<RowMatrixXd, VectorXd>> frames;
  for (int k = 0; k < 300; ++k) {
    std::vector<Eigen::RowVector4d> b;
    std::vector<double> s;
    for (int p = 0; p < 2; ++p) {
      const double x = std::fmod(50.0 + 3.0 * k + 250.0 * p, 600.0);
      if (u(rng) < 0.9) {
        b.emplace_back(x - 15.0, 150.0 + 120.0 * p, x + 15.0, 230.0 + 120.0 * p);
        s.push_back(0.8 + 0.2 * u(rng));
      }
    }
    if (u(rng) < 0.7) {
      b.emplace_back(400.0 + u(rng), 40.0 + u(rng), 430.0, 120.0);
      s.push_back(0.3 + 0.2 * u(rng));
    }
    // low-score clutter spread over the image
    const int n = static_cast<int>(rng() % 3);
    for (int i = 0; i < n; ++i) {
      const double x = 600.0 * u(rng), y = 380.0 * u(rng);
      b.emplace_back(x, y, x + 30.0, y + 80.0);
      s.push_back(0.5 * u(rng));
    }
    RowMatrixXd boxes(static_cast<Eigen::Index>(b.size()), 4);
    VectorXd scores(static_cast<Eigen::Index>(s.size()));
    for (std::size_t i = 0; i < b.size(); ++i) {
      boxes.row(static_cast<Eigen::Index>(i)) = b[i];
      scores(static_cast<Eigen::Index>(i)) = s[i];
    }
    frames.emplace_back(boxes, scores);
  }
  return frames;
}

TrackerConfig scene_config(bool map) {
  TrackerConfig c = TrackerConfig::image_plane();
  c.surveillance_area = 640.0 * 480.0;
  c.learning.clutter_map = map;
  // A prior of 50 frames (the default's 1000 needs a longer scene): the map must learn the place
  // while the false box's track is still tentative; once a track holds the box, its detections
  // are assigned, not clutter, and the map no longer sees them.
  c.learning.clutter_map_prior_frames = 50.0;
  return c;
}

// Reported (confirmed, existence >= report.min_existence) boxes whose centre is within 20 px of
// the false box's centre (415, 80).
int reported_at_false_box(Tracker& t, const std::vector<std::pair<RowMatrixXd, VectorXd>>& f) {
  const RowMatrixXd none(0, 0);
  int count = 0;
  for (const auto& [boxes, scores] : f) {
    const FrameResult r = t.step(FrameView{boxes, scores, none, none, std::nullopt});
    for (Eigen::Index j = 0; j < r.boxes.rows(); ++j) {
      if (!r.confirmed[static_cast<std::size_t>(j)] ||
          r.existence(j) < t.config().report.min_existence)
        continue;
      const double cx = 0.5 * (r.boxes(j, 0) + r.boxes(j, 2));
      const double cy = 0.5 * (r.boxes(j, 1) + r.boxes(j, 3));
      if (std::hypot(cx - 415.0, cy - 80.0) < 20.0) ++count;
    }
  }
  return count;
}

}  // namespace

TEST(ClutterMap, TrackerReportsAFalseBoxThatComesBackAtOnePlaceForFewerFrames) {
  const auto frames = scene();
  Tracker off(scene_config(false)), on(scene_config(true));
  const int without = reported_at_false_box(off, frames);
  const int with = reported_at_false_box(on, frames);
  EXPECT_GT(without, 100);       // the homogeneous model reports it most of the time
  EXPECT_LT(with, without / 2);  // the map learns the place
  EXPECT_EQ(off.clutter_map().nodes(), 0u);
  EXPECT_GT(on.clutter_map().nodes(), 0u);
  EXPECT_GT(on.clutter_map().factor_at(415.0, 120.0, on.detector_model().clutter_count() /
                                                          on.config().surveillance_area),
            3.0);
  on.reset();
  EXPECT_EQ(on.clutter_map().nodes(), 0u);
}

TEST(ClutterMap, CancelledStepAndCheckpointLeaveTheMapAsItWas) {
  struct Cancelled {};
  const Interrupt cancel([] { throw Cancelled{}; });
  const auto frames = scene();
  Tracker a(scene_config(true)), b(scene_config(true));
  const RowMatrixXd none(0, 0);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const FrameView f{frames[k].first, frames[k].second, none, none, std::nullopt};
    if (k % 3 == 0) {
      EXPECT_THROW(a.step(f, cancel), Cancelled);
    }
    const FrameResult ra = a.step(f);
    const FrameResult rb = b.step(f);
    ASSERT_EQ(ra.ids, rb.ids) << k;
    EXPECT_EIGEN_NEAR(ra.existence, rb.existence, 0.0);
    if (k == 150) {  // a continues from its checkpoint
      a = Tracker::load_state(a.save_state());
      EXPECT_EQ(a.clutter_map().nodes(), b.clutter_map().nodes());
    }
  }
  EXPECT_EQ(a.save_state(), b.save_state());
}
