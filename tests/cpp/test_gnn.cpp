// pedtrack/gnn.hpp: the cost matrix against its formula entry by entry, and the association
// against a brute-force enumeration of matchings (most allowed pairs, then least cost).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "pedtrack/gnn.hpp"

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
