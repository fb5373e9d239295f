#pragma once
// Global nearest neighbour association: the paper's appearance tracker, generalised with a
// kinematic term. For track j and measurement i
//
//   cost_ij = w a_ij + (1 - w) d^2_ij / gamma
//     a_ij    = cosine distance of detection i's unit embedding to track j's memory, in [0, 2]
//               (pedtrack/learning/embedding_memory.hpp; +inf for an empty memory)
//     d^2_ij  = squared Mahalanobis distance, gamma = chi2^-1(P_G, 2) (d^2 / gamma <= 1 inside
//               the gate)
//     w       = GnnConfig::appearance_weight, 0 without embeddings (kinematic GNN)
//
// and a pair is forbidden (+inf) when it is outside the gate (with kinematic_gate, or always
// without embeddings), when a_ij > max_appearance_distance (with embeddings and w > 0), or when
// cost_ij > max_cost. The minimum-cost assignment that matches the most allowed pairs
// (pedtrack/association/assignment.hpp) decides the matches.

#include <Eigen/Core>
#include <algorithm>
#include <limits>
#include <numeric>
#include <vector>

#include "pedtrack/association/assignment.hpp"
#include "pedtrack/association/association.hpp"
#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/interrupt.hpp"
#include "pedtrack/sparse_rows.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// The GNN cost of one pair from its d^2 and, with embeddings, its appearance distance a
/// (+inf when forbidden): the rule of the header, shared by the dense and the sparse forms.
class GnnCostRule {
 public:
  GnnCostRule(const GnnConfig& config, double gate, bool has_embeddings)
      : config_(config),
        gate_(gate),
        has_embeddings_(has_embeddings),
        w_(has_embeddings ? config.appearance_weight : 0.0),
        need_kinematics_(w_ < 1.0 || config.kinematic_gate),
        gated_(config.kinematic_gate || !has_embeddings) {}

  /// Whether the appearance distance enters the cost (else `a` is not read).
  bool reads_appearance() const noexcept { return has_embeddings_ && w_ > 0.0; }
  /// Whether pairs outside the gate are forbidden (then only the gated pairs can match).
  bool gated() const noexcept { return gated_; }

  double operator()(double d2, double a) const {
    constexpr double kForbidden = std::numeric_limits<double>::infinity();
    double c = 0.0;
    bool allowed = true;
    if (need_kinematics_) {
      // Outside the gate the kinematic cost exceeds 1; kinematic-only GNN always gates.
      if (gated_ && d2 > gate_) allowed = false;
      c += (1.0 - w_) * d2 / gate_;
    }
    if (reads_appearance()) {
      if (!(a <= config_.max_appearance_distance)) allowed = false;
      c += w_ * a;
    }
    if (!(c <= config_.max_cost)) allowed = false;
    return allowed ? c : kForbidden;
  }

 private:
  GnnConfig config_;
  double gate_;
  bool has_embeddings_;
  double w_;
  bool need_kinematics_, gated_;
};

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
  const GnnCostRule rule(config, gate, has_embeddings);
  RowMatrixXd cost(d2.rows(), d2.cols());
  for (Eigen::Index j = 0; j < d2.rows(); ++j)
    for (Eigen::Index i = 0; i < d2.cols(); ++i)
      cost(j, i) = rule(d2(j, i), rule.reads_appearance() ? appearance(j, i) : 0.0);
  return cost;
}

/// GNN association of a cost matrix: the assignment as 0/1 association probabilities.
inline Association gnn_association(const Eigen::Ref<const RowMatrixXd>& cost) {
  return association_from_assignment(solve_assignment(cost), cost.rows(), cost.cols());
}

/// Scratch of gnn_association_sparse, kept between frames.
struct GnnWorkspace {
  SparseRows allowed;  ///< the allowed pairs and their costs
  std::vector<int> parent, owner, component_of_root, component_begin, component_fill,
      component_tracks, local_of_meas, meas_of_local, row_to_col;
  RowMatrixXd block;  ///< one component's cost matrix
  Assignment assignment;
  AssignmentWorkspace solver;
};

/// GNN association from the gated pairs only (rule.gated(): a pair outside the gate is
/// forbidden), into `out` (storage reused). `d2` holds d^2 <= gamma on the gated pairs of T
/// tracks and n measurements (sparse_gate_pairs); appearance(j, i) gives the cosine distance of a
/// gated pair and is called only when the rule reads it.
///
/// The assignment is solved per connected component of the allowed pairs, each as the dense
/// problem of its tracks and measurements (pedtrack/association/assignment.hpp; a component of one
/// pair is matched directly). The objective (most matches, then least total cost) is a sum over the
/// components and no constraint crosses them, so the union of the components' optima is an
/// optimum of the whole T x n matrix: the matching gnn_association(gnn_costs(...)) finds
/// wherever the optimum is unique (tested against it), in O(pairs) work plus the components'
/// own assignments instead of O(T^2 n) for the whole matrix. Among several optima of equal cost
/// (exact ties) the choice can differ from that of the whole matrix.
template <typename Appearance>
void gnn_association_sparse(const SparseRows& d2, const GnnCostRule& rule,
                            const Appearance& appearance, const Interrupt* interrupt,
                            GnnWorkspace& ws, Association& out) {
  PEDTRACK_CHECK(rule.gated(), "gnn_association_sparse needs a gated rule (pairs outside the "
                               "gate forbidden)");
  const auto num_tracks = static_cast<int>(d2.rows());
  const auto num_meas = static_cast<int>(d2.cols);
  SparseRows& allowed = ws.allowed;
  allowed.reset(d2.cols);
  for (int j = 0; j < num_tracks; ++j) {
    for (int e = d2.begin[j]; e < d2.begin[j + 1]; ++e) {
      const int i = d2.col[e];
      const double c = rule(d2.value[e], rule.reads_appearance() ? appearance(j, i) : 0.0);
      if (c != std::numeric_limits<double>::infinity()) allowed.push(i, c);
    }
    allowed.end_row();
  }
  // Components, by union-find over the measurements each track may take (as JIPDA's clusters).
  auto& parent = ws.parent;
  detail::join_rows_sharing_columns(allowed.begin, allowed.col, num_tracks, num_meas, parent,
                                    ws.owner);
  // Tracks of each component, ascending (a counting sort by component).
  auto& component_of_root = ws.component_of_root;
  detail::fill_scratch(component_of_root, static_cast<std::size_t>(num_tracks), -1);
  auto& begin = ws.component_begin;
  begin.assign(1, 0);
  std::vector<int>& of_track = ws.component_fill;  // component of each track, then fill points
  of_track.resize(static_cast<std::size_t>(num_tracks));
  for (int j = 0; j < num_tracks; ++j) {
    const int root = detail::find_root(parent, j);
    if (component_of_root[root] < 0) {
      component_of_root[root] = static_cast<int>(begin.size()) - 1;
      begin.push_back(0);
    }
    of_track[j] = component_of_root[root];
    ++begin[of_track[j] + 1];
  }
  const std::size_t components = begin.size() - 1;
  for (std::size_t c = 0; c < components; ++c) begin[c + 1] += begin[c];
  auto& tracks = ws.component_tracks;
  tracks.resize(static_cast<std::size_t>(num_tracks));
  {
    std::vector<int>& fill = ws.row_to_col;  // scratch here; the matching below
    fill.assign(begin.begin(), begin.end() - 1);
    for (int j = 0; j < num_tracks; ++j) tracks[fill[of_track[j]]++] = j;
  }
  if (interrupt != nullptr) interrupt->check_now();  // the assignments themselves are not polled
  auto& row_to_col = ws.row_to_col;
  row_to_col.assign(static_cast<std::size_t>(num_tracks), -1);
  auto& local_of_meas = ws.local_of_meas;
  detail::fill_scratch(local_of_meas, static_cast<std::size_t>(num_meas), -1);
  auto& meas_of_local = ws.meas_of_local;
  for (std::size_t c = 0; c < components; ++c) {
    const int* ct = tracks.data() + begin[c];
    const int n = begin[c + 1] - begin[c];
    if (n == 1) {  // one track with no allowed pair, or with one (it takes it)
      const int j = ct[0];
      const int degree = allowed.begin[j + 1] - allowed.begin[j];
      if (degree == 0) continue;
      if (degree == 1) {
        row_to_col[j] = allowed.col[allowed.begin[j]];
        continue;
      }
    }
    meas_of_local.clear();
    for (int t = 0; t < n; ++t)
      for (int e = allowed.begin[ct[t]]; e < allowed.begin[ct[t] + 1]; ++e)
        if (local_of_meas[allowed.col[e]] < 0) {
          local_of_meas[allowed.col[e]] = 0;
          meas_of_local.push_back(allowed.col[e]);
        }
    std::sort(meas_of_local.begin(), meas_of_local.end());
    for (std::size_t k = 0; k < meas_of_local.size(); ++k)
      local_of_meas[meas_of_local[k]] = static_cast<int>(k);
    ws.block.setConstant(n, static_cast<Eigen::Index>(meas_of_local.size()),
                         std::numeric_limits<double>::infinity());
    for (int t = 0; t < n; ++t)
      for (int e = allowed.begin[ct[t]]; e < allowed.begin[ct[t] + 1]; ++e)
        ws.block(t, local_of_meas[allowed.col[e]]) = allowed.value[e];
    solve_assignment(ws.block, ws.assignment, ws.solver);
    for (int t = 0; t < n; ++t) {
      const int k = ws.assignment.row_to_col[static_cast<std::size_t>(t)];
      if (k >= 0) row_to_col[ct[t]] = meas_of_local[static_cast<std::size_t>(k)];
    }
    for (const int i : meas_of_local) local_of_meas[i] = -1;
  }
  hard_association(row_to_col, d2.cols, out);
}

}  // namespace pedtrack
