#pragma once
// Matrix types named by meaning and the named indices of the kinematic state.
//
// The kinematic state is the paper's constant-velocity state x = [x_p, vx_p, y_p, vy_p]^T
// (position, velocity, position, velocity: interleaved per axis). The measurement is a position
// z = [x_p, y_p]^T. Units are whatever the caller measures positions in (metres on the ground
// plane, pixels in the image plane) and seconds (or frames) for time.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace pedtrack {

template <int N>
using Vector = Eigen::Matrix<double, N, 1>;
template <int R, int C>
using Matrix = Eigen::Matrix<double, R, C>;
/// A symmetric positive-definite N x N covariance.
template <int N>
using Covariance = Eigen::Matrix<double, N, N>;
/// The gain K (S state dims x M measurement dims).
template <int S, int M>
using KalmanGain = Eigen::Matrix<double, S, M>;
/// The measurement matrix H (M measurement dims x S state dims).
template <int M, int S>
using MeasurementMatrix = Eigen::Matrix<double, M, S>;
/// The state transition F (N x N).
template <int N>
using TransitionMatrix = Eigen::Matrix<double, N, N>;

/// Dynamic row-major matrix: the layout of N x k NumPy arrays, so they cross without copies.
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXi = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXb = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using VectorXd = Eigen::VectorXd;

/// A vector of doubles whose storage only grows (a VectorXd frees and allocates on every change
/// of size, and a std::vector's resize calls out of line to grow: a frame's per-measurement and
/// per-track vectors change size most frames). resize(n) leaves the values unspecified; view()
/// is the Eigen vector of the first size() values.
class VectorBuffer {
 public:
  void resize(Eigen::Index n) {
    if (static_cast<Eigen::Index>(data_.size()) < n) data_.resize(static_cast<std::size_t>(n));
    size_ = n;
  }
  Eigen::Index size() const noexcept { return size_; }
  double& operator()(Eigen::Index i) { return data_[static_cast<std::size_t>(i)]; }
  double operator()(Eigen::Index i) const { return data_[static_cast<std::size_t>(i)]; }
  Eigen::Map<const VectorXd> view() const { return {data_.data(), size_}; }

 private:
  std::vector<double> data_;
  Eigen::Index size_ = 0;
};

/// Dimensions of the constant-velocity model.
inline constexpr int kStateDim = 4;
inline constexpr int kMeasurementDim = 2;

/// Named indices into the kinematic state [x, vx, y, vy].
namespace state {
inline constexpr int kX = 0;
inline constexpr int kVx = 1;
inline constexpr int kY = 2;
inline constexpr int kVy = 3;
}  // namespace state

using State = Vector<kStateDim>;
using StateCovariance = Covariance<kStateDim>;
using Measurement = Vector<kMeasurementDim>;
using MeasurementCovariance = Covariance<kMeasurementDim>;

/// A Gaussian density N(mean, covariance) over an N-dimensional state.
template <int N>
struct Gaussian {
  Vector<N> mean = Vector<N>::Zero();
  Covariance<N> covariance = Covariance<N>::Identity();
};

using StateGaussian = Gaussian<kStateDim>;

}  // namespace pedtrack
