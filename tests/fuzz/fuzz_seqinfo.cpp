// libFuzzer entry of pedtrack::fuzz::seqinfo: fuzz_seqinfo.hpp says what it feeds and checks.
#include <cstddef>
#include <cstdint>

#include "fuzz_seqinfo.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pedtrack::fuzz::seqinfo(data, size);
}
