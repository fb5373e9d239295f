// Per-frame cost of Tracker::step on a synthetic crowd, with no Python, so `perf record` sees the
// engine's symbols. Not part of the CMake build (it needs no Google Benchmark); build and run:
//
//   g++ -O3 -g -std=c++17 -DNDEBUG -I cpp/include -I /usr/include/eigen3 \
//     benchmarks/cpp/profile_step.cpp -o /tmp/profile_step
//   PYTHONPATH=python python benchmarks/crowds.py --pedestrians 1000 --densities 2 \
//     --dump-scenes /tmp/scenes --no-stonesoup          # the frames crowds.py times
//   /tmp/profile_step --scene /tmp/scenes/crowd_1000_2_0.txt [--repeat 3] [--top 5]
//   perf record -g /tmp/profile_step --scene ... && perf report --no-children
//
// Scenes. With --scene FILE the detections are read from a file written by crowds.py
// --dump-scenes: the very frames crowds.py times (its NumPy generator, seed = pedestrians), so the
// two agree frame for frame (crowds.py adds the binding's conversions and the wall clock). Without
// it, positional arguments [pedestrians=1000] [density=0.05] [clutter=0.0] [frames=60] draw a scene
// of the same model here (N walkers at 1.3 m/s with a random acceleration of 0.5 m/s^2, reflected
// at the walls of the square of side sqrt(N / density), P_D 0.9, 0.1 m noise, uniform clutter per
// m^2 per frame) from std::mt19937 seeded with N: the same distribution, other draws. At 2 /m^2
// the cost of a frame is set by its largest clusters, which vary a lot between draws, so compare
// such numbers with crowds.py only on the same --scene.
//
// The tracker is TrackerConfig{} (what pedtrack_cpp.TrackerConfig() gives) with the scene's
// surveillance area, dt 0.04 s, P_D 0.9 and clutter count max(clutter x area, 0.5), fed positions,
// as in crowds.py. Frames 0-9 (births) are not counted.
//
// Time is this thread's CPU time (steadier than the wall clock on a shared machine); --repeat R
// runs the sequence R times with fresh trackers and keeps each frame's fastest step (the
// tracking is deterministic, so every run computes the same). Prints mean / p99 / max ms per
// step, the largest cluster, the most hypothesis-tree nodes of a frame and ns per node on the
// slowest frames (--top K of them, default 5), and a fingerprint of the output (ids, positions,
// velocities, existence of every frame) to check that two builds compute the same bits. --gates also times the dense and the sparse gate
// on the tracks as they enter each frame (innovations without prediction) and checks they agree.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "pedtrack/association/gating.hpp"
#include "pedtrack/association/sparse_gating.hpp"
#include "pedtrack/runtime/tracker.hpp"

using namespace pedtrack;

namespace {

constexpr double kDt = 0.04;
constexpr double kPd = 0.9;
constexpr double kSigma = 0.1;

/// CPU time of this thread [s].
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Scene {
  int pedestrians = 0;
  double density = 0.0, clutter = 0.0, side = 0.0;
  std::vector<std::vector<std::array<double, 2>>> dets;  // per frame, (x, y) [m]
};

/// The scene file of crowds.py --dump-scenes:
///   pedtrack-crowd-scene 1
///   pedestrians N density D clutter C side S frames F
///   then per frame: "frame k m" and m lines "x y".
Scene read_scene(const char* path) {
  Scene s;
  FILE* in = std::fopen(path, "r");
  if (in == nullptr) {
    std::fprintf(stderr, "--scene %s: cannot open\n", path);
    std::exit(2);
  }
  int version = 0, frames = 0;
  if (std::fscanf(in, " pedtrack-crowd-scene %d", &version) != 1 || version != 1 ||
      std::fscanf(in, " pedestrians %d density %lf clutter %lf side %lf frames %d", &s.pedestrians,
                  &s.density, &s.clutter, &s.side, &frames) != 5) {
    std::fprintf(stderr, "--scene %s: header is not 'pedtrack-crowd-scene 1' + 'pedestrians N "
                         "density D clutter C side S frames F'\n", path);
    std::exit(2);
  }
  s.dets.resize(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    int k = -1, m = -1;
    if (std::fscanf(in, " frame %d %d", &k, &m) != 2 || k != f || m < 0) {
      std::fprintf(stderr, "--scene %s: expected 'frame %d M' (frame %d of %d)\n", path, f, f,
                   frames);
      std::exit(2);
    }
    auto& z = s.dets[static_cast<std::size_t>(f)];
    z.resize(static_cast<std::size_t>(m));
    for (auto& p : z)
      if (std::fscanf(in, " %lf %lf", &p[0], &p[1]) != 2) {
        std::fprintf(stderr, "--scene %s: frame %d: expected %d lines 'x y'\n", path, f, m);
        std::exit(2);
      }
  }
  std::fclose(in);
  return s;
}

/// The model of crowds.py's scene() drawn with std::mt19937 (other draws than NumPy's).
Scene draw_scene(int n, double density, double clutter, int frames) {
  Scene s;
  s.pedestrians = n;
  s.density = density;
  s.clutter = clutter;
  s.side = std::sqrt(n / density);
  const double side = s.side;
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
    s.dets.push_back(std::move(z));
  }
  return s;
}

/// FNV-1a over the bytes of `n` values: a fingerprint of the tracking output, so two builds can
/// be checked to compute the same bits.
template <typename T>
void fingerprint(std::uint64_t& h, const T* data, std::size_t n) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < n * sizeof(T); ++k) h = (h ^ bytes[k]) * 0x100000001b3ull;
}

struct FrameStat {
  double ms = 1e300;  // fastest over the repeats
  int largest = 0, approximated = 0;
  std::size_t nodes = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const char* scene_path = nullptr;
  int repeat = 1, top = 5;
  bool gates = false;
  std::vector<const char*> positional;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--scene") == 0 && a + 1 < argc) scene_path = argv[++a];
    else if (std::strcmp(argv[a], "--repeat") == 0 && a + 1 < argc) repeat = std::atoi(argv[++a]);
    else if (std::strcmp(argv[a], "--top") == 0 && a + 1 < argc) top = std::atoi(argv[++a]);
    else if (std::strcmp(argv[a], "--gates") == 0) gates = true;
    else positional.push_back(argv[a]);
  }
  const auto arg = [&](std::size_t k, const char* fallback) {
    return k < positional.size() ? positional[k] : fallback;
  };
  const Scene scene =
      scene_path != nullptr
          ? read_scene(scene_path)
          : draw_scene(std::atoi(arg(0, "1000")), std::atof(arg(1, "0.05")),
                       std::atof(arg(2, "0.0")), std::atoi(arg(3, "60")));
  const int frames = static_cast<int>(scene.dets.size());
  const double area = scene.side * scene.side;

  TrackerConfig config;
  config.surveillance_area = area;
  config.default_dt = kDt;
  config.jipda.p_detect = kPd;
  config.jipda.clutter_count = std::max(scene.clutter * area, 0.5);
  const TrackModel model(config);
  const double gate = gate_threshold(config.jipda.p_gate, kMeasurementDim);

  std::vector<FrameStat> stats(static_cast<std::size_t>(frames));
  double dense_sum = 0.0, sparse_sum = 0.0;
  std::size_t final_tracks = 0;
  std::uint64_t output_hash = 0xcbf29ce484222325ull;  // of the first run
  for (int r = 0; r < std::max(repeat, 1); ++r) {
    Tracker tracker(config);
    GateSweep sweep;
    RowMatrixXd sparse;
    for (int f = 0; f < frames; ++f) {
      const auto& z = scene.dets[static_cast<std::size_t>(f)];
      const auto m = static_cast<Eigen::Index>(z.size());
      RowMatrixXd boxes(m, 4), positions(m, 2);
      for (Eigen::Index i = 0; i < m; ++i) {
        const auto& p = z[static_cast<std::size_t>(i)];
        boxes.row(i) << p[0] - 0.25, p[1] - 0.85, p[0] + 0.25, p[1] + 0.85;
        positions.row(i) << p[0], p[1];
      }
      const VectorXd scores = VectorXd::Ones(m);
      const RowMatrixXd none;

      if (gates && r == 0) {
        std::vector<Innovation<kStateDim, kMeasurementDim>> inns;
        for (const auto& t : tracker.tracks()) inns.push_back(model.innovate(t).kinematic);
        const double g0 = cpu_seconds();
        const RowMatrixXd dense = squared_mahalanobis_matrix(inns, positions);
        const double g1 = cpu_seconds();
        sparse_squared_mahalanobis_matrix(inns, positions, gate, sparse, sweep);
        const double g2 = cpu_seconds();
        for (Eigen::Index j = 0; j < dense.rows(); ++j)  // the same gate, checked every frame
          for (Eigen::Index i = 0; i < dense.cols(); ++i)
            if ((dense(j, i) <= gate) != (sparse(j, i) <= gate) ||
                (dense(j, i) <= gate && dense(j, i) != sparse(j, i))) {
              std::fprintf(stderr, "gate mismatch at frame %d pair (%ld, %ld)\n", f, long(j),
                           long(i));
              return 1;
            }
        if (f >= 10) {
          dense_sum += 1e6 * (g1 - g0);
          sparse_sum += 1e6 * (g2 - g1);
        }
      }

      const double t0 = cpu_seconds();
      const FrameResult res = tracker.step(FrameView{boxes, scores, none, positions, f * kDt});
      const double t1 = cpu_seconds();
      if (r == 0) {
        fingerprint(output_hash, res.ids.data(), res.ids.size());
        fingerprint(output_hash, res.positions.data(), static_cast<std::size_t>(res.positions.size()));
        fingerprint(output_hash, res.velocities.data(),
                    static_cast<std::size_t>(res.velocities.size()));
        fingerprint(output_hash, res.existence.data(), static_cast<std::size_t>(res.existence.size()));
      }
      FrameStat& s = stats[static_cast<std::size_t>(f)];
      s.ms = std::min(s.ms, 1e3 * (t1 - t0));
      s.largest = 0;
      for (const int c : res.cluster_sizes) s.largest = std::max(s.largest, c);
      s.approximated = res.approximated_clusters;
      s.nodes = res.hypothesis_nodes;
    }
    final_tracks = tracker.tracks().size();
  }

  std::vector<int> timed;
  for (int f = 10; f < frames; ++f) timed.push_back(f);
  if (timed.empty()) {
    std::fprintf(stderr, "need more than 10 frames, got %d\n", frames);
    return 2;
  }
  std::vector<double> ms;
  double sum = 0.0;
  int largest = 0, approximated = 0;
  std::size_t most_nodes = 0;
  for (const int f : timed) {
    const FrameStat& s = stats[static_cast<std::size_t>(f)];
    ms.push_back(s.ms);
    sum += s.ms;
    largest = std::max(largest, s.largest);
    approximated += s.approximated;
    most_nodes = std::max(most_nodes, s.nodes);
  }
  std::sort(ms.begin(), ms.end());
  // p99 as NumPy's percentile (linear interpolation between order statistics).
  const double rank = 0.99 * static_cast<double>(ms.size() - 1);
  const auto lo = static_cast<std::size_t>(rank);
  const std::size_t hi = std::min(lo + 1, ms.size() - 1);
  const double p99 = ms[lo] + (rank - static_cast<double>(lo)) * (ms[hi] - ms[lo]);
  std::printf(
      "%s: pedestrians %d density %.3g clutter %.3g, %d frames timed, best of %d: step mean %.3f "
      "ms p99 %.3f ms max %.3f ms (thread CPU); largest cluster %d, most nodes in a frame %zu, "
      "approximated clusters %d; %zu tracks; output fingerprint %016llx\n",
      scene_path != nullptr ? scene_path : "mt19937 scene", scene.pedestrians, scene.density,
      scene.clutter, static_cast<int>(timed.size()), std::max(repeat, 1), sum / timed.size(), p99,
      ms.back(), largest, most_nodes, approximated, final_tracks,
      static_cast<unsigned long long>(output_hash));
  if (gates)
    std::printf("gate dense %.1f us sparse %.1f us (x%.1f)\n", dense_sum / timed.size(),
                sparse_sum / timed.size(), dense_sum / std::max(sparse_sum, 1e-9));
  std::sort(timed.begin(), timed.end(), [&](int a, int b) {
    return stats[static_cast<std::size_t>(a)].ms > stats[static_cast<std::size_t>(b)].ms;
  });
  for (int k = 0; k < std::min<int>(top, static_cast<int>(timed.size())); ++k) {
    const FrameStat& s = stats[static_cast<std::size_t>(timed[k])];
    std::printf("  frame %d: %.3f ms, largest cluster %d, %zu nodes (%.1f ns per node), %d "
                "approximated\n",
                timed[k], s.ms, s.largest, s.nodes,
                s.nodes > 0 ? 1e6 * s.ms / static_cast<double>(s.nodes) : 0.0, s.approximated);
  }
  return 0;
}
