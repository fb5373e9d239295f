#pragma once
// What the tracker learns about the detector from the stream: the detection probability P_D,
// the clutter rate, the birth rate and the densities of the detection score for targets and for
// clutter. The score enters JIPDA as evidence instead of a hard threshold, in the spirit of
// amplitude-information PDA (Lerro and Bar-Shalom, "Automated tracking with target amplitude
// information", ACC 1990; "Interacting multiple model tracking with target amplitude feature",
// IEEE Trans. AES 29(2), 1993), where a measurement's amplitude a multiplies its target
// likelihood by p_T(a) and the clutter density by p_C(a).
//
// 1. Rank transform (invariance). A raw score s is replaced by its rank among the scores of the
//    last W detections, including the current frame's:
//        u(s) = (#{s' < s} + (#{s' = s} + 1) / 2) / (n + 1)         in (0, 1)
//    Only comparisons of scores enter, so any strictly increasing transform of the scores
//    (probabilities, 0-100, negative SVM margins, logits) gives the same u and the same tracks.
// 2. Score densities. p_T(u) and p_C(u) are histograms on B equal bins of (0, 1), with weak
//    Dirichlet priors: targets alpha_T(u) proportional to 2u, clutter alpha_C(u) to 2(1 - u),
//    each worth `prior_weight` detections (the only assumption: a higher score means "more likely
//    a person", which is what a score is).
// 3. The JIPDA weights use the learned values: g_ij -> g_ij rho(u_i), rho = p_T / p_C (the
//    clutter density lambda p_C(u_i) and the target likelihood g_ij p_T(u_i) of AI-PDA), P_D and
//    lambda = clutter_count / V from the estimates below.
// 4. Online EM (Cappe and Moulines, "On-line expectation-maximization algorithm for latent data
//    models", JRSS B 71(3), 2009, with exponential forgetting). Latent origin of measurement i:
//    an existing track, a new target, or clutter. E-step, from this frame's JIPDA marginals:
//        w_i  = sum_j P(H^j, H_i^j | Z) = 1 - unassigned_i                  existing track
//        q_i  = beta_N p_T(u_i) / (beta_N p_T(u_i) + lambda_C p_C(u_i))      new | unassigned
//        n_i  = unassigned_i q_i,   c_i = unassigned_i (1 - q_i)              new, clutter
//    sufficient statistics, each S <- gamma S + (this frame), gamma = 1 - 1 / memory_frames:
//        D = sum_i w_i,  R = sum_j r_j^+ P_G,  N = sum_i n_i,  C = sum_i c_i,  F = frames,
//        T_b = sum_{i in bin b} (w_i + n_i),   K_b = sum_{i in bin b} c_i
//    M-step (priors as pseudo-counts):
//        P_D = (D + P_D0 prior_weight) / (R + prior_weight), clamped into [p_min, p_max]
//    With the occlusion model (pedtrack/occlusion.hpp) track j is detected with P_D,j = P_D f_j,
//    f_j its visibility factor, and P_D is the base (unoccluded) rate: R = P_G sum_j f_j r_j^+
//    (the Tracker's expected_targets). Then E[D] = sum_j P_D f_j P_G r_j = P_D R, so D / R is the
//    moment estimate of the base P_D (the exposure-weighted rate of a Poisson count; it is the
//    maximum-likelihood estimate when every f_j is 0 or 1, and f_j = 1 gives the formula above).
//    A fully hidden track (f_j -> 0) adds neither detections nor exposure, so occlusions no
//    longer pull the learned P_D down.
//        clutter_count = (C + c0 prior_frames) / (F + prior_frames), beta_N likewise
//        p_T(b) = B (alpha_T,b + T_b) / sum_b (alpha_T,b + T_b), p_C likewise with K
//    The parameters used for frame k are those learned from frames 1..k-1 (causal, streamable).
//    Convergence: the prior's weight halves after about prior_weight / (detections per frame)
//    frames; the statistics forget with time constant memory_frames, so the estimates follow a
//    change of detector or scene within about that many frames.
// 5. Birth. A measurement whose unassigned mass passes the birth threshold starts a track with
//    existence q_i: the posterior probability that an unassigned detection of that score is a
//    new target.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <deque>
#include <vector>

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// The causal rank transform of scores over a sliding window (step 1 above).
class ScoreRanks {
 public:
  explicit ScoreRanks(int window = 2048) : window_(static_cast<std::size_t>(window)) {
    PEDTRACK_CHECK(window >= 1, "score window must be >= 1, got ", window);
  }

  /// Adds scores to the window (oldest dropped first).
  void add(double s) {
    sorted_.insert(std::upper_bound(sorted_.begin(), sorted_.end(), s), s);
    order_.push_back(s);
    if (order_.size() > window_) {
      const double old = order_.front();
      order_.pop_front();
      sorted_.erase(std::lower_bound(sorted_.begin(), sorted_.end(), old));
    }
  }

  /// u(s) in (0, 1): the mid-rank of s among the window's scores.
  double rank(double s) const {
    const auto lo = std::lower_bound(sorted_.begin(), sorted_.end(), s);
    const auto hi = std::upper_bound(lo, sorted_.end(), s);
    const double less = static_cast<double>(lo - sorted_.begin());
    const double equal = static_cast<double>(hi - lo);
    return (less + 0.5 * (equal + 1.0)) / (static_cast<double>(sorted_.size()) + 1.0);
  }

  std::size_t size() const noexcept { return sorted_.size(); }

 private:
  std::size_t window_;
  std::vector<double> sorted_;
  std::deque<double> order_;
};

/// One frame's evidence for the M-step: the E-step's inputs.
struct DetectorEvidence {
  Eigen::Ref<const VectorXd> ranks;       ///< u_i of the frame's measurements
  Eigen::Ref<const VectorXd> unassigned;  ///< 1 - sum_j P(H^j, H_i^j | Z) per measurement
  /// P_G sum_j f_j r_j^+ over the tracks that existed before (f_j = 1 without occlusion model)
  double expected_targets = 0.0;
};

/// The learned detector and scene parameters (steps 2-5 above).
class DetectorModel {
 public:
  /// Lower and upper bound of the learned P_D: a detector that never or always sees a target
  /// would make a track's existence jump to 0 or 1 on one frame.
  static constexpr double kMinDetect = 0.05, kMaxDetect = 0.99;
  /// Smallest learned rate [per frame] and density: keeps every log finite.
  static constexpr double kMinRate = 1e-3, kMinDensity = 1e-3;

  DetectorModel(const LearningConfig& learning, const JipdaConfig& prior)
      : c_(learning), p_detect0_(prior.p_detect), clutter0_(prior.clutter_count),
        births0_(learning.birth_rate), ranks_(learning.score_window),
        gamma_(1.0 - 1.0 / learning.memory_frames),
        target_(static_cast<std::size_t>(learning.score_bins), 0.0),
        clutter_(static_cast<std::size_t>(learning.score_bins), 0.0) {}

  double p_detect() const {
    if (!c_.learn_rates) return p_detect0_;
    const double w = c_.prior_weight;
    return std::clamp((detected_ + p_detect0_ * w) / (expected_ + w), kMinDetect, kMaxDetect);
  }
  double clutter_count() const {
    if (!c_.learn_rates) return clutter0_;
    return std::max((clutter_n_ + clutter0_ * c_.prior_frames) / (frames_ + c_.prior_frames),
                    kMinRate);
  }
  double birth_count() const {
    if (!c_.learn_rates) return births0_;
    return std::max((births_n_ + births0_ * c_.prior_frames) / (frames_ + c_.prior_frames),
                    kMinRate);
  }

  /// Adds the frame's scores to the rank window, then returns their ranks u_i.
  VectorXd rank_frame(const Eigen::Ref<const VectorXd>& scores) {
    for (Eigen::Index i = 0; i < scores.size(); ++i) ranks_.add(scores(i));
    VectorXd u(scores.size());
    for (Eigen::Index i = 0; i < scores.size(); ++i) u(i) = ranks_.rank(scores(i));
    return u;
  }

  /// p_T(u), p_C(u): piecewise-constant densities on (0, 1).
  double target_density(double u) const { return density(target_, u, true); }
  double clutter_density(double u) const { return density(clutter_, u, false); }
  /// log rho(u) = log p_T(u) - log p_C(u).
  double log_score_ratio(double u) const {
    return std::log(target_density(u)) - std::log(clutter_density(u));
  }
  /// q(u): probability that an unassigned detection of rank u is a new target.
  double new_target_probability(double u) const {
    const double b = birth_count() * target_density(u);
    const double c = clutter_count() * clutter_density(u);
    return b / (b + c);
  }

  /// The E- and M-step of one frame (after its association).
  void learn(const DetectorEvidence& e) {
    PEDTRACK_ASSERT(e.ranks.size() == e.unassigned.size());
    double detected = 0.0, births = 0.0, clutter = 0.0;
    std::vector<double> t(target_.size(), 0.0), k(clutter_.size(), 0.0);
    for (Eigen::Index i = 0; i < e.ranks.size(); ++i) {
      const double un = std::clamp(e.unassigned(i), 0.0, 1.0);
      const double q = new_target_probability(e.ranks(i));
      const std::size_t b = bin(e.ranks(i));
      detected += 1.0 - un;
      births += un * q;
      clutter += un * (1.0 - q);
      t[b] += (1.0 - un) + un * q;
      k[b] += un * (1.0 - q);
    }
    detected_ = gamma_ * detected_ + detected;
    expected_ = gamma_ * expected_ + e.expected_targets;
    births_n_ = gamma_ * births_n_ + births;
    clutter_n_ = gamma_ * clutter_n_ + clutter;
    frames_ = gamma_ * frames_ + 1.0;
    for (std::size_t b = 0; b < target_.size(); ++b) {
      target_[b] = gamma_ * target_[b] + t[b];
      clutter_[b] = gamma_ * clutter_[b] + k[b];
    }
  }

 private:
  std::size_t bin(double u) const {
    const auto b = static_cast<std::size_t>(u * static_cast<double>(target_.size()));
    return std::min(b, target_.size() - 1);
  }

  /// Prior pseudo-count of bin b: a ramp up (targets) or down (clutter), prior_weight in all.
  double prior(std::size_t b, bool rising) const {
    const double bins = static_cast<double>(target_.size());
    const double centre = (static_cast<double>(b) + 0.5) / bins;
    return c_.prior_weight * (rising ? 2.0 * centre : 2.0 * (1.0 - centre)) / bins;
  }

  double density(const std::vector<double>& counts, double u, bool rising) const {
    if (!c_.score_evidence) return 1.0;
    double total = 0.0;
    for (std::size_t b = 0; b < counts.size(); ++b) total += prior(b, rising) + counts[b];
    const std::size_t b = bin(u);
    const double p = static_cast<double>(counts.size()) * (prior(b, rising) + counts[b]) / total;
    return std::max(p, kMinDensity);
  }

  LearningConfig c_;
  double p_detect0_, clutter0_, births0_;
  ScoreRanks ranks_;
  double gamma_;
  std::vector<double> target_, clutter_;
  double detected_ = 0.0, expected_ = 0.0, births_n_ = 0.0, clutter_n_ = 0.0, frames_ = 0.0;
};

}  // namespace pedtrack
