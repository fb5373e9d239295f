#pragma once
// Pieces shared by the learned maps over an unbounded grid of the plane
// (pedtrack/learning/detection_map.hpp, pedtrack/learning/clutter_map.hpp): the key of a grid index
// pair, the lazy forgetting factor, and the keys of a map in ascending order (what their
// checkpoints write, pedtrack/io/checkpoint.hpp).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace pedtrack::detail {

/// One 64-bit key of grid index (a, b): two 32-bit halves, so indices beyond +-2^31 cell sides
/// wrap, far outside any image or scene.
inline std::uint64_t grid_key(std::int64_t a, std::int64_t b) noexcept {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint64_t>(static_cast<std::uint32_t>(b));
}

/// gamma^(now - since): what a count stored at frame `since` has been forgotten by at frame
/// `now` (scaling a stored count by it when it is read or updated equals scaling every count
/// every frame).
inline double forgetting(double gamma, std::int64_t now, std::int64_t since) {
  return std::pow(gamma, static_cast<double>(now - since));
}

/// The keys of `map` in ascending order.
template <typename Value>
std::vector<std::uint64_t> sorted_keys(const std::unordered_map<std::uint64_t, Value>& map) {
  std::vector<std::uint64_t> keys;
  keys.reserve(map.size());
  for (const auto& entry : map) keys.push_back(entry.first);
  std::sort(keys.begin(), keys.end());
  return keys;
}

}  // namespace pedtrack::detail
