#pragma once
// Comma-separated text: the tokenizer and field parsers under pedtrack/io's readers.
//
// Accepted layout: fields separated by commas, spaces and tabs around a field ignored, LF or CRLF
// line endings, an optional UTF-8 byte order mark, an optional header as the first line (a line
// none of whose fields is a number), and empty lines only at the end. A reader may also allow
// comment lines (first non-blank character the comment character, e.g. '#') anywhere; the header
// is then the first line that is not a comment. Numbers are read locale-free (std::from_chars
// where the standard library has it). Every rejected value raises ParseError naming the file, the
// line, the field's position and name, and the text found (an excerpt: see excerpt()).
//
// A header must look like one: text without control bytes or malformed UTF-8, not opening with
// '{' or '[' (JSON), and, in a file with no data line after it, with one of the field counts a
// data line may have. Anything else that is neither a header nor a data line (a one-line JSON
// object, a binary file, a single word) raises ParseError "line <n> is not a header and not a
// <row>: '<text>'" rather than reading as an empty file.

#include <algorithm>
#include <cctype>
#include <charconv>
#include <clocale>
#include <cmath>
#include <istream>
#include <limits>
#include <locale>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "pedtrack/errors.hpp"

namespace pedtrack::detail {

/// `s` without leading and trailing spaces, tabs and carriage returns.
inline std::string_view trim(std::string_view s) {
  constexpr std::string_view blanks = " \t\r";
  const auto first = s.find_first_not_of(blanks);
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(blanks);
  return s.substr(first, last - first + 1);
}

/// The most characters of input text an error message quotes.
inline constexpr std::size_t kMaxQuoted = 64;

/// Input text for an error message: at most kMaxQuoted bytes of `text`, then "... (N more)" for
/// the N bytes left out, so a huge field never becomes a huge message. Control bytes and DEL are
/// written as \xNN to keep the message on one line.
inline std::string excerpt(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  const auto shown = std::min(text.size(), kMaxQuoted);
  std::string out;
  out.reserve(shown + 24);
  for (std::size_t i = 0; i < shown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7F) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xF];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (shown < text.size()) out += "... (" + std::to_string(text.size() - shown) + " more)";
  return out;
}

/// Splits `line` at commas into trimmed fields (an empty line gives one empty field).
inline void split_fields(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma == std::string_view::npos
                                                 ? std::string_view::npos
                                                 : comma - start)));
    if (comma == std::string_view::npos) return;
    start = comma + 1;
  }
}

/// Reads the whole of `text` as a double ("1", "-2.5", "1e3", "+4", "nan", "inf"). False when
/// `text` is empty, has anything after the number, or overflows a double.
inline bool parse_number(std::string_view text, double& value) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty() || text.front() == '+') return false;
#if defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  return result.ec == std::errc() && result.ptr == end;
#else
  // Fallback for standard libraries without floating-point from_chars: a stream imbued with the
  // classic locale, so the program's locale never changes how numbers read.
  std::istringstream in{std::string(text)};
  in.imbue(std::locale::classic());
  in >> value;
  return !in.fail() && in.peek() == std::char_traits<char>::eof();
#endif
}

/// The fields of one data line, with the file name and line number for error messages.
class FieldReader {
 public:
  FieldReader(const std::string& path, long line, const std::vector<std::string_view>& fields)
      : path_(path), line_(line), fields_(fields) {}

  std::size_t size() const { return fields_.size(); }

  /// Throws ParseError: "field <index + 1> (<name>) must be <requirement>, got '<text>'".
  [[noreturn]] void fail(std::size_t index, const char* name,
                         const std::string& requirement) const {
    throw ParseError(path_, line_,
                     concat("field ", index + 1, " (", name, ") must be ", requirement, ", got '",
                            excerpt(fields_[index]), "'"));
  }

  double finite(std::size_t index, const char* name) const {
    double value = 0.0;
    if (!parse_number(fields_[index], value) || !std::isfinite(value))
      fail(index, name, "a finite number");
    return value;
  }

  double non_negative(std::size_t index, const char* name) const {
    double value = 0.0;
    if (!parse_number(fields_[index], value) || !std::isfinite(value) || value < 0.0)
      fail(index, name, "a finite number >= 0");
    return value;
  }

  /// A finite number in [lo, hi]; `requirement` is the text of the rule ("a number in [0, 1]").
  double in_range(std::size_t index, const char* name, double lo, double hi,
                  const char* requirement) const {
    double value = 0.0;
    if (!parse_number(fields_[index], value) || !(value >= lo && value <= hi))
      fail(index, name, requirement);
    return value;
  }

  /// An integral value (written "3", "3.0" or "3e0") in [lo, hi] that fits an int. An integer
  /// that breaks only the int range (a frame 2^31 against "an integer >= 1") is told the range
  /// it breaks, [lo, 2147483647], rather than a rule it keeps.
  int integer(std::size_t index, const char* name, long lo, long hi,
              const std::string& requirement) const {
    double value = 0.0;
    const bool integral =
        parse_number(fields_[index], value) && std::isfinite(value) && std::floor(value) == value;
    if (integral && ((value > static_cast<double>(hi) && hi >= std::numeric_limits<int>::max()) ||
                     (value < static_cast<double>(lo) && lo <= std::numeric_limits<int>::min())))
      fail(index, name, int_range_rule(lo, hi));
    if (!integral || value < static_cast<double>(lo) || value > static_cast<double>(hi))
      fail(index, name, requirement);
    return static_cast<int>(value);
  }

  /// "an integer in [lo, hi]" with the bounds clamped to the int range.
  static std::string int_range_rule(long lo, long hi) {
    const long min = std::numeric_limits<int>::min(), max = std::numeric_limits<int>::max();
    return concat("an integer in [", std::max(lo, min), ", ", std::min(hi, max), "]");
  }

  int any_integer(std::size_t index, const char* name) const {
    return integer(index, name, std::numeric_limits<int>::min(), std::numeric_limits<int>::max(),
                   "an integer");
  }

  int integer_at_least(std::size_t index, const char* name, int lo) const {
    return integer(index, name, lo, std::numeric_limits<int>::max(),
                   concat("an integer >= ", lo));
  }

 private:
  const std::string& path_;
  long line_;
  const std::vector<std::string_view>& fields_;
};

/// Checks that a data line has one of the `allowed` field counts and the same count as the
/// first data line (`first_count`/`first_line` are 0 until that line is seen, then set by this).
inline void check_field_count(const std::string& path, long line, std::size_t count,
                              std::initializer_list<std::size_t> allowed, std::size_t& first_count,
                              long& first_line) {
  if (first_count == 0) {
    bool ok = false;
    std::ostringstream text;
    std::size_t i = 0;
    for (const auto n : allowed) {
      ok = ok || n == count;
      text << (i == 0 ? "" : (i + 1 == allowed.size() ? " or " : ", ")) << n;
      ++i;
    }
    if (!ok) throw ParseError(path, line, concat("expected ", text.str(), " fields, got ", count));
    first_count = count;
    first_line = line;
  } else if (count != first_count) {
    throw ParseError(path, line,
                     concat("expected ", first_count, " fields as on line ", first_line, ", got ",
                            count));
  }
}

/// True when the line is a header: it starts with neither a digit nor a sign nor a point, and
/// none of its fields is a number ("frame, id, bb_left, ..."). A mangled data line such as
/// "1;-1;5" is therefore data, and raises an error rather than being skipped.
inline bool is_header(std::string_view line, const std::vector<std::string_view>& fields) {
  const auto text = trim(line);
  if (text.empty() || std::isdigit(static_cast<unsigned char>(text.front())) ||
      text.front() == '+' || text.front() == '-' || text.front() == '.')
    return false;
  double value = 0.0;
  for (const auto f : fields)
    if (parse_number(f, value)) return false;
  return true;
}

/// True when `text` is printable text: no control byte but tab, no DEL, well-formed UTF-8 lead
/// and continuation bytes (overlong forms are not checked: this tells text from binary data).
inline bool is_text(std::string_view text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      if ((c < 0x20 && c != '\t' && c != '\r') || c == 0x7F) return false;
      continue;
    }
    const std::size_t extra = c >= 0xC2 && c <= 0xDF ? 1 : c >= 0xE0 && c <= 0xEF ? 2
                              : c >= 0xF0 && c <= 0xF4 ? 3 : 0;
    if (extra == 0 || i + extra >= text.size()) return false;
    for (std::size_t k = 1; k <= extra; ++k)
      if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) return false;
    i += extra;
  }
  return true;
}

/// True when a line that is_header() takes for a header also looks like one (see the top).
inline bool looks_like_header(std::string_view line) {
  const auto text = trim(line);
  return !text.empty() && text.front() != '{' && text.front() != '[' && is_text(text);
}

/// What a reader expects of its data lines, for telling a header from garbage.
struct RowKind {
  const char* name = "data row";       ///< "detection row", for messages
  std::vector<std::size_t> counts{};   ///< field counts a data line may have (empty: any)
};

/// The data lines of comma-separated text one at a time (see the layout at the top): the pull
/// form of for_each_csv_row, for readers that stream a file. `path` names the input in error
/// messages; `comment`, unless '\0', is the character that starts a comment line; `kind` names
/// the data lines and their field counts. The stream must outlive the reader.
class CsvRows {
 public:
  CsvRows(std::istream& in, std::string path, char comment = '\0', RowKind kind = RowKind{})
      : in_(in), path_(std::move(path)), comment_(comment), kind_(std::move(kind)) {}

  /// Reads the next data line: true with line() and fields() set, false at the end of the
  /// text (after the end-of-text checks). Throws ParseError or IoError.
  bool next() {
    while (std::getline(in_, text_)) {
      ++number_;
      std::string_view line(text_);
      if (number_ == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
      const auto content = trim(line);
      if (content.empty()) {
        if (first_empty_ == 0) first_empty_ = number_;
        continue;
      }
      if (comment_ != '\0' && content.front() == comment_) continue;
      if (first_empty_ != 0)
        throw ParseError(path_, first_empty_,
                         "empty line before more data (only trailing empty lines are allowed)");
      split_fields(line, fields_);
      const bool header = first_content_ && is_header(line, fields_);
      first_content_ = false;
      if (header) {
        if (!looks_like_header(line)) throw not_a_header(number_, line);
        header_line_ = number_;
        header_count_ = fields_.size();
        header_text_ = std::string(line);
        continue;
      }
      any_row_ = true;
      return true;
    }
    if (in_.bad()) throw IoError("error while reading '" + path_ + "'");
    // A lone "header" is only one when it has the fields of a data line; rows confirm it
    // otherwise.
    if (header_line_ != 0 && !any_row_ && !kind_.counts.empty() &&
        std::find(kind_.counts.begin(), kind_.counts.end(), header_count_) == kind_.counts.end())
      throw not_a_header(header_line_, header_text_);
    fields_.clear();
    return false;
  }

  /// The number of the line next() returned (lines count from 1).
  long line() const noexcept { return number_; }
  /// Its trimmed fields (views into the line, valid until the next call of next()).
  const std::vector<std::string_view>& fields() const noexcept { return fields_; }
  const std::string& path() const noexcept { return path_; }

 private:
  ParseError not_a_header(long at, std::string_view line) const {
    return ParseError(path_, at,
                      concat("line ", at, " is not a header and not a ", kind_.name, ": '",
                             excerpt(trim(line)), "'"));
  }

  std::istream& in_;
  std::string path_;
  char comment_;
  RowKind kind_;
  std::string text_;
  std::vector<std::string_view> fields_;
  long number_ = 0;
  long first_empty_ = 0;       // the first empty line after the last data line, 0 if none
  bool first_content_ = true;  // no header or data line seen yet
  bool any_row_ = false;
  long header_line_ = 0;
  std::size_t header_count_ = 0;
  std::string header_text_;
};

/// Calls on_row(line_number, fields) for every data line of comma-separated `in` (see the
/// layout at the top). `path` names the input in error messages. `comment`, unless '\0', is the
/// character that starts a comment line. `kind` names the data lines and their field counts.
template <typename OnRow>
void for_each_csv_row(std::istream& in, const std::string& path, OnRow&& on_row,
                      char comment = '\0', const RowKind& kind = RowKind{}) {
  CsvRows rows(in, path, comment, kind);
  while (rows.next()) on_row(rows.line(), rows.fields());
}

}  // namespace pedtrack::detail
