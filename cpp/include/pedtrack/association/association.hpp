#pragma once
// The result of associating one frame's measurements with the tracks, whatever the method:
// association probabilities beta (soft for JIPDA, 0/1 for GNN), the posterior existence, and the
// probability that each measurement is no track's (which drives births).
//
//   JIPDA (pedtrack/association/jipda.hpp): beta_ij, beta_0j, r_j^+ and 1 - sum_j P(H^j, H_i^j | Z)
//         as given; the state update is PDA (pedtrack/filter/pda.hpp).
//   GNN   (pedtrack/association/gnn.hpp): beta_ij = 1 for the assigned pair, beta_0j = 1 for an
//         unassigned track; existence is not modelled (NaN); a measurement is unassigned (1) or not
//         (0); the state update is the Kalman update with the assigned measurement.
// best_measurement() is the rule shared by both for "which detection updated the track":
// the i with the largest beta_ij if it beats beta_0j. beta is kept sparse (the scored pairs).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include "pedtrack/association/assignment.hpp"
#include "pedtrack/association/jipda.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// How the state of a track takes its associated measurements.
enum class StateUpdate {
  kPda,   ///< probabilistic data association: every measurement weighted by beta_ij
  kHard,  ///< a Kalman update with the best measurement (if any)
};

/// One frame's association of T tracks and n measurements. beta is sparse: its entries are the
/// pairs the method scored (JIPDA: the gated pairs; GNN: the assigned pair), every other beta_ij
/// is 0. The storage is reused when a Tracker passes the same object again.
struct Association {
  /// T: beta_0j, the probability that track j took none of the measurements.
  VectorXd missed;
  /// T x n, beta_ij on the scored pairs; missed(j) plus row j sums to 1.
  SparseRows beta;
  /// T posterior existence probabilities r_j^+ (NaN where the method does not model it).
  VectorXd existence;
  /// n: probability that measurement i belongs to no track.
  VectorXd measurement_unassigned;
  StateUpdate update = StateUpdate::kPda;
  /// Per track, empty for "all by `update`": kPdaUpdate for the PDA update, -1 for a hard miss
  /// (prediction only), i >= 0 for a hard update with measurement i (most_likely_joint_event).
  std::vector<Eigen::Index> hard_measurement;
  static constexpr Eigen::Index kPdaUpdate = -2;
  std::vector<int> cluster_sizes;    ///< JIPDA: tracks per cluster
  int approximated_clusters = 0;     ///< JIPDA: clusters past the exactness bound
  std::size_t hypothesis_nodes = 0;  ///< JIPDA: size of the exact computation

  /// The measurement that most probably updated track j, or -1 when missing is as likely (the
  /// first of equal largest beta_ij, by i).
  Eigen::Index best_measurement(Eigen::Index j) const {
    Eigen::Index best = -1;
    double best_beta = missed(j);
    const SparseRowView row = beta.row(j);
    for (int e = 0; e < row.size; ++e) {
      if (row.value[e] > best_beta) {
        best_beta = row.value[e];
        best = row.col[e];
      }
    }
    return best;
  }

  /// T x (n + 1): column 0 is beta_0j, column 1 + i is beta_ij (for inspection and tests).
  RowMatrixXd dense_beta() const {
    RowMatrixXd out(missed.size(), beta.cols + 1);
    out.col(0) = missed;
    out.rightCols(beta.cols) = beta.dense();
    return out;
  }
};

/// The Association of a JIPDA step: beta on the pattern of the likelihood it was computed from
/// (into `out`, reusing its storage). `m`'s missed, beta, existence and measurement_unassigned
/// are taken (swapped with out's old arrays, which m's next jipda_marginals() overwrites).
inline void association_from_jipda(const SparseRows& likelihood, JipdaMarginals& m,
                                   Association& out) {
  out.beta.begin = likelihood.begin;
  out.beta.col = likelihood.col;
  out.beta.cols = likelihood.cols;
  // m's per-pair and per-track arrays are swapped in, not copied: m is per-frame scratch that
  // the next jipda_marginals() overwrites (its cluster fields, which the caller may still read,
  // are copied).
  out.missed.swap(m.missed);
  out.beta.value.swap(m.beta);
  out.existence.swap(m.existence);
  out.measurement_unassigned.swap(m.measurement_unassigned);
  out.update = StateUpdate::kPda;
  out.hard_measurement.clear();
  out.cluster_sizes = m.cluster_sizes;
  out.approximated_clusters = m.approximated_clusters;
  out.hypothesis_nodes = m.hypothesis_nodes;
}

/// The most likely joint association event of JIPDA (each track takes at most one measurement,
/// each measurement at most one track) maximising
///     prod_{j missed} (1 - P_D,j P_G r_j)  prod_{j -> i} P_D,j P_G r_j g_ij / lambda
/// (the paper's eq:joint_event_prob), solved as a linear assignment of T tracks to the n
/// measurements plus one "missed" column per track, with costs
///     c_ij = -log(P_D,j P_G r_j g_ij / lambda),   c_j,miss(j) = -log(1 - P_D,j P_G r_j)
/// (+inf for ungated pairs and other tracks' miss columns). P_D,j = (*track_p_detect)[j] (T
/// entries, as in JipdaAssociationOptions), or p_detect for every track when it is nullptr.
/// Returns per track the measurement, or -1 for missed.
inline std::vector<Eigen::Index> most_likely_joint_event(
    const Eigen::Ref<const RowMatrixXd>& likelihood, const Eigen::Ref<const VectorXd>& existence,
    double p_detect, double p_gate, double clutter_density,
    const VectorXd* track_p_detect = nullptr) {
  const Eigen::Index t = likelihood.rows(), n = likelihood.cols();
  PEDTRACK_CHECK(track_p_detect == nullptr || track_p_detect->size() == t,
                 "track_p_detect must have ", t, " entries (one per row of likelihood), got ",
                 track_p_detect == nullptr ? 0 : track_p_detect->size());
  for (Eigen::Index j = 0; track_p_detect != nullptr && j < t; ++j)
    PEDTRACK_CHECK((*track_p_detect)(j) > 0.0 && (*track_p_detect)(j) <= 1.0, "track_p_detect[", j,
                   "] must be in (0, 1], got ", (*track_p_detect)(j));
  constexpr double kForbidden = std::numeric_limits<double>::infinity();
  RowMatrixXd cost = RowMatrixXd::Constant(t, n + t, kForbidden);
  for (Eigen::Index j = 0; j < t; ++j) {
    const double pd_j = track_p_detect != nullptr ? (*track_p_detect)(j) : p_detect;
    const double pd = pd_j * p_gate * existence(j);
    cost(j, n + j) = -std::log1p(-std::min(pd, 1.0 - 1e-300));
    for (Eigen::Index i = 0; i < n; ++i)
      if (likelihood(j, i) > 0.0 && pd > 0.0)
        cost(j, i) = -(std::log(pd) + std::log(likelihood(j, i)) - std::log(clutter_density));
  }
  const Assignment a = solve_assignment(cost);
  std::vector<Eigen::Index> out(static_cast<std::size_t>(t), -1);
  for (Eigen::Index j = 0; j < t; ++j) {
    const int col = a.row_to_col[static_cast<std::size_t>(j)];
    if (col >= 0 && col < n) out[static_cast<std::size_t>(j)] = col;
  }
  return out;
}

/// The hard association of a matching (row_to_col[j]: track j's measurement, or -1) into `out`
/// (its storage reused): beta 1 on the matched pairs, existence NaN (GNN does not model it).
inline void hard_association(const std::vector<int>& row_to_col, Eigen::Index measurements,
                             Association& out) {
  const auto tracks = static_cast<Eigen::Index>(row_to_col.size());
  out.missed.setZero(tracks);
  out.beta.reset(measurements);
  out.existence.setConstant(tracks, std::numeric_limits<double>::quiet_NaN());
  out.measurement_unassigned.setOnes(measurements);
  out.update = StateUpdate::kHard;
  out.hard_measurement.clear();
  out.cluster_sizes.clear();
  out.approximated_clusters = 0;
  out.hypothesis_nodes = 0;
  for (Eigen::Index j = 0; j < tracks; ++j) {
    const int i = row_to_col[static_cast<std::size_t>(j)];
    if (i >= 0) {
      out.beta.push(i, 1.0);
      out.measurement_unassigned(i) = 0.0;
    } else {
      out.missed(j) = 1.0;
    }
    out.beta.end_row();
  }
}

/// The Association of a linear assignment of `tracks` rows to `measurements` columns.
inline Association association_from_assignment(const Assignment& assignment, Eigen::Index tracks,
                                               Eigen::Index measurements) {
  PEDTRACK_CHECK(static_cast<Eigen::Index>(assignment.row_to_col.size()) == tracks,
                 "the assignment has ", assignment.row_to_col.size(), " rows, not ", tracks);
  Association out;
  hard_association(assignment.row_to_col, measurements, out);
  return out;
}

}  // namespace pedtrack
