// Tests of pedtrack/association/jipda.hpp against an independent brute-force enumeration of the
// joint events (written here from eq:joint_event_prob .. eq:beta_a_posteriori of the paper).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/association/association.hpp"
#include "pedtrack/association/jipda.hpp"

using namespace pedtrack;

namespace {

struct Reference {
  RowMatrixXd beta;
  VectorXd existence;
  RowMatrixXd joint;
  VectorXd unassigned;
};

// Sums P(A) over every joint event A by depth-first enumeration of the tracks' choices, in long
// double (range to 1e4932) so that scenes beyond the range of double can be checked too. The
// detection probability is one P_D or one P_D,j per track.
class BruteForce {
 public:
  BruteForce(const RowMatrixXd& g, const VectorXd& r, double pd, double pg, double lambda)
      : BruteForce(g, r, VectorXd::Constant(g.rows(), pd), pg, lambda) {}
  BruteForce(const RowMatrixXd& g, const VectorXd& r, const VectorXd& pd, double pg,
             double lambda)
      : g_(g), r_(r), pd_(pd), pg_(pg), lambda_(lambda) {}

  Reference run() {
    const auto t = g_.rows();
    const auto m = g_.cols();
    used_.assign(static_cast<std::size_t>(m), false);
    choice_.assign(static_cast<std::size_t>(t), -1);
    miss_sum_.assign(static_cast<std::size_t>(t), 0.0L);
    joint_sum_.assign(static_cast<std::size_t>(t * m), 0.0L);
    total_ = 0.0L;
    visit(0, 1.0L);
    Reference out;
    out.joint = RowMatrixXd::Zero(t, m);
    out.existence.resize(t);
    out.beta = RowMatrixXd::Zero(t, m + 1);
    out.unassigned = VectorXd::Ones(m);
    for (Eigen::Index j = 0; j < t; ++j) {
      const long double pdg = static_cast<long double>(pd_[j]) * pg_;
      const long double r = r_[j];
      const long double p0 = (1.0L - pdg) * r / (1.0L - pdg * r) * (miss_sum_[j] / total_);
      long double post = p0;
      for (Eigen::Index i = 0; i < m; ++i) post += joint_sum_[j * m + i] / total_;
      out.existence[j] = static_cast<double>(post);
      if (post == 0.0L) out.beta(j, 0) = 1.0;
      else out.beta(j, 0) = static_cast<double>(p0 / post);
      for (Eigen::Index i = 0; i < m; ++i) {
        const long double p = joint_sum_[j * m + i] / total_;
        out.joint(j, i) = static_cast<double>(p);
        if (post > 0.0L) out.beta(j, 1 + i) = static_cast<double>(p / post);
      }
    }
    for (Eigen::Index i = 0; i < m; ++i) {
      long double taken = 0.0L;
      for (Eigen::Index j = 0; j < t; ++j) taken += joint_sum_[j * m + i] / total_;
      out.unassigned[i] = static_cast<double>(1.0L - taken);
    }
    return out;
  }

 private:
  void visit(Eigen::Index j, long double weight) {
    if (j == g_.rows()) {
      total_ += weight;
      for (Eigen::Index k = 0; k < g_.rows(); ++k) {
        if (choice_[k] < 0) miss_sum_[k] += weight;
        else joint_sum_[k * g_.cols() + choice_[k]] += weight;
      }
      return;
    }
    const long double pdg = static_cast<long double>(pd_[j]) * pg_;
    const long double r = r_[j];
    choice_[j] = -1;
    visit(j + 1, weight * (1.0L - pdg * r));
    for (Eigen::Index i = 0; i < g_.cols(); ++i) {
      if (used_[i] || g_(j, i) <= 0.0) continue;
      used_[i] = true;
      choice_[j] = static_cast<int>(i);
      visit(j + 1, weight * pdg * r * static_cast<long double>(g_(j, i)) / lambda_);
      used_[i] = false;
    }
    choice_[j] = -1;
  }

  RowMatrixXd g_;
  VectorXd r_;
  VectorXd pd_;  // P_D,j
  double pg_, lambda_;
  std::vector<bool> used_;
  std::vector<int> choice_;
  std::vector<long double> miss_sum_;
  std::vector<long double> joint_sum_;  // T x M, row-major
  long double total_ = 0.0L;
};

JipdaAssociationOptions options(double pd, double pg, double lambda,
                                std::size_t max_nodes = JipdaConfig{}.max_exact_nodes) {
  JipdaAssociationOptions o;
  o.p_detect = pd;
  o.p_gate = pg;
  o.clutter_density = lambda;
  o.max_exact_nodes = max_nodes;
  return o;
}

void expect_matches(const JipdaAssociation& a, const Reference& ref, double tol) {
  EXPECT_EIGEN_NEAR(a.beta, ref.beta, tol);
  EXPECT_EIGEN_NEAR(a.existence, ref.existence, tol);
  EXPECT_EIGEN_NEAR(a.joint, ref.joint, tol);
  EXPECT_EIGEN_NEAR(a.measurement_unassigned, ref.unassigned, tol);
}

// Track j gates measurements j .. j + width - 1 (a band: one chain-shaped cluster).
RowMatrixXd band(int tracks, int width, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.05, 3.0);
  RowMatrixXd g = RowMatrixXd::Zero(tracks, tracks + width - 1);
  for (int j = 0; j < tracks; ++j)
    for (int k = 0; k < width; ++k) g(j, j + k) = u(rng);
  return g;
}

}  // namespace

TEST(Jipda, MatchesBruteForceOnRandomScenes) {
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> n_tracks(0, 7);
  std::uniform_int_distribution<int> n_meas(0, 7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int scene = 0; scene < 600; ++scene) {
    const int t = n_tracks(rng);
    const int m = n_meas(rng);
    const double density = u(rng);
    RowMatrixXd g = RowMatrixXd::Zero(t, m);
    for (int j = 0; j < t; ++j)
      for (int i = 0; i < m; ++i)
        if (u(rng) < density) g(j, i) = std::exp(4.0 * u(rng) - 2.0);
    VectorXd r(t);
    for (int j = 0; j < t; ++j) {
      const double x = u(rng);
      r[j] = x < 0.05 ? 0.0 : (x < 0.1 ? 1.0 : u(rng));
    }
    const double pd = u(rng) < 0.2 ? 1.0 : 0.5 + 0.5 * u(rng);
    const double pg = 0.5 + 0.49 * u(rng);
    const double lambda = std::exp(4.0 * u(rng) - 2.0);
    const auto ref = BruteForce(g, r, pd, pg, lambda).run();
    const auto a = jipda_association(g, r, options(pd, pg, lambda));
    SCOPED_TRACE(scene);
    expect_matches(a, ref, 1e-10);
    EXPECT_EQ(a.approximated_clusters, 0);
    for (int j = 0; j < t; ++j) EXPECT_NEAR(a.beta.row(j).sum(), 1.0, 1e-12);
  }
}

TEST(Jipda, BandClusterMatchesBruteForceAndIgnoresOrder) {
  std::mt19937 rng(7);
  const RowMatrixXd g = band(12, 3, rng);
  VectorXd r(12);
  std::uniform_real_distribution<double> u(0.05, 1.0);
  for (int j = 0; j < 12; ++j) r[j] = u(rng);
  const auto ref = BruteForce(g, r, 0.9, 0.95, 0.4).run();
  const auto a = jipda_association(g, r, options(0.9, 0.95, 0.4));
  expect_matches(a, ref, 1e-10);
  EXPECT_EQ(a.largest_cluster, 12);
  EXPECT_EQ(a.approximated_clusters, 0);
  EXPECT_GT(a.hypothesis_nodes, 0u);

  // Permuting tracks and measurements permutes the result.
  std::vector<int> pt(12), pm(static_cast<std::size_t>(g.cols()));
  std::iota(pt.begin(), pt.end(), 0);
  std::iota(pm.begin(), pm.end(), 0);
  std::shuffle(pt.begin(), pt.end(), rng);
  std::shuffle(pm.begin(), pm.end(), rng);
  RowMatrixXd gp(g.rows(), g.cols());
  VectorXd rp(12);
  for (int j = 0; j < 12; ++j) {
    rp[j] = r[pt[j]];
    for (Eigen::Index i = 0; i < g.cols(); ++i) gp(j, i) = g(pt[j], pm[i]);
  }
  const auto b = jipda_association(gp, rp, options(0.9, 0.95, 0.4));
  for (int j = 0; j < 12; ++j) {
    EXPECT_NEAR(b.existence[j], a.existence[pt[j]], 1e-12);
    EXPECT_NEAR(b.beta(j, 0), a.beta(pt[j], 0), 1e-12);
    for (Eigen::Index i = 0; i < g.cols(); ++i)
      EXPECT_NEAR(b.beta(j, 1 + i), a.beta(pt[j], 1 + pm[i]), 1e-12);
  }
}

TEST(Jipda, ClustersAreComponentsInTrackOrder) {
  // Tracks 0 and 3 share measurement 1; 1 gates nothing; 2 and 4 share measurement 3 via 4.
  RowMatrixXd g = RowMatrixXd::Zero(5, 5);
  g(0, 0) = 1.0;
  g(0, 1) = 2.0;
  g(3, 1) = 1.5;
  g(2, 2) = 0.5;
  g(2, 3) = 0.7;
  g(4, 3) = 0.2;
  const VectorXd r = VectorXd::Constant(5, 0.6);
  const auto a = jipda_association(g, r, options(0.9, 0.9, 1.0));
  EXPECT_EQ(a.cluster_of_track, (std::vector<int>{0, 1, 2, 0, 2}));
  EXPECT_EQ(a.cluster_sizes, (std::vector<int>{2, 1, 2}));
  EXPECT_EQ(a.largest_cluster, 2);
  // The track without gated measurement: IPDA miss update, beta_0 = 1.
  EXPECT_DOUBLE_EQ(a.existence[1], (1.0 - 0.81) * 0.6 / (1.0 - 0.81 * 0.6));
  EXPECT_EQ(a.beta(1, 0), 1.0);
  EXPECT_EQ(a.measurement_unassigned[4], 1.0);
  expect_matches(a, BruteForce(g, r, 0.9, 0.9, 1.0).run(), 1e-12);
}

TEST(Jipda, EmptyInputs) {
  const auto none = jipda_association(RowMatrixXd(0, 3), VectorXd(0), options(0.9, 0.9, 1.0));
  EXPECT_EQ(none.beta.rows(), 0);
  EXPECT_EQ(none.largest_cluster, 0);
  EXPECT_EIGEN_NEAR(none.measurement_unassigned, VectorXd::Ones(3), 0.0);
  const auto no_meas =
      jipda_association(RowMatrixXd(2, 0), VectorXd::Constant(2, 0.5), options(0.9, 0.9, 1.0));
  EXPECT_EQ(no_meas.beta.cols(), 1);
  EXPECT_EQ(no_meas.cluster_sizes, (std::vector<int>{1, 1}));
  EXPECT_EQ(no_meas.hypothesis_nodes, 0u);
}

TEST(Jipda, ApproximationIsCountedAndExactOnTrees) {
  // A path-shaped validation graph (track j gates j and j + 1) is a tree: loopy belief
  // propagation is exact there.
  std::mt19937 rng(3);
  const RowMatrixXd g = band(9, 2, rng);
  const VectorXd r = VectorXd::Constant(9, 0.8);
  const auto exact = jipda_association(g, r, options(0.95, 0.99, 0.5));
  const auto approx = jipda_association(g, r, options(0.95, 0.99, 0.5, 1));
  EXPECT_EQ(exact.approximated_clusters, 0);
  EXPECT_EQ(approx.approximated_clusters, 1);
  EXPECT_EQ(approx.hypothesis_nodes, 0u);
  EXPECT_EIGEN_NEAR(approx.beta, exact.beta, 1e-9);
  EXPECT_EIGEN_NEAR(approx.existence, exact.existence, 1e-9);
}

TEST(Jipda, NodeBoundSwitchesToTheApproximationMidLevel) {
  // A dense cluster (7 tracks x 7 measurements, all gated): the tree stops as soon as it holds
  // more than max_exact_nodes nodes, even inside a level.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.1, 2.0);
  RowMatrixXd g(7, 7);
  for (Eigen::Index k = 0; k < g.size(); ++k) g.data()[k] = u(rng);
  const VectorXd r = VectorXd::Constant(7, 0.7);
  const auto exact = jipda_association(g, r, options(0.9, 0.95, 1.0));
  EXPECT_EQ(exact.approximated_clusters, 0);
  expect_matches(exact, BruteForce(g, r, 0.9, 0.95, 1.0).run(), 1e-10);
  const auto just_enough = jipda_association(g, r, options(0.9, 0.95, 1.0, exact.hypothesis_nodes));
  EXPECT_EQ(just_enough.approximated_clusters, 0);
  EXPECT_EQ(just_enough.hypothesis_nodes, exact.hypothesis_nodes);
  const auto approx =
      jipda_association(g, r, options(0.9, 0.95, 1.0, exact.hypothesis_nodes - 1));
  EXPECT_EQ(approx.approximated_clusters, 1);
  EXPECT_EQ(approx.hypothesis_nodes, 0u);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(approx.beta.row(j).sum(), 1.0, 1e-12);
  EXPECT_TRUE((approx.measurement_unassigned.array() >= 0.0).all());
}

TEST(Jipda, ExtremeWeightsTakeTheLogPathsAndStayExact) {
  // g / lambda beyond 1e280 (weights formed from logs), r_j = 1e-300 (r_j^+ below 1e-280: beta
  // without dividing by r_j^+), and an ordinary track sharing their measurements.
  RowMatrixXd g(3, 3);
  g << 1e300, 1e-300, 0.0,  //
      2.0, 0.0, 1.5,        //
      0.0, 1e290, 0.7;
  VectorXd r(3);
  r << 0.4, 1e-300, 1.0;
  for (const double lambda : {1e-5, 1.0, 1e250}) {
    SCOPED_TRACE(lambda);
    const auto a = jipda_association(g, r, options(1.0, 0.999, lambda));
    const auto ref = BruteForce(g, r, 1.0, 0.999, lambda).run();
    EXPECT_TRUE(a.beta.allFinite());
    expect_matches(a, ref, 1e-9);
    EXPECT_GT(a.existence[1], 0.0);
    EXPECT_LT(a.existence[1], 1e-280);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(a.beta.row(j).sum(), 1.0, 1e-12);
  }
}

TEST(Jipda, MessagesNameArgumentAndEntry) {
  const RowMatrixXd g = RowMatrixXd::Ones(2, 3);
  const VectorXd r = VectorXd::Constant(2, 0.5);
  EXPECT_THROW_MSG(jipda_association(g, r, options(1.5, 0.9, 1.0)), InvalidArgument,
                   "p_detect must be in (0, 1], got 1.5");
  EXPECT_THROW_MSG(jipda_association(g, r, options(0.9, 1.0, 1.0)), InvalidArgument,
                   "p_gate must be in (0, 1), got 1");
  EXPECT_THROW_MSG(jipda_association(g, r, options(0.9, 0.9, 0.0)), InvalidArgument,
                   "clutter_density must be positive and finite, got 0");
  EXPECT_THROW_MSG(
      jipda_association(g, r, options(0.9, 0.9, std::numeric_limits<double>::infinity())),
      InvalidArgument, "clutter_density must be positive and finite, got inf");
  EXPECT_THROW_MSG(jipda_association(g, r, options(0.9, 0.9, 1.0, 0)), InvalidArgument,
                   "max_exact_nodes must be at least 1, got 0");
  EXPECT_THROW_MSG(jipda_association(g, VectorXd::Constant(3, 0.5), options(0.9, 0.9, 1.0)),
                   InvalidArgument,
                   "existence must have 2 entries (one per row of likelihood), got 3");
  VectorXd bad_r = r;
  bad_r[1] = 1.25;
  EXPECT_THROW_MSG(jipda_association(g, bad_r, options(0.9, 0.9, 1.0)), InvalidArgument,
                   "existence[1] must be in [0, 1], got 1.25");
  RowMatrixXd bad_g = g;
  bad_g(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW_MSG(jipda_association(bad_g, r, options(0.9, 0.9, 1.0)), InvalidArgument,
                   "likelihood[1, 2] must be finite and >= 0, got nan");
  bad_g(1, 2) = -0.5;
  EXPECT_THROW_MSG(jipda_association(bad_g, r, options(0.9, 0.9, 1.0)), InvalidArgument,
                   "likelihood[1, 2] must be finite and >= 0, got -0.5");
  JipdaAssociationOptions unset;  // clutter density has no default
  EXPECT_THROW_MSG(jipda_association(g, r, unset), InvalidArgument,
                   "clutter_density must be positive and finite, got nan");
  JipdaConfig config;
  config.max_exact_nodes = 0;
  EXPECT_THROW_MSG(config.validate(), InvalidArgument, "max_exact_nodes must be at least 1, got 0");
}

TEST(Jipda, SparseMarginalsMatchBruteForceAndReuseTheirStorage) {
  // jipda_marginals (the Tracker's form, on the gated pairs only) against the brute force, with
  // one JipdaMarginals and workspace reused across scenes of changing sizes.
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  JipdaMarginals m;
  JipdaWorkspace ws;
  for (int scene = 0; scene < 300; ++scene) {
    const int t = scene % 6;
    const int n = (scene / 6) % 6;
    RowMatrixXd g = RowMatrixXd::Zero(t, n);
    SparseRows pairs;
    pairs.reset(n);
    for (int j = 0; j < t; ++j) {
      for (int i = 0; i < n; ++i)
        if (u(rng) < 0.5) {
          g(j, i) = std::exp(4.0 * u(rng) - 2.0);
          pairs.push(i, g(j, i));
        }
      pairs.end_row();
    }
    VectorXd r(t);
    for (int j = 0; j < t; ++j) r[j] = u(rng) < 0.1 ? 0.0 : u(rng);
    const double pd = 0.5 + 0.5 * u(rng), pg = 0.9, lambda = std::exp(2.0 * u(rng) - 1.0);
    const auto ref = BruteForce(g, r, pd, pg, lambda).run();
    jipda_marginals(pairs, r, options(pd, pg, lambda), m, ws);
    SCOPED_TRACE(scene);
    ASSERT_EQ(m.beta.size(), pairs.nonzeros());
    for (int j = 0; j < t; ++j) {
      EXPECT_NEAR(m.missed[j], ref.beta(j, 0), 1e-10);
      EXPECT_NEAR(m.existence[j], ref.existence[j], 1e-10);
      for (int e = pairs.begin[j]; e < pairs.begin[j + 1]; ++e) {
        EXPECT_NEAR(m.beta[e], ref.beta(j, 1 + pairs.col[e]), 1e-10);
        EXPECT_NEAR(m.joint[e], ref.joint(j, pairs.col[e]), 1e-10);
      }
    }
    for (int i = 0; i < n; ++i) EXPECT_NEAR(m.measurement_unassigned[i], ref.unassigned[i], 1e-10);
  }
}

TEST(Jipda, TwoTrackClustersMatchBruteForceAndTheTreesNodeCount) {
  // A cluster of two tracks takes a closed form (jipda.hpp), not the tree: against the brute
  // force on random pairs (degrees 1 to 5, 1 to 5 shared measurements, existence 0 to 1,
  // per-track P_D), beside an isolated track and a three-track cluster (the tree); its node
  // count is the tree's (tree_factors on the same cluster), and so is the bound at which it is
  // approximated (max_exact_nodes) or cut by the frame budget (max_frame_nodes).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_real_distribution<double> g(0.05, 4.0);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int m = 2 + trial % 6;
    RowMatrixXd l = RowMatrixXd::Zero(6, m + 4);
    int shared = 0;
    while (shared == 0) {
      l.topRows(2).setZero();
      shared = 0;
      for (int i = 0; i < m; ++i) {
        const bool a = u(rng) < 0.6, b = u(rng) < 0.6;
        if (a) l(0, i) = g(rng);
        if (b) l(1, i) = g(rng);
        shared += a && b ? 1 : 0;
      }
    }
    l(2, m) = g(rng);  // an isolated track
    l(3, m + 1) = g(rng), l(3, m + 2) = g(rng);  // a three-track cluster (the tree)
    l(4, m + 2) = g(rng), l(4, m + 3) = g(rng);
    l(5, m + 1) = g(rng), l(5, m + 3) = g(rng);
    VectorXd r(6), pd(6);
    for (int j = 0; j < 6; ++j) r(j) = u(rng), pd(j) = 0.5 + 0.5 * u(rng);
    if (trial % 10 == 3) r(0) = 0.0;
    if (trial % 10 == 7) r(1) = 1.0;
    JipdaAssociationOptions o = options(0.9, 0.99, 0.3 + u(rng));
    o.track_p_detect = &pd;
    const JipdaAssociation a = jipda_association(l, r, o);
    expect_matches(a, BruteForce(l, r, pd, 0.99, o.clutter_density).run(), 1e-12);
    ASSERT_EQ(a.cluster_sizes, (std::vector<int>{2, 1, 3}));
    EXPECT_EQ(a.approximated_clusters, 0);
    // The tree's nodes for the pair: its cluster with the same pattern (any positive weights).
    detail::AssociationCluster c;
    c.num_tracks = 2;
    c.num_measurements = m;
    c.edge_begin.assign(1, 0);
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < m; ++i)
        if (l(j, i) > 0.0) c.edge_measurement.push_back(i), c.assign_weight.push_back(l(j, i));
      c.edge_begin.push_back(static_cast<int>(c.edge_measurement.size()));
      c.miss_weight.push_back(1.0);
    }
    detail::ClusterFactors f;
    std::size_t pair_nodes = 0;
    ASSERT_TRUE(detail::tree_factors(c, 1000, f, pair_nodes));
    EXPECT_EQ(pair_nodes, 3u + static_cast<std::size_t>(shared));
    const JipdaAssociation three = jipda_association(l.bottomRows(3), r.tail(3), [&] {
      JipdaAssociationOptions t = o;
      t.track_p_detect = nullptr;
      return t;
    }());
    EXPECT_EQ(a.hypothesis_nodes, pair_nodes + 2 + three.hypothesis_nodes);
    // The bounds: a tree of pair_nodes nodes is exact at max_exact_nodes = pair_nodes only, and
    // at a frame budget that leaves it pair_nodes (the pair is the first cluster).
    for (const std::size_t bound : {pair_nodes - 1, pair_nodes}) {
      JipdaAssociationOptions b = o;
      b.max_exact_nodes = bound;
      b.max_frame_nodes = 1u << 20;
      const JipdaAssociation x = jipda_association(l, r, b);
      EXPECT_EQ(x.approximated_clusters, (bound < pair_nodes ? 1 : 0) +
                                             (bound < three.hypothesis_nodes ? 1 : 0));
      b.max_exact_nodes = 1000;
      b.max_frame_nodes = bound;
      const JipdaAssociation y = jipda_association(l, r, b);
      EXPECT_EQ(y.approximated_clusters, bound < pair_nodes ? 2 : 1);  // the tree past the budget
    }
    ++checked;
  }
  EXPECT_EQ(checked, 300);
}

TEST(Jipda, OneTrackClusterFactorsAreExactlyTheTreesOnes) {
  // The closed form of a one-track cluster (every factor 1, two nodes) is what the hypothesis
  // tree computes, bit for bit.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    detail::AssociationCluster c;
    c.num_tracks = 1;
    c.num_measurements = 1 + trial % 6;
    c.edge_begin = {0, c.num_measurements};
    for (int i = 0; i < c.num_measurements; ++i) {
      c.edge_measurement.push_back(i);
      c.assign_weight.push_back(u(rng));
    }
    c.miss_weight = {u(rng) + 1e-3};
    detail::ClusterFactors f;
    std::size_t nodes = 0;
    ASSERT_TRUE(detail::tree_factors(c, 1000, f, nodes));
    EXPECT_EQ(nodes, 2u);
    EXPECT_EQ(f.miss, std::vector<double>{1.0});
    EXPECT_EQ(f.assign, std::vector<double>(static_cast<std::size_t>(c.num_measurements), 1.0));
  }
}

namespace {

// A random cluster of n tracks and m measurements, each track gating at least one measurement,
// with miss weights in (0, 1] and assignment weights in (0, 1].
detail::AssociationCluster random_cluster(std::mt19937& rng, int n, int m, double density) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  detail::AssociationCluster c;
  c.num_tracks = n;
  c.num_measurements = m;
  c.edge_begin = {0};
  for (int t = 0; t < n; ++t) {
    const int forced = static_cast<int>(u(rng) * m) % m;
    for (int i = 0; i < m; ++i)
      if (i == forced || u(rng) < density) {
        c.edge_measurement.push_back(i);
        c.assign_weight.push_back(1e-3 + u(rng));
      }
    c.edge_begin.push_back(static_cast<int>(c.edge_measurement.size()));
    c.miss_weight.push_back(1e-3 + u(rng));
  }
  return c;
}

// P(track t misses) and P(track t takes edge e) by enumerating every joint event (each track
// misses or takes one unused gated measurement; P(A) proportional to the product of weights).
std::vector<double> brute_force_event_probabilities(const detail::AssociationCluster& c) {
  const std::size_t n = static_cast<std::size_t>(c.num_tracks);
  std::vector<double> mass(n + c.edge_measurement.size(), 0.0);  // misses, then edges
  std::vector<int> choice(n, -1);  // -1 miss, else edge
  double total = 0.0;
  std::function<void(int, std::uint64_t, double)> visit = [&](int t, std::uint64_t used,
                                                             double w) {
    if (t == c.num_tracks) {
      total += w;
      for (std::size_t k = 0; k < n; ++k)
        mass[choice[k] < 0 ? k : n + static_cast<std::size_t>(choice[k])] += w;
      return;
    }
    choice[static_cast<std::size_t>(t)] = -1;
    visit(t + 1, used, w * c.miss_weight[t]);
    for (int e = c.edge_begin[t]; e < c.edge_begin[t + 1]; ++e) {
      const std::uint64_t bit = std::uint64_t{1} << c.edge_measurement[e];
      if (used & bit) continue;
      choice[static_cast<std::size_t>(t)] = e;
      visit(t + 1, used | bit, w * c.assign_weight[e]);
    }
  };
  visit(0, 0, 1.0);
  for (double& x : mass) x /= total;
  return mass;
}

// The same probabilities from a solver's factors: a~ X_0 / T and w~ X_i / T per track.
std::vector<double> factor_event_probabilities(const detail::AssociationCluster& c,
                                               const detail::ClusterFactors& f) {
  const std::size_t n = static_cast<std::size_t>(c.num_tracks);
  std::vector<double> p(n + c.edge_measurement.size(), 0.0);
  for (int t = 0; t < c.num_tracks; ++t) {
    double total = c.miss_weight[t] * f.miss[t];
    for (int e = c.edge_begin[t]; e < c.edge_begin[t + 1]; ++e)
      total += c.assign_weight[e] * f.assign[e];
    p[static_cast<std::size_t>(t)] = c.miss_weight[t] * f.miss[t] / total;
    for (int e = c.edge_begin[t]; e < c.edge_begin[t + 1]; ++e)
      p[n + static_cast<std::size_t>(e)] = c.assign_weight[e] * f.assign[e] / total;
  }
  return p;
}

}  // namespace

TEST(Jipda, TreeOrdersFromOtherFirstTracksMatchBruteForce) {
  // tree_layout forced to try the ends of a pseudo-diameter and every first track (bounds 0),
  // against brute force and against the greedy's own order: the order changes rounding only,
  // its open-set bound is at most the greedy's, and it is a permutation of the tracks. Each tree
  // is built with both node indices (hash and direct-address), which must agree bit for bit.
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> size(2, 9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  detail::TreeWorkspace ws;
  int changed = 0, direct_checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    SCOPED_TRACE(trial);
    const detail::AssociationCluster c = random_cluster(rng, size(rng), size(rng), 0.6 * u(rng));
    const detail::MeasurementTracks by_meas(c);
    detail::TreeLayout own = detail::greedy_layout(c, by_meas, -1);
    detail::assign_slots(own);
    const detail::TreeLayout tried = detail::tree_layout(c, nullptr, 0.0, 0.0);
    EXPECT_LE(detail::open_set_bound(c, tried), detail::open_set_bound(c, own));
    std::vector<int> order = tried.order;
    std::sort(order.begin(), order.end());
    std::vector<int> all(static_cast<std::size_t>(c.num_tracks));
    std::iota(all.begin(), all.end(), 0);
    ASSERT_EQ(order, all);
    changed += tried.order != own.order;
    const std::vector<double> ref = brute_force_event_probabilities(c);
    for (const detail::TreeLayout* layout : {static_cast<const detail::TreeLayout*>(&own), &tried}) {
      detail::ClusterFactors f, direct;
      std::size_t nodes = 0, direct_nodes = 0;
      ASSERT_TRUE(detail::tree_factors_w<1>(c, *layout, std::size_t{1} << 20, f, nodes, nullptr,
                                            ws, ws.index));
      const std::vector<double> p = factor_event_probabilities(c, f);
      for (std::size_t k = 0; k < p.size(); ++k) EXPECT_NEAR(p[k], ref[k], 1e-12);
      // The direct-address index numbers the nodes as the hash index does: the same bits. A
      // tree given up first (its table entries must be cleared) changes nothing.
      if (layout->num_slots <= detail::kDirectIndexSlots) {
        if (nodes > 2) {
          detail::ClusterFactors scrap;
          std::size_t scrap_nodes = 0;
          ASSERT_FALSE(detail::tree_factors_w<1>(c, *layout, nodes / 2, scrap, scrap_nodes,
                                                 nullptr, ws, ws.direct));
        }
        ASSERT_TRUE(detail::tree_factors_w<1>(c, *layout, std::size_t{1} << 20, direct,
                                              direct_nodes, nullptr, ws, ws.direct));
        EXPECT_EQ(direct_nodes, nodes);
        EXPECT_EQ(direct.miss, f.miss);
        EXPECT_EQ(direct.assign, f.assign);
        ++direct_checked;
      }
    }
  }
  EXPECT_GT(changed, 30);  // the other orders were exercised
  EXPECT_GT(direct_checked, 300);
}

TEST(Jipda, WideClusterTakesAnotherFirstTrackAndIgnoresOrder) {
  // A 9 x 10 grid of tracks, each gating the measurements at its own and its right and lower
  // neighbours' places: the greedy order's open-set bound is far above kTreeOrderTrials, so other
  // first tracks are tried. Permuting tracks and measurements permutes the result (the orders
  // differ, the marginals may not).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.05, 3.0);
  const int rows = 9, cols = 10, t = rows * cols;
  RowMatrixXd g = RowMatrixXd::Zero(t, t);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      const int j = y * cols + x;
      g(j, j) = u(rng);
      if (x + 1 < cols) g(j, j + 1) = u(rng);
      if (y + 1 < rows) g(j, j + cols) = u(rng);
    }
  VectorXd r(t);
  for (int j = 0; j < t; ++j) r[j] = 0.2 + 0.7 * (u(rng) - 0.05) / 2.95;
  {
    SparseRows pairs;
    pairs.assign_positive(g);
    detail::AssociationCluster c;  // the cluster as jipda_marginals builds it, weights aside
    c.num_tracks = t;
    c.num_measurements = t;
    c.edge_begin = pairs.begin;
    c.edge_measurement = pairs.col;
    c.assign_weight.assign(pairs.col.size(), 0.5);
    c.miss_weight.assign(static_cast<std::size_t>(t), 0.5);
    const detail::MeasurementTracks by_meas(c);
    EXPECT_GT(detail::open_set_bound(c, detail::greedy_layout(c, by_meas, -1)),
              detail::kTreeOrderTrials);
  }
  const auto a = jipda_association(g, r, options(0.9, 0.95, 0.4));
  EXPECT_EQ(a.largest_cluster, t);
  EXPECT_EQ(a.approximated_clusters, 0);
  std::vector<int> pt(static_cast<std::size_t>(t)), pm(static_cast<std::size_t>(t));
  std::iota(pt.begin(), pt.end(), 0);
  std::iota(pm.begin(), pm.end(), 0);
  std::shuffle(pt.begin(), pt.end(), rng);
  std::shuffle(pm.begin(), pm.end(), rng);
  RowMatrixXd gp(t, t);
  VectorXd rp(t);
  for (int j = 0; j < t; ++j) {
    rp[j] = r[pt[j]];
    for (int i = 0; i < t; ++i) gp(j, i) = g(pt[j], pm[i]);
  }
  const auto b = jipda_association(gp, rp, options(0.9, 0.95, 0.4));
  EXPECT_EQ(b.approximated_clusters, 0);
  for (int j = 0; j < t; ++j) {
    EXPECT_NEAR(b.existence[j], a.existence[pt[j]], 1e-12);
    EXPECT_NEAR(b.beta(j, 0), a.beta(pt[j], 0), 1e-12);
    for (int i = 0; i < t; ++i) EXPECT_NEAR(b.beta(j, 1 + i), a.beta(pt[j], 1 + pm[i]), 1e-12);
  }
}

TEST(Jipda, SparseInputErrorsNameTheRowAndColumn) {
  JipdaMarginals m;
  JipdaWorkspace ws;
  SparseRows pairs;
  pairs.reset(3);
  pairs.push(2, 0.5);
  pairs.push(1, 0.5);  // out of order
  pairs.end_row();
  const VectorXd r = VectorXd::Constant(1, 0.5);
  EXPECT_THROW_MSG(jipda_marginals(pairs, r, options(0.9, 0.9, 1.0), m, ws), InvalidArgument,
                   "likelihood row 0 has column 1 out of order or outside [0, 3)");
  pairs.reset(3);
  pairs.push(0, 0.0);  // a gated pair must have g > 0
  pairs.end_row();
  EXPECT_THROW_MSG(jipda_marginals(pairs, r, options(0.9, 0.9, 1.0), m, ws), InvalidArgument,
                   "likelihood[0, 0] must be finite and > 0 on a gated pair, got 0");
}

// ---- Per-track P_D (JipdaAssociationOptions::track_p_detect) ----------------------------------

namespace {

// A random scene of t tracks and m measurements (as in MatchesBruteForceOnRandomScenes).
void random_scene(std::mt19937& rng, int t, int m, RowMatrixXd& g, VectorXd& r) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double density = u(rng);
  g = RowMatrixXd::Zero(t, m);
  for (int j = 0; j < t; ++j)
    for (int i = 0; i < m; ++i)
      if (u(rng) < density) g(j, i) = std::exp(4.0 * u(rng) - 2.0);
  r.resize(t);
  for (int j = 0; j < t; ++j) {
    const double x = u(rng);
    r[j] = x < 0.05 ? 0.0 : (x < 0.1 ? 1.0 : u(rng));
  }
}

// The most likely joint event by enumeration: maximises prod (1 - P_D,j P_G r_j) over missed and
// prod P_D,j P_G r_j g_ij / lambda over detected tracks. Returns the log weight of the best event
// and writes its choice (-1: missed) to `best`.
double best_event(const RowMatrixXd& g, const VectorXd& r, const VectorXd& pd, double pg,
                  double lambda, std::vector<Eigen::Index>& best) {
  const auto t = g.rows();
  std::vector<Eigen::Index> choice(static_cast<std::size_t>(t), -1);
  std::vector<bool> used(static_cast<std::size_t>(g.cols()), false);
  double top = -std::numeric_limits<double>::infinity();
  std::function<void(Eigen::Index, double)> visit = [&](Eigen::Index j, double w) {
    if (j == t) {
      if (w > top) {
        top = w;
        best = choice;
      }
      return;
    }
    const double pdg = pd[j] * pg * r[j];
    choice[j] = -1;
    visit(j + 1, w + std::log1p(-pdg));
    for (Eigen::Index i = 0; i < g.cols(); ++i) {
      if (used[i] || !(g(j, i) > 0.0) || !(pdg > 0.0)) continue;
      used[i] = true;
      choice[j] = i;
      visit(j + 1, w + std::log(pdg * g(j, i) / lambda));
      used[i] = false;
    }
    choice[j] = -1;
  };
  visit(0, 0.0);
  return top;
}

double event_log_weight(const RowMatrixXd& g, const VectorXd& r, const VectorXd& pd, double pg,
                        double lambda, const std::vector<Eigen::Index>& event) {
  double w = 0.0;
  for (Eigen::Index j = 0; j < g.rows(); ++j) {
    const double pdg = pd[j] * pg * r[j];
    const Eigen::Index i = event[static_cast<std::size_t>(j)];
    w += i < 0 ? std::log1p(-pdg) : std::log(pdg * g(j, i) / lambda);
  }
  return w;
}

}  // namespace

TEST(JipdaPerTrackDetection, EqualValuesGiveExactlyTheScalarResult) {
  std::mt19937 rng(20261215);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int scene = 0; scene < 300; ++scene) {
    RowMatrixXd g;
    VectorXd r;
    random_scene(rng, static_cast<int>(u(rng) * 8), static_cast<int>(u(rng) * 8), g, r);
    const double pd = u(rng) < 0.2 ? 1.0 : 0.3 + 0.7 * u(rng);
    const double pg = 0.5 + 0.49 * u(rng);
    const double lambda = std::exp(4.0 * u(rng) - 2.0);
    const auto scalar = jipda_association(g, r, options(pd, pg, lambda));
    const VectorXd same = VectorXd::Constant(g.rows(), pd);
    auto o = options(0.5, pg, lambda);  // p_detect is not read when track_p_detect is given
    o.track_p_detect = &same;
    const auto per_track = jipda_association(g, r, o);
    SCOPED_TRACE(scene);
    EXPECT_TRUE(per_track.beta == scalar.beta);  // bit for bit
    EXPECT_TRUE(per_track.existence == scalar.existence);
    EXPECT_TRUE(per_track.joint == scalar.joint);
    EXPECT_TRUE(per_track.measurement_unassigned == scalar.measurement_unassigned);
    if (g.rows() > 0) {
      EXPECT_EQ(most_likely_joint_event(g, r, pd, pg, lambda, &same),
                most_likely_joint_event(g, r, pd, pg, lambda));
    }
  }
}

TEST(JipdaPerTrackDetection, MatchesBruteForceOnRandomScenes) {
  std::mt19937 rng(777);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int scene = 0; scene < 600; ++scene) {
    RowMatrixXd g;
    VectorXd r;
    random_scene(rng, static_cast<int>(u(rng) * 8), static_cast<int>(u(rng) * 8), g, r);
    VectorXd pd(g.rows());
    for (Eigen::Index j = 0; j < pd.size(); ++j) {
      const double x = u(rng);
      pd[j] = x < 0.1 ? 1.0 : (x < 0.2 ? 1e-3 : u(rng) * 0.999 + 1e-3);
    }
    const double pg = 0.5 + 0.49 * u(rng);
    const double lambda = std::exp(4.0 * u(rng) - 2.0);
    auto o = options(0.9, pg, lambda);
    o.track_p_detect = &pd;
    const auto a = jipda_association(g, r, o);
    SCOPED_TRACE(scene);
    expect_matches(a, BruteForce(g, r, pd, pg, lambda).run(), 1e-10);
    for (Eigen::Index j = 0; j < g.rows(); ++j) EXPECT_NEAR(a.beta.row(j).sum(), 1.0, 1e-12);
    if (g.rows() == 0) continue;
    // The most likely joint event reaches the enumeration's best weight (ties may differ).
    std::vector<Eigen::Index> best;
    const double top = best_event(g, r, pd, pg, lambda, best);
    const auto event = most_likely_joint_event(g, r, 0.9, pg, lambda, &pd);
    EXPECT_NEAR(event_log_weight(g, r, pd, pg, lambda, event), top, 1e-9);
  }
}

TEST(JipdaPerTrackDetection, IsolatedTrackGetsItsOwnMissUpdate) {
  // Track 0 gates nothing: r^+ = (1 - P_D,0 P_G) r / (1 - P_D,0 P_G r) with its own P_D; track 1
  // gates measurement 0, and extreme weights take the log paths with P_D,1.
  RowMatrixXd g(2, 1);
  g << 0.0, 1e300;
  VectorXd r(2);
  r << 0.8, 1e-300;
  VectorXd pd(2);
  pd << 0.05, 0.5;
  auto o = options(0.99, 0.9, 1e-5);
  o.track_p_detect = &pd;
  const auto a = jipda_association(g, r, o);
  const double pdg = 0.05 * 0.9;
  EXPECT_NEAR(a.existence[0], (1.0 - pdg) * 0.8 / (1.0 - pdg * 0.8), 1e-15);
  expect_matches(a, BruteForce(g, r, pd, 0.9, 1e-5).run(), 1e-9);
}

TEST(JipdaPerTrackDetection, MessagesNameTheEntry) {
  const RowMatrixXd g = RowMatrixXd::Ones(2, 3);
  const VectorXd r = VectorXd::Constant(2, 0.5);
  auto o = options(0.9, 0.9, 1.0);
  const VectorXd three = VectorXd::Constant(3, 0.5);
  o.track_p_detect = &three;
  EXPECT_THROW_MSG(jipda_association(g, r, o), InvalidArgument,
                   "track_p_detect must have 2 entries (one per row of likelihood), got 3");
  VectorXd bad(2);
  bad << 0.5, 0.0;
  o.track_p_detect = &bad;
  EXPECT_THROW_MSG(jipda_association(g, r, o), InvalidArgument,
                   "track_p_detect[1] must be in (0, 1], got 0");
  bad[1] = 1.5;
  EXPECT_THROW_MSG(jipda_association(g, r, o), InvalidArgument,
                   "track_p_detect[1] must be in (0, 1], got 1.5");
  EXPECT_THROW_MSG(most_likely_joint_event(g, r, 0.9, 0.9, 1.0, &three), InvalidArgument,
                   "track_p_detect must have 2 entries (one per row of likelihood), got 3");
  EXPECT_THROW_MSG(most_likely_joint_event(g, r, 0.9, 0.9, 1.0, &bad), InvalidArgument,
                   "track_p_detect[1] must be in (0, 1], got 1.5");
}

// ---- The frame's budget of tree nodes (JipdaConfig::max_frame_nodes) -------------------------

namespace {

/// Four dense clusters (5 tracks x 5 measurements each, all gated, different weights) and two
/// lone tracks, block-diagonal: clusters 0..3 are tracks 5c .. 5c + 4, the lone tracks 20, 21.
RowMatrixXd four_dense_clusters(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.1, 2.0);
  RowMatrixXd g = RowMatrixXd::Zero(22, 22);
  for (int c = 0; c < 4; ++c)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) g(5 * c + j, 5 * c + i) = u(rng);
  g(20, 20) = u(rng);
  g(21, 21) = u(rng);
  return g;
}

JipdaAssociationOptions budget(std::size_t max_frame_nodes,
                               std::size_t max_exact_nodes = JipdaConfig{}.max_exact_nodes) {
  JipdaAssociationOptions o = options(0.9, 0.95, 1.0, max_exact_nodes);
  o.max_frame_nodes = max_frame_nodes;
  return o;
}

/// Rows of tracks [first, first + count) equal bit for bit (beta, existence, joint).
void expect_same_tracks(const JipdaAssociation& a, const JipdaAssociation& b, int first, int count,
                        const std::string& what) {
  for (int j = first; j < first + count; ++j) {
    EXPECT_TRUE((a.beta.row(j).array() == b.beta.row(j).array()).all()) << what << " track " << j;
    EXPECT_EQ(a.existence(j), b.existence(j)) << what << " track " << j;
    EXPECT_TRUE((a.joint.row(j).array() == b.joint.row(j).array()).all()) << what << " track " << j;
  }
}

}  // namespace

TEST(JipdaFrameBudget, ClustersPastTheBudgetAreApproximatedInClusterOrder) {
  std::mt19937 rng(21);
  const RowMatrixXd g = four_dense_clusters(rng);
  const VectorXd r = VectorXd::Constant(22, 0.8);
  const auto exact = jipda_association(g, r, budget(std::size_t{1} << 40));
  ASSERT_EQ(exact.cluster_sizes, (std::vector<int>{5, 5, 5, 5, 1, 1}));
  EXPECT_EQ(exact.approximated_clusters, 0);
  // Every cluster's tree alone: the exact run's nodes are the four trees plus 2 per lone track.
  std::vector<std::size_t> tree(4);
  for (int c = 0; c < 4; ++c) {
    const RowMatrixXd block = g.block(5 * c, 5 * c, 5, 5);
    const auto one = jipda_association(block, r.head(5), budget(1u << 30));
    tree[static_cast<std::size_t>(c)] = one.hypothesis_nodes;
    // exact, against the enumeration of the cluster's joint events
    const Reference ref = BruteForce(block, r.head(5), 0.9, 0.95, 1.0).run();
    EXPECT_EIGEN_NEAR(exact.existence.segment(5 * c, 5), ref.existence, 1e-10);
  }
  ASSERT_EQ(exact.hypothesis_nodes, tree[0] + tree[1] + tree[2] + tree[3] + 4);
  // (max_exact_nodes 2: every tree approximated, the lone tracks' closed form kept)
  const auto all_approximated = jipda_association(g, r, budget(std::size_t{1} << 40, 2));
  ASSERT_EQ(all_approximated.approximated_clusters, 4);

  // A budget of exactly the first two trees: clusters 0 and 1 exact, 2 and 3 approximated
  // (cluster 2's tree is given up at once, 3 has nothing left), the lone tracks exact; each
  // cluster's values bit for bit those of the run that solved it the same way.
  const auto two = jipda_association(g, r, budget(tree[0] + tree[1]));
  EXPECT_EQ(two.approximated_clusters, 2);
  EXPECT_EQ(two.hypothesis_nodes, tree[0] + tree[1] + 4);
  expect_same_tracks(two, exact, 0, 10, "exact clusters");
  expect_same_tracks(two, all_approximated, 10, 10, "approximated clusters");
  expect_same_tracks(two, exact, 20, 2, "lone tracks");
  // One node short of the two trees: cluster 1's tree is given up and counts what it built, so
  // clusters 2 and 3 find the budget spent even though cluster 1 was not solved exactly.
  const auto short_one = jipda_association(g, r, budget(tree[0] + tree[1] - 1));
  EXPECT_EQ(short_one.approximated_clusters, 3);
  expect_same_tracks(short_one, exact, 0, 5, "exact cluster");
  expect_same_tracks(short_one, all_approximated, 5, 15, "approximated clusters");
  // A budget of 1: every tree approximated, the lone tracks still exact.
  const auto none = jipda_association(g, r, budget(1));
  EXPECT_EQ(none.approximated_clusters, 4);
  expect_same_tracks(none, all_approximated, 0, 20, "approximated clusters");
  expect_same_tracks(none, exact, 20, 2, "lone tracks");
  // The per-cluster bound still applies under a large frame budget.
  const auto per_cluster = jipda_association(g, r, budget(std::size_t{1} << 40, tree[0] - 1));
  EXPECT_GE(per_cluster.approximated_clusters, 1);
}

TEST(JipdaFrameBudget, ATreeGivenUpCountsTheNodesItBuilt) {
  // detail::tree_factors reports the work of every tree it tried: on success the exact tree's
  // nodes; given up at max_nodes, a little more than max_nodes (the check is per parent node,
  // after its children); nothing when a bound decides up front. A band cluster (track j gates
  // j .. j + 3), whose lower bounds are below its tree.
  std::mt19937 rng(5);
  const RowMatrixXd g = band(12, 4, rng);
  detail::AssociationCluster c;
  c.num_tracks = static_cast<int>(g.rows());
  c.num_measurements = static_cast<int>(g.cols());
  c.edge_begin.assign(1, 0);
  for (Eigen::Index j = 0; j < g.rows(); ++j) {
    c.miss_weight.push_back(0.3);
    for (Eigen::Index i = 0; i < g.cols(); ++i)
      if (g(j, i) > 0.0) {
        c.edge_measurement.push_back(static_cast<int>(i));
        c.assign_weight.push_back(g(j, i));
      }
    c.edge_begin.push_back(static_cast<int>(c.edge_measurement.size()));
  }
  detail::ClusterFactors f;
  std::size_t nodes = 0, built = 0;
  ASSERT_TRUE(detail::tree_factors(c, std::size_t{1} << 20, f, nodes, nullptr, nullptr, &built));
  EXPECT_EQ(built, nodes);
  const std::size_t full = nodes;
  const std::size_t bound = detail::tree_size_lower_bound(c, detail::tree_layout(c));
  ASSERT_LT(bound + 1, full);
  for (const std::size_t limit : {full - 1, bound}) {
    built = 0;
    EXPECT_FALSE(detail::tree_factors(c, limit, f, nodes, nullptr, nullptr, &built)) << limit;
    EXPECT_GT(built, limit) << limit;
    EXPECT_LE(built, 2 * (limit + 5)) << limit;  // at most two orders tried, each stopped
  }
  built = 0;
  EXPECT_FALSE(detail::tree_factors(c, 1, f, nodes, nullptr, nullptr, &built));
  EXPECT_EQ(built, 0u);  // decided up front: no tree built
  // A budget for the trees together: both orders' trees within it (plus one node's children).
  for (const std::size_t left : {full - 1, bound}) {
    built = 0;
    EXPECT_FALSE(detail::tree_factors(c, std::size_t{1} << 20, f, nodes, nullptr, nullptr, &built,
                                      left))
        << left;
    EXPECT_GT(built, left) << left;
    EXPECT_LE(built, left + 5) << left;
  }
  built = 0;
  ASSERT_TRUE(detail::tree_factors(c, std::size_t{1} << 20, f, nodes, nullptr, nullptr, &built,
                                   full));
  EXPECT_EQ(nodes, full);
  EXPECT_EQ(built, full);
}

TEST(JipdaFrameBudget, IsValidatedAndNamed) {
  EXPECT_THROW_MSG(jipda_association(RowMatrixXd::Ones(1, 1), VectorXd::Ones(1), budget(0)),
                   InvalidArgument, "max_frame_nodes must be at least 1, got 0");
  JipdaConfig c;
  c.max_frame_nodes = 0;
  EXPECT_THROW_MSG(c.validate(), InvalidArgument, "max_frame_nodes must be at least 1, got 0");
}
