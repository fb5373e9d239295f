#pragma once
// A small JSON reader (RFC 8259) for configuration files such as camera calibrations: objects,
// arrays, numbers, strings (with the standard escapes; \u escapes outside ASCII are kept as
// UTF-8), true, false and null. Every value remembers the line it starts on, so a reader can
// name the file, the line and the field of a bad value. Errors throw ParseError(path, line, ...).
// Not a general-purpose library: no streaming, no duplicate-key policy beyond "first wins".

#include <charconv>
#include <cstddef>
#include <initializer_list>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "pedtrack/errors.hpp"

namespace pedtrack::detail {

/// One parsed JSON value.
struct JsonValue {
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };
  Kind kind = Kind::kNull;
  bool boolean = false;
  double number = 0.0;
  std::string string;
  std::vector<JsonValue> array;
  std::vector<std::pair<std::string, JsonValue>> object;  ///< in file order
  long line = 1;                                          ///< line the value starts on

  /// The member `key` of an object, or nullptr.
  const JsonValue* find(std::string_view key) const {
    for (const auto& [k, v] : object)
      if (k == key) return &v;
    return nullptr;
  }

  const char* kind_name() const {
    switch (kind) {
      case Kind::kNull: return "null";
      case Kind::kBool: return "a boolean";
      case Kind::kNumber: return "a number";
      case Kind::kString: return "a string";
      case Kind::kArray: return "an array";
      case Kind::kObject: return "an object";
    }
    return "?";
  }
};

class JsonParser {
 public:
  JsonParser(std::string_view text, std::string path) : text_(text), path_(std::move(path)) {}

  JsonValue parse() {
    JsonValue v = value(0);
    skip_space();
    if (pos_ != text_.size()) fail("unexpected text after the JSON value");
    return v;
  }

 private:
  static constexpr int kMaxDepth = 64;

  [[noreturn]] void fail(const std::string& what) const { throw ParseError(path_, line_, what); }

  void skip_space() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') ++line_;
      if (c != ' ' && c != '\t' && c != '\n' && c != '\r') break;
      ++pos_;
    }
  }

  char peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }

  void expect(char c) {
    skip_space();
    if (peek() != c) fail(concat("expected '", c, "'", found()));
    ++pos_;
  }

  std::string found() const {
    if (pos_ >= text_.size()) return ", got the end of the file";
    return concat(", got '", text_.substr(pos_, 1), "'");
  }

  JsonValue value(int depth) {
    if (depth > kMaxDepth) fail("JSON nested deeper than 64 levels");
    skip_space();
    JsonValue v;
    v.line = line_;
    const char c = peek();
    if (c == '{') {
      v.kind = JsonValue::Kind::kObject;
      ++pos_;
      skip_space();
      if (peek() == '}') { ++pos_; return v; }
      while (true) {
        skip_space();
        if (peek() != '"') fail(std::string("expected a member name in quotes") + found());
        std::string key = string_literal();
        expect(':');
        JsonValue member = value(depth + 1);
        if (v.find(key) == nullptr) v.object.emplace_back(std::move(key), std::move(member));
        skip_space();
        if (peek() == ',') { ++pos_; continue; }
        if (peek() == '}') { ++pos_; return v; }
        fail(std::string("expected ',' or '}' in an object") + found());
      }
    }
    if (c == '[') {
      v.kind = JsonValue::Kind::kArray;
      ++pos_;
      skip_space();
      if (peek() == ']') { ++pos_; return v; }
      while (true) {
        v.array.push_back(value(depth + 1));
        skip_space();
        if (peek() == ',') { ++pos_; continue; }
        if (peek() == ']') { ++pos_; return v; }
        fail(std::string("expected ',' or ']' in an array") + found());
      }
    }
    if (c == '"') {
      v.kind = JsonValue::Kind::kString;
      v.string = string_literal();
      return v;
    }
    for (const auto& [word, kind, flag] :
         {std::tuple{"true", JsonValue::Kind::kBool, true},
          std::tuple{"false", JsonValue::Kind::kBool, false},
          std::tuple{"null", JsonValue::Kind::kNull, false}}) {
      const std::string_view w(word);
      if (text_.substr(pos_, w.size()) == w) {
        pos_ += w.size();
        v.kind = kind;
        v.boolean = flag;
        return v;
      }
    }
    if (c == '-' || (c >= '0' && c <= '9')) {
      std::size_t end = pos_;
      while (end < text_.size() && std::string_view("+-0123456789.eE").find(text_[end]) !=
                                       std::string_view::npos)
        ++end;
      const std::string_view token = text_.substr(pos_, end - pos_);
      double number = 0.0;
      const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), number);
      if (ec != std::errc() || ptr != token.data() + token.size())
        fail(concat("'", token, "' is not a number"));
      pos_ = end;
      v.kind = JsonValue::Kind::kNumber;
      v.number = number;
      return v;
    }
    fail(std::string("expected a JSON value") + found());
  }

  std::string string_literal() {
    ++pos_;  // opening quote
    std::string out;
    while (true) {
      if (pos_ >= text_.size()) fail("unterminated string");
      const char c = text_[pos_++];
      if (c == '"') return out;
      if (c == '\n') fail("unterminated string (a newline inside it)");
      if (c != '\\') { out += c; continue; }
      if (pos_ >= text_.size()) fail("unterminated string");
      const char e = text_[pos_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          if (pos_ + 4 > text_.size()) fail("incomplete \\u escape");
          unsigned code = 0;
          const auto [ptr, ec] = std::from_chars(text_.data() + pos_, text_.data() + pos_ + 4,
                                                 code, 16);
          if (ec != std::errc() || ptr != text_.data() + pos_ + 4) fail("bad \\u escape");
          pos_ += 4;
          if (code < 0x80) {
            out += static_cast<char>(code);
          } else if (code < 0x800) {
            out += static_cast<char>(0xC0 | (code >> 6));
            out += static_cast<char>(0x80 | (code & 0x3F));
          } else {
            out += static_cast<char>(0xE0 | (code >> 12));
            out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (code & 0x3F));
          }
          break;
        }
        default: fail(concat("unknown escape '\\", std::string(1, e), "'"));
      }
    }
  }

  std::string_view text_;
  std::string path_;
  std::size_t pos_ = 0;
  long line_ = 1;
};

/// Parses JSON text; `path` names it in error messages.
inline JsonValue parse_json(std::string_view text, const std::string& path) {
  return JsonParser(text, path).parse();
}

}  // namespace pedtrack::detail
