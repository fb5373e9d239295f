#pragma once
// Per-frame scratch arrays that keep their storage between frames: filled by a plain loop
// instead of a call of vector::assign (GCC 12 keeps _M_fill_assign out of line).

#include <algorithm>
#include <cstddef>
#include <vector>

namespace pedtrack {

namespace detail {

/// The first n entries of a scratch array set to `value`, for arrays read by index below n only
/// (never by size()): the array never shrinks, so a frame smaller than an earlier one
/// reallocates nothing, and the fill is a plain loop instead of a call of vector::assign.
template <typename T>
void fill_scratch(std::vector<T>& v, std::size_t n, T value) {
  if (v.size() < n) v.resize(n);
  std::fill(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n), value);
}

/// v = n copies of `value` (its size n): vector::assign without its call (GCC 12 keeps
/// _M_fill_assign out of line; about 60 instructions a call on a MOT15 frame's small vectors).
/// The storage is reused; only growing past the size calls resize's out-of-line append.
template <typename T>
void resize_fill(std::vector<T>& v, std::size_t n, T value) {
  v.resize(n);
  std::fill(v.begin(), v.end(), value);
}

}  // namespace detail

}  // namespace pedtrack
