#pragma once
// Rectangular linear assignment (the global-nearest-neighbour / Hungarian step).
//
// Problem. Given a cost matrix C (R x C'), +inf marking forbidden pairs, find a matching
// x_ij in {0, 1} (each row and each column used at most once, only allowed pairs) that
//   1. maximises the number of matched pairs, sum_ij x_ij, and then
//   2. minimises the total cost sum_ij c_ij x_ij among the matchings of that size.
// Rows (or columns) left unmatched are reported as -1: a normal outcome, not an error.
//
// Method: shortest augmenting paths with dual variables, the Jonker-Volgenant scheme in the form
// of D. F. Crouse, "On implementing 2D rectangular assignment algorithms", IEEE Trans. Aerospace
// and Electronic Systems 52(4):1679-1696, 2016 (the algorithm of SciPy's linear_sum_assignment).
// With n = min(R, C') rows (the matrix is transposed internally when R > C') and m = max(R, C')
// columns, rows are inserted one at a time in index order. For row i0, Dijkstra's algorithm on
// the reduced costs  c~_ij = c_ij - u_i - v_j >= 0  (dual feasibility; tight on matched pairs)
// grows a tree of alternating paths from i0 until it reaches a free column (the sink); then
//     u_i0 += d_sink,   u_i += d_sink - d_{col(i)} (other tree rows),
//     v_j  -= d_sink - d_j (tree columns)
// keeps the duals feasible and the new matched pairs tight, and the path is augmented. The duals
// start at u_i = min_j c_ij, v_j = 0, which is feasible for the rectangular dual (v_j <= 0, and
// v_j = 0 on unmatched columns), so no shifted copy of C is needed. Each insertion costs at most
// n Dijkstra steps of O(m): O(n^2 m) time, O(m) workspace (AssignmentWorkspace, which callers
// solving many problems keep; plus a transposed copy of C when R > C').
//
// Forbidden pairs. Every row is matched internally (n <= m), but each cost is the pair
// (k_ij, c_ij) compared lexicographically, k_ij = 1 and c_ij = 0 for a forbidden pair and
// k_ij = 0 otherwise. Since any matching of allowed pairs extends to a full one with forbidden
// pairs, the lexicographic optimum minimises the number of forbidden pairs (objective 1) and then
// the cost of the allowed ones (objective 2); its forbidden pairs are reported unmatched. The
// integer component is exact, so no "big M" constant loses precision. Matrices without +inf use
// plain doubles.
//
// Tie-breaking (deterministic): rows are inserted in increasing index; at each Dijkstra step the
// column with the smallest tentative distance is taken, ties going first to a free column, then
// to the lowest column index (indices of the transposed matrix when R > C'). For example a
// constant square matrix yields the identity matching.
//
// Input: NaN, -inf and finite costs of magnitude above kMaxAssignmentCost = 1e290 (whose sums
// along a path could overflow) are rejected with InvalidArgument naming the entry.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include "pedtrack/errors.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// Largest accepted magnitude of a finite cost: sums over any augmenting path stay finite.
inline constexpr double kMaxAssignmentCost = 1e290;

/// The result of solve_assignment.
struct Assignment {
  std::vector<int> row_to_col;  ///< column of each row, -1 = unassigned
  std::vector<int> col_to_row;  ///< row of each column, -1 = unassigned
  double total_cost = 0.0;      ///< sum of the costs of the assigned pairs
  int assigned = 0;             ///< number of assigned pairs
};

namespace detail {

/// Lexicographic cost (number of forbidden pairs, cost of the allowed ones): an ordered group.
struct LexCost {
  long long forbidden = 0;
  double cost = 0.0;
};
inline LexCost operator+(LexCost a, LexCost b) {
  return {a.forbidden + b.forbidden, a.cost + b.cost};
}
inline LexCost operator-(LexCost a, LexCost b) {
  return {a.forbidden - b.forbidden, a.cost - b.cost};
}
inline LexCost& operator+=(LexCost& a, LexCost b) { return a = a + b; }
inline LexCost& operator-=(LexCost& a, LexCost b) { return a = a - b; }
inline bool operator<(LexCost a, LexCost b) {
  return a.forbidden != b.forbidden ? a.forbidden < b.forbidden : a.cost < b.cost;
}
inline bool operator==(LexCost a, LexCost b) {
  return a.forbidden == b.forbidden && a.cost == b.cost;
}

/// Reads c_ij as a double (no forbidden entries).
struct PlainCostReader {
  using Value = double;
  static Value largest() { return std::numeric_limits<double>::infinity(); }
  static Value read(double c) { return c; }
};

/// Reads c_ij as a LexCost (+inf -> (1, 0)).
struct LexCostReader {
  using Value = LexCost;
  static Value largest() { return {std::numeric_limits<long long>::max(), 0.0}; }
  static Value read(double c) {
    return std::isinf(c) ? LexCost{1, 0.0} : LexCost{0, c};
  }
};

/// The dual variables and distances of solve_rows_le_cols, in the reader's value type.
template <typename Value>
struct DualScratch {
  std::vector<Value> u, v, dist;
};

/// Index scratch of solve_rows_le_cols.
struct IndexScratch {
  std::vector<int> path, row4col, remaining, tree_rows;
};

/// Shortest-augmenting-path solver for rows <= cols; fills col4row (every row matched), with
/// scratch vectors whose storage is reused.
template <typename Reader>
void solve_rows_le_cols(const Eigen::Ref<const RowMatrixXd>& cost, std::vector<int>& col4row,
                        DualScratch<typename Reader::Value>& duals, IndexScratch& index) {
  using Value = typename Reader::Value;
  const int nr = static_cast<int>(cost.rows());
  const int nc = static_cast<int>(cost.cols());
  PEDTRACK_ASSERT(nr <= nc);
  const double* data = cost.data();
  const Eigen::Index stride = cost.outerStride();
  auto c = [&](int i, int j) { return Reader::read(data[i * stride + j]); };

  std::vector<Value>& u = duals.u;
  std::vector<Value>& v = duals.v;
  std::vector<Value>& dist = duals.dist;
  u.resize(static_cast<std::size_t>(nr));
  v.assign(static_cast<std::size_t>(nc), Value{});
  dist.resize(static_cast<std::size_t>(nc));
  std::vector<int>& path = index.path;
  std::vector<int>& row4col = index.row4col;
  std::vector<int>& remaining = index.remaining;
  std::vector<int>& tree_rows = index.tree_rows;
  path.assign(static_cast<std::size_t>(nc), -1);
  row4col.assign(static_cast<std::size_t>(nc), -1);
  remaining.resize(static_cast<std::size_t>(nc));
  tree_rows.resize(static_cast<std::size_t>(nr));
  col4row.assign(static_cast<std::size_t>(nr), -1);

  // Feasible start: u_i = min_j c_ij, v_j = 0.
  for (int i = 0; i < nr; ++i) {
    Value lowest = c(i, 0);
    for (int j = 1; j < nc; ++j) {
      const Value x = c(i, j);
      if (x < lowest) lowest = x;
    }
    u[static_cast<std::size_t>(i)] = lowest;
  }

  for (int row = 0; row < nr; ++row) {
    std::fill(dist.begin(), dist.end(), Reader::largest());
    for (int j = 0; j < nc; ++j) remaining[static_cast<std::size_t>(j)] = j;
    int num_remaining = nc;  // remaining[num_remaining, nc) are the tree's columns
    int num_tree_rows = 0;
    Value min_val{};
    int sink = -1;
    int i = row;
    while (sink < 0) {
      tree_rows[static_cast<std::size_t>(num_tree_rows++)] = i;
      const Value base = min_val - u[static_cast<std::size_t>(i)];
      const double* cost_row = data + i * stride;
      int best = -1;
      int best_col = -1;
      bool best_free = false;
      Value lowest = Reader::largest();
      for (int k = 0; k < num_remaining; ++k) {
        const int j = remaining[static_cast<std::size_t>(k)];
        const auto ju = static_cast<std::size_t>(j);
        const Value r = base + Reader::read(cost_row[j]) - v[ju];
        if (r < dist[ju]) {
          dist[ju] = r;
          path[ju] = i;
        }
        // d < largest() always (finite sums), so the first column initialises best.
        const Value d = dist[ju];
        if (d < lowest) {
          best = k;
          best_col = j;
          best_free = row4col[ju] < 0;
          lowest = d;
        } else if (d == lowest) {
          const bool is_free = row4col[ju] < 0;
          if ((is_free && !best_free) || (is_free == best_free && j < best_col)) {
            best = k;
            best_col = j;
            best_free = is_free;
          }
        }
      }
      min_val = lowest;
      if (best_free) {
        sink = best_col;
      } else {
        i = row4col[static_cast<std::size_t>(best_col)];
      }
      --num_remaining;
      std::swap(remaining[static_cast<std::size_t>(best)],
                remaining[static_cast<std::size_t>(num_remaining)]);
    }

    // Dual update over the tree, then augment along the path to the sink.
    u[static_cast<std::size_t>(row)] += min_val;
    for (int t = 1; t < num_tree_rows; ++t) {
      const auto ti = static_cast<std::size_t>(tree_rows[static_cast<std::size_t>(t)]);
      u[ti] += min_val - dist[static_cast<std::size_t>(col4row[ti])];
    }
    for (int k = num_remaining; k < nc; ++k) {
      const auto j = static_cast<std::size_t>(remaining[static_cast<std::size_t>(k)]);
      v[j] -= min_val - dist[j];
    }
    int j = sink;
    while (true) {
      const int pi = path[static_cast<std::size_t>(j)];
      row4col[static_cast<std::size_t>(j)] = pi;
      std::swap(col4row[static_cast<std::size_t>(pi)], j);
      if (pi == row) break;
    }
  }
}

}  // namespace detail

/// Scratch of solve_assignment, kept between calls by a caller that solves many problems (the
/// GNN associator solves one per connected component of every frame): a call then allocates
/// nothing once the vectors are large enough.
struct AssignmentWorkspace {
  detail::DualScratch<double> plain;
  detail::DualScratch<detail::LexCost> lex;
  detail::IndexScratch index;
  std::vector<int> match;
  RowMatrixXd transposed;
};

/// Solves the rectangular assignment problem on `cost` (rows x cols, +inf = forbidden) into
/// `out`: the largest matching of allowed pairs, of least total cost among those (see the header
/// comment for the method and the tie-breaking). Empty matrices give an empty matching. `out`
/// and `ws` are overwritten (their storage reused). Throws InvalidArgument naming the entry when
/// a cost is NaN, -inf or a finite value of magnitude above kMaxAssignmentCost.
namespace detail {

/// Problems of one or two rows (after the transposition) up to this many columns are first
/// tried by enumeration (small_matching). Not tuned: the enumeration of two rows is m (m - 1)
/// matchings, under the solver's cost for m up to a few dozen; 16 keeps it a few hundred.
inline constexpr Eigen::Index kSmallMatchingColumns = 16;

/// For n <= 2 rows and m >= n columns: the matching that solve_rows_le_cols would report, found
/// by enumerating the n-row matchings, or false to leave the problem to the solver. Each
/// matching's cost is the lexicographic (forbidden pairs, cost of the allowed ones) as in the
/// solver, and its outcome the allowed pairs it keeps (what solve_assignment reports). The
/// enumeration's best is returned only when every matching of another outcome is worse by more
/// than a rounding margin (1e-9 of the largest finite cost's magnitude, plus 1e-9): the solver,
/// optimal to rounding, then reports that outcome too. A tie, or a near one, goes to the solver
/// and its documented tie-breaking.
/// `transposed`: the rows are the columns of `cost` (solve_assignment's transposition, read in
/// place).
inline bool small_matching(const Eigen::Ref<const RowMatrixXd>& cost, bool transposed,
                           std::vector<int>& match) {
  const Eigen::Index n = transposed ? cost.cols() : cost.rows();
  const Eigen::Index m = transposed ? cost.rows() : cost.cols();
  if (n == 0 || n > 2 || m < n || m > kSmallMatchingColumns) return false;
  const auto work = [&](Eigen::Index i, Eigen::Index j) {
    return transposed ? cost(j, i) : cost(i, j);
  };
  double scale = 0.0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < m; ++j)
      if (!std::isinf(work(i, j))) scale = std::max(scale, std::abs(work(i, j)));
  const double margin = 1e-9 * (1.0 + scale);
  struct Candidate {
    int forbidden;
    double cost;
    int a, b;        // columns of rows 0 and 1 (b = -1 with one row)
    int keep_a, keep_b;  // the allowed ones: the outcome (-1: forbidden or no row)
  };
  const auto candidate = [&](int a, int b) {
    Candidate c{0, 0.0, a, b, -1, -1};
    const double x = work(0, a);
    if (std::isinf(x)) ++c.forbidden; else { c.cost += x; c.keep_a = a; }
    if (b >= 0) {
      const double y = work(1, b);
      if (std::isinf(y)) ++c.forbidden; else { c.cost += y; c.keep_b = b; }
    }
    return c;
  };
  const auto better = [](const Candidate& x, const Candidate& y) {
    return x.forbidden != y.forbidden ? x.forbidden < y.forbidden : x.cost < y.cost;
  };
  // Two passes over the matchings: the best, then any rival of another outcome within the margin.
  const auto for_each = [&](auto&& visit) {
    for (int a = 0; a < m; ++a) {
      if (n == 1) {
        visit(candidate(a, -1));
        continue;
      }
      for (int b = 0; b < m; ++b)
        if (b != a) visit(candidate(a, b));
    }
  };
  Candidate best = candidate(0, n == 2 ? 1 : -1);
  for_each([&](const Candidate& c) {
    if (better(c, best)) best = c;
  });
  bool unique = true;
  for_each([&](const Candidate& c) {
    if (c.keep_a == best.keep_a && c.keep_b == best.keep_b) return;
    if (c.forbidden == best.forbidden && c.cost <= best.cost + margin) unique = false;
  });
  if (!unique) return false;
  match.assign(static_cast<std::size_t>(n), -1);
  match[0] = best.a;
  if (n == 2) match[1] = best.b;
  return true;
}

}  // namespace detail

inline void solve_assignment(const Eigen::Ref<const RowMatrixXd>& cost, Assignment& out,
                             AssignmentWorkspace& ws) {
  const Eigen::Index rows = cost.rows();
  const Eigen::Index cols = cost.cols();
  PEDTRACK_CHECK(rows <= std::numeric_limits<int>::max() && cols <= std::numeric_limits<int>::max(),
                 "cost must have fewer than 2^31 rows and columns, got (", rows, ", ", cols, ")");
  bool has_forbidden = false;
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index j = 0; j < cols; ++j) {
      const double x = cost(i, j);
      if (std::isnan(x) || x == -std::numeric_limits<double>::infinity()) {
        throw InvalidArgument(
            detail::concat("cost[", i, ", ", j, "] is ", x, "; use +inf to forbid a pair"));
      }
      const bool forbidden = x == std::numeric_limits<double>::infinity();
      PEDTRACK_CHECK(forbidden || std::abs(x) <= kMaxAssignmentCost, "cost[", i, ", ", j, "] is ",
                     x, "; finite costs must have magnitude at most ", kMaxAssignmentCost);
      has_forbidden = has_forbidden || forbidden;
    }
  }

  out.row_to_col.assign(static_cast<std::size_t>(rows), -1);
  out.col_to_row.assign(static_cast<std::size_t>(cols), -1);
  out.total_cost = 0.0;
  out.assigned = 0;
  if (rows == 0 || cols == 0) return;

  const bool transposed = rows > cols;
  std::vector<int>& match = ws.match;  // per row of the (possibly transposed) matrix, its column
  // One or two rows with a clear optimum: the solver's outcome, by enumeration.
  if (!detail::small_matching(cost, transposed, match)) {
    if (transposed) ws.transposed = cost.transpose();
    const Eigen::Ref<const RowMatrixXd> work =
        transposed ? Eigen::Ref<const RowMatrixXd>(ws.transposed) : cost;
    if (has_forbidden) {
      detail::solve_rows_le_cols<detail::LexCostReader>(work, match, ws.lex, ws.index);
    } else {
      detail::solve_rows_le_cols<detail::PlainCostReader>(work, match, ws.plain, ws.index);
    }
  }
  for (std::size_t k = 0; k < match.size(); ++k) {
    const int a = static_cast<int>(k);
    const int b = match[k];
    const int r = transposed ? b : a;
    const int c = transposed ? a : b;
    if (std::isinf(cost(r, c))) continue;  // a forbidden pair: left unassigned
    out.row_to_col[static_cast<std::size_t>(r)] = c;
    out.col_to_row[static_cast<std::size_t>(c)] = r;
  }
  for (Eigen::Index r = 0; r < rows; ++r) {
    const int c = out.row_to_col[static_cast<std::size_t>(r)];
    if (c < 0) continue;
    out.total_cost += cost(r, c);
    ++out.assigned;
  }
}

/// solve_assignment into a new Assignment (scratch allocated for this call).
inline Assignment solve_assignment(const Eigen::Ref<const RowMatrixXd>& cost) {
  Assignment out;
  AssignmentWorkspace ws;
  solve_assignment(cost, out, ws);
  return out;
}

}  // namespace pedtrack
