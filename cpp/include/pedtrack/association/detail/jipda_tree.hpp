#pragma once
// Internals of pedtrack/association/jipda.hpp: exact marginals of one cluster by a hypothesis tree
// in the manner of the efficient hypothesis management (EHM) of Maskell et al. (2004) and Horridge
// and Maskell (2006).
//
// Tracks are processed one per level in an order pi(0..n-1). The node of level l is keyed by
//   S = { measurements used by the tracks before l that are still gated by a track at or after l },
// because the measurements gated by no later track cannot constrain the rest of the event: all
// partial events with the same S merge into one node. Track pi(l) at a node S either misses
// (weight a~) or takes a gated measurement i not in S (weight w~_i); the child is keyed by
// (S u {i}) restricted to the measurements still gated at level l + 1.
//   forward   f_0(root) = 1,  f_{l+1}(S') = sum over (S, outcome -> S') f_l(S) weight
//   backward  b_n(leaf) = 1,  b_l(S) = sum over outcomes of S  weight b_{l+1}(child)
//   factors   X_0 = sum_S f_l(S) b_{l+1}(child_miss(S)),  X_i = sum_{S not containing i}
//             f_l(S) b_{l+1}(child_i(S))   (the ClusterFactors of jipda_cluster.hpp)
// Each level of f and of b is divided by its sum (scaling as in the forward-backward algorithm
// of hidden Markov models). X_0 and X_i of a track share the scales of f_l and b_{l+1}, so the
// scales cancel in a~ X_0 / T and w~_i X_i / T and nothing needs the product of all levels.
//
// The order keeps the levels narrow: greedily, the next track is the one that leaves the fewest
// measurements "open" (gated both by a processed and by an unprocessed track); ties go to the
// lowest local index, so the result is deterministic. The first track matters a great deal on
// long clusters (a front started in the middle of a crowd runs two ways and its levels are
// wide: on the 2 /m^2 crowds of benchmarks/crowds.py, 115,188 nodes against 4,870 from an end
// of the cluster). The greedy's own first choice (the fewest opened) is kept unless its levels
// could be wide: when U = 1 + sum_l 2^(open after level l), a bound on the nodes, exceeds
// kTreeOrderTrials, the orders started from the two ends of a pseudo-diameter of the track graph
// (George and Liu's pseudo-peripheral search) are formed too, and when the least U still exceeds
// kTreeOrderAllStarts x tracks x edges (a compact, dense cluster), the orders from every first
// track; the one of least U is taken (the earlier tried on ties, the greedy's own first). On
// those crowds this takes the largest frame's nodes from 139,881 to 36,259. The order changes
// only the rounding of the marginals; clusters below kTreeOrderTrials keep the greedy's own
// order, so their results are the same bits as with the greedy alone. tree_factors falls back
// on the greedy's own order when the chosen one's tree exceeds max_nodes, so no cluster that the
// greedy's order solves exactly is approximated. A set S is a bitmask over "slots": a
// measurement occupies a slot from its first to its last gating track in that order and slots
// are reused afterwards (interval colouring), so the key is as wide as the largest number of
// measurements open at once, not the cluster's number of measurements.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <queue>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "pedtrack/association/detail/jipda_cluster.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/interrupt.hpp"

namespace pedtrack::detail {

/// Widest key the exact solver builds, in 64-bit words; wider clusters are approximated.
inline constexpr std::size_t kMaxTreeKeyWords = 8;

/// The elimination order of a cluster and the slot of each measurement in it.
struct TreeLayout {
  std::vector<int> order;           ///< local track at each level
  std::vector<int> slot;            ///< per local measurement; -1 when gated by one track only
  std::vector<int> first;           ///< first level gating each measurement
  std::vector<int> last;            ///< last level gating each measurement
  int num_slots = 0;
};

/// Above this bound on the nodes of the greedy order's tree, other first tracks are tried
/// (tree_layout). Below it the tree costs well under a millisecond and the order is the greedy's.
/// This and kTreeOrderAllStarts were set by looking at the 1,000-pedestrian 2 /m^2 frames of
/// benchmarks/crowds.py (in-sample; lowering them to 1024 and 0.5 saved no time there). They
/// trade layout time against tree time and change no result beyond rounding (and whether a
/// cluster too large in the greedy's own order is solved exactly in another).
inline constexpr double kTreeOrderTrials = 4096.0;
/// Above this many times tracks x edges (about the cost of one greedy order per track), the
/// bound is large enough that the greedy order from every first track is worth forming.
inline constexpr double kTreeOrderAllStarts = 4.0;

/// Tracks of each measurement of a cluster (CSR by measurement).
struct MeasurementTracks {
  std::vector<int> begin;   ///< size m + 1
  std::vector<int> tracks;  ///< tracks of measurement i: begin[i] .. begin[i + 1] - 1

  MeasurementTracks() = default;
  explicit MeasurementTracks(const AssociationCluster& c) { assign(c); }

  /// The tracks of c's measurements, in this object's storage (kept between clusters).
  void assign(const AssociationCluster& c) {
    const int m = c.num_measurements;
    begin.assign(static_cast<std::size_t>(m) + 1, 0);
    for (const int i : c.edge_measurement) ++begin[static_cast<std::size_t>(i) + 1];
    for (int i = 0; i < m; ++i) begin[i + 1] += begin[i];
    tracks.resize(c.edge_measurement.size());
    fill_.assign(begin.begin(), begin.end() - 1);
    for (int t = 0; t < c.num_tracks; ++t)
      for (int e = c.edge_begin[t]; e < c.edge_begin[t + 1]; ++e)
        tracks[fill_[c.edge_measurement[e]]++] = t;
  }

 private:
  std::vector<int> fill_;
};

/// Scratch arrays of the layout functions below: a frame has many small clusters, and allocating
/// a dozen arrays for each cost more than the layout itself (the arrays are re-filled on every
/// call). The solver passes the one in its TreeWorkspace; called without one, a function uses
/// its thread's (thread_local, reached once per call: in a shared library every access to a
/// thread_local goes through __tls_get_addr and an initialisation check).
struct LayoutScratch {
  std::vector<int> remaining, candidates, by_first, free_slots, change, depth, queue, closing;
  std::vector<char> seen, state, in_block, hit, matched;
  std::vector<std::pair<int, int>> busy, overlap;
  MeasurementTracks by_meas;
  TreeLayout other, layout, own;
};

/// This thread's LayoutScratch (for the calls that pass none).
inline LayoutScratch& thread_layout_scratch() {
  thread_local LayoutScratch scratch;
  return scratch;
}

/// Greedy minimum-open-set order (see the header comment) from track `start` (-1: the track
/// opening the fewest measurements), with each measurement's first and last level (no slots). After the first track, only
/// tracks sharing a measurement with a processed one are candidates, so the order advances one
/// front through the cluster (as Cuthill-McKee does) and costs O(sum over steps of candidates x
/// degree) instead of O(n^2 degree).
/// Into `layout` (its storage reused).
inline void greedy_layout_into(const AssociationCluster& c, const MeasurementTracks& by_meas,
                               int start, TreeLayout& layout,
                               const Interrupt* interrupt = nullptr,
                               LayoutScratch& scratch = thread_layout_scratch()) {
  const int n = c.num_tracks;
  const int m = c.num_measurements;
  std::vector<int>& remaining = scratch.remaining;  // unprocessed tracks gating each measurement
  remaining.assign(static_cast<std::size_t>(m), 0);
  for (const int i : c.edge_measurement) ++remaining[i];
  const std::vector<int>& m_begin = by_meas.begin;
  const std::vector<int>& m_tracks = by_meas.tracks;
  std::vector<char>& seen = scratch.seen;
  std::vector<char>& state = scratch.state;
  seen.assign(static_cast<std::size_t>(m), 0);   // gated by a processed track
  state.assign(static_cast<std::size_t>(n), 0);  // 0 untouched, 1 candidate, 2 processed
  std::vector<int>& candidates = scratch.candidates;
  candidates.clear();
  const auto delta_of = [&](int t) {
    int delta = 0;
    for (int e = c.edge_begin[t]; e < c.edge_begin[t + 1]; ++e) {
      const int i = c.edge_measurement[e];
      if (seen[i] && remaining[i] == 1) --delta;       // closes
      else if (!seen[i] && remaining[i] > 1) ++delta;  // opens
    }
    return delta;
  };
  layout.order.clear();
  layout.slot.clear();
  layout.num_slots = 0;
  for (int step = 0; step < n; ++step) {
    int best = -1;
    int best_delta = 0;
    std::size_t best_at = 0;
    if (step == 0 && start >= 0) {
      best = start;
    } else if (candidates.empty()) {  // first track (a cluster is connected)
      for (int t = 0; t < n; ++t) {
        if (state[t] == 2) continue;
        const int delta = delta_of(t);
        if (best < 0 || delta < best_delta) {
          best = t;
          best_delta = delta;
        }
      }
    } else {
      for (std::size_t k = 0; k < candidates.size(); ++k) {
        if (interrupt != nullptr) interrupt->poll();
        const int t = candidates[k];
        const int delta = delta_of(t);
        if (best < 0 || delta < best_delta || (delta == best_delta && t < best)) {
          best = t;
          best_delta = delta;
          best_at = k;
        }
      }
      candidates[best_at] = candidates.back();
      candidates.pop_back();
    }
    state[best] = 2;
    layout.order.push_back(best);
    for (int e = c.edge_begin[best]; e < c.edge_begin[best + 1]; ++e) {
      const int i = c.edge_measurement[e];
      if (!seen[i]) {
        seen[i] = 1;
        for (int k = m_begin[i]; k < m_begin[i + 1]; ++k)
          if (state[m_tracks[k]] == 0) {
            state[m_tracks[k]] = 1;
            candidates.push_back(m_tracks[k]);
          }
      }
      --remaining[i];
    }
  }

  layout.first.assign(m, -1);
  layout.last.assign(m, -1);
  for (int l = 0; l < n; ++l) {
    const int t = layout.order[l];
    for (int e = c.edge_begin[t]; e < c.edge_begin[t + 1]; ++e) {
      const int i = c.edge_measurement[e];
      if (layout.first[i] < 0) layout.first[i] = l;
      layout.last[i] = l;
    }
  }
}

inline TreeLayout greedy_layout(const AssociationCluster& c, const MeasurementTracks& by_meas,
                                int start, const Interrupt* interrupt = nullptr) {
  TreeLayout layout;
  greedy_layout_into(c, by_meas, start, layout, interrupt);
  return layout;
}

/// Interval colouring of the measurements of `layout` (order, first and last set) into slots.
inline void assign_slots(TreeLayout& layout, LayoutScratch& scratch = thread_layout_scratch()) {
  const int m = static_cast<int>(layout.first.size());
  // Measurements by first level; a slot frees once its last level passed.
  std::vector<int>& by_first = scratch.by_first;
  by_first.clear();
  for (int i = 0; i < m; ++i)
    if (layout.first[i] < layout.last[i]) by_first.push_back(i);
  std::stable_sort(by_first.begin(), by_first.end(),
                   [&](int a, int b) { return layout.first[a] < layout.first[b]; });
  layout.slot.assign(m, -1);
  layout.num_slots = 0;
  // Two min-heaps (std::push_heap / pop_heap with greater: what std::priority_queue does) on
  // storage kept between calls.
  using Busy = std::pair<int, int>;  // (last level, slot)
  std::vector<Busy>& busy = scratch.busy;
  std::vector<int>& free_slots = scratch.free_slots;
  busy.clear();
  free_slots.clear();
  const std::greater<Busy> busy_later;
  const std::greater<int> slot_later;
  for (const int i : by_first) {
    while (!busy.empty() && busy.front().first < layout.first[i]) {
      free_slots.push_back(busy.front().second);
      std::push_heap(free_slots.begin(), free_slots.end(), slot_later);
      std::pop_heap(busy.begin(), busy.end(), busy_later);
      busy.pop_back();
    }
    int s;
    if (free_slots.empty()) {
      s = layout.num_slots++;
    } else {
      s = free_slots.front();
      std::pop_heap(free_slots.begin(), free_slots.end(), slot_later);
      free_slots.pop_back();
    }
    layout.slot[i] = s;
    busy.push_back({layout.last[i], s});
    std::push_heap(busy.begin(), busy.end(), busy_later);
  }
}

/// U = 1 + sum_l 2^(number of measurements open after level l): at least the tree's nodes (the
/// keys of level l + 1 are subsets of the open measurements). Saturates at 2^1000.
inline double open_set_bound(const AssociationCluster& c, const TreeLayout& layout,
                             LayoutScratch& scratch = thread_layout_scratch()) {
  std::vector<int>& change = scratch.change;
  change.assign(static_cast<std::size_t>(c.num_tracks) + 1, 0);
  for (int i = 0; i < c.num_measurements; ++i)
    if (layout.first[i] < layout.last[i]) {
      ++change[layout.first[i]];
      --change[layout.last[i]];
    }
  double bound = 1.0;
  int open = 0;
  for (int l = 0; l < c.num_tracks; ++l) {
    open += change[l];
    bound += std::ldexp(1.0, std::min(open, 1000));
  }
  return bound;
}

/// A pseudo-peripheral track (George and Liu 1979) and the other end of its pseudo-diameter:
/// from `root`, breadth-first search in the track graph (two tracks adjacent when they gate a
/// common measurement) and move to the farthest track of least degree (lowest index on ties)
/// while the eccentricity grows. O(edges x tracks per measurement) per search.
inline std::pair<int, int> pseudo_diameter(const AssociationCluster& c,
                                           const MeasurementTracks& by_meas, int root,
                                           LayoutScratch& scratch = thread_layout_scratch()) {
  const int n = c.num_tracks;
  std::vector<int>& depth = scratch.depth;
  std::vector<int>& queue = scratch.queue;
  const auto farthest = [&](int from, int& eccentricity) {
    depth.assign(static_cast<std::size_t>(n), -1);
    queue.assign(1, from);
    depth[from] = 0;
    for (std::size_t k = 0; k < queue.size(); ++k) {
      const int t = queue[k];
      for (int e = c.edge_begin[t]; e < c.edge_begin[t + 1]; ++e) {
        const int i = c.edge_measurement[e];
        for (int q = by_meas.begin[i]; q < by_meas.begin[i + 1]; ++q) {
          const int u = by_meas.tracks[q];
          if (depth[u] < 0) {
            depth[u] = depth[t] + 1;
            queue.push_back(u);
          }
        }
      }
    }
    eccentricity = depth[queue.back()];
    int best = -1;
    for (const int t : queue)
      if (depth[t] == eccentricity &&
          (best < 0 || c.degree(t) < c.degree(best) || (c.degree(t) == c.degree(best) && t < best)))
        best = t;
    return best;
  };
  int eccentricity = 0;
  int end = farthest(root, eccentricity);
  for (int k = 0; k < n; ++k) {  // the eccentricity grows at most n times
    int next_eccentricity = 0;
    const int other = farthest(end, next_eccentricity);
    if (next_eccentricity <= eccentricity) return {end, other};
    root = end;
    end = other;
    eccentricity = next_eccentricity;
  }
  return {end, root};
}

/// The elimination order of a cluster and its slots: the greedy's, or when its open_set_bound
/// exceeds kTreeOrderTrials, the least bound of the greedy orders from the greedy's own first
/// track and from the two ends of a pseudo-diameter, and from every track when the least bound
/// still exceeds kTreeOrderAllStarts x tracks x edges (see the header comment).
/// `trials` and `all_starts` replace kTreeOrderTrials and kTreeOrderAllStarts (tests).
inline void tree_layout_into(const AssociationCluster& c, TreeLayout& layout,
                             const Interrupt* interrupt = nullptr,
                             double trials = kTreeOrderTrials,
                             double all_starts = kTreeOrderAllStarts,
                             LayoutScratch& scratch = thread_layout_scratch()) {
  MeasurementTracks& by_meas = scratch.by_meas;
  by_meas.assign(c);
  greedy_layout_into(c, by_meas, -1, layout, interrupt, scratch);
  double bound = open_set_bound(c, layout, scratch);
  if (bound > trials) {
    const int own = layout.order[0];
    TreeLayout& other = scratch.other;
    const auto try_start = [&](int start) {
      greedy_layout_into(c, by_meas, start, other, interrupt, scratch);
      const double other_bound = open_set_bound(c, other, scratch);
      if (other_bound < bound) {
        std::swap(layout, other);
        bound = other_bound;
      }
    };
    const auto [a, b] = pseudo_diameter(c, by_meas, own, scratch);
    if (a != own) try_start(a);
    if (b != own && b != a) try_start(b);
    const double work = static_cast<double>(c.num_tracks) *
                        static_cast<double>(c.edge_measurement.size());
    if (bound > all_starts * work)
      for (int t = 0; t < c.num_tracks; ++t)
        if (t != own && t != a && t != b) try_start(t);
  }
  assign_slots(layout, scratch);
}

inline TreeLayout tree_layout(const AssociationCluster& c, const Interrupt* interrupt = nullptr,
                              double trials = kTreeOrderTrials,
                              double all_starts = kTreeOrderAllStarts) {
  TreeLayout layout;
  tree_layout_into(c, layout, interrupt, trials, all_starts);
  return layout;
}

/// A set of slots, W 64-bit words wide.
template <std::size_t W>
struct SlotSet {
  std::array<std::uint64_t, W> bits{};

  bool test(int s) const { return (bits[s >> 6] >> (s & 63)) & 1u; }
  void set(int s) { bits[s >> 6] |= std::uint64_t{1} << (s & 63); }
  SlotSet operator&(const SlotSet& o) const {
    SlotSet out;
    for (std::size_t k = 0; k < W; ++k) out.bits[k] = bits[k] & o.bits[k];
    return out;
  }
  bool operator==(const SlotSet& o) const {
    for (std::size_t k = 0; k < W; ++k)
      if (bits[k] != o.bits[k]) return false;
    return true;
  }
  /// Multiplicative (Fibonacci) hash: its high bits index LevelIndex's table. One multiply per
  /// word; every bit of the key reaches the high bits of the product.
  std::uint64_t hash() const {
    std::uint64_t h = 0;
    for (std::size_t k = 0; k < W; ++k) h = (h ^ bits[k]) * 0x9e3779b97f4a7c15ull;
    return h;
  }
};

/// Open-addressing index from the keys of one level to their position in `keys[base..]`
/// (linear probing, at most half full, slot = the hash's high bits). Positions are given in the
/// order keys are first inserted, so the tree's nodes do not depend on the hash.
class LevelIndex {
 public:
  void reset(std::size_t expected) {
    std::size_t capacity = 16;
    shift_ = 60;
    while (capacity < 2 * expected) {
      capacity <<= 1;
      --shift_;
    }
    table_.assign(capacity, -1);
    count_ = 0;
  }

  /// Position (relative to base) of `key`, appending it to keys (and 0 to weights) when new.
  template <typename Key>
  int find_or_insert(const Key& key, std::vector<Key>& keys, std::vector<double>& weights,
                     std::size_t base) {
    if (2 * (count_ + 1) > table_.size()) grow(keys, base);
    const std::size_t mask = table_.size() - 1;
    std::size_t h = static_cast<std::size_t>(key.hash() >> shift_);
    while (true) {
      const int at = table_[h];
      if (at < 0) {
        table_[h] = static_cast<int>(count_);
        keys.push_back(key);
        weights.push_back(0.0);
        return static_cast<int>(count_++);
      }
      if (keys[base + static_cast<std::size_t>(at)] == key) return at;
      h = (h + 1) & mask;
    }
  }

 private:
  template <typename Key>
  void grow(const std::vector<Key>& keys, std::size_t base) {
    table_.assign(table_.size() * 2, -1);
    --shift_;
    const std::size_t mask = table_.size() - 1;
    for (std::size_t k = 0; k < count_; ++k) {
      std::size_t h = static_cast<std::size_t>(keys[base + k].hash() >> shift_);
      while (table_[h] >= 0) h = (h + 1) & mask;
      table_[h] = static_cast<int>(k);
    }
  }

  std::vector<int> table_;
  std::size_t count_ = 0;
  int shift_ = 60;  // 64 - log2(table size)
};

/// Index of the keys of one level when they fit in kDirectIndexSlots slots: a table with one
/// entry per possible key (the key's bits are its position) holding the node's position in
/// `keys`, which is the level's (it is >= base) or left from an earlier level (< base, i.e.
/// absent). The same positions, in the same order, as LevelIndex gives, without hashing,
/// probing or comparing keys (the crowds' widest levels hold nearly every subset of their live
/// slots). Every entry is -1 between trees: the tree's keys are cleared when it ends (Clear).
class DirectIndex {
 public:
  /// Table entries for keys of `slots` slots (allocated once, kept between trees).
  void prepare(int slots) {
    const std::size_t size = std::size_t{1} << slots;
    if (table_.size() < size) table_.assign(size, -1);
  }
  void reset(std::size_t /*expected*/) {}

  template <typename Key>
  int find_or_insert(const Key& key, std::vector<Key>& keys, std::vector<double>& weights,
                     std::size_t base) {
    std::int32_t& at = table_[static_cast<std::size_t>(key.bits[0])];
    if (static_cast<std::int64_t>(at) >= static_cast<std::int64_t>(base))
      return static_cast<int>(static_cast<std::size_t>(at) - base);
    at = static_cast<std::int32_t>(keys.size());
    keys.push_back(key);
    weights.push_back(0.0);
    return static_cast<int>(keys.size() - 1 - base);
  }

  /// Sets the entries of `keys` back to -1 when it goes out of scope (also when the tree gives
  /// up or an interrupt throws), so the next tree starts from an empty table.
  template <typename Key>
  struct Clear {
    DirectIndex& index;
    const std::vector<Key>& keys;
    ~Clear() {
      for (const Key& k : keys) index.table_[static_cast<std::size_t>(k.bits[0])] = -1;
    }
  };

 private:
  std::vector<std::int32_t> table_;
};

/// Keys of at most this many slots use DirectIndex (a table of 2^16 entries, 256 KiB), wider
/// ones LevelIndex. Not tuned: the largest table that stays in a core's L2 cache.
inline constexpr int kDirectIndexSlots = 16;

/// A growable array whose new elements are left uninitialised (std::vector::resize writes every
/// new element, and the tree's child and b arrays, rewritten for each tree, would be filled
/// twice). Growth keeps the contents; `resize` keeps capacity between trees. Copies are empty.
template <typename T>
class ScratchArray {
 public:
  ScratchArray() = default;
  // Scratch: a copy (of a Tracker, say) starts empty and keeps its own storage.
  ScratchArray(const ScratchArray& /*other*/) {}
  ScratchArray& operator=(const ScratchArray& /*other*/) { return *this; }
  ScratchArray(ScratchArray&&) noexcept = default;
  ScratchArray& operator=(ScratchArray&&) noexcept = default;
  ~ScratchArray() = default;

  void resize(std::size_t n) {
    if (n > capacity_) {
      const std::size_t capacity = std::max(n, 2 * capacity_);
      std::unique_ptr<T[]> grown(new T[capacity]);  // default-initialised: no writes
      std::copy(data_.get(), data_.get() + size_, grown.get());
      data_ = std::move(grown);
      capacity_ = capacity;
    }
    size_ = n;
  }
  void clear() { size_ = 0; }
  std::size_t size() const { return size_; }
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  T& operator[](std::size_t k) { return data_[k]; }

 private:
  std::unique_ptr<T[]> data_;
  std::size_t size_ = 0, capacity_ = 0;
};

/// One outcome of a level's track: its edge (0 .. deg - 1), the word and bit of its measurement's
/// slot in a key (bit 0 when the measurement has no slot) and the slot (-1: none).
struct Outcome {
  int edge;
  int word;
  std::uint64_t bit;
  int slot;
};

/// Storage of the hypothesis tree, kept between clusters (and frames, in JipdaWorkspace) so a
/// large tree does not allocate and fault in its arrays again each time. Contents are scratch.
struct TreeWorkspace {
  template <std::size_t W>
  using Keys = std::vector<SlotSet<W>>;
  std::tuple<Keys<1>, Keys<2>, Keys<4>, Keys<kMaxTreeKeyWords>> keys, live;
  std::vector<double> f;
  ScratchArray<double> b;
  ScratchArray<int> child;
  std::vector<std::size_t> level_begin, child_begin;
  /// The outcomes of a level's track (tree_factors_w): to the miss child, to a live slot.
  std::vector<Outcome> to_miss, to_live;
  LevelIndex index;
  DirectIndex direct;
  LayoutScratch scratch;  ///< of the layout functions
};

/// Forward-backward pass over the hypothesis tree with W-word keys. Returns false, leaving `out`
/// unspecified, as soon as the tree holds more than max_nodes nodes; otherwise fills `out`. Sets
/// `nodes` to the number of nodes built, of all levels (root and leaf included; when it gives
/// up, those built until then).
///
/// Children: at node S of level l, with M = S n live_l the miss child's key, taking measurement i
/// (slot s not in S) leads to M u {s} when s is live after l, and to M itself when i is gated by
/// no later track (s = -1, or s not in live_l): such outcomes need no lookup.
template <std::size_t W, typename Index>
bool tree_factors_w(const AssociationCluster& c, const TreeLayout& layout, std::size_t max_nodes,
                    ClusterFactors& out, std::size_t& nodes, const Interrupt* interrupt,
                    TreeWorkspace& ws, Index& index) {
  using Key = SlotSet<W>;
  const int n = c.num_tracks;
  // live[l]: slots that may be set in the keys of level l + 1.
  std::vector<Key>& live = std::get<TreeWorkspace::Keys<W>>(ws.live);
  live.assign(static_cast<std::size_t>(n), Key{});
  for (int i = 0; i < c.num_measurements; ++i) {
    if (layout.slot[i] < 0) continue;
    for (int l = layout.first[i]; l < layout.last[i]; ++l) live[l].set(layout.slot[i]);
  }

  std::vector<Key>& keys = std::get<TreeWorkspace::Keys<W>>(ws.keys);
  std::vector<double>& f = ws.f;
  keys.assign(1, Key{});
  [[maybe_unused]] const auto clear = [&] {
    if constexpr (std::is_same_v<Index, DirectIndex>) {
      index.prepare(layout.num_slots);
      return DirectIndex::Clear<Key>{index, keys};
    } else {
      return 0;
    }
  }();
  f.assign(1, 1.0);
  std::vector<std::size_t>& level_begin = ws.level_begin;
  level_begin.assign({0, 1});
  // Per node of level l: deg + 1 children in level l + 1 (miss first, then one per outcome in
  // edge order; a used measurement's is -1, which the backward pass reads as the 0 stored just
  // before the next level's b).
  ScratchArray<int>& child = ws.child;
  std::vector<std::size_t>& child_begin = ws.child_begin;
  child.clear();
  child_begin.clear();
  for (int l = 0; l < n; ++l) {
    const int t = layout.order[l];
    const int e0 = c.edge_begin[t];
    const int deg = c.degree(t);
    const std::size_t begin = level_begin[l];
    const std::size_t end = level_begin[l + 1];
    const std::size_t next = end;
    const Key lv = live[l];
    // The level's outcomes in two lists, each in edge order: those whose measurement is gated
    // by no later track (its child is the miss child: no lookup; `bit` 0 when no earlier track
    // gates it either, so it is never used) and those whose slot stays live (a lookup unless
    // used). The lists depend on the level only, so the loops over them branch predictably.
    ws.to_miss.clear();
    ws.to_live.clear();
    for (int o = 0; o < deg; ++o) {
      const int s = layout.slot[c.edge_measurement[e0 + o]];
      const Outcome out{o, s >= 0 ? s >> 6 : 0, s >= 0 ? std::uint64_t{1} << (s & 63) : 0, s};
      if (s >= 0 && lv.test(s)) {
        ws.to_live.push_back(out);
      } else {
        ws.to_miss.push_back(out);
      }
    }
    const Outcome* miss_begin = ws.to_miss.data();
    const Outcome* miss_end = miss_begin + ws.to_miss.size();
    const Outcome* live_begin = ws.to_live.data();
    const Outcome* live_end = live_begin + ws.to_live.size();
    const double* w = c.assign_weight.data() + e0;
    child_begin.push_back(child.size());
    child.resize(child.size() + (end - begin) * static_cast<std::size_t>(deg + 1));
    index.reset((end - begin) * 2);
    const double a = c.miss_weight[t];
    for (std::size_t g = begin; g < end; ++g) {
      if (interrupt != nullptr) interrupt->poll();
      const Key key = keys[g];
      const double fg = f[g];
      int* ch = child.data() + child_begin[l] + (g - begin) * static_cast<std::size_t>(deg + 1);
      const Key miss_key = key & lv;
      const int miss = index.find_or_insert(miss_key, keys, f, next);
      ch[0] = miss;
      // The miss child's terms in edge order, as one sum (a used outcome adds +0.0, which
      // leaves it as it is: every term is >= 0); the live outcomes' children differ from it.
      double fm = f[next + static_cast<std::size_t>(miss)] + fg * a;
      for (const Outcome* q = miss_begin; q != miss_end; ++q) {
        const bool used = (key.bits[q->word] & q->bit) != 0;
        ch[1 + q->edge] = used ? -1 : miss;
        fm += used ? 0.0 : fg * w[q->edge];
      }
      f[next + static_cast<std::size_t>(miss)] = fm;
      for (const Outcome* q = live_begin; q != live_end; ++q) {
        if ((key.bits[q->word] & q->bit) != 0) {  // used before level l
          ch[1 + q->edge] = -1;
          continue;
        }
        Key k2 = miss_key;
        k2.set(q->slot);
        const int to = index.find_or_insert(k2, keys, f, next);
        ch[1 + q->edge] = to;
        f[next + static_cast<std::size_t>(to)] += fg * w[q->edge];
      }
      if (keys.size() > max_nodes) {
        nodes = keys.size();
        return false;
      }
    }
    level_begin.push_back(keys.size());
    double total = 0.0;
    for (std::size_t g = next; g < keys.size(); ++g) total += f[g];
    PEDTRACK_ASSERT(total > 0.0);
    const double inv = 1.0 / total;
    for (std::size_t g = next; g < keys.size(); ++g) f[g] *= inv;
  }
  PEDTRACK_ASSERT(level_begin[n + 1] - level_begin[n] == 1);  // one leaf: nothing stays open

  nodes = keys.size();
  out.miss.assign(static_cast<std::size_t>(n), 0.0);
  out.assign.assign(c.edge_measurement.size(), 0.0);
  // b of level l is stored at level_begin[l] + l + 1 .. level_begin[l + 1] + l, after a 0 that
  // the used outcomes read (child -1): they add fg x 0 and w x 0, i.e. +0.0, which leaves every
  // sum as the skipped term would (all terms are >= 0), so no branch is needed.
  ScratchArray<double>& b = ws.b;
  b.resize(keys.size() + static_cast<std::size_t>(n) + 1);  // written before being read
  b[level_begin[n] + n] = 0.0;
  b[level_begin[n] + n + 1] = 1.0;
  for (int l = n - 1; l >= 0; --l) {
    const int t = layout.order[l];
    const int e0 = c.edge_begin[t];
    const int deg = c.degree(t);
    const std::size_t begin = level_begin[l];
    const std::size_t next = level_begin[l + 1];
    const double a = c.miss_weight[t];
    const double* w = c.assign_weight.data() + e0;
    double* x = out.assign.data() + e0;
    const double* b_next = b.data() + next + static_cast<std::size_t>(l) + 2;
    double* b_here = b.data() + begin + static_cast<std::size_t>(l) + 1;
    b_here[-1] = 0.0;
    double x0 = 0.0;
    double total = 0.0;
    const int* ch = child.data() + child_begin[l];
    for (std::size_t g = 0; g < next - begin; ++g, ch += deg + 1) {
      const double fg = f[begin + g];
      const double bm = b_next[ch[0]];
      x0 += fg * bm;
      double sum = a * bm;
      for (int o = 0; o < deg; ++o) {
        const double bo = b_next[ch[1 + o]];
        x[o] += fg * bo;
        sum += w[o] * bo;
      }
      b_here[g] = sum;
      total += sum;
    }
    out.miss[t] = x0;
    PEDTRACK_ASSERT(total > 0.0);
    const double inv = 1.0 / total;
    for (std::size_t g = 0; g < next - begin; ++g) b_here[g] *= inv;
  }
  return true;
}

/// A lower bound on the number of nodes of the tree of `layout`, from a greedy matching built
/// along the order: level l's track is matched to one of its measurements that is still gated
/// by a later track and not matched yet (the one gated longest). If k_l matched measurements are
/// still open after level l, each of their 2^k_l subsets is a distinct key of level l + 1 (the
/// matched tracks of the subset take their measurement, every other processed track misses),
/// so the tree has at least 1 + sum_l 2^k_l nodes. O(edges); saturates at SIZE_MAX.
inline std::size_t tree_size_lower_bound(const AssociationCluster& c, const TreeLayout& layout,
                                          LayoutScratch& scratch = thread_layout_scratch()) {
  const int n = c.num_tracks;
  std::vector<char>& matched = scratch.matched;
  std::vector<int>& closing = scratch.closing;  // matched measurements last at l
  matched.assign(static_cast<std::size_t>(c.num_measurements), 0);
  closing.assign(static_cast<std::size_t>(n), 0);
  constexpr std::size_t kSaturated = static_cast<std::size_t>(-1);
  std::size_t bound = 1;
  int open = 0;
  for (int l = 0; l < n; ++l) {
    const int t = layout.order[l];
    int best = -1;
    for (int e = c.edge_begin[t]; e < c.edge_begin[t + 1]; ++e) {
      const int i = c.edge_measurement[e];
      if (matched[i] || layout.last[i] <= l) continue;
      if (best < 0 || layout.last[i] > layout.last[best]) best = i;
    }
    if (best >= 0) {
      matched[best] = 1;
      ++closing[layout.last[best]];
      ++open;
    }
    open -= closing[l];
    const std::size_t width = open >= 63 ? kSaturated : std::size_t{1} << open;
    bound = width > kSaturated - bound ? kSaturated : bound + width;
  }
  return bound;
}

/// Whether the tree of `c` exceeds max_nodes nodes in every elimination order, by a complete
/// block: if every track of a set A gates every measurement of a set B, then at the level right
/// after the p-th track of A is processed (p = 1 .. |A| - 1, one level each), every measurement
/// of B is still open and every subset of B of at most p measurements is a key (the processed
/// tracks of A take them, the other processed tracks miss), so the tree has at least
///     sum_{p = 1}^{|A| - 1} sum_{k <= min(p, |B|)} C(|B|, k)
/// nodes. The block is grown greedily from the track of largest degree (B its measurements),
/// adding tracks by decreasing overlap with B and intersecting B with theirs. O(edges + tracks
/// log tracks + tracks x |B|), before the elimination order (whose greedy search costs
/// O(tracks^2 x degree) on such clusters) is computed.
inline bool dense_block_exceeds(const AssociationCluster& c, std::size_t max_nodes,
                                LayoutScratch& scratch = thread_layout_scratch()) {
  const int n = c.num_tracks;
  if (n < 2) return false;
  int top = 0;
  for (int t = 1; t < n; ++t)
    if (c.degree(t) > c.degree(top)) top = t;
  std::vector<char>& in_block = scratch.in_block;
  in_block.assign(static_cast<std::size_t>(c.num_measurements), 0);
  for (int e = c.edge_begin[top]; e < c.edge_begin[top + 1]; ++e) in_block[c.edge_measurement[e]] = 1;
  std::vector<std::pair<int, int>>& overlap = scratch.overlap;  // (-|N(t) and B|, t)
  overlap.clear();
  for (int t = 0; t < n; ++t) {
    if (t == top) continue;
    int k = 0;
    for (int e = c.edge_begin[t]; e < c.edge_begin[t + 1]; ++e) k += in_block[c.edge_measurement[e]];
    overlap.push_back({-k, t});
  }
  std::sort(overlap.begin(), overlap.end());
  // The bound for a block of a tracks and b measurements, saturating past max_nodes: the level
  // sums S(p) = sum_{k <= min(p, b)} C(b, k) grow with p up to 2^b at p = b.
  const double limit = static_cast<double>(max_nodes);
  const auto block_nodes = [limit](int a, int b) {
    double total = 0.0, level = 1.0, binomial = 1.0;  // S(0) = 1
    for (int p = 1; p < a && total <= limit; ++p) {
      if (p <= b) {
        binomial *= static_cast<double>(b - p + 1) / static_cast<double>(p);
        level += binomial;  // S(p)
        total += level;
      } else {  // S(p) = 2^b from here on: the rest at once
        total += level * static_cast<double>(a - p);
        break;
      }
    }
    return total;
  };
  int b = c.degree(top);
  int a = 1;
  std::vector<char>& hit = scratch.hit;
  hit.assign(static_cast<std::size_t>(c.num_measurements), 0);
  for (const auto& [negative_overlap, t] : overlap) {
    if (-negative_overlap == 0) break;
    for (int e = c.edge_begin[t]; e < c.edge_begin[t + 1]; ++e) hit[c.edge_measurement[e]] = 1;
    b = 0;
    for (int e = c.edge_begin[top]; e < c.edge_begin[top + 1]; ++e) {
      const int i = c.edge_measurement[e];
      if (in_block[i] && !hit[i]) in_block[i] = 0;
      b += in_block[i];
    }
    for (int e = c.edge_begin[t]; e < c.edge_begin[t + 1]; ++e) hit[c.edge_measurement[e]] = 0;
    ++a;
    if (block_nodes(a, b) > limit) return true;
    if (b == 0) break;
  }
  return false;
}

/// The tree of one layout: false when it exceeds max_nodes nodes (decided before it is built
/// when tree_size_lower_bound already shows it) or its keys kMaxTreeKeyWords words. `nodes`:
/// the nodes built (0 when none was).
inline bool tree_factors_of_layout(const AssociationCluster& c, const TreeLayout& layout,
                                   std::size_t max_nodes, ClusterFactors& out, std::size_t& nodes,
                                   const Interrupt* interrupt, TreeWorkspace& ws) {
  nodes = 0;
  if (tree_size_lower_bound(c, layout, ws.scratch) > max_nodes) return false;
  const std::size_t words = (static_cast<std::size_t>(layout.num_slots) + 63) / 64;
  if (layout.num_slots <= kDirectIndexSlots)
    return tree_factors_w<1>(c, layout, max_nodes, out, nodes, interrupt, ws, ws.direct);
  if (words <= 1)
    return tree_factors_w<1>(c, layout, max_nodes, out, nodes, interrupt, ws, ws.index);
  if (words <= 2)
    return tree_factors_w<2>(c, layout, max_nodes, out, nodes, interrupt, ws, ws.index);
  if (words <= 4)
    return tree_factors_w<4>(c, layout, max_nodes, out, nodes, interrupt, ws, ws.index);
  if (words <= kMaxTreeKeyWords)
    return tree_factors_w<kMaxTreeKeyWords>(c, layout, max_nodes, out, nodes, interrupt, ws,
                                            ws.index);
  return false;
}

/// Exact factors of a cluster, or false when its tree would exceed max_nodes nodes (or its keys
/// kMaxTreeKeyWords words) both in tree_layout's order and in the greedy's own order (the one
/// from its own first track, which tree_layout may have replaced by an order of smaller
/// open-set bound): a cluster solved exactly with the greedy's own order alone stays exact.
/// Decided before a tree is built when dense_block_exceeds (which holds for every order) or
/// tree_size_lower_bound already shows it exceeds max_nodes: the tree would then give up at the
/// same bound, so the decision is the same as building it.
/// `workspace`, when given, lends its storage (kept between calls); otherwise a local one is used.
/// `built`, when given, is increased by the nodes of every tree built, given up or not (the work
/// done); `nodes` is the exact tree's alone. `budget`: the nodes the trees tried here may build
/// together (what is left of a frame's budget): each is limited to min(max_nodes, what is left),
/// so they build at most budget nodes plus the children of the node at which one gives up.
/// With the default (no budget) the decision is max_nodes' alone.
inline bool tree_factors(const AssociationCluster& c, std::size_t max_nodes, ClusterFactors& out,
                         std::size_t& nodes, const Interrupt* interrupt = nullptr,
                         TreeWorkspace* workspace = nullptr, std::size_t* built = nullptr,
                         std::size_t budget = std::numeric_limits<std::size_t>::max()) {
  std::size_t spent = 0;
  const auto limit = [&] { return std::min(max_nodes, budget - std::min(budget, spent)); };
  const auto give = [&](bool exact, std::size_t tried) {
    spent += tried;
    if (exact) nodes = tried;
    if (built != nullptr) *built += spent;
    return exact;
  };
  std::optional<TreeWorkspace> local;  // only when the caller lends none
  TreeWorkspace& ws = workspace != nullptr ? *workspace : local.emplace();
  LayoutScratch& scratch = workspace != nullptr ? workspace->scratch : thread_layout_scratch();
  if (dense_block_exceeds(c, limit(), scratch)) return false;
  TreeLayout& layout = scratch.layout;
  TreeLayout& own = scratch.own;
  tree_layout_into(c, layout, interrupt, kTreeOrderTrials, kTreeOrderAllStarts, scratch);
  std::size_t tried = 0;
  if (tree_factors_of_layout(c, layout, limit(), out, tried, interrupt, ws))
    return give(true, tried);
  spent += tried;
  MeasurementTracks& by_meas = scratch.by_meas;
  by_meas.assign(c);
  greedy_layout_into(c, by_meas, -1, own, interrupt, scratch);
  if (own.order == layout.order) return give(false, 0);
  assign_slots(own, scratch);
  const bool exact = tree_factors_of_layout(c, own, limit(), out, tried, interrupt, ws);
  return give(exact, tried);
}

}  // namespace pedtrack::detail
