// libFuzzer entry of pedtrack::fuzz::tracker_step: fuzz_tracker_step.hpp says what it does.
#include <cstddef>
#include <cstdint>

#include "fuzz_tracker_step.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pedtrack::fuzz::tracker_step(data, size);
}
