// libFuzzer target: pedtrack::io::parse_seqinfo on arbitrary text. It either throws ParseError
// or IoError or returns a SequenceInfo that keeps the documented rules (frame rate finite and
// > 0, lengths and sizes >= 1, no empty text field); anything else aborts.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "pedtrack/io/mot.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const auto info = pedtrack::io::parse_seqinfo(in, "seqinfo.ini");
    if (!(std::isfinite(info.frame_rate) && info.frame_rate > 0.0 && info.seq_length >= 1 &&
          info.im_width >= 1 && info.im_height >= 1 && !info.name.empty() &&
          !info.im_dir.empty() && !info.im_ext.empty()))
      std::abort();
  } catch (const pedtrack::ParseError& e) {
    if (std::string(e.what()).rfind("seqinfo.ini:", 0) != 0) std::abort();  // names the file
  } catch (const pedtrack::IoError&) {
  }
  return 0;
}
