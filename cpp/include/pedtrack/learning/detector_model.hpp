#pragma once
// What the tracker learns about the detector from the stream: the detection probability P_D,
// the clutter rate, the birth rate and the densities of the detection score for targets and for
// clutter. The score enters JIPDA as evidence instead of a hard threshold, in the spirit of
// amplitude-information PDA (Lerro and Bar-Shalom, "Automated tracking with target amplitude
// information", ACC 1990; "Interacting multiple model tracking with target amplitude feature",
// IEEE Trans. AES 29(2), 1993), where a measurement's amplitude a multiplies its target
// likelihood by p_T(a) and the clutter density by p_C(a).
//
// 1. Rank transform (invariance). A raw score s is replaced by its rank among the scores of the
//    last W detections, including the current frame's:
//        u(s) = (#{s' < s} + (#{s' = s} + 1) / 2) / (n + 1)         in (0, 1)
//    Only comparisons of scores enter, so any strictly increasing transform of the scores
//    (probabilities, 0-100, negative SVM margins, logits) gives the same u and the same tracks.
// 2. Score densities. p_T(u) and p_C(u) are histograms on B equal bins of (0, 1), with weak
//    Dirichlet priors: targets alpha_T(u) proportional to 2u, clutter alpha_C(u) to 2(1 - u),
//    each worth `prior_weight` detections (the only assumption: a higher score means "more likely
//    a person", which is what a score is).
// 3. The JIPDA weights use the learned values: g_ij -> g_ij rho(u_i), rho = p_T / p_C (the
//    clutter density lambda p_C(u_i) and the target likelihood g_ij p_T(u_i) of AI-PDA), P_D and
//    lambda = clutter_count / V from the estimates below.
// 4. Online EM (Cappe and Moulines, "On-line expectation-maximization algorithm for latent data
//    models", JRSS B 71(3), 2009, with exponential forgetting). Latent origin of measurement i:
//    an existing track, a new target, or clutter. E-step, from this frame's JIPDA marginals:
//        w_i  = sum_j P(H^j, H_i^j | Z) = 1 - unassigned_i                  existing track
//        q_i  = beta_N p_T(u_i) / (beta_N p_T(u_i) + lambda_C p_C(u_i))      new | unassigned
//    (with the clutter map of pedtrack/learning/clutter_map.hpp, lambda_C is kappa_i lambda_C: the
//    clutter rate at measurement i's place)
//        n_i  = unassigned_i q_i,   c_i = unassigned_i (1 - q_i)              new, clutter
//    sufficient statistics, each S <- gamma S + (this frame), gamma = 1 - 1 / memory_frames:
//        D = sum_i w_i,  R = sum_j r_j^+ P_G,  N = sum_i n_i,  C = sum_i c_i,  F = frames,
//        T_b = sum_{i in bin b} (w_i + n_i),   K_b = sum_{i in bin b} c_i
//    M-step (priors as pseudo-counts):
//        P_D = (D + P_D0 prior_weight) / (R + prior_weight), clamped into [p_min, p_max]
//    With the occlusion model (pedtrack/learning/occlusion.hpp) track j is detected with P_D,j =
//    P_D f_j, f_j its visibility factor, and P_D is the base (unoccluded) rate: R = P_G sum_j f_j
//    r_j^+ (the Tracker's expected_targets). Then E[D] = sum_j P_D f_j P_G r_j = P_D R, so D / R is
//    the moment estimate of the base P_D (the exposure-weighted rate of a Poisson count; it is the
//    maximum-likelihood estimate when every f_j is 0 or 1, and f_j = 1 gives the formula above).
//    A fully hidden track (f_j -> 0) adds neither detections nor exposure, so occlusions no
//    longer pull the learned P_D down.
//        clutter_count = (C + c0 prior_frames) / (F + prior_frames), beta_N likewise
//        p_T(b) = B (alpha_T,b + T_b) / sum_b (alpha_T,b + T_b), p_C likewise with K
//    The parameters used for frame k are those learned from frames 1..k-1 (causal, streamable).
//    Convergence: the prior's weight halves after about prior_weight / (detections per frame)
//    frames; the statistics forget with time constant memory_frames, so the estimates follow a
//    change of detector or scene within about that many frames.
// 5. Birth. A measurement whose unassigned mass passes the birth threshold starts a track with
//    existence q_i: the posterior probability that an unassigned detection of that score is a
//    new target.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "pedtrack/config.hpp"
#include "pedtrack/detail/scratch.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// The causal rank transform of scores over a sliding window (step 1 above).
///
/// Layout: the window's scores in ascending order as a sorted list of sorted blocks of fewer than
/// kBlock values each (blocks of a fixed-size pool, in value order through `seq_`), with each
/// block's size and largest value in contiguous arrays. count(s) finds the blocks below s by a
/// binary search over the block maxima, adds their sizes, and searches the one or few blocks
/// holding s; every search step is a masked add, not a branch on the data (a score's
/// rank is unpredictable, so a branching search mispredicts about every other step). A block's
/// slots past its values hold kPad (NaN), which no comparison counts, so a search within a block
/// runs the same log2(kBlock) steps over all kBlock - 1 slots whatever the block's size (a loop
/// the compiler unrolls, without the general search's trip-count arithmetic). An
/// insertion or removal moves fewer than kBlock values. Only comparisons of scores are counted,
/// so every rank is exact whatever the layout.
class ScoreRanks {
 public:
  /// Capacity of a block: a block that fills splits in two halves; two neighbours that fit in
  /// half a block merge, so a block holds kBlock / 4 or more values on average. Not tuned on any
  /// data: it affects speed only (the ranks are exact counts), chosen so that a block's move
  /// stays within a few cache lines and a 2,048-score window has a few dozen blocks.
  static constexpr std::size_t kBlock = 128;
  /// The value of a block's unused slots and of last_'s entries past the last block: NaN, below
  /// and above nothing, so no search counts it.
  static constexpr double kPad = std::numeric_limits<double>::quiet_NaN();

  explicit ScoreRanks(int window = 2048) : window_(static_cast<std::size_t>(window)) {
    PEDTRACK_CHECK(window >= 1, "score window must be >= 1, got ", window);
  }

  /// Frames of at most this many scores are ranked from their insertions (add_and_rank): the
  /// corrections for the frame's own later additions and removals cost about n^2 comparisons,
  /// against a search of the window per score saved, so larger frames search. Not tuned on any
  /// data for accuracy: it affects speed only (either way the ranks are the same exact counts).
  /// Set where the two costs meet by callgrind instruction counts of profile_mot15 on
  /// MOT15-frcnn (about 90 instructions a search, 6 a comparison pair, so n^2 6 < n 90 up to n
  /// of about 15); any value gives the same tracks.
  static constexpr Eigen::Index kFusedFrame = 16;

  /// Adds scores to the window (oldest dropped first).
  void add(double s) { add_counting<false>(s, nullptr); }

  /// u(s) in (0, 1): the mid-rank of s among the window's scores.
  double rank(double s) const {
    const auto [less, equal] = count(s);
    return mid_rank(static_cast<double>(less), static_cast<double>(equal),
                    static_cast<double>(size_));
  }

  /// add(s_1) .. add(s_n), then u_i = rank(s_i): the ranks of a frame's scores among the window
  /// they join. undo_adds() takes the n additions back (a cancelled Tracker step). `u`: a
  /// VectorXd or a VectorBuffer (resized to n).
  ///
  /// A frame of up to kFusedFrame scores is ranked from its insertions: inserting s_i finds
  /// #{w <= s_i} over the window before it (blocks below plus the place in its block), which is
  /// #{w < s_i} when no value there equals s_i; the frame's later additions s_k (k > i) and the
  /// removals from add i on (values that were counted, s_i itself included) then move the
  /// counts by comparison. The same exact counts as rank() after the additions (tested against
  /// brute force), without a search of the window per score. A score that meets an equal value
  /// in the window is ranked by rank(). (Scores are never NaN: the window could not find one to
  /// remove it; the Tracker's are validated finite.)
  template <typename Ranks>
  void add_and_rank(const Eigen::Ref<const VectorXd>& scores, Ranks& u) {
    added_.clear();
    const Eigen::Index n = scores.size();
    const bool fused = n <= kFusedFrame;
    std::array<std::size_t, kFusedFrame> at_or_below{};
    std::array<bool, kFusedFrame> tie{};
    // The frame's scores and the value each addition removed (NaN where it removed none, which
    // no comparison counts): plain arrays, so the comparison loops below vectorise.
    std::array<double, kFusedFrame> frame{}, removed{};
    bool removals = false;  // whether any addition removed a value (the window was full)
    for (Eigen::Index i = 0; i < n; ++i) {
      const double s = scores(i);
      const bool full = order_.size() == window_;
      const double leaving = full ? order_[head_] : kPad;  // the value this addition removes
      added_.push_back({full, leaving});
      if (fused) {
        frame[i] = s;
        removed[i] = leaving;
        removals = removals || full;
        tie[i] = add_counting<true>(s, &at_or_below[i]);
      } else {
        add(s);
      }
    }
    u.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double s = scores(i);
      if (!fused || tie[i]) {
        u(i) = rank(s);
        continue;
      }
      int later_less = 0, later_equal = 0, removed_less = 0, removed_equal = 0;
      for (Eigen::Index k = i + 1; k < n; ++k) {
        later_less += frame[k] < s;
        later_equal += frame[k] == s;
      }
      for (Eigen::Index k = i; k < n && removals; ++k) {
        removed_less += removed[k] < s;
        removed_equal += removed[k] == s;
      }
      const auto less = static_cast<std::ptrdiff_t>(at_or_below[i]) + later_less - removed_less;
      const std::ptrdiff_t equal = 1 + later_equal - removed_equal;
      u(i) = mid_rank(static_cast<double>(less), static_cast<double>(equal),
                      static_cast<double>(size_));
    }
  }

  /// Takes back the additions of the last add_and_rank(), newest first: the window holds the
  /// scores it held before, in the same arrival order (the block layout may differ, which no
  /// rank and no checkpoint sees). A second call does nothing.
  void undo_adds() {
    for (auto it = added_.rbegin(); it != added_.rend(); ++it) {
      if (!it->dropped) {  // the window was not full: the score was appended
        const double s = order_.back();
        order_.pop_back();
        erase(s);
        continue;
      }
      head_ = (head_ + window_ - 1) % window_;  // the slot the score took from the oldest
      const double s = order_[head_];
      order_[head_] = it->old;
      erase(s);
      insert(it->old);
    }
    added_.clear();
  }

  std::size_t size() const noexcept { return size_; }

 private:
  friend struct CheckpointAccess;  // pedtrack/io/checkpoint.hpp: the window in arrival order
  /// One addition of add_and_rank(): whether it dropped the oldest score, and that score (the
  /// pad, never read, when it dropped none).
  struct Added {
    bool dropped;
    double old;
  };
  using Block = std::array<double, kBlock>;
  static double mid_rank(double less, double equal, double n) {
    return (less + 0.5 * (equal + 1.0)) / (n + 1.0);
  }

  /// #{v < s} (Inclusive: #{v <= s}) among the first p - 1 of p slots (p a power of two) that
  /// hold ascending values followed by NaN, which no comparison counts: a binary search by steps
  /// p / 2, p / 4, .., 1, each adding its step under a mask, with no branch on the data.
  /// (Written with a conditional expression, GCC 12 compiled the step into a branch, which a
  /// rank's unpredictable comparisons mispredict about every other step: most of this class's
  /// time.) The trip count depends on p only, so a block's search (p = kBlock) is unrolled.
  template <bool Inclusive>
  static std::size_t rank_in(const double* v, std::size_t p, double s) {
    std::size_t lo = 0;  // v[0, lo) are below s; the steps add up to p - 1
    for (std::size_t step = p / 2; step > 0; step /= 2) {
      const double x = v[lo + step - 1];
      const bool below = Inclusive ? x <= s : x < s;
      lo += step & (std::size_t{0} - static_cast<std::size_t>(below));
    }
    return lo;
  }

  /// rank_in() over a block's values: a block holds at most kBlock - 1 values between operations
  /// (one that fills splits at once), its other slots NaN.
  template <bool Inclusive>
  static std::size_t rank_in_block(const double* v, double s) {
    static_assert((kBlock & (kBlock - 1)) == 0, "kBlock must be a power of two");
    return rank_in<Inclusive>(v, kBlock, s);
  }

  /// The first block whose largest value is >= s (Inclusive: > s), or the number of blocks.
  template <bool Inclusive>
  std::size_t first_block_above(double s) const {
    return rank_in<Inclusive>(last_.data(), last_.size(), s);
  }

  /// The values in the first b blocks. (A 32-bit sum, which the window's size bounds, so the
  /// loop vectorises: a widening sum into size_t did not.)
  std::size_t blocks_size(std::size_t b) const {
    std::uint32_t sum = 0;
    for (std::size_t k = 0; k < b; ++k) sum += sizes_[k];
    return sum;
  }

  /// (#{w < s}, #{w = s}) over the window: whole blocks below s, then the blocks holding s.
  std::pair<std::size_t, std::size_t> count(double s) const {
    std::size_t b = first_block_above<false>(s);
    std::size_t less = blocks_size(b), equal = 0;
    for (; b < seq_.size(); ++b) {
      const double* v = pool_[seq_[b]].data();
      if (v[0] > s) break;
      if (v[0] == s && last_[b] == s) {  // a block of ties (e.g. constant scores)
        equal += sizes_[b];
        continue;
      }
      const std::size_t l = rank_in_block<false>(v, s);
      less += l;
      // The values equal to s follow v[l]: counted by a scan, not a second search (ties are
      // rare, and a block of ties is the case above).
      std::size_t h = l;
      while (h < sizes_[b] && v[h] == s) ++h;
      equal += h - l;
      if (last_[b] > s) break;  // the next block starts at or above this one's last
    }
    return {less, equal};
  }

  /// The k-th oldest score of the window (0: the next to drop).
  double oldest(std::size_t k) const {
    return order_.size() < window_ ? order_[k] : order_[(head_ + k) % window_];
  }

  /// A free block of the pool (reused after merges and removals), every slot NaN.
  std::uint32_t new_block() {
    std::uint32_t id = 0;
    if (!free_.empty()) {
      id = free_.back();
      free_.pop_back();
    } else {
      pool_.emplace_back();
      id = static_cast<std::uint32_t>(pool_.size() - 1);
    }
    pool_[id].fill(kPad);
    return id;
  }

  /// Block b takes position b of the value order (its size and largest value with it).
  void place_block(std::size_t b, std::uint32_t id, std::uint32_t size) {
    const auto at = static_cast<std::ptrdiff_t>(b);
    seq_.insert(seq_.begin() + at, id);
    sizes_.insert(sizes_.begin() + at, size);
    last_.insert(last_.begin() + at, pool_[id][size - 1]);
    // last_ keeps a power-of-two length above the number of blocks, NaN past them (rank_in)
    if (seq_.size() < last_.size() - 1) {
      last_.pop_back();  // the pad that moved up
    } else {
      last_.resize(2 * (last_.size() - 1), kPad);
    }
  }

  void remove_block(std::size_t b) {
    const auto at = static_cast<std::ptrdiff_t>(b);
    free_.push_back(seq_[b]);
    seq_.erase(seq_.begin() + at);
    sizes_.erase(sizes_.begin() + at);
    last_.erase(last_.begin() + at);
    last_.push_back(kPad);
  }

  /// add(s); with Count, *at_or_below = #{w <= s} over the window before s joined, and the
  /// result says whether a value there equals s.
  template <bool Count>
  bool add_counting(double s, std::size_t* at_or_below) {
    const bool tie = insert<Count>(s, at_or_below);
    if (order_.size() < window_) {
      order_.push_back(s);
      return tie;
    }
    const double old = order_[head_];  // the window is full: the oldest goes
    order_[head_] = s;
    head_ = (head_ + 1) % window_;
    erase(old);
    return tie;
  }

  /// Into the first block whose largest value is above s (or the last block), after every
  /// value <= s in it; a block that fills splits in two. With Count: the count and tie of
  /// add_counting (the blocks before the one s joins hold values <= s only, and the largest
  /// value <= s is the one before s's place).
  template <bool Count = false>
  bool insert(double s, std::size_t* at_or_below = nullptr) {
    ++size_;
    if (seq_.empty()) {
      const std::uint32_t id = new_block();
      pool_[id][0] = s;
      place_block(0, id, 1);
      if constexpr (Count) *at_or_below = 0;
      return false;
    }
    const std::size_t b = std::min(first_block_above<true>(s), seq_.size() - 1);
    double* v = pool_[seq_[b]].data();
    const std::size_t n = sizes_[b];
    const std::size_t at = rank_in_block<true>(v, s);
    bool tie = false;
    if constexpr (Count) {
      *at_or_below = at + blocks_size(b);
      tie = at > 0 ? v[at - 1] == s : b > 0 && last_[b - 1] == s;
    }
    std::copy_backward(v + at, v + n, v + n + 1);
    v[at] = s;
    sizes_[b] = static_cast<std::uint32_t>(n + 1);
    last_[b] = v[n];
    if (n + 1 < kBlock) return tie;
    constexpr std::size_t half = kBlock / 2;  // full: the upper half moves to a new block
    const std::uint32_t id = new_block();
    v = pool_[seq_[b]].data();  // the pool may have grown
    std::copy(v + half, v + kBlock, pool_[id].data());
    std::fill(v + half, v + kBlock, kPad);
    sizes_[b] = half;
    last_[b] = v[half - 1];
    place_block(b + 1, id, static_cast<std::uint32_t>(kBlock - half));
    return tie;
  }

  /// One copy of s out of the blocks (s is in the window): from the first block whose largest
  /// value is >= s, which holds s (the blocks before it are below s). An emptied block goes; a
  /// block and a neighbour that fit in half a block merge.
  void erase(double s) {
    const std::size_t b = first_block_above<false>(s);
    PEDTRACK_ASSERT(b < seq_.size());
    double* v = pool_[seq_[b]].data();
    const std::size_t n = sizes_[b];
    const std::size_t at = rank_in_block<false>(v, s);
    PEDTRACK_ASSERT(at < n && v[at] == s);
    std::copy(v + at + 1, v + n, v + at);
    v[n - 1] = kPad;
    --size_;
    if (n == 1) {
      remove_block(b);
      return;
    }
    sizes_[b] = static_cast<std::uint32_t>(n - 1);
    last_[b] = v[n - 2];
    if (b + 1 < seq_.size() && sizes_[b] + sizes_[b + 1] <= kBlock / 2) {
      merge_next(b);
    } else if (b > 0 && sizes_[b - 1] + sizes_[b] <= kBlock / 2) {
      merge_next(b - 1);
    }
  }

  /// Block b + 1's values appended to block b (they are all >= block b's), block b + 1 gone.
  void merge_next(std::size_t b) {
    const Block& from = pool_[seq_[b + 1]];
    Block& into = pool_[seq_[b]];
    std::copy(from.begin(), from.begin() + sizes_[b + 1], into.begin() + sizes_[b]);
    sizes_[b] += sizes_[b + 1];
    last_[b] = last_[b + 1];
    remove_block(b + 1);
  }

  std::size_t window_;
  std::size_t size_ = 0;
  std::vector<Block> pool_;            ///< storage of the blocks
  std::vector<std::uint32_t> free_;    ///< pool blocks not in use
  std::vector<std::uint32_t> seq_;     ///< pool block at each position of the value order
  std::vector<std::uint32_t> sizes_;   ///< values in each block (by position)
  /// Largest value of each block (by position), then NaN up to a power-of-two length above the
  /// number of blocks (see rank_in).
  std::vector<double> last_ = {kPad};
  /// The window's scores in arrival order: a ring of window_ values once full, head_ the oldest.
  std::vector<double> order_;
  std::size_t head_ = 0;
  std::vector<Added> added_;  ///< the last add_and_rank(), for undo_adds()
};

/// One frame's evidence for the M-step: the E-step's inputs.
struct DetectorEvidence {
  Eigen::Ref<const VectorXd> ranks;       ///< u_i of the frame's measurements
  Eigen::Ref<const VectorXd> unassigned;  ///< 1 - sum_j P(H^j, H_i^j | Z) per measurement
  /// P_G sum_j f_j r_j^+ over the tracks that existed before (f_j = 1 without occlusion model)
  double expected_targets = 0.0;
  /// kappa_i, the clutter-map factor of each measurement's clutter density
  /// (pedtrack/learning/clutter_map.hpp), or nullptr for the homogeneous density (kappa_i = 1).
  const VectorXd* clutter_factors = nullptr;
};

/// The learned detector and scene parameters (steps 2-5 above).
class DetectorModel {
 public:
  /// Lower and upper bound of the learned P_D: a detector that never or always sees a target
  /// would make a track's existence jump to 0 or 1 on one frame.
  static constexpr double kMinDetect = 0.05, kMaxDetect = 0.99;
  /// Smallest learned rate [per frame] and density: keeps every log finite.
  static constexpr double kMinRate = 1e-3, kMinDensity = 1e-3;

  DetectorModel(const LearningConfig& learning, const JipdaConfig& prior)
      : c_(learning), p_detect0_(prior.p_detect), clutter0_(prior.clutter_count),
        births0_(learning.birth_rate), ranks_(learning.score_window),
        gamma_(1.0 - 1.0 / learning.memory_frames),
        target_(static_cast<std::size_t>(learning.score_bins), 0.0),
        clutter_(static_cast<std::size_t>(learning.score_bins), 0.0) {
    tabulate_priors();
    update_totals();
  }

  double p_detect() const {
    if (!c_.learn_rates) return p_detect0_;
    const double w = c_.prior_weight;
    return std::clamp((detected_ + p_detect0_ * w) / (expected_ + w), kMinDetect, kMaxDetect);
  }
  double clutter_count() const {
    if (!c_.learn_rates) return clutter0_;
    return std::max((clutter_n_ + clutter0_ * c_.prior_frames) / (frames_ + c_.prior_frames),
                    kMinRate);
  }
  double birth_count() const {
    if (!c_.learn_rates) return births0_;
    return std::max((births_n_ + births0_ * c_.prior_frames) / (frames_ + c_.prior_frames),
                    kMinRate);
  }

  /// Adds the frame's scores to the rank window, then returns their ranks u_i.
  VectorXd rank_frame(const Eigen::Ref<const VectorXd>& scores) {
    VectorXd u;
    rank_frame(scores, u);
    return u;
  }
  /// rank_frame(scores) into `u` (storage reused), which undo_rank_frame() takes back: a Tracker
  /// step ranks its measurements before its last cancellation point, and a cancelled step
  /// undoes the additions.
  template <typename Ranks>
  void rank_frame(const Eigen::Ref<const VectorXd>& scores, Ranks& u) {
    ranks_.add_and_rank(scores, u);
  }
  /// Takes back the scores the last rank_frame added (the window as it was).
  void undo_rank_frame() { ranks_.undo_adds(); }

  /// p_T(u), p_C(u): piecewise-constant densities on (0, 1).
  double target_density(double u) const { return density(target_, target_total_, u, true); }
  double clutter_density(double u) const { return density(clutter_, clutter_total_, u, false); }
  /// rho(u) = p_T(u) / p_C(u) (both densities are in [kMinDensity, score_bins]): the factor of
  /// g_ij (step 3).
  double score_ratio(double u) const { return target_density(u) / clutter_density(u); }
  /// log rho(u).
  double log_score_ratio(double u) const { return std::log(score_ratio(u)); }
  /// q(u): probability that an unassigned detection of rank u is a new target.
  double new_target_probability(double u) const {
    return new_target_probability(u, birth_count(), clutter_count());
  }
  /// q(u) where the clutter density is kappa times the global one
  /// (pedtrack/learning/clutter_map.hpp): beta p_T(u) / (beta p_T(u) + kappa C p_C(u)).
  double new_target_probability(double u, double kappa) const {
    return new_target_probability(u, birth_count(), kappa * clutter_count());
  }

  /// The E- and M-step of one frame (after its association).
  void learn(const DetectorEvidence& e) {
    PEDTRACK_ASSERT(e.ranks.size() == e.unassigned.size());
    PEDTRACK_ASSERT(e.clutter_factors == nullptr || e.clutter_factors->size() == e.ranks.size());
    double detected = 0.0, births = 0.0, clutter = 0.0;
    std::vector<double>& t = frame_target_;
    std::vector<double>& k = frame_clutter_;
    detail::fill_scratch(t, target_.size(), 0.0);  // (read by bin only)
    detail::fill_scratch(k, clutter_.size(), 0.0);
    const double birth = birth_count(), clutter_rate = clutter_count();  // fixed in the loop
    for (Eigen::Index i = 0; i < e.ranks.size(); ++i) {
      const double un = std::clamp(e.unassigned(i), 0.0, 1.0);
      const double kappa = e.clutter_factors != nullptr ? (*e.clutter_factors)(i) : 1.0;
      const double q = new_target_probability(e.ranks(i), birth, kappa * clutter_rate);
      const std::size_t b = bin(e.ranks(i));
      detected += 1.0 - un;
      births += un * q;
      clutter += un * (1.0 - q);
      t[b] += (1.0 - un) + un * q;
      k[b] += un * (1.0 - q);
    }
    detected_ = gamma_ * detected_ + detected;
    expected_ = gamma_ * expected_ + e.expected_targets;
    births_n_ = gamma_ * births_n_ + births;
    clutter_n_ = gamma_ * clutter_n_ + clutter;
    frames_ = gamma_ * frames_ + 1.0;
    // The counts decay and take the frame's, and the normalisers (update_totals) are summed in
    // the same pass: the same operations in the same order as total(), so the same bits.
    double target_total = 0.0, clutter_total = 0.0;
    for (std::size_t b = 0; b < target_.size(); ++b) {
      target_[b] = gamma_ * target_[b] + t[b];
      clutter_[b] = gamma_ * clutter_[b] + k[b];
      target_total += prior(b, true) + target_[b];
      clutter_total += prior(b, false) + clutter_[b];
    }
    target_total_ = target_total;
    clutter_total_ = clutter_total;
    PEDTRACK_ASSERT(target_total_ == total(target_, true));
    PEDTRACK_ASSERT(clutter_total_ == total(clutter_, false));
  }

 private:
  /// q(u) with the birth and clutter rates given.
  double new_target_probability(double u, double birth, double clutter_rate) const {
    const double b = birth * target_density(u);
    const double c = clutter_rate * clutter_density(u);
    return b / (b + c);
  }

  std::size_t bin(double u) const {
    const auto b = static_cast<std::size_t>(u * static_cast<double>(target_.size()));
    return std::min(b, target_.size() - 1);
  }

  /// Prior pseudo-count of bin b: a ramp up (targets) or down (clutter), prior_weight in all.
  double prior(std::size_t b, bool rising) const {
    return rising ? prior_target_[b] : prior_clutter_[b];
  }
  /// The priors of every bin, formed once (prior() is read per measurement and per bin).
  void tabulate_priors() {
    const std::size_t n = target_.size();
    const double bins = static_cast<double>(n);
    prior_target_.resize(n);
    prior_clutter_.resize(n);
    for (std::size_t b = 0; b < n; ++b) {
      const double centre = (static_cast<double>(b) + 0.5) / bins;
      prior_target_[b] = c_.prior_weight * (2.0 * centre) / bins;
      prior_clutter_[b] = c_.prior_weight * (2.0 * (1.0 - centre)) / bins;
    }
  }

  /// sum_b (alpha_b + counts_b), the normaliser of a density.
  double total(const std::vector<double>& counts, bool rising) const {
    double sum = 0.0;
    for (std::size_t b = 0; b < counts.size(); ++b) sum += prior(b, rising) + counts[b];
    return sum;
  }
  /// The normalisers, once per change of the counts (density() is called per measurement).
  void update_totals() {
    target_total_ = total(target_, true);
    clutter_total_ = total(clutter_, false);
  }

  friend struct CheckpointAccess;  // pedtrack/io/checkpoint.hpp: saves and restores the statistics

  double density(const std::vector<double>& counts, double total, double u, bool rising) const {
    if (!c_.score_evidence) return 1.0;
    const std::size_t b = bin(u);
    const double p = static_cast<double>(counts.size()) * (prior(b, rising) + counts[b]) / total;
    return std::max(p, kMinDensity);
  }

  LearningConfig c_;
  double p_detect0_, clutter0_, births0_;
  ScoreRanks ranks_;
  double gamma_;
  std::vector<double> target_, clutter_;
  std::vector<double> prior_target_, prior_clutter_;  ///< prior(b, true), prior(b, false)
  double target_total_ = 0.0, clutter_total_ = 0.0;  ///< total() of target_, clutter_
  std::vector<double> frame_target_, frame_clutter_;  ///< scratch of learn()
  double detected_ = 0.0, expected_ = 0.0, births_n_ = 0.0, clutter_n_ = 0.0, frames_ = 0.0;
};

}  // namespace pedtrack
