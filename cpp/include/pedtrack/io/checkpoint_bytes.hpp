#pragma once
// The byte layer of checkpoints (the format is described in pedtrack/io/checkpoint.hpp):
// little-endian fixed-width fields written by Writer and read back, checked, by Reader; the
// header (magic, version, body length) and trailer (FNV-1a hash) that seal a body and that
// open() checks; and the MultiTracker wrapper of one Tracker checkpoint per stream.

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "pedtrack/errors.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {
namespace checkpoint {

inline constexpr std::string_view kMagic{"PEDTRKCP", 8};
inline constexpr std::string_view kMultiMagic{"PEDTRKMT", 8};  ///< MultiTracker checkpoints
inline constexpr std::uint32_t kVersion = 2;
inline constexpr std::size_t kHeaderBytes = 8 + 4 + 8;  ///< magic, version, body length
inline constexpr std::size_t kTrailerBytes = 8;         ///< FNV-1a hash

/// FNV-1a, 64 bits (offset basis 14695981039346656037, prime 1099511628211): a corruption check,
/// not a cryptographic one.
inline std::uint64_t fnv1a(std::string_view bytes) noexcept {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

/// Appends little-endian fixed-width fields to a byte string.
class Writer {
 public:
  void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v) { put(v, 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void boolean(bool v) { u8(v ? 1 : 0); }
  void f64(double v) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    u64(bits);
  }
  void text(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    out_.append(s.data(), s.size());
  }
  /// The coefficients of a matrix of known shape, row by row.
  template <typename Derived>
  void fixed(const Eigen::DenseBase<Derived>& m) {
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c) f64(m(r, c));
  }
  void vector(const Eigen::RowVectorXd& v) {
    u64(static_cast<std::uint64_t>(v.size()));
    fixed(v);
  }
  void matrix(const RowMatrixXd& m) {
    u64(static_cast<std::uint64_t>(m.rows()));
    u64(static_cast<std::uint64_t>(m.cols()));
    fixed(m);
  }
  void doubles(const std::vector<double>& v) {
    u64(v.size());
    for (const double x : v) f64(x);
  }

  std::string& bytes() noexcept { return out_; }

 private:
  void put(std::uint64_t v, int n) {
    for (int k = 0; k < n; ++k) out_.push_back(static_cast<char>((v >> (8 * k)) & 0xffu));
  }
  std::string out_;
};

/// Reads what Writer writes; every read checks the bytes that remain and every failure throws
/// InvalidArgument "checkpoint: WHAT at byte OFFSET: PROBLEM".
class Reader {
 public:
  /// `base`: the byte offset of `data` in the whole checkpoint (for the messages).
  explicit Reader(std::string_view data, std::size_t base = 0) : data_(data), base_(base) {}

  std::size_t offset() const noexcept { return base_ + pos_; }
  std::size_t remaining() const noexcept { return data_.size() - pos_; }

  [[noreturn]] void fail(std::size_t at, std::string_view what, const std::string& problem) const {
    throw InvalidArgument(detail::concat("checkpoint: ", what, " at byte ", at, ": ", problem));
  }
  /// Throws "checkpoint: WHAT at byte AT: PROBLEM" unless `ok`.
  template <typename... Args>
  void require(bool ok, std::size_t at, std::string_view what, const Args&... problem) const {
    if (!ok) fail(at, what, detail::concat(problem...));
  }

  std::uint8_t u8(std::string_view what) {
    need(1, what);
    return static_cast<std::uint8_t>(data_[pos_++]);
  }
  std::uint32_t u32(std::string_view what) { return static_cast<std::uint32_t>(get(4, what)); }
  std::uint64_t u64(std::string_view what) { return get(8, what); }
  std::int32_t i32(std::string_view what) { return static_cast<std::int32_t>(u32(what)); }
  std::int64_t i64(std::string_view what) { return static_cast<std::int64_t>(u64(what)); }
  bool boolean(std::string_view what) {
    const std::size_t at = offset();
    const std::uint8_t v = u8(what);
    require(v <= 1, at, what, "expected a boolean (0 or 1), got ", int{v});
    return v == 1;
  }
  double f64(std::string_view what) {
    const std::uint64_t bits = u64(what);
    double v = 0.0;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  std::string text(std::string_view what) {
    const std::size_t at = offset();
    const std::uint32_t n = u32(what);
    require(n <= remaining(), at, what, "length ", n, " exceeds the ", remaining(),
            " bytes that remain");
    std::string s(data_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  /// A u64 count of items of at least `item_bytes` bytes each, checked against the bytes that
  /// remain (so that no allocation exceeds the blob).
  std::size_t count(std::string_view what, std::size_t item_bytes) {
    const std::size_t at = offset();
    const std::uint64_t n = u64(what);
    if (item_bytes > 0)
      require(n <= remaining() / item_bytes, at, what, "count ", n, " of ", item_bytes,
              "-byte items exceeds the ", remaining(), " bytes that remain");
    return static_cast<std::size_t>(n);
  }
  /// The coefficients of a matrix of known shape, row by row.
  template <typename Derived>
  void fixed(Eigen::DenseBase<Derived>& m, std::string_view what) {
    if (m.size() == 0) return;
    need(static_cast<std::size_t>(m.size()) * 8, what);
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c) m(r, c) = f64(what);
  }
  Eigen::RowVectorXd vector(std::string_view what) {
    Eigen::RowVectorXd v(static_cast<Eigen::Index>(count(what, 8)));
    fixed(v, what);
    return v;
  }
  RowMatrixXd matrix(std::string_view what) {
    const std::size_t at = offset();
    const std::uint64_t rows = u64(what);
    const std::uint64_t cols = u64(what);
    const std::uint64_t limit = remaining() / 8;
    // Each side at most 2^24, far above any gallery or embedding size: an empty matrix holds
    // no bytes, but Eigen still walks its rows (a fuzzed 2^31 x 0 gallery took seconds to scan;
    // tests/fuzz/regressions/checkpoint).
    constexpr std::uint64_t kMaxSide = std::uint64_t{1} << 24;
    require(rows <= kMaxSide && cols <= kMaxSide && (cols == 0 || rows <= limit / cols), at,
            what, "shape ", rows, " x ", cols, " exceeds the ", remaining(),
            " bytes that remain (or 2^24 rows or columns)");
    RowMatrixXd m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    fixed(m, what);
    return m;
  }
  std::vector<double> doubles(std::string_view what) {
    std::vector<double> v(count(what, 8));
    for (double& x : v) x = f64(what);
    return v;
  }

  /// Moves past n bytes (checked against the bytes that remain by the caller).
  void skip(std::size_t n) { pos_ += std::min(n, remaining()); }

  /// Throws unless every byte has been read.
  void expect_end(std::string_view what) const {
    require(remaining() == 0, offset(), what, remaining(), " bytes left over after the last field");
  }

 private:
  void need(std::size_t n, std::string_view what) const {
    if (remaining() < n)
      fail(offset(), what, detail::concat("truncated: needs ", n, " bytes, ", remaining(),
                                          " remain"));
  }
  std::uint64_t get(int n, std::string_view what) {
    need(static_cast<std::size_t>(n), what);
    std::uint64_t v = 0;
    for (int k = 0; k < n; ++k)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(data_[pos_ + k])) << (8 * k);
    pos_ += static_cast<std::size_t>(n);
    return v;
  }

  std::string_view data_;
  std::size_t base_;
  std::size_t pos_ = 0;
};

/// The bytes as text for a message: printable ASCII kept, anything else as \xNN.
inline std::string printable(std::string_view bytes) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (const char c : bytes) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f && c != '\\') {
      out += c;
    } else {
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 0xfu];
    }
  }
  return out;
}

// ---- Header and trailer ----------------------------------------------------------------------

/// Wraps a body in the header (of `magic`) and the trailer.
inline std::string seal(const std::string& body, std::string_view magic = kMagic) {
  Writer w;
  w.bytes().append(magic.data(), magic.size());
  w.u32(kVersion);
  w.u64(body.size());
  w.bytes() += body;
  w.u64(fnv1a(w.bytes()));
  return std::move(w.bytes());
}

/// The body of a sealed checkpoint after checking magic, version, length and hash. `kind` names
/// what `magic` is the checkpoint of, for the messages.
inline std::string_view open(std::string_view bytes, std::string_view magic = kMagic,
                             std::string_view kind = "Tracker") {
  Reader r(bytes);
  const std::string_view head = bytes.substr(0, std::min(bytes.size(), magic.size()));
  r.require(head == magic.substr(0, head.size()), 0, "magic", "not a pedtrack ", kind,
            " checkpoint: expected '", magic, "', got '", printable(head), "'");
  r.require(bytes.size() >= kHeaderBytes, 0, "header",
            "truncated: a checkpoint starts with a ", kHeaderBytes, "-byte header, got ",
            bytes.size(), " bytes");
  Reader h(bytes.substr(magic.size()), magic.size());
  const std::uint32_t version = h.u32("version");
  h.require(version == kVersion, magic.size(), "version", "expected format version ", kVersion,
            ", got ", version, " (this build reads version ", kVersion, " only)");
  const std::uint64_t length = h.u64("body length");
  const std::size_t present = bytes.size() - kHeaderBytes;
  h.require(present >= kTrailerBytes && length == present - kTrailerBytes, magic.size() + 4,
            "body length",
            "expected the header's body length ", length, " + ", kTrailerBytes,
            " hash bytes to follow the header, got ", present, " bytes (truncated or extended)");
  Reader t(bytes.substr(bytes.size() - kTrailerBytes), bytes.size() - kTrailerBytes);
  const std::uint64_t stored = t.u64("hash");
  const std::uint64_t computed = fnv1a(bytes.substr(0, bytes.size() - kTrailerBytes));
  t.require(stored == computed, bytes.size() - kTrailerBytes, "hash",
            "corrupt checkpoint: stored FNV-1a hash ", stored, ", computed ", computed);
  return bytes.substr(kHeaderBytes, static_cast<std::size_t>(length));
}

/// A MultiTracker checkpoint of the streams' Tracker checkpoints (format above).
inline std::string seal_streams(const std::vector<std::string>& streams) {
  Writer w;
  w.u64(streams.size());
  for (const std::string& s : streams) {
    w.u64(s.size());
    w.bytes() += s;
  }
  return seal(w.bytes(), kMultiMagic);
}

/// One stream's checkpoint inside a MultiTracker checkpoint.
struct StreamBytes {
  std::string_view bytes;
  std::size_t offset;  ///< where it starts in the whole checkpoint
};

/// The streams' Tracker checkpoints of a MultiTracker checkpoint, after checking its header,
/// hash, count and lengths (not the streams' own contents: Tracker::load_state does).
inline std::vector<StreamBytes> open_streams(std::string_view bytes) {
  const std::string_view magic = bytes.substr(0, std::min(bytes.size(), kMagic.size()));
  if (magic == kMagic)
    Reader(bytes).fail(0, "magic", detail::concat(
        "not a pedtrack MultiTracker checkpoint: expected '", kMultiMagic, "', got '", kMagic,
        "' (a Tracker checkpoint: Tracker.load_state reads it)"));
  const std::string_view body = open(bytes, kMultiMagic, "MultiTracker");
  Reader r(body, kHeaderBytes);
  std::size_t at = r.offset();
  const std::size_t n = r.count("stream count", 8 + kHeaderBytes + kTrailerBytes);
  r.require(n >= 1, at, "stream count", "must be >= 1, got 0");
  std::vector<StreamBytes> streams;
  streams.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::string name = "stream " + std::to_string(k) + " length";
    at = r.offset();
    const std::uint64_t length = r.u64(name);
    r.require(length <= r.remaining(), at, name, "length ", length, " exceeds the ",
              r.remaining(), " bytes that remain");
    const std::size_t begin = r.offset() - kHeaderBytes;
    streams.push_back({body.substr(begin, static_cast<std::size_t>(length)), r.offset()});
    r.skip(static_cast<std::size_t>(length));
  }
  r.expect_end("end of body");
  return streams;
}

}  // namespace checkpoint
}  // namespace pedtrack
