// Tests of pedtrack/association/sparse_gating.hpp and sparse_pairwise_gating
// (pedtrack/association/measurement_covariance.hpp): on random scenes (anisotropic, ill-conditioned
// S, measurements placed on the gate boundary, per-measurement covariances) every pair inside the
// gate by the dense computation is found with a bit-identical d^2 (and log|S_ij|), and every pair
// left out is outside the gate by the dense computation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "pedtrack/association/gating.hpp"
#include "pedtrack/association/measurement_covariance.hpp"
#include "pedtrack/association/sparse_gating.hpp"
#include "pedtrack/runtime/tracker.hpp"

using namespace pedtrack;

namespace {

using Inn = Innovation<kStateDim, kMeasurementDim>;

/// A random predicted track: position in [0, side]^2, a covariance with axis ratio up to 1e3
/// and a random orientation.
Track random_track(std::mt19937& rng, double side) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Track t;
  t.state.mean << side * u(rng), u(rng) - 0.5, side * u(rng), u(rng) - 0.5;
  const double angle = 6.283185307179586 * u(rng);
  const double s1 = std::pow(10.0, -2.0 + 2.0 * u(rng));
  const double s2 = s1 * std::pow(10.0, -1.5 * u(rng));
  Matrix<2, 2> rot;
  rot << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  const Matrix<2, 2> pos = rot * Vector<2>(s1, s2).asDiagonal() * rot.transpose();
  t.state.covariance.setZero();
  t.state.covariance(0, 0) = pos(0, 0);
  t.state.covariance(0, 2) = t.state.covariance(2, 0) = pos(0, 1);
  t.state.covariance(2, 2) = pos(1, 1);
  t.state.covariance(1, 1) = t.state.covariance(3, 3) = 0.1;
  t.size.mean << 0.5, 1.7;
  return t;
}

/// Measurements: uniform clutter, plus for every innovation points on its gate boundary
/// (d^2 = gamma (1 + eps) for eps in a few multiples of 1e-15 either side, along random
/// directions and the principal axes).
RowMatrixXd scene_measurements(std::mt19937& rng, const std::vector<Inn>& inns, double side,
                               double gate, int clutter) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vector<2>> points;
  for (int k = 0; k < clutter; ++k) points.emplace_back(side * u(rng), side * u(rng));
  for (const auto& inn : inns) {
    // Principal axes of S in closed form: angle theta = atan2(2 S01, S00 - S11) / 2.
    const Covariance<2>& s = inn.covariance;
    const double theta = 0.5 * std::atan2(2.0 * s(0, 1), s(0, 0) - s(1, 1));
    for (int k = 0; k < 6; ++k) {
      Vector<2> dir = k == 0   ? Vector<2>(std::cos(theta), std::sin(theta))
                      : k == 1 ? Vector<2>(-std::sin(theta), std::cos(theta))
                               : Vector<2>(u(rng) - 0.5, u(rng) - 0.5).normalized();
      // Scale so that d^2 = gate (1 + eps): d^2 of t*dir is t^2 dir^T S^{-1} dir.
      const double q = dir.dot(inn.factor.solve(dir));
      for (const double eps : {-4e-15, -1e-15, 0.0, 1e-15, 4e-15, 1e-9}) {
        const double t = std::sqrt(gate * (1.0 + eps) / q);
        points.emplace_back(inn.predicted_measurement + t * dir);
      }
    }
  }
  std::shuffle(points.begin(), points.end(), rng);
  RowMatrixXd z(static_cast<Eigen::Index>(points.size()), 2);
  for (std::size_t k = 0; k < points.size(); ++k) z.row(static_cast<Eigen::Index>(k)) = points[k];
  return z;
}

/// Every dense in-gate pair is in the sparse result with the same bits; every sparse entry is
/// either the dense value or +inf for a pair outside the dense gate. Returns the in-gate count.
int expect_same_gate(const RowMatrixXd& dense, const RowMatrixXd& sparse, double gate) {
  EXPECT_EQ(dense.rows(), sparse.rows());
  EXPECT_EQ(dense.cols(), sparse.cols());
  int inside = 0;
  for (Eigen::Index j = 0; j < dense.rows(); ++j)
    for (Eigen::Index i = 0; i < dense.cols(); ++i) {
      if (dense(j, i) <= gate) {
        ++inside;
        EXPECT_EQ(sparse(j, i), dense(j, i)) << "pair (" << j << ", " << i << ")";
      } else {
        EXPECT_TRUE(std::isinf(sparse(j, i)) || sparse(j, i) == dense(j, i))
            << "pair (" << j << ", " << i << ")";
        EXPECT_FALSE(sparse(j, i) <= gate);
      }
    }
  return inside;
}

}  // namespace

TEST(SparseGating, GershgorinBoundsTheLargestEigenvalue) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    // 2 x 2: the closed-form largest eigenvalue (a + d) / 2 + sqrt(((a - d) / 2)^2 + b^2).
    Matrix<2, 2> a2;
    a2 << n(rng), n(rng), n(rng), n(rng);
    const Covariance<2> s2 = a2 * a2.transpose();
    const double half = 0.5 * (s2(0, 0) - s2(1, 1));
    const double lmax2 = 0.5 * (s2(0, 0) + s2(1, 1)) + std::hypot(half, s2(0, 1));
    EXPECT_GE(largest_eigenvalue_bound<2>(s2), lmax2 * (1.0 - 1e-14));
    // 3 x 3: above every Rayleigh quotient v^T S v / |v|^2 (each a lower bound on lambda_max).
    Matrix<3, 3> a3;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) a3(r, c) = n(rng);
    const Covariance<3> s3 = a3 * a3.transpose();
    for (int v = 0; v < 50; ++v) {
      const Vector<3> x(n(rng), n(rng), n(rng));
      EXPECT_GE(largest_eigenvalue_bound<3>(s3), x.dot(s3 * x) / x.squaredNorm() * (1.0 - 1e-14));
    }
  }
  // Diagonal: the bound is the largest entry exactly.
  EXPECT_EQ(largest_eigenvalue_bound<2>(Vector<2>(3.0, 5.0).asDiagonal().toDenseMatrix()), 5.0);
}

TEST(SparseGating, MatchesTheDenseGateOnRandomScenes) {
  const TrackerConfig config;
  const TrackModel model(config);
  GateSweep sweep;  // reused across scenes, as in the Tracker
  int inside_total = 0;
  for (const double p_gate : {0.5, 0.99, 0.999999}) {
    const double gate = gate_threshold(p_gate, kMeasurementDim);
    for (int seed = 0; seed < 20; ++seed) {
      std::mt19937 rng(static_cast<unsigned>(seed));
      const double side = seed % 2 == 0 ? 5.0 : 50.0;
      const int num_tracks = 1 + seed * 3;
      std::vector<Track> tracks;
      std::vector<Inn> inns;
      for (int j = 0; j < num_tracks; ++j) {
        tracks.push_back(random_track(rng, side));
        inns.push_back(model.innovate(tracks.back()).kinematic);
      }
      const RowMatrixXd z = scene_measurements(rng, inns, side, gate, 5 * num_tracks);
      const RowMatrixXd dense = squared_mahalanobis_matrix(inns, z);
      RowMatrixXd sparse;
      sparse_squared_mahalanobis_matrix(inns, z, gate, sparse, sweep);
      inside_total += expect_same_gate(dense, sparse, gate);
    }
  }
  EXPECT_GT(inside_total, 1000);  // the boundary points make the comparison meaningful
}

TEST(SparseGating, GatedPairsAreTheDenseEntriesInsideTheGate) {
  // sparse_gate_pairs (the JIPDA path: no T x n matrix) against the dense matrix: the same pairs
  // (d^2 <= gamma), columns ascending, and the same d^2 bit for bit, on the boundary scenes.
  const TrackerConfig config;
  const TrackModel model(config);
  GateSweep sweep;
  SparseRows pairs;  // reused across scenes, as in the Tracker
  int inside_total = 0;
  for (const double p_gate : {0.5, 0.99, 0.999999}) {
    const double gate = gate_threshold(p_gate, kMeasurementDim);
    for (int seed = 0; seed < 20; ++seed) {
      std::mt19937 rng(static_cast<unsigned>(100 + seed));
      const double side = seed % 2 == 0 ? 5.0 : 50.0;
      const int num_tracks = 1 + seed * 3;
      std::vector<Inn> inns;
      for (int j = 0; j < num_tracks; ++j) inns.push_back(model.innovate(random_track(rng, side)).kinematic);
      const RowMatrixXd all = scene_measurements(rng, inns, side, gate, 5 * num_tracks);
      // The whole scene (the sweep), and its first rows around kSweepMinMeasurements (below
      // it every measurement is tested against the disc).
      for (const Eigen::Index count :
           {all.rows(), Eigen::Index{1}, Eigen::Index{7}, kSweepMinMeasurements - 1,
            kSweepMinMeasurements, kSweepMinMeasurements + 1}) {
        const RowMatrixXd z = all.topRows(std::min(count, all.rows()));
        const RowMatrixXd dense = squared_mahalanobis_matrix(inns, z);
        sparse_gate_pairs(inns, z, gate, pairs, sweep);
        ASSERT_EQ(pairs.rows(), num_tracks);
        ASSERT_EQ(pairs.cols, z.rows());
        for (int j = 0; j < num_tracks; ++j) {
          std::vector<int> expected_cols;
          std::vector<double> expected_d2;
          for (Eigen::Index i = 0; i < z.rows(); ++i)
            if (dense(j, i) <= gate) {
              expected_cols.push_back(static_cast<int>(i));
              expected_d2.push_back(dense(j, i));
            }
          const SparseRowView row = pairs.row(j);
          ASSERT_EQ(std::vector<int>(row.col, row.col + row.size), expected_cols) << "track " << j;
          for (int e = 0; e < row.size; ++e) EXPECT_EQ(row.value[e], expected_d2[e]);
          inside_total += row.size;
        }
      }
    }
  }
  EXPECT_GT(inside_total, 1000);
  // No measurements: one empty row per track; no tracks: no rows.
  sparse_gate_pairs(std::vector<Inn>(2, model.innovate(Track{}).kinematic), RowMatrixXd(0, 2), 9.0,
                    pairs, sweep);
  EXPECT_EQ(pairs.rows(), 2);
  EXPECT_EQ(pairs.nonzeros(), 0u);
  sparse_gate_pairs(std::vector<Inn>{}, RowMatrixXd::Zero(3, 2), 9.0, pairs, sweep);
  EXPECT_EQ(pairs.rows(), 0);
  EXPECT_EQ(pairs.cols, 3);
}

TEST(SparseGating, PerMeasurementCovariancesMatchPairwiseGating) {
  const TrackerConfig config;
  const TrackModel model(config);
  GateSweep sweep;
  const double gate = gate_threshold(config.jipda.p_gate, kMeasurementDim);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int seed = 0; seed < 20; ++seed) {
    std::mt19937 rng(static_cast<unsigned>(100 + seed));
    const double side = 20.0;
    std::vector<Track> tracks;
    std::vector<Inn> inns;
    for (int j = 0; j < 1 + 2 * seed; ++j) {
      tracks.push_back(random_track(rng, side));
      inns.push_back(model.innovate(tracks.back()).kinematic);
    }
    Measurements m;
    const RowMatrixXd z = scene_measurements(rng, inns, side, gate, 40);
    const Eigen::Index n = z.rows();
    m.set(z, RowMatrixXd::Ones(n, 2), VectorXd::Ones(n));
    m.covariances.resize(n, 4);
    for (Eigen::Index i = 0; i < n; ++i) {
      // Anisotropic R_i, sizes spanning three decades.
      const double a = std::pow(10.0, -3.0 + 3.0 * u(rng));
      const double b = a * (0.05 + u(rng));
      const double angle = 6.283185307179586 * u(rng);
      Matrix<2, 2> rot;
      rot << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
      const Matrix<2, 2> r = rot * Vector<2>(a, b).asDiagonal() * rot.transpose();
      m.covariances.row(i) << r(0, 0), r(0, 1), r(0, 1), r(1, 1);
      m.rows.push_back(i);
    }
    RowMatrixXd d2, log_det, sparse_d2, sparse_log_det;
    pairwise_gating(tracks, model.h(), m, d2, log_det);
    sparse_pairwise_gating(tracks, model.h(), m, gate, sparse_d2, sparse_log_det, sweep);
    expect_same_gate(d2, sparse_d2, gate);
    for (Eigen::Index j = 0; j < d2.rows(); ++j)
      for (Eigen::Index i = 0; i < d2.cols(); ++i)
        if (d2(j, i) <= gate) {
          EXPECT_EQ(sparse_log_det(j, i), log_det(j, i));
        }
  }
}

TEST(SparseGating, EmptyInputsAndErrors) {
  GateSweep sweep;
  RowMatrixXd d2;
  const std::vector<Inn> none;
  sparse_squared_mahalanobis_matrix(none, RowMatrixXd::Zero(3, 2), 5.0, d2, sweep);
  EXPECT_EQ(d2.rows(), 0);
  EXPECT_EQ(d2.cols(), 3);
  const TrackModel model{TrackerConfig{}};
  Track t;
  t.state.mean.setZero();
  t.state.covariance.setIdentity();
  t.size.mean << 0.5, 1.7;
  const std::vector<Inn> one = {model.innovate(t).kinematic};
  sparse_squared_mahalanobis_matrix(one, RowMatrixXd(0, 2), 5.0, d2, sweep);
  EXPECT_EQ(d2.rows(), 1);
  EXPECT_EQ(d2.cols(), 0);
  EXPECT_THROW(sparse_squared_mahalanobis_matrix(one, RowMatrixXd::Zero(2, 3), 5.0, d2, sweep),
               InvalidArgument);
  RowMatrixXd bad = RowMatrixXd::Zero(2, 2);
  bad(1, 0) = std::nan("");
  EXPECT_THROW(sparse_squared_mahalanobis_matrix(one, bad, 5.0, d2, sweep), InvalidArgument);
  EXPECT_THROW(sparse_squared_mahalanobis_matrix(one, RowMatrixXd::Zero(2, 2), -1.0, d2, sweep),
               InvalidArgument);
}
