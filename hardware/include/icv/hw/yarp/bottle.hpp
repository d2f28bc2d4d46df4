// YARP Bottles: the nested, typed lists every YARP message carries (cameras send images as a
// Bottle too, see image.hpp). Binary encoding both ways, with the tag numbers of YARP 3.x (the
// default) or YARP 4, and the text form of Bottle::toString() with its parser (dataDumper logs).
//
// Wire form (little-endian int32 unless noted) [yarp os/Bottle.h, impl/BottleImpl.cpp, Storable]:
//   list  = (256 + subcode) count items...   subcode 0: each item is <tag> <raw value>;
//           subcode = a primitive tag: every item has that tag and carries no tag of its own.
//   YARP specialises a list exactly when it is non-empty and all items have one primitive tag
//   (not a list or dict): `(1 2 3)` is 257 3 1 2 3, `(cup 0.93)` is mixed, `()` is 256 0.
//   raw values: int8/int16/int32/int64/float32/float64 as such, vocab32 as int32, vocab64 as
//   int64, string and blob as int32 length + bytes (no NUL), list as above, dict as
//   a list of (key value) lists. A dict item is tagged 768 (LIST|DICT, YARP's StoreDict::code).
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "icv/hw/yarp/error.hpp"

namespace icv::hw::yarp {

// The order is that of Value's alternatives.
enum class Type : std::uint8_t {
  int8,
  int16,
  int32,
  int64,
  vocab32,
  vocab64,
  float32,
  float64,
  string,
  blob,
  list,
  dict
};
std::string_view type_name(Type type);  // "int32", "float64", ...

// The tag numbers of one YARP generation. YARP 4 renumbered the float tags and added VOCAB64;
// a tag of 0 means the type cannot be sent with this generation.
struct TagSet {
  int major = 3;  // 4 also means an image header's quantum is a plain int32 (see image.hpp)
  std::int32_t int8 = 32, int16 = 64, int32 = 1, int64 = 17, vocab32 = 9, vocab64 = 0;
  std::int32_t float32 = 128, float64 = 10, string = 4, blob = 12;
  std::int32_t list = 256, dict = 512;

  static constexpr TagSet yarp3() { return TagSet{}; }
  static constexpr TagSet yarp4() {
    TagSet t;
    t.major = 4;
    t.float32 = 10;
    t.float64 = 20;
    t.vocab64 = 18;
    return t;
  }
  // The tag of a primitive type (throws std::invalid_argument for list/dict or a type this
  // generation lacks).
  std::int32_t tag_of(Type type) const;
  // The primitive type a tag stands for; false when it is not one.
  bool primitive_of(std::int32_t tag, Type& type) const;
};

// Vocabs are up to 4 (vocab32) or 8 (vocab64) characters packed little-endian into an integer:
// vocab32("mat") == 'm' | 'a' << 8 | 't' << 16. Longer text throws std::invalid_argument.
std::uint32_t vocab32(std::string_view text);
std::uint64_t vocab64(std::string_view text);
std::string vocab_text(std::uint64_t code);  // the characters up to the first NUL

class Value;

// A dict's key and value. A template only so that it can be declared before Value (it holds one)
// and still be complete wherever Value's members need it.
template <typename V>
struct BasicDictEntry {
  std::string key;
  V value;
  friend bool operator==(const BasicDictEntry&, const BasicDictEntry&) = default;
};
using DictEntry = BasicDictEntry<Value>;

// A list of values; a message's top-level Bottle is one, written without parentheses in text.
// (The members that touch the items are defined after Value, which must be complete for them.)
class Bottle {
 public:
  using const_iterator = std::vector<Value>::const_iterator;

  Bottle() = default;
  Bottle(std::initializer_list<Value> items);

  std::size_t size() const;
  bool empty() const;
  const Value& operator[](std::size_t i) const;
  Value& operator[](std::size_t i);
  const Value& at(std::size_t i) const;  // throws std::out_of_range
  void push_back(Value value);
  void reserve(std::size_t n);
  std::vector<Value>& items() { return items_; }
  const std::vector<Value>& items() const { return items_; }
  const_iterator begin() const;
  const_iterator end() const;

  friend bool operator==(const Bottle& a, const Bottle& b);

 private:
  std::vector<Value> items_;
};

// Key/value pairs in order (YARP's Property, as a Bottle item).
class Dict {
 public:
  std::vector<DictEntry> entries;
  const Value* find(std::string_view key) const;  // nullptr when absent
  friend bool operator==(const Dict& a, const Dict& b);
};

using Blob = std::vector<std::uint8_t>;

class Value {
 public:
  // Implicit from the common types, so that Bottle{"cup", 0.93, 10} reads naturally: int is
  // int32, double float64, text a string. The other types have named factories.
  Value() : Value(Tagged{}, std::int32_t{0}) {}
  Value(std::int32_t x) : Value(Tagged{}, x) {}                   // NOLINT(google-explicit-constructor)
  Value(double x) : Value(Tagged{}, x) {}                         // NOLINT(google-explicit-constructor)
  Value(std::string x) : Value(Tagged{}, std::move(x)) {}         // NOLINT(google-explicit-constructor)
  Value(std::string_view x) : Value(Tagged{}, std::string(x)) {}  // NOLINT(google-explicit-constructor)
  Value(const char* x) : Value(Tagged{}, std::string(x)) {}       // NOLINT(google-explicit-constructor)
  Value(Bottle x) : Value(Tagged{}, std::move(x)) {}              // NOLINT(google-explicit-constructor)
  Value(Dict x) : Value(Tagged{}, std::move(x)) {}                // NOLINT(google-explicit-constructor)

  static Value int8(std::int8_t x) { return Value(Tagged{}, x); }
  static Value int16(std::int16_t x) { return Value(Tagged{}, x); }
  static Value int32(std::int32_t x) { return Value(Tagged{}, x); }
  static Value int64(std::int64_t x) { return Value(Tagged{}, x); }
  static Value vocab32(std::string_view text) { return Value(Tagged{}, Vocab32{yarp::vocab32(text)}); }
  static Value vocab32_code(std::uint32_t code) { return Value(Tagged{}, Vocab32{code}); }
  static Value vocab64(std::string_view text) { return Value(Tagged{}, Vocab64{yarp::vocab64(text)}); }
  static Value vocab64_code(std::uint64_t code) { return Value(Tagged{}, Vocab64{code}); }
  static Value float32(float x) { return Value(Tagged{}, x); }
  static Value float64(double x) { return Value(Tagged{}, x); }
  static Value string(std::string x) { return Value(Tagged{}, std::move(x)); }
  static Value blob(Blob x) { return Value(Tagged{}, std::move(x)); }
  static Value list(Bottle x) { return Value(Tagged{}, std::move(x)); }
  static Value dict(Dict x) { return Value(Tagged{}, std::move(x)); }

  Type type() const { return static_cast<Type>(v_.index()); }
  bool is(Type t) const { return type() == t; }
  bool is_integer() const { return type() <= Type::int64; }
  bool is_number() const { return is_integer() || type() == Type::float32 || type() == Type::float64; }

  // Typed access; the wrong type throws std::logic_error naming both types.
  std::int8_t as_int8() const { return get<std::int8_t>(Type::int8); }
  std::int16_t as_int16() const { return get<std::int16_t>(Type::int16); }
  std::int32_t as_int32() const { return get<std::int32_t>(Type::int32); }
  std::int64_t as_int64() const { return get<std::int64_t>(Type::int64); }
  float as_float32() const { return get<float>(Type::float32); }
  double as_float64() const { return get<double>(Type::float64); }
  std::uint32_t as_vocab32() const { return get<Vocab32>(Type::vocab32).code; }
  std::uint64_t as_vocab64() const { return get<Vocab64>(Type::vocab64).code; }
  const std::string& as_string() const { return get<std::string>(Type::string); }
  const Blob& as_blob() const { return get<Blob>(Type::blob); }
  const Bottle& as_list() const { return get<Bottle>(Type::list); }
  Bottle& as_list() { return const_cast<Bottle&>(std::as_const(*this).as_list()); }
  const Dict& as_dict() const { return get<Dict>(Type::dict); }
  Dict& as_dict() { return const_cast<Dict&>(std::as_const(*this).as_dict()); }

  std::int64_t to_integer() const;  // any integer type, widened
  double to_number() const;         // any integer or float type

  // Floats compare by bit pattern, so a decoded NaN equals its re-decoded self.
  friend bool operator==(const Value& a, const Value& b);

 private:
  struct Tagged {};
  struct Vocab32 {
    std::uint32_t code;
    bool operator==(const Vocab32&) const = default;
  };
  struct Vocab64 {
    std::uint64_t code;
    bool operator==(const Vocab64&) const = default;
  };
  template <typename T>
  Value(Tagged, T x) : v_(std::in_place_type<T>, std::move(x)) {}
  template <typename T>
  const T& get(Type wanted) const;

  std::variant<std::int8_t, std::int16_t, std::int32_t, std::int64_t, Vocab32, Vocab64, float, double,
               std::string, Blob, Bottle, Dict>
      v_;
};

[[noreturn]] void throw_type_mismatch(Type wanted, Type actual);

template <typename T>
const T& Value::get(Type wanted) const {
  if (const T* p = std::get_if<T>(&v_)) return *p;
  throw_type_mismatch(wanted, type());
}

inline std::size_t Bottle::size() const { return items_.size(); }
inline bool Bottle::empty() const { return items_.empty(); }
inline void Bottle::reserve(std::size_t n) { items_.reserve(n); }
inline Bottle::const_iterator Bottle::begin() const { return items_.begin(); }
inline Bottle::const_iterator Bottle::end() const { return items_.end(); }
inline const Value& Bottle::operator[](std::size_t i) const { return items_[i]; }
inline Value& Bottle::operator[](std::size_t i) { return items_[i]; }
inline void Bottle::push_back(Value value) { items_.push_back(std::move(value)); }

// ---- binary form ----

// Appends the wire bytes of `bottle` (a top-level list) to `out`. Throws std::invalid_argument
// for a type `tags` cannot carry (vocab64 with YARP 3) or a string/blob/list over 2^31-1.
void append_bottle(std::vector<std::uint8_t>& out, const Bottle& bottle, const TagSet& tags = {});
std::vector<std::uint8_t> encode_bottle(const Bottle& bottle, const TagSet& tags = {});

// Decodes exactly one top-level Bottle filling all of `bytes` (trailing bytes are an error).
// Throws ProtocolError on truncation, bad tags, over-limit lengths or nesting.
Bottle decode_bottle(std::span<const std::uint8_t> bytes, const TagSet& tags = {}, const Limits& limits = {});
// The same for a Bottle at the start of `bytes`; `consumed` receives its length.
Bottle decode_bottle_prefix(std::span<const std::uint8_t> bytes, std::size_t& consumed,
                            const TagSet& tags = {}, const Limits& limits = {});

// ---- text form (Bottle::toString) ----

struct TextOptions {
  // yarp: printf("%.21g") plus ".0" for integral values, byte for byte what YARP 3.12 prints on
  // x86-64 Linux (0.9 -> "0.900000000000000022204", seen in yarpdatadumper logs).
  // shortest: the shortest text that reads back to the same double ("0.9"), also ".0"-suffixed.
  enum class Floats { yarp, shortest } floats = Floats::yarp;
};

// Items separated by spaces; lists in (), vocabs in [] (0 and '1' as false/true), blobs as
// {byte values}, strings bare when they are identifier-like and quoted (with \" \\ \n \r \0
// escapes) otherwise, dicts as ((key value) ...).
std::string to_text(const Bottle& bottle, const TextOptions& options = {});
std::string to_text(const Value& value, const TextOptions& options = {});

// Parses the text form as YARP's Bottle::fromString does: integers become int32 (int64 when
// they do not fit), numbers with '.', 'e', inf or nan float64, [abc] vocab32 ([abcde] to
// [abcdefgh] vocab64, which only YARP 4 tags can send), {1 2} a blob,
// true/false vocab32 '1'/0, quoted or other words strings; ',' separates like a space. Throws
// ProtocolError for unbalanced brackets or quotes, nesting deeper than limits.max_depth and
// lists or strings over their limits.
Bottle parse_text(std::string_view text, const Limits& limits = {});

}  // namespace icv::hw::yarp
