#pragma once
// The data-association step of joint integrated probabilistic data association (JIPDA).
//
// Paper: Bicanic et al., "Pedestrian Tracking by Probabilistic Data Association and
// Correspondence Embeddings", Sec. "Joint Integrated Probabilistic Data Association"
// (\label{sec:jipda}), after Musicki and Evans (2002). Symbols as in the paper: track j with
// predicted existence P_{H^j} = P_{k|k-1}(H^j) =: r_j, measurement i, detection probability P_D,
// gating probability P_G, clutter density lambda. The detection probability may differ per
// track, P_D,j (JipdaAssociationOptions::track_p_detect, e.g. an occluded track's,
// pedtrack/learning/occlusion.hpp); the equations below are written with it. Without it P_D,j = P_D
// for every j (the paper).
//
//  eq:likelihood             g_ij = P_G^{-1} N(z_i; z^_j, S_j) inside the gate, 0 outside
//                            (built by the caller: the `likelihood` argument, T x M).
//  eq:joint_event_prob       P(A | Z) = C prod_{j in T0} (1 - P_D,j P_G r_j)
//                                         prod_{j in T1} (P_D,j P_G r_j g_ij / lambda)
//                            over the joint events A: each track takes at most one measurement,
//                            each measurement at most one track (T0 missed, T1 detected in A).
//  eq:p_exist_detected_i     P(H^j, H_i^j | Z) = sum_{A in A(i,j)} P(A | Z)         -> joint
//  eq:p_exist_not_detected   P(H^j, H_0^j | Z) = (1 - P_D,j P_G) r_j / (1 - P_D,j P_G r_j)
//                                                 sum_{A in A(0,j)} P(A | Z)
//  eq:a_posteriori_existence_prob
//                            r_j^+ = P(H^j, H_0^j | Z) + sum_i P(H^j, H_i^j | Z)    -> existence
//  eq:beta_a_posteriori      beta_ij = P(H^j, H_i^j | Z) / r_j^+,
//                            beta_0j = P(H^j, H_0^j | Z) / r_j^+                     -> beta
//  birth marginal            1 - sum_j P(H^j, H_i^j | Z): probability that no track took
//                            measurement i                                 -> measurement_unassigned
// Rows of beta sum to 1. With r_j = 0 the track cannot exist: r_j^+ = 0 and beta_0j = 1.
// When r_j^+ is so small (< 1e-280) that the division would lose precision, beta comes from the
// same ratio without r_j: with X_0j, X_ij the weight of the rest of the events (see
// detail/jipda_cluster.hpp),
//     beta_ij : beta_0j = (P_D,j P_G g_ij / lambda) X_ij : (1 - P_D,j P_G) X_0j.
//
// Computation.
//  1. Clusters: connected components of the bipartite validation graph (g_ij > 0). Clusters are
//     independent (the events factor over them) and numbered by their lowest track index. A
//     track gating no measurement is a cluster of its own and gets the closed-form IPDA miss
//     update r_j^+ = (1 - P_D,j P_G) r_j / (1 - P_D,j P_G r_j), beta_0j = 1.
//  2. Per track, its weights 1 - P_D,j P_G r_j and P_D,j P_G r_j g_ij / lambda are divided by their
//     largest, which leaves every P(A | Z) unchanged (formed from logs when a weight is outside
//     [1e-280, 1e280], so g_ij / lambda may overflow a double without harm).
//  3. Exact marginals of a cluster by the hypothesis tree of Maskell et al. ("Fast mutual
//     exclusion", SPIE 2004) and Horridge and Maskell ("Real-time tracking of hundreds of targets
//     with efficient exact JPDAF implementation", FUSION 2006): nodes at track level l are keyed
//     by the measurements used before l that are still gated at or after l; a forward and a
//     backward pass, each normalised per level, give all marginals (detail/jipda_tree.hpp).
//     A cluster of two tracks takes the same factors in closed form (JipdaPass::solve_two_tracks:
//     sums of the other track's weights), counted as the 3 + s nodes its tree would build (s
//     shared measurements) and held to the same bounds as that tree.
//  4. A cluster whose tree would exceed options.max_exact_nodes nodes (in the chosen elimination
//     order and in the greedy's own, detail/jipda_tree.hpp) is approximated by loopy
//     belief propagation (Williams and Lau, IEEE Trans. AES 2014; detail/jipda_bp.hpp) and then
//     the same existence and beta formulas; it is counted in approximated_clusters. The choice
//     is made before the tree is built when a lower bound on its size (a greedy matching along
//     the elimination order, detail/jipda_tree.hpp) already exceeds the bound, and otherwise
//     by building it until the bound; both give the same decision. Belief propagation runs
//     within a work budget (kBeliefPropagationWork edge updates per cluster), so one
//     association costs O(edges + clusters x budget) past the exactness bound.
//  5. The trees of one association together build at most options.max_frame_nodes nodes (plus
//     the children of the node at which the last one gives up): the clusters are taken in
//     order, each tree is limited to min(max_exact_nodes, what is left), a tree given up counts
//     the nodes it built, and a cluster past the limit is approximated as in 4. Clusters of one
//     track need no tree and are always exact.
// The result does not depend on the order of tracks or measurements (up to rounding), except
// for the numbering of clusters and, once a frame reaches max_frame_nodes, which clusters are
// approximated.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <vector>

#include <Eigen/Core>

#include "pedtrack/association/detail/jipda_bp.hpp"
#include "pedtrack/association/detail/jipda_cluster.hpp"
#include "pedtrack/association/detail/jipda_tree.hpp"
#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/interrupt.hpp"
#include "pedtrack/sparse_rows.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// Parameters of one association. p_detect, p_gate and max_exact_nodes default to JipdaConfig's;
/// the clutter density lambda = clutter_count / V depends on the surveillance area V and has no
/// default (NaN, rejected until set).
struct JipdaAssociationOptions {
  /// P_D in (0, 1].
  double p_detect = JipdaConfig{}.p_detect;
  /// P_D,j of each track (T entries in (0, 1]), used instead of p_detect; nullptr: P_D,j = P_D
  /// for every track. Not owned.
  const VectorXd* track_p_detect = nullptr;
  /// P_G in (0, 1).
  double p_gate = JipdaConfig{}.p_gate;
  /// lambda > 0: expected clutter measurements per unit of measurement space.
  double clutter_density = std::numeric_limits<double>::quiet_NaN();
  /// Clusters whose hypothesis tree would exceed this many nodes are approximated.
  std::size_t max_exact_nodes = JipdaConfig{}.max_exact_nodes;
  /// Tree nodes of all clusters together (JipdaConfig::max_frame_nodes): each cluster's tree is
  /// limited to what is left of it, and a cluster past that is approximated.
  std::size_t max_frame_nodes = JipdaConfig{}.max_frame_nodes;
  /// Work budget of belief propagation per cluster, in edge updates
  /// (detail::kBeliefPropagationWork; +inf: to the tolerance or 10000 iterations, as before the
  /// budget, for comparison in benchmarks/bench_pileup.py).
  double belief_propagation_work = detail::kBeliefPropagationWork;
  /// Polled in the long loops (pedtrack/interrupt.hpp); nullptr: never cancelled. Not owned.
  const Interrupt* interrupt = nullptr;

  void validate() const {
    detail::check_probability_open_closed("p_detect", p_detect);
    detail::check_probability_open("p_gate", p_gate);
    detail::check_positive("clutter_density", clutter_density);
    PEDTRACK_CHECK(max_exact_nodes >= 1, "max_exact_nodes must be at least 1, got ",
                   max_exact_nodes);
    PEDTRACK_CHECK(max_frame_nodes >= 1, "max_frame_nodes must be at least 1, got ",
                   max_frame_nodes);
    PEDTRACK_CHECK(belief_propagation_work > 0.0, "belief_propagation_work must be positive, got ",
                   belief_propagation_work);
  }
};

/// Marginals of one JIPDA association of T tracks and M measurements.
struct JipdaAssociation {
  /// beta, T x (M + 1): column 0 is beta_0j (missed), column 1 + i is beta_ij. Rows sum to 1.
  RowMatrixXd beta;
  /// r_j^+ = P_{k|k}(H^j | Z), T.
  VectorXd existence;
  /// P(H^j, H_i^j | Z), T x M (row j, column i).
  RowMatrixXd joint;
  /// 1 - sum_j P(H^j, H_i^j | Z), M: the probability that measurement i is no track's (birth).
  VectorXd measurement_unassigned;
  /// Cluster of each track (T), numbered 0.. by lowest track index.
  std::vector<int> cluster_of_track;
  /// Number of tracks in each cluster.
  std::vector<int> cluster_sizes;
  /// Largest entry of cluster_sizes (0 without tracks).
  int largest_cluster = 0;
  /// Clusters solved by loopy belief propagation instead of exactly.
  int approximated_clusters = 0;
  /// Nodes of the hypothesis trees of the clusters solved exactly, all levels included.
  std::size_t hypothesis_nodes = 0;
};

namespace detail {

/// Range in which products and ratios of weights keep full double precision; outside it the
/// weights are formed from logs.
inline constexpr double kLinearMin = 1e-280;
inline constexpr double kLinearMax = 1e280;

/// options.track_p_detect, when given: one P_D,j in (0, 1] per track.
inline void check_track_p_detect(const JipdaAssociationOptions& options, Eigen::Index tracks) {
  if (options.track_p_detect == nullptr) return;
  const VectorXd& pd = *options.track_p_detect;
  PEDTRACK_CHECK(pd.size() == tracks, "track_p_detect must have ", tracks,
                 " entries (one per row of likelihood), got ", pd.size());
  for (Eigen::Index j = 0; j < pd.size(); ++j)
    PEDTRACK_CHECK(pd[j] > 0.0 && pd[j] <= 1.0, "track_p_detect[", j,
                   "] must be in (0, 1], got ", pd[j]);
}

/// The options and the per-track arguments (existence, track_p_detect) of `tracks` rows.
inline void check_jipda_tracks(Eigen::Index tracks, const Eigen::Ref<const VectorXd>& existence,
                               const JipdaAssociationOptions& options) {
  options.validate();
  PEDTRACK_CHECK(existence.size() == tracks, "existence must have ", tracks,
                 " entries (one per row of likelihood), got ", existence.size());
  for (Eigen::Index j = 0; j < existence.size(); ++j)
    PEDTRACK_CHECK(existence[j] >= 0.0 && existence[j] <= 1.0, "existence[", j,
                   "] must be in [0, 1], got ", existence[j]);
  check_track_p_detect(options, tracks);
}

/// Validates the arguments of jipda_association (messages name the argument and entry).
inline void check_jipda_inputs(const Eigen::Ref<const RowMatrixXd>& likelihood,
                               const Eigen::Ref<const VectorXd>& existence,
                               const JipdaAssociationOptions& options) {
  check_jipda_tracks(likelihood.rows(), existence, options);
  for (Eigen::Index j = 0; j < likelihood.rows(); ++j)
    for (Eigen::Index i = 0; i < likelihood.cols(); ++i) {
      const double g = likelihood(j, i);
      PEDTRACK_CHECK(std::isfinite(g) && g >= 0.0, "likelihood[", j, ", ", i,
                     "] must be finite and >= 0, got ", g);
    }
}

inline int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

/// Union-find of the rows of a sparse T x n matrix (given by its row starts and columns) that
/// share a column: afterwards find_root(parent, j) is the lowest row of row j's component.
/// `owner` is scratch (the first row seen in each column; at least `cols` entries after).
inline void join_rows_sharing_columns(const std::vector<int>& row_begin,
                                      const std::vector<int>& col, int rows, Eigen::Index cols,
                                      std::vector<int>& parent, std::vector<int>& owner) {
  parent.resize(static_cast<std::size_t>(rows));
  std::iota(parent.begin(), parent.end(), 0);
  fill_scratch(owner, static_cast<std::size_t>(cols), -1);
  for (int j = 0; j < rows; ++j)
    for (int e = row_begin[j]; e < row_begin[j + 1]; ++e) {
      const int i = col[e];
      if (owner[i] < 0) {
        owner[i] = j;
      } else {
        const int a = find_root(parent, owner[i]);
        const int b = find_root(parent, j);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
}

}  // namespace detail

/// Marginals of one association in the sparse form a Tracker uses: the values on the gated
/// pairs, in the pattern of the likelihood (SparseRows) they came from. Storage is kept between
/// frames when the same object is passed again.
struct JipdaMarginals {
  /// beta_0j (missed), T.
  VectorXd missed;
  /// beta_ij on each pair of the likelihood's pattern (its `value` order).
  std::vector<double> beta;
  /// P(H^j, H_i^j | Z) on each pair.
  std::vector<double> joint;
  /// r_j^+ = P_{k|k}(H^j | Z), T.
  VectorXd existence;
  /// 1 - sum_j P(H^j, H_i^j | Z), n.
  VectorXd measurement_unassigned;
  std::vector<int> cluster_of_track;  ///< as JipdaAssociation
  std::vector<int> cluster_sizes;     ///< as JipdaAssociation
  int largest_cluster = 0;
  int approximated_clusters = 0;
  std::size_t hypothesis_nodes = 0;
};

/// Scratch of jipda_marginals, kept between frames.
struct JipdaWorkspace {
  std::vector<int> parent, owner, cluster_of_root, cluster_begin, cluster_fill, cluster_tracks;
  std::vector<int> local_of_meas, meas_of_local;
  std::vector<double> log_weight, assigned, single;
  detail::AssociationCluster cluster;
  detail::ClusterFactors factors;
  detail::TreeWorkspace tree;
};

namespace detail {

/// Checks the sparse arguments of jipda_marginals (the pattern is the caller's, e.g. from
/// gating; its values must be the in-gate likelihoods, finite and > 0).
inline void check_jipda_sparse_inputs(const SparseRows& likelihood,
                                      const Eigen::Ref<const VectorXd>& existence,
                                      const JipdaAssociationOptions& options) {
  check_jipda_tracks(likelihood.rows(), existence, options);
  for (Eigen::Index j = 0; j < likelihood.rows(); ++j)
    for (int e = likelihood.begin[j]; e < likelihood.begin[j + 1]; ++e) {
      const double g = likelihood.value[e];
      const int i = likelihood.col[e];
      PEDTRACK_CHECK(i >= 0 && i < likelihood.cols && (e == likelihood.begin[j] ||
                                                       i > likelihood.col[e - 1]),
                     "likelihood row ", j, " has column ", i,
                     " out of order or outside [0, ", likelihood.cols, ")");
      PEDTRACK_CHECK(std::isfinite(g) && g > 0.0, "likelihood[", j, ", ", i,
                     "] must be finite and > 0 on a gated pair, got ", g);
    }
}

}  // namespace detail

namespace detail {

/// One call of jipda_marginals: its arguments, its outputs and the frame's tree budget, with the
/// steps of the computation (header comment) as members. run() takes the clusters (step 1) in
/// order and solves each by the first of solve_one_track (one track, closed form),
/// solve_two_tracks (two tracks, closed form) and solve_cluster (steps 2-5) that applies; each
/// ends in posterior() (eq:p_exist_detected_i .. eq:beta_a_posteriori) and the birth marginals
/// of the cluster's measurements.
class JipdaPass {
 public:
  JipdaPass(const SparseRows& likelihood, const Eigen::Ref<const VectorXd>& existence,
            const JipdaAssociationOptions& options, JipdaMarginals& out, JipdaWorkspace& ws)
      : likelihood_(likelihood),
        existence_(existence),
        options_(options),
        out_(out),
        ws_(ws),
        num_tracks_(static_cast<int>(likelihood.rows())),
        num_meas_(static_cast<int>(likelihood.cols)),
        row_begin_(likelihood.begin),
        row_meas_(likelihood.col) {}

  void run() {
    reset_outputs();
    find_clusters();
    fill_scratch(ws_.local_of_meas, static_cast<std::size_t>(num_meas_), -1);
    fill_scratch(ws_.assigned, static_cast<std::size_t>(num_meas_), 0.0);  // sum_j joint
    const std::size_t num_clusters = out_.cluster_sizes.size();
    for (std::size_t c = 0; c < num_clusters; ++c) {
      const int* tracks = ws_.cluster_tracks.data() + ws_.cluster_begin[c];
      const int n = ws_.cluster_begin[c + 1] - ws_.cluster_begin[c];
      if (n == 1 && options_.max_exact_nodes >= 2 && solve_one_track(tracks[0])) continue;
      if (n == 2 && solve_two_tracks(tracks[0], tracks[1])) continue;
      solve_cluster(tracks, n);
    }
  }

 private:
  // Track j's miss weight 1 - P_D,j P_G r_j (>= 1 - P_D,j P_G > 0), its detection factor
  // P_D,j P_G r_j / lambda (times g_ij: the assignment weight), the largest of its weights and
  // whether every weight lies in the range where doubles keep full precision.
  struct LinearWeights {
    double miss, detect, top;
    bool linear;
  };

  // P_D,j P_G of track j (P_D P_G without per-track values).
  double pdg_of(int j) const {
    return (options_.track_p_detect != nullptr ? (*options_.track_p_detect)[j]
                                               : options_.p_detect) *
           options_.p_gate;
  }
  // log lambda for the rare paths (weights outside the linear range), formed when first needed.
  double log_lambda() const { return std::log(options_.clutter_density); }
  // log(P_D,j P_G g_ij / lambda) of track j's pair e, the assignment weight without r_j: only on
  // the rare log paths.
  double log_detect(int j, int e) const {
    return std::log(pdg_of(j)) + std::log(likelihood_.value[e]) - log_lambda();
  }

  LinearWeights linear_weights(int j) const {
    const double r = existence_[j];
    const double pdg = pdg_of(j);
    LinearWeights lw{1.0 - pdg * r, pdg * r / options_.clutter_density, 0.0, true};
    lw.top = lw.miss;
    for (int e = row_begin_[j]; e < row_begin_[j + 1]; ++e) {
      const double w = lw.detect * likelihood_.value[e];
      lw.linear = lw.linear && (r == 0.0 || (w >= kLinearMin && w <= kLinearMax));
      lw.top = std::max(lw.top, w);
    }
    return lw;
  }

  void reset_outputs() {
    const std::size_t pairs = likelihood_.nonzeros();
    out_.missed.setZero(num_tracks_);
    out_.existence.setZero(num_tracks_);
    resize_fill(out_.beta, pairs, 0.0);
    resize_fill(out_.joint, pairs, 0.0);
    out_.measurement_unassigned.setOnes(num_meas_);
    resize_fill(out_.cluster_of_track, static_cast<std::size_t>(num_tracks_), -1);
    // At most one cluster a track: sized once, cut to the clusters found (a push_back per
    // cluster is a call of vector::emplace_back).
    out_.cluster_sizes.resize(static_cast<std::size_t>(num_tracks_));
    out_.largest_cluster = 0;
    out_.approximated_clusters = 0;
    out_.hypothesis_nodes = 0;
  }

  // Step 1. Clusters, by union-find over the measurements each track gates, numbered by their
  // lowest track; then the tracks of each cluster, ascending (a counting sort by cluster).
  void find_clusters() {
    auto& parent = ws_.parent;
    join_rows_sharing_columns(row_begin_, row_meas_, num_tracks_, num_meas_, parent, ws_.owner);
    auto& cluster_of_root = ws_.cluster_of_root;
    fill_scratch(cluster_of_root, static_cast<std::size_t>(num_tracks_), -1);
    int clusters_found = 0;
    for (int j = 0; j < num_tracks_; ++j) {
      const int root = find_root(parent, j);
      if (cluster_of_root[root] < 0) {
        cluster_of_root[root] = clusters_found;
        out_.cluster_sizes[static_cast<std::size_t>(clusters_found++)] = 0;
      }
      out_.cluster_of_track[j] = cluster_of_root[root];
      ++out_.cluster_sizes[cluster_of_root[root]];
    }
    out_.cluster_sizes.resize(static_cast<std::size_t>(clusters_found));
    for (const int size : out_.cluster_sizes)
      out_.largest_cluster = std::max(out_.largest_cluster, size);
    const std::size_t num_clusters = out_.cluster_sizes.size();
    // (workspace arrays: read by index, never by size, so they only grow)
    fill_scratch(ws_.cluster_begin, num_clusters + 1, 0);
    for (std::size_t c = 0; c < num_clusters; ++c)
      ws_.cluster_begin[c + 1] = ws_.cluster_begin[c] + out_.cluster_sizes[c];
    fill_scratch(ws_.cluster_fill, num_clusters, 0);
    std::copy_n(ws_.cluster_begin.begin(), num_clusters, ws_.cluster_fill.begin());
    fill_scratch(ws_.cluster_tracks, static_cast<std::size_t>(num_tracks_), 0);
    for (int j = 0; j < num_tracks_; ++j)
      ws_.cluster_tracks[ws_.cluster_fill[out_.cluster_of_track[j]]++] = j;
  }

  // eq:p_exist_detected_i .. eq:beta_a_posteriori of track j from its cluster's rescaled
  // weights (miss_w, assign_w per pair of row j) and factors (x_miss, x_assign).
  void posterior(int j, double miss_w, const double* assign_w, double x_miss,
                 const double* x_assign) {
    const double r = existence_[j];
    const int g0 = row_begin_[j];
    const int deg = row_begin_[j + 1] - g0;
    const double miss_mass = miss_w * x_miss;
    double total = miss_mass;
    for (int e = 0; e < deg; ++e) total += assign_w[e] * x_assign[e];
    PEDTRACK_ASSERT(total > 0.0);
    const double p_missed = miss_mass / total;  // sum over A(0, j) of P(A | Z)
    const double pdg = pdg_of(j);
    double existence_post = (1.0 - pdg) * r / (1.0 - pdg * r) * p_missed;
    const double p_exist_missed = existence_post;  // P(H^j, H_0^j | Z)
    for (int e = 0; e < deg; ++e) {
      const double p = assign_w[e] * x_assign[e] / total;
      out_.joint[g0 + e] = p;
      ws_.assigned[row_meas_[g0 + e]] += p;
      existence_post += p;
    }
    // r_j^+ is a probability; its terms, each in [0, 1], can sum to one ulp above 1 when r_j is
    // 1 (P_S = 1): kept at 1, so that later checks of r_j in [0, 1] hold (beta uses the sum).
    out_.existence[j] = std::min(existence_post, 1.0);
    if (r == 0.0) {
      out_.missed[j] = 1.0;
    } else if (existence_post >= kLinearMin) {
      out_.missed[j] = p_exist_missed / existence_post;
      for (int e = 0; e < deg; ++e) out_.beta[g0 + e] = out_.joint[g0 + e] / existence_post;
    } else {
      // r_j^+ (nearly) underflows: beta from (1 - P_D,j P_G) X_0 and P_D,j P_G g / lambda X_i.
      const double log_b0 = std::log1p(-pdg) + std::log(x_miss);  // finite: P_G < 1
      std::vector<double>& log_weight = ws_.log_weight;
      log_weight.clear();
      double log_top = log_b0;
      for (int e = 0; e < deg; ++e) {
        log_weight.push_back(log_detect(j, g0 + e) + std::log(x_assign[e]));
        log_top = std::max(log_top, log_weight.back());
      }
      double sum = std::exp(log_b0 - log_top);
      for (const double lw : log_weight) sum += std::exp(lw - log_top);
      out_.missed[j] = std::exp(log_b0 - log_top) / sum;
      for (int e = 0; e < deg; ++e) out_.beta[g0 + e] = std::exp(log_weight[e] - log_top) / sum;
    }
  }

  // Birth marginal 1 - sum_j P(H^j, H_i^j | Z) of measurement i, once its cluster is solved.
  void set_unassigned(int i) {
    out_.measurement_unassigned[i] = std::clamp(1.0 - ws_.assigned[i], 0.0, 1.0);
  }
  void set_unassigned_of_row(int j) {
    for (int e = row_begin_[j]; e < row_begin_[j + 1]; ++e) set_unassigned(row_meas_[e]);
  }

  // One track: the general path without its local problem. Its events are "missed" and one per
  // gated measurement, none excluding another, so every factor is 1 (what the hypothesis tree's
  // two nodes, root and leaf, give exactly). The same arithmetic, so the same bits. Returns
  // false (nothing written) when a weight is outside the linear range: the general path then.
  bool solve_one_track(int j) {
    const int g0 = row_begin_[j];
    const int deg = row_begin_[j + 1] - g0;
    const LinearWeights lw = linear_weights(j);
    if (!lw.linear) return false;
    std::vector<double>& single = ws_.single;  // the assign weights, then the factors
    single.resize(2 * static_cast<std::size_t>(deg));
    for (int e = 0; e < deg; ++e) {
      single[e] = lw.detect * likelihood_.value[g0 + e] / lw.top;
      single[deg + e] = 1.0;
    }
    posterior(j, lw.miss / lw.top, single.data(), 1.0, single.data() + deg);
    set_unassigned_of_row(j);
    if (deg > 0) out_.hypothesis_nodes += 2;
    return true;
  }

  // Two tracks a, b (they share s >= 1 measurements): the factors in closed form. With the
  // rescaled weights w_a0 (missed), w_ai (a takes i) and b's likewise, the events are a's
  // choice times b's compatible choices, so
  //     X_0a = w_b0 + sum_k w_bk,        X_ia = w_b0 + sum_{k != i} w_bk
  // (and the same with a and b swapped), each a sum of positive terms (no cancellation).
  // The tree gives these products up to a common factor per track, which posterior()
  // divides out; it would build 3 + s nodes (root, 1 + s at the middle level, leaf), which
  // is counted and held to the same bounds, so the choice of exact or approximated
  // clusters is the tree's. Returns false (nothing written) when a weight is outside the
  // linear range or a bound is below 3 + s: the general path then.
  bool solve_two_tracks(int a, int b) {
    const int ga = row_begin_[a], da = row_begin_[a + 1] - ga;
    const int gb = row_begin_[b], db = row_begin_[b + 1] - gb;
    int shared = 0;
    for (int e = 0, f = 0; e < da && f < db;) {  // the rows' columns ascend
      const int i = row_meas_[ga + e], k = row_meas_[gb + f];
      shared += i == k ? 1 : 0;
      e += i <= k ? 1 : 0;
      f += k <= i ? 1 : 0;
    }
    const std::size_t nodes = 3 + static_cast<std::size_t>(shared);
    const std::size_t left =
        options_.max_frame_nodes - std::min(options_.max_frame_nodes, tree_work_);
    const LinearWeights la = linear_weights(a), lb = linear_weights(b);
    if (!(la.linear && lb.linear && nodes <= std::min(options_.max_exact_nodes, left)))
      return false;
    std::vector<double>& single = ws_.single;
    single.resize(2 * static_cast<std::size_t>(da + db));
    double* const wa = single.data();
    double* const wb = wa + da;
    double* const xa = wb + db;
    double* const xb = xa + da;
    for (int e = 0; e < da; ++e) wa[e] = la.detect * likelihood_.value[ga + e] / la.top;
    for (int f = 0; f < db; ++f) wb[f] = lb.detect * likelihood_.value[gb + f] / lb.top;
    const double wa0 = la.miss / la.top, wb0 = lb.miss / lb.top;
    // X of one track's events: the other's missed weight plus its assignments other than
    // measurement i (i = -1: all of them).
    const auto others = [&](double w0, const double* w, int g0, int deg, int i) {
      double x = w0;
      for (int f = 0; f < deg; ++f)
        if (row_meas_[g0 + f] != i) x += w[f];
      return x;
    };
    for (int e = 0; e < da; ++e) xa[e] = others(wb0, wb, gb, db, row_meas_[ga + e]);
    for (int f = 0; f < db; ++f) xb[f] = others(wa0, wa, ga, da, row_meas_[gb + f]);
    posterior(a, wa0, wa, others(wb0, wb, gb, db, -1), xa);
    posterior(b, wb0, wb, others(wa0, wa, ga, da, -1), xb);
    set_unassigned_of_row(a);
    set_unassigned_of_row(b);
    out_.hypothesis_nodes += nodes;
    tree_work_ += nodes;
    return true;
  }

  // Step 2. The local problem of a cluster of n tracks: its measurements numbered 0.. in
  // ascending order, each track's weights divided by their largest (linear unless a weight
  // leaves the range where doubles keep full precision, then from logs).
  void build_cluster(const int* tracks, int n) {
    AssociationCluster& cluster = ws_.cluster;
    std::vector<int>& local_of_meas = ws_.local_of_meas;
    std::vector<int>& meas_of_local = ws_.meas_of_local;
    cluster.num_tracks = n;
    cluster.edge_begin.assign(1, 0);
    cluster.edge_measurement.clear();
    cluster.assign_weight.clear();
    cluster.miss_weight.clear();
    meas_of_local.clear();
    for (int t = 0; t < n; ++t) {
      const int j = tracks[t];
      for (int e = row_begin_[j]; e < row_begin_[j + 1]; ++e)
        if (local_of_meas[row_meas_[e]] < 0) {
          local_of_meas[row_meas_[e]] = 0;
          meas_of_local.push_back(row_meas_[e]);
        }
    }
    std::sort(meas_of_local.begin(), meas_of_local.end());
    for (std::size_t k = 0; k < meas_of_local.size(); ++k)
      local_of_meas[meas_of_local[k]] = static_cast<int>(k);
    cluster.num_measurements = static_cast<int>(meas_of_local.size());
    for (int t = 0; t < n; ++t) {
      const int j = tracks[t];
      const double r = existence_[j];
      const LinearWeights lw = linear_weights(j);
      const double miss = lw.miss, detect = lw.detect, top = lw.top;
      if (lw.linear) {
        cluster.miss_weight.push_back(miss / top);
        for (int e = row_begin_[j]; e < row_begin_[j + 1]; ++e)
          cluster.assign_weight.push_back(detect * likelihood_.value[e] / top);
      } else {
        const double log_r = std::log(r);
        const double log_miss = std::log(miss);
        double log_top = log_miss;
        for (int e = row_begin_[j]; e < row_begin_[j + 1]; ++e)
          log_top = std::max(log_top, log_detect(j, e) + log_r);
        cluster.miss_weight.push_back(std::exp(log_miss - log_top));
        for (int e = row_begin_[j]; e < row_begin_[j + 1]; ++e)
          cluster.assign_weight.push_back(std::exp(log_detect(j, e) + log_r - log_top));
      }
      for (int e = row_begin_[j]; e < row_begin_[j + 1]; ++e)
        cluster.edge_measurement.push_back(local_of_meas[row_meas_[e]]);
      cluster.edge_begin.push_back(static_cast<int>(cluster.edge_measurement.size()));
    }
  }

  // Steps 3-5. The factors of the local problem of n tracks: exact by the hypothesis tree
  // within max_exact_nodes and what is left of the frame's max_frame_nodes, else by belief
  // propagation (counted in approximated_clusters).
  void cluster_factors(int n) {
    const AssociationCluster& cluster = ws_.cluster;
    ClusterFactors& factors = ws_.factors;
    if (cluster.edge_measurement.empty()) {  // one track, no gated measurement
      factors.miss.assign(1, 1.0);
      factors.assign.clear();
    } else if (n == 1 && options_.max_exact_nodes >= 2) {
      // One track: its events are "missed" and one per gated measurement, none excluding
      // another, so every factor is 1 -- what the hypothesis tree's two nodes (root and leaf)
      // give exactly (forward 1 at the root, backward 1 at the leaf).
      factors.miss.assign(1, 1.0);
      factors.assign.assign(cluster.edge_measurement.size(), 1.0);
      out_.hypothesis_nodes += 2;
    } else {
      std::size_t nodes = 0;
      // Within what is left of the frame's budget (every tree tried counts what it built).
      const std::size_t left =
          options_.max_frame_nodes - std::min(options_.max_frame_nodes, tree_work_);
      if (tree_factors(cluster, options_.max_exact_nodes, factors, nodes, options_.interrupt,
                       &ws_.tree, &tree_work_, left)) {
        out_.hypothesis_nodes += nodes;
      } else {
        factors = belief_propagation_factors(cluster, options_.interrupt,
                                             options_.belief_propagation_work);
        ++out_.approximated_clusters;
      }
    }
  }

  // A cluster of n tracks by the general path: steps 2-5, then eq:p_exist_detected_i ..
  // eq:beta_a_posteriori from the factors and the birth marginals of its measurements.
  void solve_cluster(const int* tracks, int n) {
    build_cluster(tracks, n);
    cluster_factors(n);
    const AssociationCluster& cluster = ws_.cluster;
    const ClusterFactors& factors = ws_.factors;
    for (int t = 0; t < n; ++t) {
      const int e0 = cluster.edge_begin[t];
      posterior(tracks[t], cluster.miss_weight[t], cluster.assign_weight.data() + e0,
                factors.miss[t], factors.assign.data() + e0);
    }
    for (const int i : ws_.meas_of_local) {
      set_unassigned(i);
      ws_.local_of_meas[i] = -1;
    }
  }

  const SparseRows& likelihood_;
  const Eigen::Ref<const VectorXd>& existence_;
  const JipdaAssociationOptions& options_;
  JipdaMarginals& out_;
  JipdaWorkspace& ws_;
  const int num_tracks_;
  const int num_meas_;
  const std::vector<int>& row_begin_;
  const std::vector<int>& row_meas_;
  std::size_t tree_work_ = 0;  // nodes built by the trees so far (options.max_frame_nodes)
};

/// jipda_marginals without its checks of the arguments, for a caller whose arguments hold them
/// by construction: the JipdaAssociator of a Tracker, whose pairs come from gating (columns
/// ascending, in range), whose likelihoods are checked finite and > 0 where they are formed
/// (gated_likelihood_pairs), whose existences are the engine's own probabilities and whose
/// options are the validated config's or the detector model's clamped estimates. (The checks
/// cost about 300 of a MOT15 frame's 24,000 instructions; debug builds still run them.)
inline void jipda_marginals_unchecked(const SparseRows& likelihood,
                                      const Eigen::Ref<const VectorXd>& existence,
                                      const JipdaAssociationOptions& options, JipdaMarginals& out,
                                      JipdaWorkspace& ws) {
#ifndef NDEBUG
  check_jipda_sparse_inputs(likelihood, existence, options);
#endif
  JipdaPass(likelihood, existence, options, out, ws).run();
}

}  // namespace detail

/// One JIPDA association step on the gated pairs: the sparse form of jipda_association (the
/// same equations and arithmetic, so the same values bit for bit). `likelihood` holds g_ij > 0 on
/// the gated pairs only; `out` and `ws` are overwritten (their storage reused). Throws
/// InvalidArgument on bad input.
inline void jipda_marginals(const SparseRows& likelihood,
                            const Eigen::Ref<const VectorXd>& existence,
                            const JipdaAssociationOptions& options, JipdaMarginals& out,
                            JipdaWorkspace& ws) {
  detail::check_jipda_sparse_inputs(likelihood, existence, options);
  detail::jipda_marginals_unchecked(likelihood, existence, options, out, ws);
}

/// One JIPDA association step: beta, posterior existence and the birth marginal of every track
/// and measurement (equations in the header comment). likelihood is T x M with g_ij >= 0 (0 =
/// outside the gate), existence is r_j (T). Throws InvalidArgument on bad input. The dense form
/// of jipda_marginals (the pairs are the entries > 0).
inline JipdaAssociation jipda_association(const Eigen::Ref<const RowMatrixXd>& likelihood,
                                          const Eigen::Ref<const VectorXd>& existence,
                                          const JipdaAssociationOptions& options) {
  detail::check_jipda_inputs(likelihood, existence, options);
  SparseRows pairs;
  pairs.assign_positive(likelihood);
  JipdaMarginals m;
  JipdaWorkspace ws;
  jipda_marginals(pairs, existence, options, m, ws);
  const Eigen::Index num_tracks = likelihood.rows();
  JipdaAssociation out;
  out.beta = RowMatrixXd::Zero(num_tracks, likelihood.cols() + 1);
  out.joint = RowMatrixXd::Zero(num_tracks, likelihood.cols());
  for (Eigen::Index j = 0; j < num_tracks; ++j) {
    out.beta(j, 0) = m.missed[j];
    for (int e = pairs.begin[j]; e < pairs.begin[j + 1]; ++e) {
      out.beta(j, 1 + pairs.col[e]) = m.beta[e];
      out.joint(j, pairs.col[e]) = m.joint[e];
    }
  }
  out.existence = std::move(m.existence);
  out.measurement_unassigned = std::move(m.measurement_unassigned);
  out.cluster_of_track = std::move(m.cluster_of_track);
  out.cluster_sizes = std::move(m.cluster_sizes);
  out.largest_cluster = m.largest_cluster;
  out.approximated_clusters = m.approximated_clusters;
  out.hypothesis_nodes = m.hypothesis_nodes;
  return out;
}

}  // namespace pedtrack
