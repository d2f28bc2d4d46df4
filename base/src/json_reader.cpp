#include "icv/base/json_reader.hpp"

#include <cmath>
#include <sstream>
#include <utility>

namespace icv {

namespace {

// A number as a message shows it: integers exactly, others with up to 6 significant digits.
std::string number_text(const nlohmann::json& v) {
  if (v.is_number_unsigned()) return std::to_string(v.get<std::uint64_t>());
  if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
  std::ostringstream s;
  s << v.get<double>();
  return s.str();
}

// A key in a message, cut short so that a huge one keeps the message one line.
std::string short_text(const std::string& s) {
  constexpr std::size_t kShown = 40;
  std::string shown = s.size() > kShown ? s.substr(0, kShown) + "..." : s;
  for (char& c : shown) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return shown;
}

}  // namespace

std::string json_kind(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::object:
      return "an object";
    case nlohmann::json::value_t::array:
      return "an array";
    case nlohmann::json::value_t::string:
      return "a string";
    case nlohmann::json::value_t::boolean:
      return value.get<bool>() ? "true" : "false";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
    case nlohmann::json::value_t::number_float:
      return "a number";
    default:
      return "a binary value";
  }
}

JsonValue::JsonValue(const nlohmann::json& value, std::string origin)
    : value_(&value), origin_(std::move(origin)) {}

JsonValue::JsonValue(const nlohmann::json& value, std::string origin, std::string path)
    : value_(&value), origin_(std::move(origin)), path_(std::move(path)) {}

std::string JsonValue::where() const { return path_.empty() ? origin_ : origin_ + ": " + path_; }

void JsonValue::fail(const std::string& problem) const { throw InputError(where() + ": " + problem); }

void JsonValue::fail_setting(std::vector<SettingError::Part> problem) const {
  throw SettingError(std::move(problem)).prefixed(where() + ": ");
}

void JsonValue::expected(const std::string& what) const {
  fail("expected " + what + ", got " + json_kind(*value_));
}

void JsonValue::range_fail(const std::string& min, const std::string& max, bool integer) const {
  fail(std::string(integer ? "expected an integer" : "expected a number") + " in [" + min + ", " + max +
       "], got " + number_text(*value_));
}

void JsonValue::require_object() const {
  if (!value_->is_object()) expected("an object");
}

bool JsonValue::has(std::string_view key) const {
  require_object();
  return value_->contains(key);
}

JsonValue JsonValue::operator[](std::string_view key) const {
  auto member = find(key);
  if (!member) fail("missing field '" + std::string(key) + "'");
  return *member;
}

std::optional<JsonValue> JsonValue::find(std::string_view key) const {
  require_object();
  const auto it = value_->find(key);
  if (it == value_->end()) return std::nullopt;
  return JsonValue(*it, origin_, path_.empty() ? std::string(key) : path_ + "." + std::string(key));
}

void JsonValue::only(std::initializer_list<std::string_view> keys) const {
  require_object();
  for (const auto& [key, value] : value_->items()) {
    bool known = false;
    for (std::string_view k : keys) known = known || k == key;
    if (!known) fail("unknown field '" + short_text(key) + "'");
  }
}

std::size_t JsonValue::size(std::size_t min, std::size_t max) const {
  if (!value_->is_array()) expected("an array");
  const std::size_t n = value_->size();
  if (n < min || n > max) {
    const std::string wanted = min == max        ? std::to_string(min)
                               : max == kNoLimit ? "at least " + std::to_string(min)
                               : min == 0        ? "at most " + std::to_string(max)
                                                 : std::to_string(min) + " to " + std::to_string(max);
    fail("expected an array of " + wanted + " elements, got " + std::to_string(n));
  }
  return n;
}

JsonValue JsonValue::operator[](std::size_t index) const {
  if (index >= size()) fail("no element " + std::to_string(index));
  return JsonValue((*value_)[index], origin_, path_ + "[" + std::to_string(index) + "]");
}

std::vector<JsonValue> JsonValue::elements(std::size_t min, std::size_t max) const {
  const std::size_t n = size(min, max);
  std::vector<JsonValue> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    out.push_back(JsonValue((*value_)[i], origin_, path_ + "[" + std::to_string(i) + "]"));
  return out;
}

std::string JsonValue::string() const {
  if (!value_->is_string()) expected("a string");
  return value_->get<std::string>();
}

bool JsonValue::boolean() const {
  if (!value_->is_boolean()) expected("true or false");
  return value_->get<bool>();
}

double JsonValue::number() const {
  if (!value_->is_number()) expected("a number");
  const double v = value_->get<double>();
  if (!std::isfinite(v)) fail("expected a finite number, got " + number_text(*value_));
  return v;
}

double JsonValue::number(double min, double max) const {
  const double v = number();
  if (v < min || v > max) {
    std::ostringstream lo, hi;
    lo << min;
    hi << max;
    range_fail(lo.str(), hi.str(), false);
  }
  return v;
}

std::int64_t JsonValue::int64(std::int64_t min, std::int64_t max) const {
  const auto out_of_range = [&] { range_fail(std::to_string(min), std::to_string(max), true); };
  if (value_->is_number_unsigned()) {
    const auto v = value_->get<std::uint64_t>();
    if (max < 0 || v > static_cast<std::uint64_t>(max)) out_of_range();
    return static_cast<std::int64_t>(v);
  }
  std::int64_t v = 0;
  if (value_->is_number_integer()) {
    v = value_->get<std::int64_t>();
  } else if (value_->is_number_float()) {
    const double d = value_->get<double>();
    if (!std::isfinite(d) || d != std::trunc(d)) expected("an integer");
    // Beyond +-2^63 no int64 holds it; the bounds below are exact doubles.
    if (d < -9.2233720368547758e18 || d >= 9.2233720368547758e18) out_of_range();
    v = static_cast<std::int64_t>(d);
  } else {
    expected("an integer");
  }
  if (v < min || v > max) out_of_range();
  return v;
}

std::uint64_t JsonValue::uint64() const {
  if (value_->is_number_unsigned()) return value_->get<std::uint64_t>();
  if (value_->is_number_integer() && value_->get<std::int64_t>() < 0) {
    range_fail("0", std::to_string(std::numeric_limits<std::uint64_t>::max()), true);
  }
  return static_cast<std::uint64_t>(int64(0, std::numeric_limits<std::int64_t>::max()));
}

}  // namespace icv
