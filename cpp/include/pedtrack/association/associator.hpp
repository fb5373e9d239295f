#pragma once
// The association step of a Tracker, one value type per method, each composed of the free
// functions that do the work:
//
//   JipdaAssociator  likelihood g_ij (pedtrack/association/likelihood.hpp, with the appearance
//                    ratio when the frame has embeddings) -> jipda_association
//                    (pedtrack/association/jipda.hpp)
//   GnnAssociator    costs (pedtrack/association/gnn.hpp, appearance distances from each track's
//                    memory) -> linear assignment (pedtrack/association/assignment.hpp): per
//                    connected component of the allowed gated pairs when pairs outside the gate are
//                    forbidden, else of the whole T x n cost matrix
//
// Both map (tracks, squared distances d2 or the gated pairs, measurements) to an Association
// (pedtrack/association/association.hpp); the Tracker holds one of them in an std::variant.

#include <Eigen/Core>
#include <optional>
#include <variant>
#include <vector>

#include "pedtrack/association/association.hpp"
#include "pedtrack/association/gating.hpp"
#include "pedtrack/association/gnn.hpp"
#include "pedtrack/association/jipda.hpp"
#include "pedtrack/association/likelihood.hpp"
#include "pedtrack/association/sparse_gating.hpp"
#include "pedtrack/config.hpp"
#include "pedtrack/filter/track.hpp"
#include "pedtrack/learning/detector_model.hpp"
#include "pedtrack/learning/embedding_memory.hpp"

namespace pedtrack {

/// Exact JIPDA association (the paper's Sec. V).
class JipdaAssociator {
 public:
  explicit JipdaAssociator(const TrackerConfig& c)
      : appearance_(c.appearance), gate_(gate_threshold(c.jipda.p_gate, kMeasurementDim)),
        hard_in_clusters_(c.jipda.hard_in_clusters), surveillance_area_(c.surveillance_area),
        learning_(c.learning.score_evidence || c.learning.learn_rates) {
    options_.p_detect = c.jipda.p_detect;
    options_.p_gate = c.jipda.p_gate;
    options_.clutter_density = c.jipda.clutter_count / c.surveillance_area;
    options_.max_exact_nodes = c.jipda.max_exact_nodes;
    options_.max_frame_nodes = c.jipda.max_frame_nodes;
  }

  double gate() const noexcept { return gate_; }

  /// `detector`: the learned detector model (P_D, clutter rate, score densities) and `ranks` the
  /// score ranks u_i of the measurements, or nullptr to use the configured values.
  /// `pair_log_det`: log|S_ij| with per-measurement noise (T x n), or nullptr. The gated pairs
  /// come from `d2_pairs` (d^2 <= gamma, sparse gating) or, when it is nullptr, from the dense d2.
  /// `detect_factors`: f_j in (0, 1] per track, P_D,j = P_D f_j (pedtrack/learning/occlusion.hpp),
  /// or nullptr for one P_D. `clutter_factors`: kappa_i per measurement, the clutter density at
  /// measurement i over the global one (pedtrack/learning/clutter_map.hpp), or nullptr for kappa_i
  /// = 1; read with the learned model only (g_ij / kappa_i, exact for a non-homogeneous density).
  void operator()(const std::vector<Track>& tracks,
                  const std::vector<Innovation<kStateDim, kMeasurementDim>>& innovations,
                  const Eigen::Ref<const RowMatrixXd>& d2, const SparseRows* d2_pairs,
                  const Measurements& m, const DetectorModel* detector,
                  const Eigen::Ref<const VectorXd>& ranks,
                  const RowMatrixXd* pair_log_det, const Interrupt* interrupt,
                  const VectorXd* detect_factors, const VectorXd* clutter_factors,
                  Association& out) const {
    const auto t = static_cast<Eigen::Index>(tracks.size());
    RowMatrixXd log_ratio;
    if (m.has_embeddings()) {
      std::vector<const AppearanceMemory*> memories;
      memories.reserve(tracks.size());
      for (const auto& track : tracks) memories.push_back(&track.appearance);
      log_ratio = appearance_log_ratios(memories, m.embeddings, appearance_);
    }
    JipdaAssociationOptions options = options_;
    options.interrupt = interrupt;
    // the score evidence rho(u_i), a factor of g_ij
    std::optional<Eigen::Ref<const VectorXd>> column_ratio;
    if (learning_ && detector != nullptr) {
      score_ratio_.resize(m.size());
      for (Eigen::Index i = 0; i < m.size(); ++i) score_ratio_(i) = detector->score_ratio(ranks(i));
      if (clutter_factors != nullptr) {
        PEDTRACK_ASSERT(clutter_factors->size() == m.size());
        for (Eigen::Index i = 0; i < m.size(); ++i) score_ratio_(i) /= (*clutter_factors)(i);
      }
      column_ratio.emplace(score_ratio_.view());
      options.p_detect = detector->p_detect();
      options.clutter_density = detector->clutter_count() / surveillance_area_;
    } else if (clutter_factors != nullptr) {  // lambda_i = lambda kappa_i without learning
      PEDTRACK_ASSERT(clutter_factors->size() == m.size());
      score_ratio_.resize(m.size());
      for (Eigen::Index i = 0; i < m.size(); ++i) score_ratio_(i) = 1.0 / (*clutter_factors)(i);
      column_ratio.emplace(score_ratio_.view());
    }
    // Into buffers kept between frames (the associator belongs to one Tracker, whose steps
    // never run at once).
    if (d2_pairs == nullptr) {
      gated_pairs_from_dense(d2, gate_, d2_pairs_);
      d2_pairs = &d2_pairs_;
    }
    gated_likelihood_pairs(innovations, *d2_pairs, options.p_gate, log_ratio, pair_log_det,
                           likelihood_, column_ratio ? &*column_ratio : nullptr);
    existence_.resize(t);
    for (Eigen::Index j = 0; j < t; ++j)
      existence_(j) = tracks[static_cast<std::size_t>(j)].existence;
    if (detect_factors != nullptr) {
      track_p_detect_ = options.p_detect * *detect_factors;
      options.track_p_detect = &track_p_detect_;
    }
    // Arguments formed above from gating, the checked likelihoods and the engine's own
    // existences: no second check (detail::jipda_marginals_unchecked).
    detail::jipda_marginals_unchecked(likelihood_, existence_.view(), options, marginals_,
                                      workspace_);
    association_from_jipda(likelihood_, marginals_, out);
    if (hard_in_clusters_ && t > 0) {
      const auto event =
          most_likely_joint_event(likelihood_.dense(), existence_.view(), options.p_detect,
                                  options.p_gate, options.clutter_density, options.track_p_detect);
      out.hard_measurement.assign(static_cast<std::size_t>(t), Association::kPdaUpdate);
      for (std::size_t j = 0; j < out.hard_measurement.size(); ++j) {
        const int cluster = marginals_.cluster_of_track[j];
        if (marginals_.cluster_sizes[static_cast<std::size_t>(cluster)] > 1)
          out.hard_measurement[j] = event[j];
      }
    }
  }

 private:
  AppearanceConfig appearance_;
  double gate_;
  bool hard_in_clusters_;
  double surveillance_area_;
  bool learning_;
  JipdaAssociationOptions options_;
  // Per-frame storage kept between frames.
  mutable SparseRows d2_pairs_;          ///< gated pairs of a dense d2
  mutable SparseRows likelihood_;        ///< g_ij on the gated pairs
  mutable VectorBuffer existence_;       ///< r_j
  mutable VectorXd track_p_detect_;      ///< P_D,j (occlusion model)
  mutable JipdaMarginals marginals_;
  mutable JipdaWorkspace workspace_;
  mutable VectorBuffer score_ratio_;     ///< score ratio rho(u_i) of each measurement (learning)
};

/// Global nearest neighbour association (the paper's appearance tracker, or kinematic).
class GnnAssociator {
 public:
  explicit GnnAssociator(const TrackerConfig& c)
      : config_(c.gnn), gate_(gate_threshold(c.gnn.p_gate, kMeasurementDim)) {}

  double gate() const noexcept { return gate_; }

  void operator()(const std::vector<Track>& tracks,
                  const std::vector<Innovation<kStateDim, kMeasurementDim>>& /*innovations*/,
                  const Eigen::Ref<const RowMatrixXd>& d2, const SparseRows* d2_pairs,
                  const Measurements& m, const DetectorModel* /*detector*/,
                  const Eigen::Ref<const VectorXd>& /*ranks*/,
                  const RowMatrixXd* /*pair_log_det*/,
                  const Interrupt* interrupt, const VectorXd* /*detect_factors*/,
                  const VectorXd* /*clutter_factors*/, Association& out) const {
    const auto distance = [&](Eigen::Index j, Eigen::Index i) {
      return tracks[static_cast<std::size_t>(j)].appearance.distance(m.embeddings.row(i),
                                                                     config_.memory);
    };
    if (d2_pairs != nullptr) {  // gated: per connected component of the allowed pairs
      gnn_association_sparse(*d2_pairs, GnnCostRule(config_, gate_, m.has_embeddings()),
                             distance, interrupt, workspace_, out);
      return;
    }
    RowMatrixXd appearance;
    if (m.has_embeddings()) {
      appearance.resize(d2.rows(), d2.cols());
      for (Eigen::Index j = 0; j < d2.rows(); ++j)
        for (Eigen::Index i = 0; i < d2.cols(); ++i) appearance(j, i) = distance(j, i);
    }
    const RowMatrixXd cost = gnn_costs(d2, appearance, config_, gate_);
    if (interrupt != nullptr) interrupt->check_now();  // the assignment itself is not polled
    solve_assignment(cost, workspace_.assignment, workspace_.solver);
    hard_association(workspace_.assignment.row_to_col, cost.cols(), out);
  }

 private:
  GnnConfig config_;
  double gate_;
  mutable GnnWorkspace workspace_;  ///< per-frame storage kept between frames
};

using Associator = std::variant<JipdaAssociator, GnnAssociator>;

/// The associator of `config.method`.
inline Associator make_associator(const TrackerConfig& config) {
  if (config.method == Method::kJipda) return JipdaAssociator(config);
  return GnnAssociator(config);
}

/// The memory rules of `config.method`.
inline MemoryRules memory_rules(const TrackerConfig& config) {
  return config.method == Method::kJipda ? MemoryRules::jipda(config.appearance)
                                         : MemoryRules::gnn(config.gnn);
}

}  // namespace pedtrack
