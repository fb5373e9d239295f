#pragma once
// libFuzzer target: Tracker::load_state (pedtrack/checkpoint.hpp). The first byte chooses what the
// rest is: even, a whole checkpoint (magic, version, length and hash checked first); odd, a body,
// sealed with a valid header and hash here so the mutations reach the field parser. load_state
// must throw InvalidArgument (a message starting "checkpoint: ") or give a tracker whose own
// checkpoint loads back to the same bytes, and which steps one frame (or refuses it with
// InvalidArgument) without crashing.
#include <cstdint>
#include <string>
#include <string_view>

#include "pedtrack/checkpoint.hpp"
#include "pedtrack/tracker.hpp"
#include "fuzz_input.hpp"

namespace pedtrack::fuzz {

/// One input of the fuzz_checkpoint target (see the top); aborts on a finding.
inline int checkpoint_load(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  const std::string blob = data[0] % 2 == 0 ? rest : checkpoint::seal(rest);
  std::string saved;
  try {
    const Tracker t = Tracker::load_state(blob);
    saved = t.save_state();
  } catch (const InvalidArgument& e) {
    if (std::string_view(e.what()).rfind("checkpoint: ", 0) != 0) fuzz_fail(__FILE__, __LINE__);
    return 0;
  }
  Tracker again = Tracker::load_state(saved);  // a crash here: the saved state does not load
  if (again.save_state() != saved) fuzz_fail(__FILE__, __LINE__);
  RowMatrixXd boxes(2, 4);
  boxes << 10, 10, 30, 60, 100, 20, 125, 80;
  const VectorXd scores = VectorXd::Constant(2, 0.9);
  const RowMatrixXd none(0, 0);
  try {
    again.step(FrameView{boxes, scores, none, none, std::nullopt});
  } catch (const InvalidArgument&) {
    // a frame the restored state refuses (e.g. embeddings expected): refused, not a crash
  }
  return 0;
}

}  // namespace pedtrack::fuzz
