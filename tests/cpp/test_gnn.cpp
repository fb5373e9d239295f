// pedtrack/association/gnn.hpp: the cost matrix against its formula entry by entry, and the
// association against a brute-force enumeration of matchings (most allowed pairs, then least cost).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "pedtrack/association/gnn.hpp"

using namespace pedtrack;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Best matching by enumerating every injective map of rows to columns or "none".
std::pair<int, double> brute_force(const RowMatrixXd& cost) {
  const int t = static_cast<int>(cost.rows());
  const int n = static_cast<int>(cost.cols());
  int best_count = -1;
  double best_cost = kInf;
  std::vector<int> choice(static_cast<std::size_t>(t), -1);
  std::vector<bool> used(static_cast<std::size_t>(n), false);
  std::function<void(int, int, double)> go = [&](int j, int count, double total) {
    if (j == t) {
      if (count > best_count || (count == best_count && total < best_cost)) {
        best_count = count;
        best_cost = total;
      }
      return;
    }
    go(j + 1, count, total);
    for (int i = 0; i < n; ++i) {
      if (used[static_cast<std::size_t>(i)] || !(cost(j, i) < kInf)) continue;
      used[static_cast<std::size_t>(i)] = true;
      go(j + 1, count + 1, total + cost(j, i));
      used[static_cast<std::size_t>(i)] = false;
    }
  };
  go(0, 0, 0.0);
  return {best_count, best_count == 0 ? 0.0 : best_cost};
}

}  // namespace

TEST(Gnn, CostsFollowTheFormula) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double gate = 9.21;
  for (int trial = 0; trial < 40; ++trial) {
    GnnConfig g;
    g.appearance_weight = (trial % 4) / 3.0;
    g.kinematic_gate = trial % 2 == 0;
    g.max_appearance_distance = 0.6;
    g.max_cost = 0.8;
    const bool with_appearance = trial % 3 != 0;
    RowMatrixXd d2(3, 4), a(3, 4);
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) {
        d2(j, i) = 15.0 * u(rng);
        a(j, i) = 2.0 * u(rng);
      }
    const RowMatrixXd empty(0, 0);
    const RowMatrixXd cost = gnn_costs(d2, with_appearance ? a : empty, g, gate);
    const double w = with_appearance ? g.appearance_weight : 0.0;
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 4; ++i) {
        const double c = w * (with_appearance ? a(j, i) : 0.0) + (1.0 - w) * d2(j, i) / gate;
        bool allowed = c <= g.max_cost;
        if ((g.kinematic_gate || !with_appearance) && d2(j, i) > gate) allowed = false;
        if (with_appearance && w > 0.0 && a(j, i) > g.max_appearance_distance) allowed = false;
        if (allowed) {
          EXPECT_NEAR(cost(j, i), c, 1e-12);
        } else {
          EXPECT_EQ(cost(j, i), kInf) << j << " " << i;
        }
      }
    }
  }
}

TEST(Gnn, AssociationIsTheBestMatchingAsZeroOneBetas) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    const int t = 1 + trial % 4;
    const int n = 1 + (trial / 4) % 5;
    RowMatrixXd cost(t, n);
    for (int j = 0; j < t; ++j)
      for (int i = 0; i < n; ++i) cost(j, i) = u(rng) < 0.3 ? kInf : u(rng);
    const Association a = gnn_association(cost);
    const RowMatrixXd beta = a.dense_beta();
    ASSERT_EQ(beta.rows(), t);
    ASSERT_EQ(beta.cols(), n + 1);
    EXPECT_EQ(a.update, StateUpdate::kHard);
    int count = 0;
    double total = 0.0;
    Eigen::VectorXd column_use = Eigen::VectorXd::Zero(n);
    for (int j = 0; j < t; ++j) {
      EXPECT_DOUBLE_EQ(beta.row(j).sum(), 1.0);
      EXPECT_TRUE(std::isnan(a.existence(j)));
      const auto i = a.best_measurement(j);
      if (i >= 0) {
        ++count;
        total += cost(j, i);
        column_use(i) += 1.0;
      }
    }
    for (int i = 0; i < n; ++i) {
      EXPECT_LE(column_use(i), 1.0);
      EXPECT_DOUBLE_EQ(a.measurement_unassigned(i), 1.0 - column_use(i));
    }
    const auto [best_count, best_cost] = brute_force(cost);
    EXPECT_EQ(count, best_count);
    EXPECT_NEAR(total, best_cost, 1e-12);
  }
}

TEST(Gnn, ComponentsOfTheGatedPairsGiveTheWholeMatrixAssociation) {
  // gnn_association_sparse solves each connected component of the allowed pairs on its own:
  // on random gated scenes (tracks in clumps, so components of 1 to 6 tracks, with and without
  // appearance) it gives the association of gnn_association on the whole T x n cost matrix
  // (real-valued costs: the optimum is unique), whose totals the brute force confirms on the
  // small scenes.
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double gate = 9.21;
  int components_checked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    GnnConfig g;
    const bool with_appearance = trial % 3 == 1;
    g.appearance_weight = with_appearance ? 0.4 : 0.0;
    g.kinematic_gate = true;
    g.max_appearance_distance = 0.7;
    g.max_cost = trial % 5 == 0 ? 0.6 : 1e300;
    const int t = 1 + trial % 9, n = 1 + (trial * 7) % 11;
    // d^2: a track gates measurements near it on a line (clumps of neighbours).
    RowMatrixXd d2(t, n), a(t, n);
    std::vector<double> xt(static_cast<std::size_t>(t)), xm(static_cast<std::size_t>(n));
    for (auto& x : xt) x = 12.0 * u(rng);
    for (auto& x : xm) x = 12.0 * u(rng);
    SparseRows pairs;
    pairs.reset(n);
    for (int j = 0; j < t; ++j) {
      for (int i = 0; i < n; ++i) {
        const double d = xt[static_cast<std::size_t>(j)] - xm[static_cast<std::size_t>(i)];
        d2(j, i) = 4.0 * d * d;
        a(j, i) = 1.5 * u(rng);
        if (d2(j, i) <= gate) pairs.push(i, d2(j, i));
      }
      pairs.end_row();
    }
    const RowMatrixXd empty(0, 0);
    const RowMatrixXd cost = gnn_costs(d2, with_appearance ? a : empty, g, gate);
    const Association whole = gnn_association(cost);
    GnnWorkspace ws;
    Association parts;
    const GnnCostRule rule(g, gate, with_appearance);
    gnn_association_sparse(pairs, rule, [&](Eigen::Index j, Eigen::Index i) { return a(j, i); },
                           nullptr, ws, parts);
    SCOPED_TRACE(trial);
    EXPECT_EQ(parts.dense_beta(), whole.dense_beta());
    EXPECT_EQ(parts.measurement_unassigned, whole.measurement_unassigned);
    EXPECT_EQ(parts.update, StateUpdate::kHard);
    EXPECT_TRUE(parts.existence.array().isNaN().all());
    if (t <= 6 && n <= 7) {
      const auto [count, total] = brute_force(cost);
      int matched = 0;
      double sum = 0.0;
      for (Eigen::Index j = 0; j < t; ++j)
        for (int e = parts.beta.begin[j]; e < parts.beta.begin[j + 1]; ++e)
          ++matched, sum += cost(j, parts.beta.col[e]);
      EXPECT_EQ(matched, count);
      EXPECT_NEAR(sum, total, 1e-12);
    }
    components_checked += static_cast<int>(ws.component_begin.size()) - 1;
    // The workspace's storage is reused: a second call into the same objects gives the same.
    gnn_association_sparse(pairs, rule, [&](Eigen::Index j, Eigen::Index i) { return a(j, i); },
                           nullptr, ws, parts);
    EXPECT_EQ(parts.dense_beta(), whole.dense_beta());
  }
  EXPECT_GT(components_checked, 800);
}

TEST(Gnn, SparseAssociationNeedsAGatedRule) {
  GnnConfig g;
  g.appearance_weight = 0.5;
  g.kinematic_gate = false;  // with embeddings, pairs outside the gate may match
  SparseRows pairs;
  pairs.reset(1);
  GnnWorkspace ws;
  Association out;
  EXPECT_THROW(gnn_association_sparse(pairs, GnnCostRule(g, 9.21, true),
                                      [](Eigen::Index, Eigen::Index) { return 0.0; }, nullptr, ws,
                                      out),
               InvalidArgument);
}
