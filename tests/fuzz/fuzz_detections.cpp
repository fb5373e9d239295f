// libFuzzer entry of pedtrack::fuzz::detections: fuzz_detections.hpp says what it feeds and checks.
#include <cstddef>
#include <cstdint>

#include "fuzz_detections.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pedtrack::fuzz::detections(data, size);
}
