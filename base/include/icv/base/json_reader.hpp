// Checked reading of JSON inputs: every value knows the file it came from and its JSON path, so a
// missing field, a wrong type or a value out of range is an InputError that names all three
// ("'genome.json': nodes[3].function: expected a string, got a number"), never nlohmann's own
// type_error. Every reader of a JSON file goes through JsonValue.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "icv/base/error.hpp"

namespace icv {

// "a number", "an object", "null", ...: the kind of a JSON value, for messages.
std::string json_kind(const nlohmann::json& value);

class JsonValue {
 public:
  // The root of a document; `origin` names it in messages (a file, "--resume 'run.ckpt'", ...).
  // The value must outlive this and every JsonValue taken from it.
  JsonValue(const nlohmann::json& value, std::string origin);
  // A value found at `path` below a root named `origin` (for readers that walk the tree themselves).
  JsonValue(const nlohmann::json& value, std::string origin, std::string path);

  const nlohmann::json& raw() const { return *value_; }
  const std::string& origin() const { return origin_; }
  const std::string& path() const { return path_; }  // "" at the root, "nodes[3].function" below
  // "ORIGIN: PATH" (or ORIGIN at the root): what messages start with.
  std::string where() const;
  [[noreturn]] void fail(const std::string& problem) const;
  // The same for a problem that names settings: a SettingError "WHERE: PROBLEM".
  [[noreturn]] void fail_setting(std::vector<SettingError::Part> problem) const;

  // Objects. A member that is absent is "missing"; present but null is a wrong type.
  void require_object() const;
  bool has(std::string_view key) const;                           // requires an object
  JsonValue operator[](std::string_view key) const;               // a required member
  std::optional<JsonValue> find(std::string_view key) const;      // an optional member
  void only(std::initializer_list<std::string_view> keys) const;  // any other member is an error

  // Arrays, with their length checked before anything is read.
  std::size_t size(std::size_t min = 0, std::size_t max = kNoLimit) const;  // requires an array
  JsonValue operator[](std::size_t index) const;                            // in range
  std::vector<JsonValue> elements(std::size_t min = 0, std::size_t max = kNoLimit) const;

  // Scalars. Numbers must be finite; an integer may be written as 3 or 3.0.
  std::string string() const;
  bool boolean() const;
  double number() const;
  double number(double min, double max) const;
  std::int64_t int64(std::int64_t min, std::int64_t max) const;
  std::uint64_t uint64() const;

  // The typed forms: std::string, bool, an integer type (range of the type), float/double, or a
  // std::vector of one of those.
  template <typename T>
  T as() const;
  // Numbers only: the value must lie in [min, max].
  template <typename T>
  requires std::is_arithmetic_v<T> T as(T min, T max)
  const {
    if constexpr (std::is_floating_point_v<T>) {
      return static_cast<T>(number(static_cast<double>(min), static_cast<double>(max)));
    } else if constexpr (std::is_unsigned_v<T> && sizeof(T) == 8) {
      const std::uint64_t v = uint64();
      if (v < min || v > max) range_fail(std::to_string(min), std::to_string(max), true);
      return v;
    } else {
      return static_cast<T>(int64(static_cast<std::int64_t>(min), static_cast<std::int64_t>(max)));
    }
  }

  // Member shorthands: require<T>("format"), require<int>("votes", 1, 64), optional<T>(key, fallback).
  template <typename T>
  T require(std::string_view key) const {
    return (*this)[key].as<T>();
  }
  template <typename T>
  requires std::is_arithmetic_v<T> T require(std::string_view key, T min, T max)
  const { return (*this)[key].as<T>(min, max); }
  template <typename T>
  T optional(std::string_view key, T fallback) const {
    const auto member = find(key);
    return member ? member->as<T>() : fallback;
  }
  template <typename T>
  requires std::is_arithmetic_v<T> T optional(std::string_view key, T fallback, T min, T max)
  const {
    const auto member = find(key);
    return member ? member->as<T>(min, max) : fallback;
  }

  static constexpr std::size_t kNoLimit = std::numeric_limits<std::size_t>::max();

 private:
  [[noreturn]] void expected(const std::string& what) const;
  [[noreturn]] void range_fail(const std::string& min, const std::string& max, bool integer) const;

  const nlohmann::json* value_;
  std::string origin_;
  std::string path_;
};

template <typename T>
T JsonValue::as() const {
  if constexpr (std::is_same_v<T, std::string>) {
    return string();
  } else if constexpr (std::is_same_v<T, bool>) {
    return boolean();
  } else if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(number());
  } else if constexpr (std::is_unsigned_v<T> && sizeof(T) == 8) {
    return uint64();
  } else if constexpr (std::is_integral_v<T>) {
    return as<T>(std::numeric_limits<T>::min(), std::numeric_limits<T>::max());
  } else {
    // std::vector<U>
    using U = typename T::value_type;
    T out;
    for (const JsonValue& e : elements()) out.push_back(e.as<U>());
    return out;
  }
}

}  // namespace icv
