// The text form of Bottles: Bottle::toString() and Bottle::fromString() [yarp os/impl/
// BottleImpl.cpp smartAdd/fromString, Storable.cpp toStringNested/fromStringNested].
#include <charconv>
#include <cmath>
#include <limits>
#include <string>
#include <system_error>

#include "byte_io.hpp"
#include "icv/hw/yarp/bottle.hpp"

namespace icv::hw::yarp {

namespace {

bool is_alpha(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// YARP quotes a string unless it is letters, '_' and (after the first) digits, '.' and '-'.
bool needs_quotes(const std::string& s) {
  if (s.empty() || s == "true" || s == "false") return true;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (is_alpha(c) || c == '_') continue;
    if ((is_digit(c) || c == '.' || c == '-') && i > 0) continue;
    return true;
  }
  return false;
}

void append_string(std::string& out, const std::string& s) {
  if (!needs_quotes(s)) {
    out += s;
    return;
  }
  out += '"';
  for (const char c : s) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\0') {
      out += "\\0";
    } else {
      if (c == '\\' || c == '"') out += '\\';
      out += c;
    }
  }
  out += '"';
}

// fp_to_string: "%.21g" (DECIMAL_DIG), then ".0" when the text would read back as an integer.
std::string float_text(double v, bool is_float32, const TextOptions& options) {
  std::string s;
  if (options.floats == TextOptions::Floats::yarp) {
    s = detail::format_general(v, 21);
  } else {
    s = is_float32 ? detail::format_shortest(static_cast<float>(v)) : detail::format_shortest(v);
  }
  if (s.find('.') == std::string::npos && s.find('e') == std::string::npos && s != "inf" && s != "-inf" &&
      s != "nan") {
    s += ".0";
  }
  return s;
}

void append_vocab(std::string& out, std::uint64_t code) {
  if (code == 0) {
    out += "false";
  } else if (code == '1') {
    out += "true";
  } else {
    out += '[';
    out += vocab_text(code);
    out += ']';
  }
}

void append_items(std::string& out, const Bottle& b, const TextOptions& o);

void append_value(std::string& out, const Value& v, const TextOptions& o) {
  switch (v.type()) {
    case Type::int8:
    case Type::int16:
    case Type::int32:
    case Type::int64:
      out += std::to_string(v.to_integer());
      break;
    case Type::float32:
      out += float_text(v.as_float32(), true, o);
      break;
    case Type::float64:
      out += float_text(v.as_float64(), false, o);
      break;
    case Type::vocab32:
      append_vocab(out, v.as_vocab32());
      break;
    case Type::vocab64:
      append_vocab(out, v.as_vocab64());
      break;
    case Type::string:
      append_string(out, v.as_string());
      break;
    case Type::blob: {
      out += '{';
      bool first = true;
      for (const std::uint8_t byte : v.as_blob()) {
        if (!first) out += ' ';
        first = false;
        out += std::to_string(byte);
      }
      out += '}';
      break;
    }
    case Type::list:
      out += '(';
      append_items(out, v.as_list(), o);
      out += ')';
      break;
    case Type::dict: {
      out += '(';
      bool first = true;
      for (const auto& e : v.as_dict().entries) {
        if (!first) out += ' ';
        first = false;
        out += '(';
        append_string(out, e.key);
        out += ' ';
        append_value(out, e.value, o);
        out += ')';
      }
      out += ')';
      break;
    }
  }
}

void append_items(std::string& out, const Bottle& b, const TextOptions& o) {
  bool first = true;
  for (const Value& v : b) {
    if (!first) out += ' ';
    first = false;
    append_value(out, v, o);
  }
}

// ---- parsing ----

bool is_separator(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == ','; }

char unescape(char c) {
  if (c == 'n') return '\n';
  if (c == 'r') return '\r';
  if (c == '0') return '\0';
  return c;
}

// A bare word as smartAdd types it; nullopt-like false when it is not a number.
bool parse_number(std::string_view w, Value& out) {
  if (w == "inf" || w == "-inf" || w == "nan") {
    out = Value::float64(w == "nan" ? std::numeric_limits<double>::quiet_NaN()
                                    : (w[0] == '-' ? -1.0 : 1.0) * std::numeric_limits<double>::infinity());
    return true;
  }
  std::string_view body = w;
  if (!body.empty() && body[0] == '+') body.remove_prefix(1);
  if (body.empty()) return false;
  const bool negative = body[0] == '-';
  std::string_view digits = negative ? body.substr(1) : body;
  if (digits.size() > 2 && digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X')) {
    // YARP reads at most 32-bit hexadecimals as numbers.
    digits.remove_prefix(2);
    std::uint64_t x = 0;
    const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), x, 16);
    if (digits.size() > 8 || r.ec != std::errc() || r.ptr != digits.data() + digits.size()) return false;
    const std::int64_t v = negative ? -static_cast<std::int64_t>(x) : static_cast<std::int64_t>(x);
    out = v >= std::numeric_limits<std::int32_t>::min() && v <= std::numeric_limits<std::int32_t>::max()
              ? Value::int32(static_cast<std::int32_t>(v))
              : Value::int64(v);
    return true;
  }
  for (const char c : body) {
    if (!is_digit(c) && c != '.' && c != 'e' && c != 'E' && c != '+' && c != '-') return false;
  }
  const char* end = body.data() + body.size();
  if (body.find_first_of(".eE") == std::string_view::npos) {
    std::int64_t v = 0;
    const auto r = std::from_chars(body.data(), end, v);
    if (r.ptr == end && r.ec == std::errc()) {
      out = v >= std::numeric_limits<std::int32_t>::min() && v <= std::numeric_limits<std::int32_t>::max()
                ? Value::int32(static_cast<std::int32_t>(v))
                : Value::int64(v);
      return true;
    }
    if (r.ptr != end) return false;  // out of int64 range falls through to a float64
  }
  double d = 0.0;
  const auto r = std::from_chars(body.data(), end, d);
  if (r.ptr != end || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) return false;
  if (r.ec == std::errc::result_out_of_range) {
    // from_chars leaves d alone; strtod would give +-inf for a large exponent, +-0 for a small one.
    const std::size_t e = body.find_first_of("eE");
    const bool tiny = e != std::string_view::npos && e + 1 < body.size() && body[e + 1] == '-';
    d = std::copysign(tiny ? 0.0 : std::numeric_limits<double>::infinity(), negative ? -1.0 : 1.0);
  }
  out = Value::float64(d);
  return true;
}

class TextParser {
 public:
  TextParser(std::string_view text, const Limits& limits) : s_(text), limits_(limits) {}

  Bottle items(std::size_t depth, bool nested) {
    if (depth > limits_.max_depth) fail("lists nested deeper than " + std::to_string(limits_.max_depth));
    Bottle out;
    for (;;) {
      while (pos_ < s_.size() && is_separator(s_[pos_])) ++pos_;
      if (pos_ == s_.size()) {
        if (nested) fail("'(' without ')'");
        return out;
      }
      const char c = s_[pos_];
      if (c == ')') {
        if (!nested) fail("')' without '('");
        ++pos_;
        return out;
      }
      if (out.size() >= limits_.max_list_items) {
        fail("list over " + std::to_string(limits_.max_list_items) + " items");
      }
      if (c == '(') {
        ++pos_;
        out.push_back(Value::list(items(depth + 1, true)));
      } else {
        out.push_back(atom());
      }
    }
  }

 private:
  [[noreturn]] void fail(const std::string& why) const {
    throw ProtocolError("YARP text: " + why + " (at character " + std::to_string(pos_) + ")");
  }

  Value atom() {
    const char c = s_[pos_];
    if (c == '"') return Value::string(quoted());
    if (c == '[') return vocab();
    if (c == '{') return blob();
    std::string word = bare();
    if (word == "null") return Value::vocab32("null");
    if (word == "true") return Value::vocab32_code('1');
    if (word == "false") return Value::vocab32_code(0);
    Value number;
    if (parse_number(word, number)) return number;
    return Value::string(std::move(word));
  }

  void check_string(const std::string& s) const {
    if (s.size() > limits_.max_string) fail("string over " + std::to_string(limits_.max_string) + " bytes");
  }

  std::string quoted() {
    ++pos_;
    std::string out;
    for (;;) {
      if (pos_ == s_.size()) fail("'\"' without its closing quote");
      const char c = s_[pos_++];
      if (c == '"') break;
      if (c == '\\') {
        if (pos_ == s_.size()) fail("'\\' at the end of the text");
        out += unescape(s_[pos_++]);
      } else {
        out += c;
      }
      check_string(out);
    }
    return out;
  }

  // A word ends at a separator or a bracket; a backslash escapes the next character.
  std::string bare() {
    std::string out;
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (is_separator(c) || c == '(' || c == ')') break;
      ++pos_;
      if (c == '\\' && pos_ < s_.size()) {
        out += unescape(s_[pos_++]);
      } else {
        out += c;
      }
      check_string(out);
    }
    return out;
  }

  Value vocab() {
    const std::size_t close = s_.find(']', pos_);
    if (close == std::string_view::npos) fail("'[' without ']'");
    const std::string_view text = s_.substr(pos_ + 1, close - pos_ - 1);
    if (text.size() > 8) fail("vocab [" + std::string(text) + "] over 8 characters");
    pos_ = close + 1;
    return text.size() <= 4 ? Value::vocab32(text) : Value::vocab64(text);
  }

  Value blob() {
    const std::size_t close = s_.find('}', pos_);
    if (close == std::string_view::npos) fail("'{' without '}'");
    Blob bytes;
    std::size_t i = pos_ + 1;
    while (i < close) {
      if (is_separator(s_[i])) {
        ++i;
        continue;
      }
      int v = -1;
      const auto r = std::from_chars(s_.data() + i, s_.data() + close, v);
      if (r.ec != std::errc() || v < 0 || v > 255 || (r.ptr != s_.data() + close && !is_separator(*r.ptr))) {
        pos_ = i;
        fail("blob bytes must be numbers 0..255");
      }
      if (bytes.size() >= limits_.max_blob) fail("blob over " + std::to_string(limits_.max_blob) + " bytes");
      bytes.push_back(static_cast<std::uint8_t>(v));
      i = static_cast<std::size_t>(r.ptr - s_.data());
    }
    pos_ = close + 1;
    return Value::blob(std::move(bytes));
  }

  std::string_view s_;
  const Limits& limits_;
  std::size_t pos_ = 0;
};

}  // namespace

std::string to_text(const Bottle& bottle, const TextOptions& options) {
  std::string out;
  append_items(out, bottle, options);
  return out;
}

std::string to_text(const Value& value, const TextOptions& options) {
  std::string out;
  append_value(out, value, options);
  return out;
}

Bottle parse_text(std::string_view text, const Limits& limits) {
  return TextParser(text, limits).items(1, false);
}

}  // namespace icv::hw::yarp
