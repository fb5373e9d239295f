// Time per JIPDA association (pedtrack::jipda_association) on one chain-shaped cluster of T
// tracks, each gating 3 measurements (track j gates j, j + 1, j + 2), and, in the same process,
// a brute-force enumeration of all joint events (depth-first over the tracks' choices) where it
// can run. Build with -DPEDTRACK_BUILD_BENCHMARKS=ON, run build/<dir>/benchmarks/cpp/bench_jipda;
// compare BM_JipdaExact/T with BM_BruteForce/T for the ratio.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "pedtrack/association/jipda.hpp"

namespace {

using pedtrack::RowMatrixXd;
using pedtrack::VectorXd;

constexpr double kPd = 0.99;
constexpr double kPg = 0.99;
constexpr double kLambda = 0.5;

struct Scene {
  RowMatrixXd g;
  VectorXd r;
};

Scene band(int tracks) {
  std::mt19937 rng(static_cast<unsigned>(tracks));
  std::uniform_real_distribution<double> u(0.05, 3.0);
  std::uniform_real_distribution<double> ur(0.2, 1.0);
  Scene s{RowMatrixXd::Zero(tracks, tracks + 2), VectorXd(tracks)};
  for (int j = 0; j < tracks; ++j) {
    for (int k = 0; k < 3; ++k) s.g(j, j + k) = u(rng);
    s.r[j] = ur(rng);
  }
  return s;
}

// Marginal event masses of every (track, measurement) pair and every miss, by enumeration.
struct BruteForce {
  const Scene& s;
  std::vector<char> used;
  std::vector<int> choice;
  RowMatrixXd mass;  // T x (M + 1), column 0 = missed
  double total = 0.0;

  explicit BruteForce(const Scene& scene)
      : s(scene),
        used(static_cast<std::size_t>(scene.g.cols()), 0),
        choice(static_cast<std::size_t>(scene.g.rows()), -1),
        mass(RowMatrixXd::Zero(scene.g.rows(), scene.g.cols() + 1)) {}

  void visit(Eigen::Index j, double weight) {
    if (j == s.g.rows()) {
      total += weight;
      for (Eigen::Index k = 0; k < s.g.rows(); ++k) mass(k, choice[k] + 1) += weight;
      return;
    }
    choice[j] = -1;
    visit(j + 1, weight * (1.0 - kPd * kPg * s.r[j]));
    for (Eigen::Index i = 0; i < s.g.cols(); ++i) {
      if (used[i] || s.g(j, i) <= 0.0) continue;
      used[i] = 1;
      choice[j] = static_cast<int>(i);
      visit(j + 1, weight * kPd * kPg * s.r[j] * s.g(j, i) / kLambda);
      used[i] = 0;
    }
    choice[j] = -1;
  }
};

void BM_JipdaExact(benchmark::State& state) {
  const Scene s = band(static_cast<int>(state.range(0)));
  pedtrack::JipdaAssociationOptions options;
  options.p_detect = kPd;
  options.p_gate = kPg;
  options.clutter_density = kLambda;
  std::size_t nodes = 0;
  for (auto _ : state) {
    auto a = pedtrack::jipda_association(s.g, s.r, options);
    nodes = a.hypothesis_nodes;
    benchmark::DoNotOptimize(a.beta.data());
  }
  state.counters["nodes"] = static_cast<double>(nodes);
}
BENCHMARK(BM_JipdaExact)->Arg(8)->Arg(10)->Arg(20)->Arg(30)->Arg(40)->Unit(benchmark::kMicrosecond);

void BM_BruteForce(benchmark::State& state) {
  const Scene s = band(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    BruteForce bf(s);
    bf.visit(0, 1.0);
    benchmark::DoNotOptimize(bf.mass.data());
  }
}
BENCHMARK(BM_BruteForce)->Arg(8)->Arg(10)->Arg(12)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
