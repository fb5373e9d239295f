#pragma once
// A spatial clutter map: a non-homogeneous clutter density learned online from the stream, in
// the spirit of the clutter-map IPDA / JIPDA of Musicki and Evans ("Clutter map information for
// data association and track initialization", IEEE Trans. AES 40(2), 2004).
//
// Why. JIPDA weighs a detection in track j's gate against the clutter density lambda at that
// place. With one lambda = clutter_count / V for the whole image, the clutter of a real detector
// is assumed to be spread evenly; it is not. False boxes come back at the same places (a poster,
// a reflection, a pattern of the floor) and near people (part and duplicate boxes). There the
// true density is many times lambda, and a uniform lambda makes every such detection strong
// evidence (g_ij / lambda in the thousands for a gate of a few pixels on a 1920 x 1080 image):
// tracks are born on them and kept alive by them.
//
// Model. The measurement plane is cut into square cells of side s (LearningConfig::
// clutter_map_cell, measurement units: pixels in the image plane), with one node at the centre of
// each cell: node (a, b) at ((a + 1/2) s, (b + 1/2) s), unbounded (no image size needed). The
// clutter density at a point z is a mixture of the map and the uniform density,
//     lambda(z) = lambda_bar kappa(z),     kappa(z) = max(kappa_min, alpha k(z) + 1 - alpha),
//     k(z) = (C(z) / (A lambda_bar) + w) / (F + w),                               A = s^2,
// where lambda_bar = clutter_count / V is the learned global density
// (pedtrack/learning/detector_model.hpp), C(z) = sum_n t_n(z) C_n the bilinear interpolation
// (weights t_n(z) >= 0, summing to 1, of the four nodes around z) of the clutter mass C_n counted
// at the nodes, F the number of frames counted, and w (LearningConfig::clutter_map_prior_frames) a
// prior worth w frames of the global density.
// C(z) / (F A) is the moment estimate of the clutter density at z (the clutter counted within a
// cell's area, per frame), so k integrates to about V over the plane (a density ratio); the prior
// pulls a place seen little towards lambda_bar, and a map with nothing counted gives k = 1.
// alpha in (0, 1) is how much of the clutter the map explains: near 1 for a static camera whose
// false boxes come back at the same places, near 0 for a moving camera whose clutter moves with
// the scene. kappa_min (LearningConfig::clutter_map_floor) bounds how much cleaner than average
// a place may be taken to be: with the floor at 1 the map only finds the places with more clutter
// than average, the side that breeds false tracks; a place it has not seen keeps lambda_bar.
//
// Estimator. Measurement i's clutter mass is the E-step's c_i = u_i (1 - q_i) of
// pedtrack/learning/detector_model.hpp (u_i its unassigned probability, q_i the probability that an
// unassigned detection there is a new target). Each frame, first the mixture weight's online EM
// with the map as it was (the responsibility of the map for clutter point i is
// e_i = alpha k_i / (alpha k_i + 1 - alpha)):
//     E <- gamma E + sum_i c_i e_i,   M <- gamma M + sum_i c_i,
//     alpha = (E + alpha_0 m_0) / (M + m_0)          (prior alpha_0 = 1/2 worth m_0 = 20 clutter
//                                                     detections: not tuned),
// then the masses splatted onto the four nodes around z_i with the bilinear weights t_n(z_i) (the
// mass counted is the mass of the frame, sum_n t_n = 1), with exponential forgetting:
//     C_n <- gamma C_n + sum_i t_n(z_i) c_i,   F <- gamma F + 1,   gamma = 1 - 1 / memory_frames.
//
// Use. In JIPDA a joint event's likelihood is prod_{assigned (i, j)} P_D g_ij prod_{clutter i}
// lambda(z_i); divided by prod_i lambda(z_i) (the same for every event of the frame) it is
// prod_{(i, j)} P_D g_ij / lambda(z_i). So a non-homogeneous density is exactly the homogeneous
// one with column i of g scaled by lambda_bar / lambda(z_i) = 1 / kappa(z_i): the score-evidence
// factor rho_i becomes rho_i / kappa_i. The birth probability of an unassigned detection uses
// the same density: q_i = beta p_T(u_i) / (beta p_T(u_i) + kappa_i C p_C(u_i)), beta and C the
// birth and clutter rates per frame.
//
// Causality. kappa for frame k is read from frames 1..k-1 (the Tracker reads the map before the
// association and adds the frame after the step's last cancellation point, so a cancelled step
// leaves the map unchanged). Forgetting is lazy as in pedtrack/learning/detection_map.hpp: a node
// stores the frame of its last update and is scaled by gamma^(frames since) when read or updated.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include <Eigen/Core>

#include "pedtrack/config.hpp"
#include "pedtrack/detail/grid.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// The learned clutter density factor kappa(z) (see the header).
class ClutterMap {
 public:
  explicit ClutterMap(const LearningConfig& config = LearningConfig{})
      : cell_(config.clutter_map_cell),
        prior_(config.clutter_map_prior_frames),
        floor_(config.clutter_map_floor),
        gamma_(1.0 - 1.0 / config.memory_frames) {
    config.validate();
  }

  /// The largest clutter-density factor: far above any real place's (a place with one false
  /// box every frame on a 1920 x 1080 image is about 10^3), a bound for arithmetic only.
  static constexpr double kMaxFactor = 1e12;

  /// The prior of the mixture weight: alpha_0 = 1/2, worth m_0 = 20 clutter detections.
  static constexpr double kWeightPrior = 0.5, kWeightPriorMass = 20.0;

  /// The four nodes around point (x, y) and their bilinear weights t_n (summing to 1).
  struct Nodes {
    std::array<std::uint64_t, 4> keys{};
    std::array<double, 4> weights{};
  };

  /// The nodes around (x, y); throws InvalidArgument for a non-finite point.
  Nodes nodes_of(double x, double y) const {
    PEDTRACK_CHECK(std::isfinite(x) && std::isfinite(y), "clutter map: point (", x, ", ", y,
                   ") must be finite");
    // node (a, b) sits at ((a + 1/2) s, (b + 1/2) s): u = x / s - 1/2 in node units
    const double u = x / cell_ - 0.5, v = y / cell_ - 0.5;
    const double a = std::floor(u), b = std::floor(v);
    const double fu = u - a, fv = v - b;
    const auto ia = static_cast<std::int64_t>(a), ib = static_cast<std::int64_t>(b);
    Nodes n;
    n.keys = {key(ia, ib), key(ia + 1, ib), key(ia, ib + 1), key(ia + 1, ib + 1)};
    n.weights = {(1.0 - fu) * (1.0 - fv), fu * (1.0 - fv), (1.0 - fu) * fv, fu * fv};
    return n;
  }

  /// C(z): the interpolated clutter mass at (x, y) at the current frame.
  double mass_at(double x, double y) const {
    const Nodes n = nodes_of(x, y);
    double c = 0.0;
    for (std::size_t k = 0; k < 4; ++k) {
      if (n.weights[k] == 0.0) continue;
      const auto it = nodes_.find(n.keys[k]);
      if (it != nodes_.end()) c += n.weights[k] * decay(it->second.frame) * it->second.mass;
    }
    return c;
  }

  /// The map's own density ratio k(z) = (C(z) / (A lambda_bar) + w) / (F + w), lambda_bar > 0.
  double map_ratio_at(double x, double y, double global_density) const {
    PEDTRACK_ASSERT(global_density > 0.0);
    const double c = mass_at(x, y);
    return (c / (cell_ * cell_ * global_density) + prior_) / (frames_ + prior_);
  }

  /// alpha = (E + alpha_0 m_0) / (M + m_0): the learned weight of the map against the uniform
  /// density.
  double weight() const noexcept {
    return (weighted_ + kWeightPrior * kWeightPriorMass) / (clutter_ + kWeightPriorMass);
  }

  /// kappa = max(floor, alpha k + 1 - alpha) of a map ratio k (map_ratio_at), at most
  /// kMaxFactor: a ratio that is not finite (a global density that underflows, as with a
  /// surveillance area near the largest double) counts as the largest factor, so g_ij / kappa
  /// stays finite and the step goes on.
  double factor_of_ratio(double k) const {
    const double a = weight();
    const double kappa = a * k + (1.0 - a);
    if (!(kappa <= kMaxFactor)) return kMaxFactor;  // NaN too
    return kappa < floor_ ? floor_ : kappa;
  }
  /// kappa(z) at the current frame: max(floor, 1) before any frame was counted.
  double factor_at(double x, double y, double global_density) const {
    return factor_of_ratio(map_ratio_at(x, y, global_density));
  }

  /// One frame's learning from the points z_i, their clutter masses c_i and their map ratios
  /// k_i = map_ratio_at(z_i) read before it (the ratios the frame's association used): the
  /// mixture weight's E-step (responsibility of the map for clutter point i: alpha k_i /
  /// (alpha k_i + 1 - alpha)), then every mass added (add()), then next_frame().
  void learn_frame(const Eigen::Ref<const RowMatrixXd>& z, const Eigen::Ref<const VectorXd>& mass,
                   const Eigen::Ref<const VectorXd>& ratio) {
    PEDTRACK_ASSERT(z.rows() == mass.size() && ratio.size() == mass.size());
    const double a = weight();
    double weighted = 0.0, clutter = 0.0;
    for (Eigen::Index i = 0; i < mass.size(); ++i) {
      const double k = a * ratio(i);
      weighted += mass(i) * k / (k + 1.0 - a);
      clutter += mass(i);
    }
    weighted_ = gamma_ * weighted_ + weighted;
    clutter_ = gamma_ * clutter_ + clutter;
    for (Eigen::Index i = 0; i < mass.size(); ++i) add(z(i, 0), z(i, 1), mass(i));
    next_frame();
  }

  /// Adds one measurement's clutter mass c_i >= 0 at (x, y) in the current frame, split over its
  /// four nodes by the bilinear weights. Throws InvalidArgument (map unchanged) for a negative or
  /// non-finite mass or point.
  void add(double x, double y, double mass) {
    PEDTRACK_CHECK(std::isfinite(mass) && mass >= 0.0,
                   "clutter map: mass must be finite and >= 0, got ", mass);
    const Nodes n = nodes_of(x, y);
    if (mass == 0.0) return;
    for (std::size_t k = 0; k < 4; ++k) {
      if (n.weights[k] == 0.0) continue;
      Node& node = nodes_[n.keys[k]];
      node.mass = decay(node.frame) * node.mass + n.weights[k] * mass;
      node.frame = frame_;
    }
  }

  /// Ends the current frame: F <- gamma F + 1, and the next add() and factor_at() see one more
  /// frame of forgetting.
  void next_frame() noexcept {
    frames_ = gamma_ * frames_ + 1.0;
    ++frame_;
  }

  /// Forgets everything (kappa = 1 everywhere).
  void reset() noexcept {
    nodes_.clear();
    frame_ = 0;
    frames_ = 0.0;
    weighted_ = clutter_ = 0.0;
  }

  /// Nodes with a count.
  std::size_t nodes() const noexcept { return nodes_.size(); }
  /// F: the frames counted, with forgetting.
  double frames() const noexcept { return frames_; }

 private:
  friend struct CheckpointAccess;  // pedtrack/io/checkpoint.hpp: saves and restores the nodes

  struct Node {
    double mass = 0.0;
    std::int64_t frame = 0;
  };

  static std::uint64_t key(std::int64_t a, std::int64_t b) noexcept {
    return detail::grid_key(a, b);
  }
  double decay(std::int64_t since) const { return detail::forgetting(gamma_, frame_, since); }

  double cell_, prior_, floor_, gamma_;
  std::int64_t frame_ = 0;
  double frames_ = 0.0;
  double weighted_ = 0.0, clutter_ = 0.0;
  std::unordered_map<std::uint64_t, Node> nodes_;
};

}  // namespace pedtrack
