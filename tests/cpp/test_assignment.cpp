#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/association/assignment.hpp"

using namespace pedtrack;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Best {
  int assigned = -1;
  double cost = 0.0;
};

// Brute force: every injection of the shorter side into the longer one (all permutations of
// the longer side's indices, first k used), scored as (allowed pairs, cost of allowed pairs).
// Any matching of allowed pairs extends to such an injection, so the best injection gives the
// largest matching and, among those, the cheapest.
Best brute_force(const RowMatrixXd& cost) {
  const bool transpose = cost.rows() > cost.cols();
  const RowMatrixXd c = transpose ? RowMatrixXd(cost.transpose()) : cost;
  const int k = static_cast<int>(c.rows());
  const int n = static_cast<int>(c.cols());
  std::vector<int> perm(static_cast<std::size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  Best best;
  do {
    int assigned = 0;
    double total = 0.0;
    for (int i = 0; i < k; ++i) {
      const double x = c(i, perm[static_cast<std::size_t>(i)]);
      if (std::isinf(x)) continue;
      ++assigned;
      total += x;
    }
    if (assigned > best.assigned || (assigned == best.assigned && total < best.cost)) {
      best.assigned = assigned;
      best.cost = total;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

// The result is a matching of allowed pairs whose reported count and cost are its own.
void expect_valid(const RowMatrixXd& cost, const Assignment& a) {
  ASSERT_EQ(a.row_to_col.size(), static_cast<std::size_t>(cost.rows()));
  ASSERT_EQ(a.col_to_row.size(), static_cast<std::size_t>(cost.cols()));
  int assigned = 0;
  double total = 0.0;
  for (int r = 0; r < cost.rows(); ++r) {
    const int c = a.row_to_col[static_cast<std::size_t>(r)];
    if (c < 0) {
      EXPECT_EQ(c, -1);
      continue;
    }
    ASSERT_LT(c, cost.cols());
    EXPECT_EQ(a.col_to_row[static_cast<std::size_t>(c)], r);
    EXPECT_FALSE(std::isinf(cost(r, c))) << "forbidden pair (" << r << ", " << c << ")";
    ++assigned;
    total += cost(r, c);
  }
  for (int c = 0; c < cost.cols(); ++c) {
    const int r = a.col_to_row[static_cast<std::size_t>(c)];
    if (r >= 0) {
      EXPECT_EQ(a.row_to_col[static_cast<std::size_t>(r)], c);
    } else {
      EXPECT_EQ(r, -1);
    }
  }
  EXPECT_EQ(a.assigned, assigned);
  EXPECT_DOUBLE_EQ(a.total_cost, total);
}

enum class Kind { kUniform, kIntegerTies, kForbidden, kForbiddenTies, kMostlyForbidden };

RowMatrixXd random_cost(int rows, int cols, Kind kind, std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(-10.0, 10.0);
  std::uniform_int_distribution<int> small(0, 3);
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  RowMatrixXd c(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      switch (kind) {
        case Kind::kUniform: c(i, j) = uniform(rng); break;
        case Kind::kIntegerTies: c(i, j) = small(rng); break;
        case Kind::kForbidden: c(i, j) = coin(rng) < 0.3 ? kInf : uniform(rng); break;
        case Kind::kForbiddenTies: c(i, j) = coin(rng) < 0.4 ? kInf : small(rng); break;
        case Kind::kMostlyForbidden: c(i, j) = coin(rng) < 0.8 ? kInf : uniform(rng); break;
      }
    }
  }
  return c;
}

}  // namespace

TEST(Assignment, OptimalAgainstBruteForceForAllSmallSizes) {
  std::mt19937 rng(2024);
  const Kind kinds[] = {Kind::kUniform, Kind::kIntegerTies, Kind::kForbidden,
                        Kind::kForbiddenTies, Kind::kMostlyForbidden};
  int checked = 0;
  for (int rows = 1; rows <= 7; ++rows) {
    for (int cols = 1; cols <= 7; ++cols) {
      for (int draw = 0; draw < 10; ++draw) {
        const Kind kind = kinds[draw % 5];
        const RowMatrixXd cost = random_cost(rows, cols, kind, rng);
        const Assignment a = solve_assignment(cost);
        expect_valid(cost, a);
        const Best best = brute_force(cost);
        EXPECT_EQ(a.assigned, best.assigned) << rows << " x " << cols << "\n" << cost;
        EXPECT_NEAR(a.total_cost, best.cost, 1e-9) << rows << " x " << cols << "\n" << cost;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 490);
}

TEST(Assignment, SmallMatchingReportsTheSolversOutcome) {
  // detail::small_matching (one or two rows, enumerated) against the solver itself
  // (solve_rows_le_cols) on the same matrix: wherever the enumeration answers, it keeps the same
  // allowed pairs; where it declines (ties, near ties), solve_assignment leaves it to the
  // solver. Integer costs make ties common, uniform ones rare; forbidden entries both ways.
  std::mt19937 rng(77);
  const Kind kinds[] = {Kind::kUniform, Kind::kIntegerTies, Kind::kForbidden,
                        Kind::kForbiddenTies, Kind::kMostlyForbidden};
  int answered = 0, declined = 0;
  for (int rows = 1; rows <= 2; ++rows)
    for (int cols = rows; cols <= 9; ++cols)
      for (int draw = 0; draw < 400; ++draw) {
        const RowMatrixXd cost = random_cost(rows, cols, kinds[draw % 5], rng);
        std::vector<int> fast, solver, fast_transposed;
        // the same problem as the columns of its transpose: read in place, the same answer
        const RowMatrixXd flipped = cost.transpose();
        const bool answers = detail::small_matching(cost, false, fast);
        ASSERT_EQ(detail::small_matching(flipped, true, fast_transposed), answers);
        if (answers) {
          ASSERT_EQ(fast_transposed, fast);
        }
        if (!answers) {
          ++declined;
          continue;
        }
        ++answered;
        bool forbidden = false;
        for (int i = 0; i < rows; ++i)
          for (int j = 0; j < cols; ++j) forbidden = forbidden || std::isinf(cost(i, j));
        detail::IndexScratch index;
        if (forbidden) {
          detail::DualScratch<detail::LexCost> duals;
          detail::solve_rows_le_cols<detail::LexCostReader>(cost, solver, duals, index);
        } else {
          detail::DualScratch<double> duals;
          detail::solve_rows_le_cols<detail::PlainCostReader>(cost, solver, duals, index);
        }
        ASSERT_EQ(fast.size(), solver.size());
        for (int i = 0; i < rows; ++i) {
          const auto kept = [&](const std::vector<int>& m) {
            return std::isinf(cost(i, m[i])) ? -1 : m[i];
          };
          ASSERT_EQ(kept(fast), kept(solver)) << "row " << i << " of\n" << cost;
        }
      }
  EXPECT_GT(answered, 2000);
  EXPECT_GT(declined, 100);
}

TEST(Assignment, AllForbiddenAssignsNothing) {
  const RowMatrixXd cost = RowMatrixXd::Constant(3, 4, kInf);
  const Assignment a = solve_assignment(cost);
  expect_valid(cost, a);
  EXPECT_EQ(a.assigned, 0);
  EXPECT_EQ(a.total_cost, 0.0);
}

// A row with only forbidden entries stays unassigned instead of making the problem infeasible;
// the cheaper pair is given up when that lets more pairs be assigned.
TEST(Assignment, MaximisesCardinalityBeforeCost) {
  RowMatrixXd cost(3, 3);
  cost << 0.0, 100.0, kInf,  //
      0.0, kInf, kInf,       //
      kInf, kInf, kInf;
  const Assignment a = solve_assignment(cost);
  expect_valid(cost, a);
  EXPECT_EQ(a.assigned, 2);
  EXPECT_EQ(a.total_cost, 100.0);
  EXPECT_EQ(a.row_to_col, (std::vector<int>{1, 0, -1}));
  EXPECT_EQ(a.col_to_row, (std::vector<int>{1, 0, -1}));
}

TEST(Assignment, TieBreakingIsDeterministic) {
  // Constant matrices give the identity (lowest column first), also when transposed.
  for (const auto& shape : {std::pair<int, int>{4, 4}, {3, 5}, {5, 3}}) {
    const RowMatrixXd cost = RowMatrixXd::Constant(shape.first, shape.second, 1.0);
    const Assignment a = solve_assignment(cost);
    const int n = std::min(shape.first, shape.second);
    EXPECT_EQ(a.assigned, n);
    for (int i = 0; i < n; ++i) EXPECT_EQ(a.row_to_col[static_cast<std::size_t>(i)], i);
  }
  std::mt19937 rng(9);
  const RowMatrixXd cost = random_cost(6, 7, Kind::kForbiddenTies, rng);
  const Assignment first = solve_assignment(cost);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(solve_assignment(cost).row_to_col, first.row_to_col);
}

TEST(Assignment, EmptyMatrices) {
  for (const auto& shape : {std::pair<int, int>{0, 0}, {0, 4}, {3, 0}}) {
    const RowMatrixXd cost(shape.first, shape.second);
    const Assignment a = solve_assignment(cost);
    EXPECT_EQ(a.row_to_col, std::vector<int>(static_cast<std::size_t>(shape.first), -1));
    EXPECT_EQ(a.col_to_row, std::vector<int>(static_cast<std::size_t>(shape.second), -1));
    EXPECT_EQ(a.assigned, 0);
    EXPECT_EQ(a.total_cost, 0.0);
  }
}

// A block of a larger matrix (outer stride > cols) is read in place correctly.
TEST(Assignment, ReadsStridedBlocks) {
  std::mt19937 rng(4);
  const RowMatrixXd big = random_cost(9, 9, Kind::kForbidden, rng);
  const RowMatrixXd copy = big.block(1, 2, 5, 6);
  const Assignment a = solve_assignment(big.block(1, 2, 5, 6));
  const Assignment b = solve_assignment(copy);
  EXPECT_EQ(a.row_to_col, b.row_to_col);
  EXPECT_EQ(a.total_cost, b.total_cost);
  EXPECT_NEAR(a.total_cost, brute_force(copy).cost, 1e-9);
}

TEST(Assignment, RejectsNanAndNegativeInfinityNamingTheEntry) {
  RowMatrixXd cost = RowMatrixXd::Zero(4, 5);
  cost(2, 3) = std::nan("");
  EXPECT_THROW_MSG(solve_assignment(cost), InvalidArgument,
                   "cost[2, 3] is nan; use +inf to forbid a pair");
  cost(2, 3) = 0.0;
  cost(0, 1) = -kInf;
  EXPECT_THROW_MSG(solve_assignment(cost), InvalidArgument,
                   "cost[0, 1] is -inf; use +inf to forbid a pair");
  cost(0, 1) = -1e300;
  EXPECT_THROW_MSG(solve_assignment(cost), InvalidArgument,
                   "cost[0, 1] is -1e+300; finite costs must have magnitude at most 1e+290");
  cost(0, 1) = kMaxAssignmentCost;
  EXPECT_NO_THROW(solve_assignment(cost));
  // Indices are those of the caller's matrix also when it is transposed internally.
  RowMatrixXd tall = RowMatrixXd::Zero(6, 2);
  tall(4, 1) = std::nan("");
  EXPECT_THROW_MSG(solve_assignment(tall), InvalidArgument,
                   "cost[4, 1] is nan; use +inf to forbid a pair");
}
