// Per-frame cost of Tracker::step on a synthetic crowd (the scene of benchmarks/crowds.py:
// N pedestrians walking at 1.3 m/s in a square sized by the density, P_D 0.9, 0.1 m noise,
// uniform clutter), with the dense and the sparse gate timed in the same process on the same
// innovations. No Python, so `perf record` sees the engine's symbols. Not part of the CMake
// build (it needs no Google Benchmark); build and run:
//
//   g++ -O2 -g -std=c++17 -DNDEBUG -I cpp/include -I /usr/include/eigen3 \
//     benchmarks/cpp/profile_step.cpp -o /tmp/profile_step
//   /tmp/profile_step [pedestrians=1000] [density=0.05] [clutter=0.0] [frames=60]
//   perf record -g /tmp/profile_step 1000 && perf report --no-children
//
// Prints mean / max ms per step over frames 10.., and us per call of each gate.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "pedtrack/gating.hpp"
#include "pedtrack/sparse_gating.hpp"
#include "pedtrack/tracker.hpp"

using namespace pedtrack;

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 1000;
  const double density = argc > 2 ? std::atof(argv[2]) : 0.05;
  const double clutter = argc > 3 ? std::atof(argv[3]) : 0.0;
  const int frames = argc > 4 ? std::atoi(argv[4]) : 60;
  constexpr double kDt = 0.04;
  constexpr double kPd = 0.9;
  constexpr double kSigma = 0.1;
  const double side = std::sqrt(n / density);

  std::mt19937 rng(static_cast<unsigned>(n));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> x(n), y(n), vx(n), vy(n);
  for (int k = 0; k < n; ++k) {
    x[k] = side * u(rng);
    y[k] = side * u(rng);
    const double heading = 6.283185307179586 * u(rng);
    vx[k] = 1.3 * std::cos(heading);
    vy[k] = 1.3 * std::sin(heading);
  }

  TrackerConfig config;
  config.surveillance_area = side * side;
  config.default_dt = kDt;
  config.jipda.p_detect = kPd;
  config.jipda.clutter_count = std::max(clutter * side * side, 0.5);
  Tracker tracker(config);
  const TrackModel model(config);
  const double gate = gate_threshold(config.jipda.p_gate, kMeasurementDim);
  GateSweep sweep;
  RowMatrixXd sparse;

  double step_sum = 0.0, step_max = 0.0, dense_sum = 0.0, sparse_sum = 0.0;
  int timed = 0;
  using Clock = std::chrono::steady_clock;
  for (int f = 0; f < frames; ++f) {
    std::vector<std::array<double, 2>> z;
    for (int k = 0; k < n; ++k) {
      vx[k] += 0.5 * kDt * noise(rng);
      vy[k] += 0.5 * kDt * noise(rng);
      x[k] += vx[k] * kDt;
      y[k] += vy[k] * kDt;
      if (x[k] < 0) { x[k] = -x[k]; vx[k] = -vx[k]; }
      if (x[k] > side) { x[k] = 2 * side - x[k]; vx[k] = -vx[k]; }
      if (y[k] < 0) { y[k] = -y[k]; vy[k] = -vy[k]; }
      if (y[k] > side) { y[k] = 2 * side - y[k]; vy[k] = -vy[k]; }
      if (u(rng) < kPd) z.push_back({x[k] + kSigma * noise(rng), y[k] + kSigma * noise(rng)});
    }
    std::poisson_distribution<int> clutter_count(clutter * side * side);
    for (int c = clutter_count(rng); c > 0; --c) z.push_back({side * u(rng), side * u(rng)});
    std::shuffle(z.begin(), z.end(), rng);
    const auto m = static_cast<Eigen::Index>(z.size());
    RowMatrixXd boxes(m, 4), positions(m, 2);
    for (Eigen::Index i = 0; i < m; ++i) {
      const auto& p = z[static_cast<std::size_t>(i)];
      boxes.row(i) << p[0] - 0.25, p[1] - 0.85, p[0] + 0.25, p[1] + 0.85;
      positions.row(i) << p[0], p[1];
    }
    const VectorXd scores = VectorXd::Ones(m);
    const RowMatrixXd none;

    // The two gates on the tracks as they enter this frame (innovations without prediction).
    std::vector<Innovation<kStateDim, kMeasurementDim>> inns;
    for (const auto& t : tracker.tracks()) inns.push_back(model.innovate(t).kinematic);
    const auto g0 = Clock::now();
    const RowMatrixXd dense = squared_mahalanobis_matrix(inns, positions);
    const auto g1 = Clock::now();
    sparse_squared_mahalanobis_matrix(inns, positions, gate, sparse, sweep);
    const auto g2 = Clock::now();
    for (Eigen::Index j = 0; j < dense.rows(); ++j)  // the same gate, checked every frame
      for (Eigen::Index i = 0; i < dense.cols(); ++i)
        if ((dense(j, i) <= gate) != (sparse(j, i) <= gate) ||
            (dense(j, i) <= gate && dense(j, i) != sparse(j, i))) {
          std::fprintf(stderr, "gate mismatch at frame %d pair (%ld, %ld)\n", f, long(j), long(i));
          return 1;
        }

    const auto t0 = Clock::now();
    tracker.step(FrameView{boxes, scores, none, positions, f * kDt});
    const auto t1 = Clock::now();
    if (f >= 10) {
      const double ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
      step_sum += ms;
      step_max = std::max(step_max, ms);
      dense_sum += std::chrono::duration<double, std::micro>(g1 - g0).count();
      sparse_sum += std::chrono::duration<double, std::micro>(g2 - g1).count();
      ++timed;
    }
  }
  std::printf(
      "pedestrians %d density %.3g clutter %.3g: step mean %.3f ms max %.3f ms; gate dense %.1f "
      "us sparse %.1f us (x%.1f); %zu tracks\n",
      n, density, clutter, step_sum / timed, step_max, dense_sum / timed, sparse_sum / timed,
      dense_sum / std::max(sparse_sum, 1e-9), tracker.tracks().size());
  return 0;
}
