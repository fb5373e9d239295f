#pragma once
// Sparse gating: the squared distances d^2_ij of squared_mahalanobis_matrix (gating.hpp) for the
// pairs that can lie inside the gate, and +inf (outside every gate) for the others, without
// forming d^2 for the pairs that are far apart.
//
// Bound. For a symmetric positive definite S with largest eigenvalue lambda_max,
//     d^2 = nu^T S^{-1} nu >= |nu|^2 / lambda_max(S)        (Rayleigh quotient of S^{-1})
// and lambda_max(S) <= g(S) = max_r (S_rr + sum_{c != r} |S_rc|)   (Gershgorin), so
//     |nu|^2 > gamma g(S)   =>   d^2 > gamma   (outside the gate).
// A track's candidates are therefore the measurements within the radius rho_j = sqrt(gamma g(S_j))
// of its predicted measurement; they are found by a sweep over the measurements sorted by their
// first coordinate (|nu_0| <= rho_j, a binary search and a scan), then |nu|^2 <= rho_j^2. The
// radius carries a relative margin (kGateRadiusMargin) far above the rounding of d^2, so a pair
// left out has a computed d^2 above gamma as well: every gate decision is the dense one, and
// every candidate's d^2 is computed by the same mahalanobis_squared call, so bit-identical.
// With per-measurement noise S_ij = H P_j H^T + R_i and g(A + B) <= g(A) + g(B), so one radius per
// track from g(H P_j H^T) + max_i g(R_i) is conservative for every pair (measurement_covariance.hpp).
//
// Cost: O(M log M) for the sort plus O(T (log M + k)) with k the measurements in a track's strip,
// instead of the dense O(T M) triangular solves; the T x M output is still filled (with +inf).
// sparse_gate_pairs skips the sweep below kSweepMinMeasurements measurements and tests every
// measurement against the same disc |nu|^2 <= rho_j^2: the sort and the searches cost more than
// they save on a frame of a few detections, and the pairs, their order (ascending i) and their
// d^2 are the same (a pair inside the gate lies inside the disc by the margin, and so inside
// the strip as well; its d^2 is the same call).
// The +inf entries are only valid where d^2 outside the gate is not used: JIPDA (g_ij = 0 outside)
// and gated GNN (forbidden outside); ungated GNN with appearance uses the dense matrix.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "pedtrack/association/gating.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/filter/kalman.hpp"
#include "pedtrack/interrupt.hpp"
#include "pedtrack/sparse_rows.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// Relative margin on the squared candidate radius gamma g(S): far above the relative rounding
/// of a computed d^2 (a few eps times the condition number of S), so no pair inside the gate by
/// the dense computation is ever left out.
inline constexpr double kGateRadiusMargin = 1e-6;

/// Fewest measurements for which sparse_gate_pairs sorts them for the sweep (fewer: each track
/// tests every measurement against its disc). Not a tuned value: below it a sort of n indices and
/// T binary searches cost more than T n disc tests of three flops each; either way the result is
/// the same.
inline constexpr Eigen::Index kSweepMinMeasurements = 32;

/// Gershgorin bound g(S) >= lambda_max(S) of a symmetric matrix (see the header).
template <int M>
double largest_eigenvalue_bound(const Covariance<M>& s) {
  double bound = 0.0;
  for (int r = 0; r < M; ++r) {
    double row = s(r, r);
    for (int c = 0; c < M; ++c)
      if (c != r) row += std::abs(s(r, c));
    bound = std::max(bound, row);
  }
  return bound;
}

/// The measurements sorted by their first coordinate, for the candidate sweep. Reused between
/// frames (its buffers keep their capacity).
class GateSweep {
 public:
  /// Sorts the rows of `measurements` (count x M) by column 0; ties keep the row order.
  void build(const Eigen::Ref<const RowMatrixXd>& measurements) {
    const auto n = static_cast<std::size_t>(measurements.rows());
    order_.resize(n);
    std::iota(order_.begin(), order_.end(), Eigen::Index{0});
    // Ties by row: the order of a stable sort, without its buffer.
    std::sort(order_.begin(), order_.end(), [&](Eigen::Index a, Eigen::Index b) {
      const double za = measurements(a, 0), zb = measurements(b, 0);
      return za < zb || (!(zb < za) && a < b);
    });
    keys_.resize(n);
    for (std::size_t k = 0; k < n; ++k) keys_[k] = measurements(order_[k], 0);
  }

  /// Calls visit(i) for every measurement i with |z_i0 - centre| <= radius, in sorted order.
  /// A non-finite radius visits every measurement.
  template <typename Visit>
  void for_each_in_strip(double centre, double radius, Visit&& visit) const {
    if (!std::isfinite(radius) || !std::isfinite(centre)) {
      for (const Eigen::Index i : order_) visit(i);
      return;
    }
    auto it = std::lower_bound(keys_.begin(), keys_.end(), centre - radius);
    const double high = centre + radius;
    for (; it != keys_.end() && *it <= high; ++it)
      visit(order_[static_cast<std::size_t>(it - keys_.begin())]);
  }

  /// Scratch for one track's in-gate pairs (sparse_gate_pairs).
  std::vector<std::pair<int, double>>& row_scratch() { return row_; }

 private:
  std::vector<Eigen::Index> order_;
  std::vector<double> keys_;
  std::vector<std::pair<int, double>> row_;
};

/// Squared candidate radius gamma g (1 + margin), +inf when that is not finite.
inline double candidate_radius2(double gate, double eigen_bound) {
  const double r2 = gate * eigen_bound * (1.0 + kGateRadiusMargin);
  return std::isfinite(r2) ? r2 : std::numeric_limits<double>::infinity();
}

/// Whether z is a candidate of a track: inside its disc |z - z^|^2 <= r2 (every measurement when
/// r2 is not finite).
template <int M>
bool in_candidate_disc(const Vector<M>& z, const Vector<M>& predicted, double r2) {
  return (z - predicted).squaredNorm() <= r2 || !std::isfinite(r2);
}

/// A row-major T x n scratch matrix that keeps its storage between frames: shape() reuses the
/// buffer (growing it only when a frame is larger than every earlier one), so a Tracker's
/// per-frame matrices do not return to the allocator (and the kernel's page faults) each frame.
class MatrixBuffer {
 public:
  /// A rows x cols view of the buffer; its entries are unspecified until written.
  Eigen::Map<RowMatrixXd> shape(Eigen::Index rows, Eigen::Index cols) {
    const auto n = static_cast<std::size_t>(rows * cols);
    if (storage_.size() < n) storage_.resize(n);
    rows_ = rows;
    cols_ = cols;
    return {storage_.data(), rows, cols};
  }
  /// The view of the last shape().
  Eigen::Map<const RowMatrixXd> view() const { return {storage_.data(), rows_, cols_}; }

 private:
  std::vector<double> storage_;
  Eigen::Index rows_ = 0;
  Eigen::Index cols_ = 0;
};

/// d^2 into `d2` (T x count, already of that shape): squared_mahalanobis_matrix's value for
/// every pair that can be inside the gate `gate`, +inf for the others (see the header). Entries
/// <= gate are exactly the dense ones. `sweep` is scratch (reused between calls). Throws
/// InvalidArgument like squared_mahalanobis_matrix, for a negative or NaN gate, or for a d2 of
/// another shape.
template <int N, int M>
void sparse_squared_mahalanobis_matrix(const std::vector<Innovation<N, M>>& innovations,
                                       const Eigen::Ref<const RowMatrixXd>& measurements,
                                       double gate, Eigen::Ref<RowMatrixXd> d2, GateSweep& sweep,
                                       const Interrupt* interrupt = nullptr) {
  PEDTRACK_CHECK(gate >= 0.0, "gate must be >= 0, got ", gate);
  check_measurements<M>(measurements);
  const Eigen::Index count = measurements.rows();
  const auto targets = static_cast<Eigen::Index>(innovations.size());
  PEDTRACK_CHECK(d2.rows() == targets && d2.cols() == count, "d2 must have shape (", targets,
                 ", ", count, "), got (", d2.rows(), ", ", d2.cols(), ")");
  d2.setConstant(std::numeric_limits<double>::infinity());
  if (targets == 0 || count == 0) return;
  sweep.build(measurements);
  for (Eigen::Index j = 0; j < targets; ++j) {
    const auto& inn = innovations[static_cast<std::size_t>(j)];
    if (interrupt != nullptr) interrupt->poll();
    const double r2 = candidate_radius2(gate, largest_eigenvalue_bound<M>(inn.covariance));
    sweep.for_each_in_strip(inn.predicted_measurement(0), std::sqrt(r2), [&](Eigen::Index i) {
      const Vector<M> z = measurements.row(i).transpose();
      if (!in_candidate_disc<M>(z, inn.predicted_measurement, r2)) return;
      d2(j, i) = mahalanobis_squared(inn, z);
    });
  }
}

/// The same into a matrix resized to T x count.
template <int N, int M>
void sparse_squared_mahalanobis_matrix(const std::vector<Innovation<N, M>>& innovations,
                                       const Eigen::Ref<const RowMatrixXd>& measurements,
                                       double gate, RowMatrixXd& d2, GateSweep& sweep,
                                       const Interrupt* interrupt = nullptr) {
  d2.resize(static_cast<Eigen::Index>(innovations.size()), measurements.rows());
  sparse_squared_mahalanobis_matrix(innovations, measurements, gate, Eigen::Ref<RowMatrixXd>(d2),
                                    sweep, interrupt);
}

/// The pairs inside the gate, d^2_ij <= gate, into `pairs` (T rows, count columns, columns
/// ascending; storage reused): the entries <= gate of squared_mahalanobis_matrix, bit for bit,
/// found by the same sweep, and no T x count matrix. Throws InvalidArgument as
/// sparse_squared_mahalanobis_matrix.
template <int N, int M>
void sparse_gate_pairs(const std::vector<Innovation<N, M>>& innovations,
                       const Eigen::Ref<const RowMatrixXd>& measurements, double gate,
                       SparseRows& pairs, GateSweep& sweep, const Interrupt* interrupt = nullptr) {
  PEDTRACK_CHECK(gate >= 0.0, "gate must be >= 0, got ", gate);
  check_measurements<M>(measurements);
  const Eigen::Index count = measurements.rows();
  pairs.reset(count);
  if (count < kSweepMinMeasurements) {  // a few measurements: every one against the disc
    for (const auto& inn : innovations) {
      if (interrupt != nullptr) interrupt->poll();
      const double r2 = candidate_radius2(gate, largest_eigenvalue_bound<M>(inn.covariance));
      for (Eigen::Index i = 0; i < count; ++i) {
        const Vector<M> z = measurements.row(i).transpose();
        if (!in_candidate_disc<M>(z, inn.predicted_measurement, r2)) continue;
        const double d2 = mahalanobis_squared(inn, z);
        if (d2 <= gate) pairs.push(static_cast<int>(i), d2);
      }
      pairs.end_row();
    }
    return;
  }
  sweep.build(measurements);
  auto& row = sweep.row_scratch();
  for (const auto& inn : innovations) {
    if (interrupt != nullptr) interrupt->poll();
    row.clear();
    {
      const double r2 = candidate_radius2(gate, largest_eigenvalue_bound<M>(inn.covariance));
      sweep.for_each_in_strip(inn.predicted_measurement(0), std::sqrt(r2), [&](Eigen::Index i) {
        const Vector<M> z = measurements.row(i).transpose();
        if (!in_candidate_disc<M>(z, inn.predicted_measurement, r2)) return;
        const double d2 = mahalanobis_squared(inn, z);
        if (d2 <= gate) row.emplace_back(static_cast<int>(i), d2);
      });
      std::sort(row.begin(), row.end());
    }
    for (const auto& [i, d2] : row) pairs.push(i, d2);
    pairs.end_row();
  }
}

}  // namespace pedtrack
