#pragma once
// Decoding of fuzz bytes into values: integers, doubles (raw bit patterns, so NaN, infinities,
// subnormals and huge values come up, or small decimals and the edge values of the validation),
// and choices. Past the end every read gives zero.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

namespace pedtrack::fuzz {

/// A finding: the oracle at file:line does not hold. Aborts, so libFuzzer saves the input (and
/// a GoogleTest replaying it dies with the location).
[[noreturn]] inline void fuzz_fail(const char* file, int line) {
  std::fprintf(stderr, "fuzz oracle failed at %s:%d\n", file, line);
  std::abort();
}

class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool empty() const noexcept { return pos_ >= size_; }

  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }

  /// An integer in [0, n).
  std::size_t below(std::size_t n) {
    if (n <= 1) return 0;
    std::size_t v = byte();
    if (n > 256) v = v << 8 | byte();
    return v % n;
  }

  /// A double: a raw 8-byte pattern, an edge value, or a small decimal (k / 8, |k| < 2^15).
  double number() {
    switch (byte() % 4) {
      case 0: {
        std::uint64_t bits = 0;
        for (int i = 0; i < 8; ++i) bits = bits << 8 | byte();
        double v;
        std::memcpy(&v, &bits, sizeof v);
        return v;
      }
      case 1: {
        static constexpr double kEdges[] = {
            0.0, -0.0, 1.0, -1.0, 0.5, 1e-300, 1e300, 1e156, 1e6, 5e5, 2147483648.0,
            std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
            std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::max(),
            std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::epsilon()};
        return kEdges[below(sizeof kEdges / sizeof kEdges[0])];
      }
      default: {
        const auto k = static_cast<std::int16_t>(byte() << 8 | byte());
        return k / 8.0;
      }
    }
  }

  /// The rest of the bytes as text.
  std::string rest() {
    std::string out(reinterpret_cast<const char*>(data_ + std::min(pos_, size_)),
                    size_ - std::min(pos_, size_));
    pos_ = size_;
    return out;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace pedtrack::fuzz
