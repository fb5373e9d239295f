#pragma once
// A sparse T x n matrix by rows (compressed sparse rows): the gated track-measurement pairs of
// one frame and the values on them (squared distances, likelihoods, association probabilities).
// Gating leaves a track a handful of candidate measurements however many there are in the
// frame, so the per-frame work after gating is O(pairs), not O(T n). The storage is kept
// between frames (reset() keeps every vector's capacity): a Tracker's steps do not return it
// to the allocator.

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <vector>

#include "pedtrack/detail/scratch.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/types.hpp"

/// Inlines every call in the function it marks (GCC and Clang). SparseRows::push and end_row
/// use it for std::vector::push_back, which GCC 12 otherwise calls out of line (a clone of
/// emplace_back per element type): about 300 of a MOT15 JIPDA frame's 24,000 instructions.
#if defined(__GNUC__)
#define PEDTRACK_FLATTEN __attribute__((flatten))
#else
#define PEDTRACK_FLATTEN
#endif

namespace pedtrack {

/// One row of a SparseRows: `size` entries (col[e], value[e]), columns ascending.
struct SparseRowView {
  const int* col = nullptr;
  const double* value = nullptr;
  int size = 0;
};

struct SparseRows {
  /// Row j's entries are [begin[j], begin[j + 1]) of col and value; size rows() + 1.
  std::vector<int> begin = {0};
  /// Column of each entry, ascending within a row.
  std::vector<int> col;
  /// Value of each entry.
  std::vector<double> value;
  /// Number of columns n.
  Eigen::Index cols = 0;

  Eigen::Index rows() const noexcept { return static_cast<Eigen::Index>(begin.size()) - 1; }
  std::size_t nonzeros() const noexcept { return col.size(); }

  /// Row j.
  SparseRowView row(Eigen::Index j) const {
    const int b = begin[static_cast<std::size_t>(j)];
    return {col.data() + b, value.data() + b, begin[static_cast<std::size_t>(j) + 1] - b};
  }

  /// Empties the matrix to 0 x `columns`, keeping the storage.
  void reset(Eigen::Index columns) {
    begin.assign(1, 0);
    col.clear();
    value.clear();
    cols = columns;
  }
  /// Appends entry (current row, c) = v; columns must be appended in ascending order.
  PEDTRACK_FLATTEN void push(int c, double v) {
    col.push_back(c);
    value.push_back(v);
  }
  /// Closes the current row.
  PEDTRACK_FLATTEN void end_row() { begin.push_back(static_cast<int>(col.size())); }

  /// The entries of a dense matrix that are > 0 (the gated pairs of a likelihood matrix).
  void assign_positive(const Eigen::Ref<const RowMatrixXd>& dense) {
    reset(dense.cols());
    for (Eigen::Index j = 0; j < dense.rows(); ++j) {
      for (Eigen::Index i = 0; i < dense.cols(); ++i)
        if (dense(j, i) > 0.0) push(static_cast<int>(i), dense(j, i));
      end_row();
    }
  }

  /// The dense rows() x cols matrix, `fill` where there is no entry.
  RowMatrixXd dense(double fill = 0.0) const {
    RowMatrixXd out = RowMatrixXd::Constant(rows(), cols, fill);
    for (Eigen::Index j = 0; j < rows(); ++j)
      for (int e = begin[static_cast<std::size_t>(j)]; e < begin[static_cast<std::size_t>(j) + 1];
           ++e)
        out(j, col[static_cast<std::size_t>(e)]) = value[static_cast<std::size_t>(e)];
    return out;
  }
};

}  // namespace pedtrack
