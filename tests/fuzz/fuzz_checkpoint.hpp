#pragma once
// libFuzzer target: Tracker::load_state and MultiTracker::load_state (pedtrack/io/checkpoint.hpp).
// The first byte chooses what the rest is, by its value mod 4: 0, a whole Tracker checkpoint
// (magic, version, length and hash checked first); 1, a Tracker checkpoint's body, sealed with a
// valid header and hash here so the mutations reach the field parser; 2 and 3, the same for a
// MultiTracker checkpoint (its body: the stream count and each stream's length and Tracker
// checkpoint). Loading must throw InvalidArgument (a message starting "checkpoint: ", or for a
// stream's error "stream "), or give a tracker whose own checkpoint loads back to the same bytes
// and which steps one frame (or refuses it with InvalidArgument) without crashing.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "pedtrack/io/checkpoint.hpp"
#include "pedtrack/runtime/multi_tracker.hpp"
#include "pedtrack/runtime/tracker.hpp"
#include "fuzz_input.hpp"

namespace pedtrack::fuzz {

namespace checkpoint_detail {

/// The frame every restored tracker steps.
inline FrameResult step_one(Tracker& t) {
  RowMatrixXd boxes(2, 4);
  boxes << 10, 10, 30, 60, 100, 20, 125, 80;
  const VectorXd scores = VectorXd::Constant(2, 0.9);
  const RowMatrixXd none(0, 0);
  return t.step(FrameView{boxes, scores, none, none, std::nullopt});
}

inline bool named(const InvalidArgument& e, bool streams) {
  const std::string_view m(e.what());
  return m.rfind("checkpoint: ", 0) == 0 || (streams && m.rfind("stream ", 0) == 0);
}

}  // namespace checkpoint_detail

/// One input of the fuzz_checkpoint target (see the top); aborts on a finding.
inline int checkpoint_load(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  const int mode = data[0] % 4;
  const bool multi = mode >= 2;
  const std::string blob =
      mode % 2 == 0 ? rest : checkpoint::seal(rest, multi ? checkpoint::kMultiMagic
                                                          : checkpoint::kMagic);
  std::string saved;
  try {
    saved = multi ? MultiTracker::load_state(blob, 1).save_state()
                  : Tracker::load_state(blob).save_state();
  } catch (const InvalidArgument& e) {
    if (!checkpoint_detail::named(e, multi)) fuzz_fail(__FILE__, __LINE__);
    return 0;
  }
  // A crash here: the saved state does not load.
  std::vector<Tracker> again;
  if (multi) {
    again = MultiTracker::load_streams(saved);
    if (MultiTracker(std::vector<Tracker>(again), 1).save_state() != saved)
      fuzz_fail(__FILE__, __LINE__);
  } else {
    again.push_back(Tracker::load_state(saved));
    if (again.front().save_state() != saved) fuzz_fail(__FILE__, __LINE__);
  }
  for (Tracker& t : again) {
    try {
      checkpoint_detail::step_one(t);
    } catch (const InvalidArgument&) {
      // a frame the restored state refuses (e.g. embeddings expected): refused, not a crash
    }
  }
  return 0;
}

}  // namespace pedtrack::fuzz
