#pragma once
// The appearance memory of one track: what a track remembers of its detections' embeddings, and
// how similar a new embedding is to it. Every embedding given here is unit norm (the tracker
// normalises each detection's embedding once per frame).
//
// Two memories, chosen by GnnConfig::memory for GNN (JIPDA always keeps the mean):
//   moving average   e <- normalise(m e + (1 - m) e_new)            (hard update, GNN hit)
//                    e <- normalise((1 - (1 - m) B) e + (1 - m) sum_i beta_i e_i),  B = sum_i beta_i
//                                                       (soft update, JIPDA; see
//                                                        pedtrack/learning/appearance.hpp)
//                    distance d(e_new) = 1 - e . e_new  (cosine distance, in [0, 2])
//   gallery          the last K embeddings in a ring buffer; d(e_new) = min_k (1 - g_k . e_new)
// An empty memory (no embedding yet) is infinitely far from everything.

#include <Eigen/Core>
#include <algorithm>
#include <limits>

#include "pedtrack/config.hpp"
#include "pedtrack/learning/appearance.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// How a memory takes a new embedding: which kind, its momentum and its gallery size.
struct MemoryRules {
  EmbeddingMemory kind = EmbeddingMemory::kMovingAverage;
  double momentum = 0.9;  ///< m of the moving average
  int gallery_size = 1;   ///< K of the gallery

  /// GNN: the memory GnnConfig chooses.
  static MemoryRules gnn(const GnnConfig& g) {
    return MemoryRules{g.memory, g.ema_momentum, g.gallery_size};
  }
  /// JIPDA: the moving average with AppearanceConfig's momentum (soft updates by beta).
  static MemoryRules jipda(const AppearanceConfig& a) {
    return MemoryRules{EmbeddingMemory::kMovingAverage, a.memory_momentum, 1};
  }
};

/// One track's appearance memory (a value type: copy it to keep a snapshot).
struct AppearanceMemory {
  Eigen::RowVectorXd mean;  ///< moving average (unit norm), empty before the first embedding
  RowMatrixXd gallery;      ///< gallery_size x D ring buffer (gallery memory)
  int gallery_count = 0;    ///< filled rows of the gallery
  int gallery_head = 0;     ///< row the next embedding replaces

  bool empty() const noexcept { return mean.size() == 0 && gallery_count == 0; }

  /// Takes the unit embedding `e` of the detection that updated the track (or started it).
  void remember(const Eigen::Ref<const Eigen::RowVectorXd>& e, const MemoryRules& rules) {
    if (rules.kind == EmbeddingMemory::kMovingAverage) {
      if (mean.size() == 0) {
        mean = e;
      } else {
        const double m = rules.momentum;
        mean = (m * mean + (1.0 - m) * e).normalized();
      }
      return;
    }
    if (gallery.rows() == 0) gallery.resize(rules.gallery_size, e.size());
    gallery.row(gallery_head) = e;
    gallery_head = (gallery_head + 1) % rules.gallery_size;
    gallery_count = std::min(gallery_count + 1, rules.gallery_size);
  }

  /// The soft (JIPDA) update of the mean with the association probabilities `beta` of the unit
  /// embeddings `embeddings` (one row each); unchanged when sum beta = 0.
  void blend(const Eigen::Ref<const RowMatrixXd>& embeddings,
             const Eigen::Ref<const Eigen::VectorXd>& beta, double momentum) {
    appearance::update_memory(mean, embeddings, beta, momentum);
  }

  /// Cosine distance of the unit embedding `e` to the memory (+inf when empty).
  double distance(const Eigen::Ref<const Eigen::RowVectorXd>& e, EmbeddingMemory kind) const {
    if (kind == EmbeddingMemory::kMovingAverage) {
      if (mean.size() == 0) return std::numeric_limits<double>::infinity();
      return 1.0 - mean.dot(e);
    }
    double best = std::numeric_limits<double>::infinity();
    for (int g = 0; g < gallery_count; ++g) best = std::min(best, 1.0 - gallery.row(g).dot(e));
    return best;
  }

  /// Cosine similarity of the unit embedding `e` to the mean, clamped into [-1, 1] (the mean
  /// must not be empty).
  double similarity(const Eigen::Ref<const Eigen::RowVectorXd>& e) const {
    return std::clamp(mean.dot(e), -1.0, 1.0);
  }
};

}  // namespace pedtrack
