// libFuzzer entry of pedtrack::fuzz::config: fuzz_config.hpp says what it feeds and checks.
#include <cstddef>
#include <cstdint>

#include "fuzz_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pedtrack::fuzz::config(data, size);
}
