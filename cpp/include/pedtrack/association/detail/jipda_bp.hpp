#pragma once
// Internals of pedtrack/association/jipda.hpp: approximate marginals of one cluster by loopy belief
// propagation (Williams and Lau, "Approximate evaluation of marginal association probabilities
// with belief propagation", IEEE Trans. AES 50(4), 2014), used past the exactness bound.
//
// The matching of tracks j to measurements i is a graphical model with one variable per track
// (its measurement or "missed") and one per measurement (its track or "clutter"). With JIPDA's
// weights, rescaled per track (jipda_cluster.hpp),
//   psi_0j = a~_j (miss),  psi_ij = w~_ij (assignment),  clutter weight of a measurement 1,
// Williams and Lau's iteration is, from mu_ij = 1,
//   nu_ji = psi_ij / (psi_0j + sum_{i' != i} psi_i'j mu_i'j)     (track j to measurement i)
//   mu_ij = 1 / (1 + sum_{j' != j} nu_j'i)                       (measurement i to track j)
// until max |mu_new - mu| < kBeliefPropagationTolerance (or kBeliefPropagationMaxIterations);
// they prove it converges. The belief of track j is
//   P(missed) ~ psi_0j,  P(takes i) ~ psi_ij mu_ij,
// i.e. ClusterFactors X_0j = 1, X_ij = mu_ij; the caller applies the existence formula to it.
// The result is exact when the cluster's validation graph is a tree, and otherwise approximate:
// measured largest errors on beta / existence are 0.018 / 0.010 on a sparse scene of 40 tracks
// gating 2 of 4 nearby measurements (tests/python/test_jipda.py, asserted to 0.03), and up to
// 0.065 / 0.039 on dense chains where neighbours share 2 of their 3 measurements.
// Leave-one-out sums use prefix and suffix sums, never a total minus one term, so a dominant
// term cannot cancel the others.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "pedtrack/association/detail/jipda_cluster.hpp"
#include "pedtrack/interrupt.hpp"

namespace pedtrack::detail {

/// Convergence threshold on the largest change of a measurement-to-track message.
inline constexpr double kBeliefPropagationTolerance = 1e-13;
/// Iteration cap of the message passing (reached only on slowly mixing dense clusters).
inline constexpr int kBeliefPropagationMaxIterations = 10000;
/// Work budget of one cluster's message passing, in edge updates (one iteration updates every
/// edge twice): 2^20, about 15 ms at 15 ns an update. A cluster of E edges gets
/// min(kBeliefPropagationMaxIterations, max(kBeliefPropagationMinIterations, budget / 2E))
/// iterations, so a dense pile-up (300 x 300 gated pairs) stops after 5 iterations instead of
/// running to the tolerance (10000 iterations, 9 s). Measured on a dense 300 x 300 cluster of
/// random likelihoods: beta and existence within 0.006 of the converged messages' (the
/// approximation error of belief propagation itself reaches 0.065, see above). Clusters of up to
/// 52 edges keep the full 10000 iterations.
inline constexpr double kBeliefPropagationWork = 1048576.0;
/// Fewest iterations a cluster gets whatever its size.
inline constexpr int kBeliefPropagationMinIterations = 5;

/// Iterations of the message passing on a cluster of `num_edges` edges within `work` edge
/// updates (see kBeliefPropagationWork; +inf: up to kBeliefPropagationMaxIterations).
inline int belief_propagation_iterations(std::size_t num_edges,
                                         double work = kBeliefPropagationWork) {
  const double budget = work / (2.0 * static_cast<double>(num_edges));
  if (budget >= kBeliefPropagationMaxIterations) return kBeliefPropagationMaxIterations;
  return std::max(kBeliefPropagationMinIterations, static_cast<int>(budget));
}

inline ClusterFactors belief_propagation_factors(const AssociationCluster& c,
                                                 const Interrupt* interrupt = nullptr,
                                                 double work = kBeliefPropagationWork) {
  const std::size_t num_edges = c.edge_measurement.size();
  // Edges of each measurement, grouped (CSR by measurement).
  std::vector<int> m_begin(static_cast<std::size_t>(c.num_measurements) + 1, 0);
  for (const int i : c.edge_measurement) ++m_begin[static_cast<std::size_t>(i) + 1];
  for (int i = 0; i < c.num_measurements; ++i) m_begin[i + 1] += m_begin[i];
  std::vector<int> m_edges(num_edges);
  {
    std::vector<int> fill(m_begin.begin(), m_begin.end() - 1);
    for (std::size_t e = 0; e < num_edges; ++e)
      m_edges[fill[c.edge_measurement[e]]++] = static_cast<int>(e);
  }

  std::vector<double> mu(num_edges, 1.0);
  std::vector<double> nu(num_edges, 0.0);
  std::vector<double> prefix;
  std::vector<double> suffix;
  const int iterations = belief_propagation_iterations(num_edges, work);
  for (int iter = 0; iter < iterations; ++iter) {
    for (int t = 0; t < c.num_tracks; ++t) {
      if (interrupt != nullptr) interrupt->poll();
      const int e0 = c.edge_begin[t];
      const int deg = c.degree(t);
      prefix.assign(static_cast<std::size_t>(deg) + 1, 0.0);
      suffix.assign(static_cast<std::size_t>(deg) + 1, 0.0);
      for (int o = 0; o < deg; ++o)
        prefix[o + 1] = prefix[o] + c.assign_weight[e0 + o] * mu[e0 + o];
      for (int o = deg - 1; o >= 0; --o)
        suffix[o] = suffix[o + 1] + c.assign_weight[e0 + o] * mu[e0 + o];
      for (int o = 0; o < deg; ++o)
        nu[e0 + o] = c.assign_weight[e0 + o] / (c.miss_weight[t] + prefix[o] + suffix[o + 1]);
    }
    double change = 0.0;
    for (int i = 0; i < c.num_measurements; ++i) {
      const int b0 = m_begin[i];
      const int deg = m_begin[i + 1] - b0;
      prefix.assign(static_cast<std::size_t>(deg) + 1, 0.0);
      suffix.assign(static_cast<std::size_t>(deg) + 1, 0.0);
      for (int o = 0; o < deg; ++o) prefix[o + 1] = prefix[o] + nu[m_edges[b0 + o]];
      for (int o = deg - 1; o >= 0; --o) suffix[o] = suffix[o + 1] + nu[m_edges[b0 + o]];
      for (int o = 0; o < deg; ++o) {
        const int e = m_edges[b0 + o];
        const double updated = 1.0 / (1.0 + prefix[o] + suffix[o + 1]);
        change = std::max(change, std::abs(updated - mu[e]));
        mu[e] = updated;
      }
    }
    if (change < kBeliefPropagationTolerance) break;
  }
  ClusterFactors out;
  out.miss.assign(static_cast<std::size_t>(c.num_tracks), 1.0);
  out.assign = mu;
  return out;
}

}  // namespace pedtrack::detail
