// Bottle values and their binary form [yarp os/impl/BottleImpl.cpp, Storable.cpp/.h].
#include "icv/hw/yarp/bottle.hpp"

#include <bit>
#include <stdexcept>
#include <string>
#include <utility>

#include "byte_io.hpp"

namespace icv::hw::yarp {

using detail::fail;
using detail::Reader;

std::string_view type_name(Type type) {
  static constexpr std::string_view names[] = {"int8",    "int16",   "int32",  "int64", "vocab32", "vocab64",
                                               "float32", "float64", "string", "blob",  "list",    "dict"};
  const auto i = static_cast<std::size_t>(type);
  return i < std::size(names) ? names[i] : std::string_view("?");
}

std::int32_t TagSet::tag_of(Type type) const {
  // In Type order, int8 to blob.
  const std::int32_t tags[] = {int8, int16, int32, int64, vocab32, vocab64, float32, float64, string, blob};
  const auto i = static_cast<std::size_t>(type);
  const std::int32_t tag = i < std::size(tags) ? tags[i] : 0;
  if (tag == 0) {
    throw std::invalid_argument("YARP " + std::to_string(major) + " has no primitive tag for " +
                                std::string(type_name(type)));
  }
  return tag;
}

bool TagSet::primitive_of(std::int32_t tag, Type& type) const {
  if (tag == 0) return false;  // an absent tag (vocab64 in YARP 3) matches nothing
  const std::int32_t tags[] = {int8, int16, int32, int64, vocab32, vocab64, float32, float64, string, blob};
  for (std::size_t i = 0; i < std::size(tags); ++i) {
    if (tags[i] == tag) {
      type = static_cast<Type>(i);
      return true;
    }
  }
  return false;
}

std::uint32_t vocab32(std::string_view text) {
  if (text.size() > 4) {
    throw std::invalid_argument("vocab32 '" + std::string(text) + "' is over 4 characters");
  }
  std::uint32_t code = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    code |= std::uint32_t{static_cast<unsigned char>(text[i])} << (8 * i);
  }
  return code;
}

std::uint64_t vocab64(std::string_view text) {
  if (text.size() > 8) {
    throw std::invalid_argument("vocab64 '" + std::string(text) + "' is over 8 characters");
  }
  std::uint64_t code = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    code |= std::uint64_t{static_cast<unsigned char>(text[i])} << (8 * i);
  }
  return code;
}

std::string vocab_text(std::uint64_t code) {
  std::string text;
  for (; code != 0; code >>= 8) {
    const auto ch = static_cast<char>(code & 0xff);
    if (ch == '\0') break;
    text += ch;
  }
  return text;
}

void throw_type_mismatch(Type wanted, Type actual) {
  throw std::logic_error("YARP value is " + std::string(type_name(actual)) + ", not " +
                         std::string(type_name(wanted)));
}

Bottle::Bottle(std::initializer_list<Value> items) : items_(items) {}

const Value& Bottle::at(std::size_t i) const {
  if (i >= items_.size()) {
    throw std::out_of_range("Bottle item " + std::to_string(i) + " of " + std::to_string(items_.size()));
  }
  return items_[i];
}

bool operator==(const Bottle& a, const Bottle& b) { return a.items_ == b.items_; }
bool operator==(const Dict& a, const Dict& b) { return a.entries == b.entries; }

const Value* Dict::find(std::string_view key) const {
  for (const auto& e : entries) {
    if (e.key == key) return &e.value;
  }
  return nullptr;
}

std::int64_t Value::to_integer() const {
  switch (type()) {
    case Type::int8:
      return as_int8();
    case Type::int16:
      return as_int16();
    case Type::int32:
      return as_int32();
    case Type::int64:
      return as_int64();
    default:
      throw_type_mismatch(Type::int64, type());
  }
}

double Value::to_number() const {
  if (type() == Type::float32) return as_float32();
  if (type() == Type::float64) return as_float64();
  return static_cast<double>(to_integer());
}

bool operator==(const Value& a, const Value& b) {
  if (a.type() != b.type()) return false;
  if (a.type() == Type::float32) {
    return std::bit_cast<std::uint32_t>(a.as_float32()) == std::bit_cast<std::uint32_t>(b.as_float32());
  }
  if (a.type() == Type::float64) {
    return std::bit_cast<std::uint64_t>(a.as_float64()) == std::bit_cast<std::uint64_t>(b.as_float64());
  }
  return a.v_ == b.v_;
}

// ---- encoding ----

namespace {

std::int32_t item_code(const Value& v, const TagSet& tags);

// YARP's subCoder: a non-empty list whose items all have one primitive tag is specialised to it.
std::int32_t list_subcode(const Bottle& list, const TagSet& tags) {
  if (list.empty()) return 0;
  const Type first = list[0].type();
  if (first == Type::list || first == Type::dict) return 0;
  for (const Value& v : list) {
    if (v.type() != first) return 0;
  }
  return tags.tag_of(first);
}

std::int32_t item_code(const Value& v, const TagSet& tags) {
  if (v.is(Type::list)) return tags.list + list_subcode(v.as_list(), tags);
  if (v.is(Type::dict)) return tags.list | tags.dict;
  return tags.tag_of(v.type());
}

void put_list(std::vector<std::uint8_t>& out, const Bottle& list, const TagSet& tags, bool with_code);

// A Property goes on the wire as a top-level Bottle of (key value) lists [Property::write].
Bottle dict_as_bottle(const Dict& dict) {
  Bottle entries;
  entries.reserve(dict.entries.size());
  for (const auto& e : dict.entries) entries.push_back(Value::list(Bottle{Value::string(e.key), e.value}));
  return entries;
}

void put_raw(std::vector<std::uint8_t>& out, const Value& v, const TagSet& tags) {
  using namespace detail;
  switch (v.type()) {
    case Type::int8:
      put_u8(out, static_cast<std::uint8_t>(v.as_int8()));
      break;
    case Type::int16:
      put_i16(out, v.as_int16());
      break;
    case Type::int32:
      put_i32(out, v.as_int32());
      break;
    case Type::int64:
      put_i64(out, v.as_int64());
      break;
    case Type::vocab32:
      put_u32(out, v.as_vocab32());
      break;
    case Type::vocab64:
      put_u64(out, v.as_vocab64());
      break;
    case Type::float32:
      put_f32(out, v.as_float32());
      break;
    case Type::float64:
      put_f64(out, v.as_float64());
      break;
    case Type::string:
      put_i32(out, wire_length(v.as_string().size(), "string"));
      put_text(out, v.as_string());
      break;
    case Type::blob:
      put_i32(out, wire_length(v.as_blob().size(), "blob"));
      put_bytes(out, v.as_blob());
      break;
    case Type::list:
      put_list(out, v.as_list(), tags, false);
      break;
    case Type::dict:
      put_list(out, dict_as_bottle(v.as_dict()), tags, true);
      break;
  }
}

// A nested list's code is its item tag, written by the parent; a top-level one writes its own.
void put_list(std::vector<std::uint8_t>& out, const Bottle& list, const TagSet& tags, bool with_code) {
  const std::int32_t sub = list_subcode(list, tags);
  if (with_code) detail::put_i32(out, tags.list + sub);
  detail::put_i32(out, detail::wire_length(list.size(), "list"));
  for (const Value& v : list) {
    if (sub == 0) detail::put_i32(out, item_code(v, tags));
    put_raw(out, v, tags);
  }
}

}  // namespace

void append_bottle(std::vector<std::uint8_t>& out, const Bottle& bottle, const TagSet& tags) {
  put_list(out, bottle, tags, true);
}

std::vector<std::uint8_t> encode_bottle(const Bottle& bottle, const TagSet& tags) {
  std::vector<std::uint8_t> out;
  append_bottle(out, bottle, tags);
  return out;
}

// ---- decoding ----

namespace {

class Decoder {
 public:
  Decoder(Reader& r, const TagSet& tags, const Limits& limits) : r_(r), tags_(tags), limits_(limits) {}

  // A list code (256 + 0 or a primitive tag) and the list it introduces.
  Bottle top_list(std::size_t depth) {
    const std::size_t at = r_.offset();
    const std::int32_t code = r_.i32("list tag");
    if ((code & tags_.dict) != 0 || (code & tags_.list) == 0) {
      fail("expected a list, got tag " + std::to_string(code), at);
    }
    return list(code - tags_.list, depth, at);
  }

 private:
  Bottle list(std::int32_t sub, std::size_t depth, std::size_t at) {
    if (depth > limits_.max_depth) fail("lists nested deeper than " + std::to_string(limits_.max_depth), at);
    Type item_type = Type::int32;
    if (sub != 0 && !tags_.primitive_of(sub, item_type)) fail("bad list subcode " + std::to_string(sub), at);
    // The smallest an item can be: with its own tag 4 bytes, else its raw size.
    const std::size_t min_item = sub == 0 ? 4 : raw_min_size(item_type);
    const std::size_t count = r_.length("list count", limits_.max_list_items, min_item);
    Bottle out;
    out.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t item_at = r_.offset();
      const std::int32_t tag = sub != 0 ? sub : r_.i32("item tag");
      out.push_back(item(tag, depth, item_at));
    }
    return out;
  }

  static std::size_t raw_min_size(Type t) {
    switch (t) {
      case Type::int8:
        return 1;
      case Type::int16:
        return 2;
      case Type::int64:
      case Type::vocab64:
      case Type::float64:
        return 8;
      default:
        return 4;  // int32, vocab32, float32; string and blob lengths
    }
  }

  Value item(std::int32_t tag, std::size_t depth, std::size_t at) {
    Type type = Type::int32;
    if (tags_.primitive_of(tag, type)) return primitive(type);
    if (tag == tags_.dict || tag == (tags_.dict | tags_.list)) return Value::dict(dict(depth + 1));
    if ((tag & tags_.list) != 0 && (tag & tags_.dict) == 0) {
      return Value::list(list(tag - tags_.list, depth + 1, at));
    }
    fail("unknown tag " + std::to_string(tag), at);
  }

  Value primitive(Type type) {
    switch (type) {
      case Type::int8:
        return Value::int8(static_cast<std::int8_t>(r_.u8("int8")));
      case Type::int16:
        return Value::int16(static_cast<std::int16_t>(r_.u16("int16")));
      case Type::int32:
        return Value::int32(r_.i32("int32"));
      case Type::int64:
        return Value::int64(r_.i64("int64"));
      case Type::vocab32:
        return Value::vocab32_code(r_.u32("vocab32"));
      case Type::vocab64:
        return Value::vocab64_code(r_.u64("vocab64"));
      case Type::float32:
        return Value::float32(r_.f32("float32"));
      case Type::float64:
        return Value::float64(r_.f64("float64"));
      case Type::string: {
        const auto bytes = r_.bytes(r_.length("string", limits_.max_string), "string");
        return Value::string(std::string(bytes.begin(), bytes.end()));
      }
      case Type::blob: {
        const auto bytes = r_.bytes(r_.length("blob", limits_.max_blob), "blob");
        return Value::blob(Blob(bytes.begin(), bytes.end()));
      }
      default:
        break;
    }
    fail("not a primitive type", r_.offset());
  }

  // A top-level Bottle of (key value...) lists [Property::read]; the key is the first item (its
  // text form unless it is a string), the value the second, or a list of the rest when not 2.
  Dict dict(std::size_t depth) {
    const std::size_t at = r_.offset();
    Bottle entries = top_list(depth);
    Dict out;
    out.entries.reserve(entries.size());
    for (Value& e : entries.items()) {
      if (!e.is(Type::list) || e.as_list().empty()) fail("dict entry is not a (key value) list", at);
      auto& items = e.as_list().items();
      std::string key = items[0].is(Type::string) ? items[0].as_string() : to_text(items[0]);
      if (items.size() == 2) {
        out.entries.push_back({std::move(key), std::move(items[1])});
      } else {
        Bottle rest;
        for (std::size_t i = 1; i < items.size(); ++i) rest.push_back(std::move(items[i]));
        out.entries.push_back({std::move(key), Value::list(std::move(rest))});
      }
    }
    return out;
  }

  Reader& r_;
  const TagSet& tags_;
  const Limits& limits_;
};

}  // namespace

Bottle decode_bottle_prefix(std::span<const std::uint8_t> bytes, std::size_t& consumed, const TagSet& tags,
                            const Limits& limits) {
  Reader r(bytes);
  Decoder d(r, tags, limits);
  Bottle b = d.top_list(1);
  consumed = r.position();
  return b;
}

Bottle decode_bottle(std::span<const std::uint8_t> bytes, const TagSet& tags, const Limits& limits) {
  std::size_t consumed = 0;
  Bottle b = decode_bottle_prefix(bytes, consumed, tags, limits);
  if (consumed != bytes.size()) {
    fail(std::to_string(bytes.size() - consumed) + " bytes after the end of the Bottle", consumed);
  }
  return b;
}

}  // namespace icv::hw::yarp
