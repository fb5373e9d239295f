#pragma once
// libFuzzer target: pedtrack::io::parse_seqinfo on arbitrary text. It either throws ParseError
// or IoError or returns a SequenceInfo that keeps the documented rules (frame rate finite and
// > 0, lengths and sizes >= 1, no empty text field); anything else aborts.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "pedtrack/io/mot.hpp"
#include "fuzz_input.hpp"

namespace pedtrack::fuzz {

/// One input of the fuzz_seqinfo target (see the top); aborts on a finding.
inline int seqinfo(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const auto info = pedtrack::io::parse_seqinfo(in, "seqinfo.ini");
    if (!(std::isfinite(info.frame_rate) && info.frame_rate > 0.0 && info.seq_length >= 1 &&
          info.im_width >= 1 && info.im_height >= 1 && !info.name.empty() &&
          !info.im_dir.empty() && !info.im_ext.empty()))
      fuzz_fail(__FILE__, __LINE__);
  } catch (const pedtrack::ParseError& e) {
    // the message names the file
    if (std::string(e.what()).rfind("seqinfo.ini:", 0) != 0) fuzz_fail(__FILE__, __LINE__);
  } catch (const pedtrack::IoError&) {
  }
  return 0;
}

}  // namespace pedtrack::fuzz
