// libFuzzer entry of pedtrack::fuzz::checkpoint_load: fuzz_checkpoint.hpp says what it feeds and
// checks.
#include <cstddef>
#include <cstdint>

#include "fuzz_checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pedtrack::fuzz::checkpoint_load(data, size);
}
