#pragma once
// Error handling for pedtrack.
//
// Two tiers (see STYLE.md):
//  * PEDTRACK_CHECK(cond, message): always on, at the public boundary (dimensions, finite values,
//    probabilities in range, frame order). Throws pedtrack::InvalidArgument.
//  * PEDTRACK_ASSERT(cond): internal invariants, compiled out unless PEDTRACK_DEBUG or !NDEBUG.
//
// Every exception derives from a std exception so pybind11 maps it without extra code:
// InvalidArgument and ParseError (std::invalid_argument) -> ValueError; IoError
// (std::runtime_error) -> RuntimeError, registered by the bindings as OSError.
// The library never prints and never aborts.

#include <cassert>
#include <charconv>
#include <type_traits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace pedtrack {

/// A caller passed a value the library cannot accept (shape, range, NaN, order).
class InvalidArgument : public std::invalid_argument {
 public:
  explicit InvalidArgument(const std::string& what) : std::invalid_argument(what) {}
};

/// A file could not be parsed; the message names the file, the line and the field.
class ParseError : public std::invalid_argument {
 public:
  ParseError(std::string path, long line, const std::string& what)
      : std::invalid_argument(path + ":" + std::to_string(line) + ": " + what),
        path_(std::move(path)),
        line_(line) {}
  const std::string& path() const noexcept { return path_; }
  long line() const noexcept { return line_; }

 private:
  std::string path_;
  long line_;
};

/// A file could not be opened, read or written.
class IoError : public std::runtime_error {
 public:
  explicit IoError(const std::string& what) : std::runtime_error(what) {}
};

namespace detail {

/// Shortest text that reads back to the same double (1.5 -> "1.5", 0.1 -> "0.1", nan, inf).
inline std::string format_double(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

template <typename T>
void append(std::ostringstream& out, const T& value) {
  if constexpr (std::is_floating_point_v<T>) {
    out << format_double(static_cast<double>(value));
  } else {
    out << value;
  }
}

/// Streams all arguments into one string: concat("p_detect must be in (0, 1], got ", 1.5).
/// Doubles use their shortest round-trip form so messages show exactly the value passed.
template <typename... Args>
std::string concat(const Args&... args) {
  std::ostringstream out;
  (append(out, args), ...);
  return out.str();
}

}  // namespace detail
}  // namespace pedtrack

/// Always-on boundary check. `...` is streamed into the message.
#define PEDTRACK_CHECK(cond, ...)                                               \
  do {                                                                          \
    if (!(cond)) throw ::pedtrack::InvalidArgument(::pedtrack::detail::concat(__VA_ARGS__)); \
  } while (false)

/// Debug-only internal invariant.
#if defined(PEDTRACK_DEBUG) || !defined(NDEBUG)
#define PEDTRACK_ASSERT(cond) assert(cond)
#else
#define PEDTRACK_ASSERT(cond) ((void)0)
#endif
