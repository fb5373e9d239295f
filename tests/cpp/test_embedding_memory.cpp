// pedtrack/learning/embedding_memory.hpp: the moving average against its recurrence, the gallery
// against a brute-force list of the last K embeddings, the soft update against
// appearance::update_memory.
#include <gtest/gtest.h>

#include <deque>
#include <limits>
#include <random>

#include "eigen_matchers.hpp"
#include "pedtrack/learning/embedding_memory.hpp"

using namespace pedtrack;

namespace {

Eigen::RowVectorXd random_unit(std::mt19937& rng, int d) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::RowVectorXd v(d);
  for (int i = 0; i < d; ++i) v(i) = n(rng);
  return v.normalized();
}

}  // namespace

TEST(EmbeddingMemory, EmptyMemoryIsInfinitelyFar) {
  const AppearanceMemory memory;
  EXPECT_TRUE(memory.empty());
  const Eigen::RowVector3d e(1.0, 0.0, 0.0);
  EXPECT_EQ(memory.distance(e, EmbeddingMemory::kMovingAverage),
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(memory.distance(e, EmbeddingMemory::kGallery), std::numeric_limits<double>::infinity());
}

TEST(EmbeddingMemory, MovingAverageFollowsItsRecurrence) {
  std::mt19937 rng(5);
  const MemoryRules rules{EmbeddingMemory::kMovingAverage, 0.8, 1};
  AppearanceMemory memory;
  Eigen::RowVectorXd expected;
  for (int k = 0; k < 20; ++k) {
    const Eigen::RowVectorXd e = random_unit(rng, 8);
    memory.remember(e, rules);
    expected = k == 0 ? e : Eigen::RowVectorXd((0.8 * expected + 0.2 * e).normalized());
    EXPECT_EIGEN_NEAR(memory.mean, expected, 1e-12);
    EXPECT_NEAR(memory.mean.norm(), 1.0, 1e-12);
    const Eigen::RowVectorXd probe = random_unit(rng, 8);
    EXPECT_NEAR(memory.distance(probe, EmbeddingMemory::kMovingAverage),
                1.0 - expected.dot(probe), 1e-12);
  }
}

TEST(EmbeddingMemory, GalleryKeepsTheLastKAndReturnsTheNearest) {
  std::mt19937 rng(9);
  for (const int k : {1, 3, 5}) {
    const MemoryRules rules{EmbeddingMemory::kGallery, 0.9, k};
    AppearanceMemory memory;
    std::deque<Eigen::RowVectorXd> last;  // brute force: the last k embeddings
    for (int step = 0; step < 12; ++step) {
      const Eigen::RowVectorXd e = random_unit(rng, 6);
      memory.remember(e, rules);
      last.push_back(e);
      if (static_cast<int>(last.size()) > k) last.pop_front();
      EXPECT_EQ(memory.gallery_count, static_cast<int>(last.size()));
      for (int probe_index = 0; probe_index < 4; ++probe_index) {
        const Eigen::RowVectorXd probe = random_unit(rng, 6);
        double best = std::numeric_limits<double>::infinity();
        for (const auto& g : last) best = std::min(best, 1.0 - g.dot(probe));
        EXPECT_NEAR(memory.distance(probe, EmbeddingMemory::kGallery), best, 1e-12);
      }
    }
  }
}

TEST(EmbeddingMemory, BlendIsTheBetaWeightedUpdate) {
  std::mt19937 rng(2);
  AppearanceMemory memory;
  memory.mean = random_unit(rng, 4);
  RowMatrixXd embeddings(3, 4);
  for (int i = 0; i < 3; ++i) embeddings.row(i) = random_unit(rng, 4);
  const Eigen::Vector3d beta(0.2, 0.5, 0.1);
  const double m = 0.7;
  const Eigen::RowVectorXd before = memory.mean;
  memory.blend(embeddings, beta, m);
  const Eigen::RowVectorXd next =
      (1.0 - (1.0 - m) * beta.sum()) * before + (1.0 - m) * (beta.transpose() * embeddings);
  EXPECT_EIGEN_NEAR(memory.mean, next.normalized(), 1e-12);
  // No association: unchanged.
  const Eigen::RowVectorXd kept = memory.mean;
  memory.blend(embeddings, Eigen::Vector3d::Zero(), m);
  EXPECT_EIGEN_NEAR(memory.mean, kept, 0.0);
}
