#pragma once
// Internals of pedtrack/association/jipda.hpp: one cluster of the validation graph as the exact and
// the approximate solvers see it, and what they return.
//
// Every joint event A takes exactly one factor from every track j: either its miss weight
// (1 - P_D P_G r_j) or one assignment weight P_D P_G r_j g_ij / lambda. Dividing all of track j's
// weights by one constant c_j > 0 therefore scales every P(A) alike and leaves every marginal
// unchanged; the caller divides by the largest of them so every weight lies in [0, 1] and the
// largest is 1 (the "a~" and "w~" below).

#include <cstddef>
#include <vector>

namespace pedtrack::detail {

/// A connected component of the bipartite validation graph with rescaled weights.
/// Tracks and measurements are numbered locally (0 .. n-1, 0 .. m-1); the edges of local track t
/// are edge_begin[t] .. edge_begin[t + 1] - 1, in increasing measurement order.
struct AssociationCluster {
  int num_tracks = 0;
  int num_measurements = 0;
  std::vector<int> edge_begin;         ///< size num_tracks + 1
  std::vector<int> edge_measurement;   ///< local measurement of each edge
  std::vector<double> assign_weight;   ///< w~_ij of each edge, in [0, 1]
  std::vector<double> miss_weight;     ///< a~_j of each track, in (0, 1]

  int degree(int t) const { return edge_begin[t + 1] - edge_begin[t]; }
};

/// What a solver returns: for track j, nonnegative factors X_0j (miss) and X_ij (each edge),
/// all on one scale per track, such that
///   P(H_0^j-event | Z) = a~_j X_0j / T_j,  P(A(i, j) | Z) = w~_ij X_ij / T_j,
///   T_j = a~_j X_0j + sum_i w~_ij X_ij.
/// The exact solver's X are sums of forward x backward weights of the hypothesis tree; loopy
/// belief propagation's are X_0j = 1 and X_ij = the message from measurement i to track j.
/// Keeping the factor apart from track j's own weight lets the caller form beta without r_j.
struct ClusterFactors {
  std::vector<double> miss;    ///< X_0j per local track
  std::vector<double> assign;  ///< X_ij per edge
};

}  // namespace pedtrack::detail
