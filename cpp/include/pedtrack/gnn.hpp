#pragma once
// Global nearest neighbour association: the paper's appearance tracker, generalised with a
// kinematic term. For track j and measurement i
//
//   cost_ij = w a_ij + (1 - w) d^2_ij / gamma
//     a_ij    = cosine distance of detection i's unit embedding to track j's memory, in [0, 2]
//               (pedtrack/embedding_memory.hpp; +inf for an empty memory)
//     d^2_ij  = squared Mahalanobis distance, gamma = chi2^-1(P_G, 2) (d^2 / gamma <= 1 inside
//               the gate)
//     w       = GnnConfig::appearance_weight, 0 without embeddings (kinematic GNN)
//
// and a pair is forbidden (+inf) when it is outside the gate (with kinematic_gate, or always
// without embeddings), when a_ij > max_appearance_distance (with embeddings and w > 0), or when
// cost_ij > max_cost. The minimum-cost assignment that matches the most allowed pairs
// (pedtrack/assignment.hpp) decides the matches.

#include <Eigen/Core>
#include <limits>

#include "pedtrack/assignment.hpp"
#include "pedtrack/association.hpp"
#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// The GNN cost matrix (T x n, +inf forbidden). `d2` is T x n; `appearance` the T x n cosine
/// distances, or empty without embeddings; `gate` is gamma for GnnConfig::p_gate.
inline RowMatrixXd gnn_costs(const Eigen::Ref<const RowMatrixXd>& d2,
                             const Eigen::Ref<const RowMatrixXd>& appearance,
                             const GnnConfig& config, double gate) {
  const bool has_embeddings = appearance.size() > 0;
  PEDTRACK_CHECK(!has_embeddings || (appearance.rows() == d2.rows() &&
                                     appearance.cols() == d2.cols()),
                 "appearance must have the shape of d2 (", d2.rows(), ", ", d2.cols(),
                 "), got (", appearance.rows(), ", ", appearance.cols(), ")");
  const double w = has_embeddings ? config.appearance_weight : 0.0;
  const bool need_kinematics = w < 1.0 || config.kinematic_gate;
  const bool gated = config.kinematic_gate || !has_embeddings;
  constexpr double kForbidden = std::numeric_limits<double>::infinity();
  RowMatrixXd cost(d2.rows(), d2.cols());
  for (Eigen::Index j = 0; j < d2.rows(); ++j) {
    for (Eigen::Index i = 0; i < d2.cols(); ++i) {
      double c = 0.0;
      bool allowed = true;
      if (need_kinematics) {
        // Outside the gate the kinematic cost exceeds 1; kinematic-only GNN always gates.
        if (gated && d2(j, i) > gate) allowed = false;
        c += (1.0 - w) * d2(j, i) / gate;
      }
      if (has_embeddings && w > 0.0) {
        const double a = appearance(j, i);
        if (!(a <= config.max_appearance_distance)) allowed = false;
        c += w * a;
      }
      if (!(c <= config.max_cost)) allowed = false;
      cost(j, i) = allowed ? c : kForbidden;
    }
  }
  return cost;
}

/// GNN association of a cost matrix: the assignment as 0/1 association probabilities.
inline Association gnn_association(const Eigen::Ref<const RowMatrixXd>& cost) {
  return association_from_assignment(solve_assignment(cost), cost.rows(), cost.cols());
}

}  // namespace pedtrack
