// WorkerPool runs every index once per batch; MultiTracker equals N separate Trackers fed the
// same frames, and refuses a bad frame (naming the stream) before any tracker changes.
#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <string>
#include <vector>

#include "pedtrack/runtime/multi_tracker.hpp"

using namespace pedtrack;

namespace {

struct Frame {
  RowMatrixXd boxes;
  VectorXd scores;
};

// Walkers on a 30 m square, detected with P_D 0.9, plus clutter; one scene per seed.
std::vector<Frame> scene(unsigned seed, int frames) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 30.0);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::bernoulli_distribution detected(0.9);
  std::vector<double> x(8), y(8);
  for (std::size_t w = 0; w < x.size(); ++w) x[w] = uniform(rng), y[w] = uniform(rng);
  std::vector<Frame> out;
  for (int k = 0; k < frames; ++k) {
    std::vector<Eigen::RowVector4d> rows;
    for (std::size_t w = 0; w < x.size(); ++w) {
      x[w] += 0.05;
      if (!detected(rng)) continue;
      const double cx = x[w] + noise(rng), cy = y[w] + noise(rng);
      rows.emplace_back(cx - 0.25, cy - 0.85, cx + 0.25, cy + 0.85);
    }
    if (k % 3 == 0) rows.emplace_back(5.0, 5.0, 5.5, 6.7);  // clutter
    Frame f{RowMatrixXd(static_cast<Eigen::Index>(rows.size()), 4),
            VectorXd::Ones(static_cast<Eigen::Index>(rows.size()))};
    for (std::size_t i = 0; i < rows.size(); ++i)
      f.boxes.row(static_cast<Eigen::Index>(i)) = rows[i];
    out.push_back(std::move(f));
  }
  return out;
}

void expect_same(const FrameResult& a, const FrameResult& b) {
  EXPECT_EQ(a.frame, b.frame);
  EXPECT_EQ(a.timestamp, b.timestamp);
  EXPECT_EQ(a.ids, b.ids);
  EXPECT_TRUE(a.boxes.cwiseEqual(b.boxes).all());
  EXPECT_TRUE(a.velocities.cwiseEqual(b.velocities).all());
  EXPECT_EQ(a.existence.size(), b.existence.size());
  for (Eigen::Index j = 0; j < a.existence.size(); ++j)  // NaN (GNN) equals NaN here
    EXPECT_TRUE(a.existence(j) == b.existence(j) ||
                (std::isnan(a.existence(j)) && std::isnan(b.existence(j))));
  EXPECT_EQ(a.hits, b.hits);
  EXPECT_EQ(a.misses, b.misses);
  EXPECT_EQ(a.confirmed, b.confirmed);
  EXPECT_EQ(a.detection, b.detection);
  EXPECT_EQ(a.births, b.births);
  EXPECT_EQ(a.deaths, b.deaths);
  EXPECT_EQ(a.cluster_sizes, b.cluster_sizes);
}

TrackerConfig config_for(Method method) {
  TrackerConfig c;
  c.method = method;
  c.surveillance_area = 900.0;
  return c;
}

/// One config per method, a separate Tracker of each (the oracle) and a scene per stream (seeds
/// first_seed, first_seed + 1, ...).
struct Streams {
  std::vector<TrackerConfig> configs;
  std::vector<Tracker> separate;
  std::vector<std::vector<Frame>> scenes;
};

Streams streams_of(const std::vector<Method>& methods, unsigned first_seed, int frames) {
  Streams s;
  for (std::size_t i = 0; i < methods.size(); ++i) {
    s.configs.push_back(config_for(methods[i]));
    s.separate.emplace_back(s.configs.back());
    s.scenes.push_back(scene(first_seed + static_cast<unsigned>(i), frames));
  }
  return s;
}

}  // namespace

TEST(WorkerPool, RunsEveryIndexExactlyOncePerBatch) {
  for (const std::size_t threads : {1u, 2u, 5u}) {
    WorkerPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (const std::size_t n : {0u, 1u, 3u, 17u}) {
      for (int batch = 0; batch < 200; ++batch) {
        std::vector<std::atomic<int>> hits(n);
        pool.run(n, [&](std::size_t i) { hits[i].fetch_add(1); });
        for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << threads << " " << n;
      }
    }
  }
}

TEST(MultiTracker, EqualsSeparateTrackers) {
  const std::vector<Method> methods{Method::kJipda, Method::kGnn, Method::kJipda, Method::kGnn};
  auto [configs, separate, scenes] = streams_of(methods, 40, 60);
  MultiTracker multi(configs, 3);
  ASSERT_EQ(multi.size(), methods.size());
  EXPECT_EQ(multi.threads(), 3u);
  const RowMatrixXd none(0, 0);
  for (int k = 0; k < 60; ++k) {
    std::vector<FrameView> views;
    for (std::size_t i = 0; i < methods.size(); ++i) {
      const Frame& f = scenes[i][static_cast<std::size_t>(k)];
      views.push_back(FrameView{f.boxes, f.scores, none, none,
                                i == 1 ? std::optional<double>(0.1 * k) : std::nullopt});
    }
    const auto results = multi.step(views);
    ASSERT_EQ(results.size(), methods.size());
    for (std::size_t i = 0; i < methods.size(); ++i) {
      SCOPED_TRACE("stream " + std::to_string(i) + " frame " + std::to_string(k));
      expect_same(results[i], separate[i].step(views[i]));
    }
  }
  for (std::size_t i = 0; i < methods.size(); ++i) EXPECT_EQ(multi.tracker(i).frame(), 60);
}

TEST(MultiTracker, RefusesABadFrameBeforeAnyTrackerChanges) {
  MultiTracker multi({config_for(Method::kJipda), config_for(Method::kGnn)});
  RowMatrixXd good(1, 4), bad(1, 4);
  good << 0.0, 0.0, 1.0, 2.0;
  bad << 0.0, 0.0, -1.0, 2.0;
  const VectorXd one = VectorXd::Ones(1);
  const RowMatrixXd none(0, 0);
  multi.step({FrameView{good, one, none, none, std::nullopt},
              FrameView{good, one, none, none, std::nullopt}});
  try {
    multi.step({FrameView{good, one, none, none, std::nullopt},
                FrameView{bad, one, none, none, std::nullopt}});
    FAIL() << "a bad frame was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("stream 1: boxes[0] must have x2 > x1", 0), 0u)
        << e.what();
  }
  EXPECT_THROW(multi.step({FrameView{good, one, none, none, std::nullopt}}), InvalidArgument);
  EXPECT_EQ(multi.tracker(0).frame(), 1);  // the refused calls stepped no stream
  EXPECT_EQ(multi.tracker(1).frame(), 1);
  EXPECT_THROW(MultiTracker(std::vector<TrackerConfig>{}), InvalidArgument);
}

TEST(MultiTracker, SteppingIntoReusedResultsEqualsSeparateTrackers) {
  // step(frames, out) overwrites every field of each out[i]: the same results, passed to other
  // streams each frame (their arrays then hold another stream's tracks, births and deaths), give
  // each stream exactly what a separate Tracker's step returns.
  const std::vector<Method> methods{Method::kJipda, Method::kGnn, Method::kJipda};
  auto [configs, separate, scenes] = streams_of(methods, 70, 80);
  MultiTracker multi(configs, 2);
  std::vector<FrameResult> kept(methods.size());
  const RowMatrixXd none(0, 0);
  std::size_t births = 0, deaths = 0;
  for (int k = 0; k < 80; ++k) {
    std::vector<FrameView> views;
    std::vector<FrameResult*> out;
    for (std::size_t i = 0; i < methods.size(); ++i) {
      const Frame& f = scenes[i][static_cast<std::size_t>(k)];
      views.push_back(FrameView{f.boxes, f.scores, none, none, std::nullopt});
      out.push_back(&kept[(i + static_cast<std::size_t>(k)) % kept.size()]);
    }
    multi.step(views, out);
    for (std::size_t i = 0; i < methods.size(); ++i) {
      SCOPED_TRACE("stream " + std::to_string(i) + " frame " + std::to_string(k));
      const FrameResult want = separate[i].step(views[i]);
      expect_same(*out[i], want);
      EXPECT_EQ(out[i]->approximated_clusters, want.approximated_clusters);
      EXPECT_EQ(out[i]->hypothesis_nodes, want.hypothesis_nodes);
      EXPECT_EQ(out[i]->used_detections, want.used_detections);
      births += want.births.size();
      deaths += want.deaths.size();
    }
  }
  EXPECT_GT(births, 10u);  // the results did carry other streams' events
  EXPECT_GT(deaths, 0u);
  std::vector<FrameResult*> short_out{&kept[0]};
  std::vector<FrameView> views;
  for (std::size_t i = 0; i < methods.size(); ++i)
    views.push_back(FrameView{scenes[i][0].boxes, scenes[i][0].scores, none, none, std::nullopt});
  try {
    multi.step(views, short_out);
    FAIL() << "one result for three streams was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "MultiTracker.step needs one result per stream: 3 streams, got 1 results");
  }
  EXPECT_EQ(multi.tracker(0).frame(), 80);  // the refused call stepped no stream
}
