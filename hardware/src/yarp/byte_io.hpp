// Internal to the YARP codec: bounds-checked little-endian reading and appending. Every read
// checks what is left first, so a decoder built on Reader cannot run past its input.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "icv/hw/yarp/error.hpp"

namespace icv::hw::yarp::detail {

[[noreturn]] void fail(std::string_view what, std::size_t offset);

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> data, std::size_t base_offset = 0)
      : data_(data), base_(base_offset) {}

  std::size_t remaining() const { return data_.size() - pos_; }
  std::size_t offset() const { return base_ + pos_; }  // for messages: where in the input we are
  std::size_t position() const { return pos_; }
  bool at_end() const { return pos_ == data_.size(); }

  void need(std::size_t n, std::string_view what) const {
    if (n > remaining()) {
      fail(std::string(what) + ": needs " + std::to_string(n) + " bytes, " + std::to_string(remaining()) +
               " left",
           offset());
    }
  }
  std::span<const std::uint8_t> bytes(std::size_t n, std::string_view what) {
    need(n, what);
    auto out = data_.subspan(pos_, n);
    pos_ += n;
    return out;
  }
  std::uint8_t u8(std::string_view what) { return bytes(1, what)[0]; }
  std::uint16_t u16(std::string_view what) { return static_cast<std::uint16_t>(le(bytes(2, what))); }
  std::uint32_t u32(std::string_view what) { return static_cast<std::uint32_t>(le(bytes(4, what))); }
  std::uint64_t u64(std::string_view what) { return le(bytes(8, what)); }
  std::int32_t i32(std::string_view what) { return static_cast<std::int32_t>(u32(what)); }
  std::int64_t i64(std::string_view what) { return static_cast<std::int64_t>(u64(what)); }
  float f32(std::string_view what) { return std::bit_cast<float>(u32(what)); }
  double f64(std::string_view what) { return std::bit_cast<double>(u64(what)); }

  // An int32 length that must be >= 0, <= limit and (each unit `unit` bytes) fit in what is left;
  // checked before the caller allocates anything for it.
  std::size_t length(std::string_view what, std::size_t limit, std::size_t unit = 1) {
    const std::size_t at = offset();
    const std::int32_t n = i32(what);
    if (n < 0) fail(std::string(what) + ": negative length " + std::to_string(n), at);
    const auto size = static_cast<std::size_t>(n);
    if (size > limit) {
      fail(
          std::string(what) + ": length " + std::to_string(size) + " over the limit " + std::to_string(limit),
          at);
    }
    if (unit != 0 && size > remaining() / unit) {
      fail(std::string(what) + ": length " + std::to_string(size) + " but only " +
               std::to_string(remaining()) + " bytes left",
           at);
    }
    return size;
  }

 private:
  static std::uint64_t le(std::span<const std::uint8_t> b) {
    std::uint64_t v = 0;
    for (std::size_t i = b.size(); i-- > 0;) v = (v << 8) | b[i];
    return v;
  }

  std::span<const std::uint8_t> data_;
  std::size_t base_ = 0;
  std::size_t pos_ = 0;
};

inline void put_le(std::vector<std::uint8_t>& out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
inline void put_u8(std::vector<std::uint8_t>& out, std::uint8_t v) { out.push_back(v); }
inline void put_i16(std::vector<std::uint8_t>& out, std::int16_t v) {
  put_le(out, static_cast<std::uint16_t>(v), 2);
}
inline void put_i32(std::vector<std::uint8_t>& out, std::int32_t v) {
  put_le(out, static_cast<std::uint32_t>(v), 4);
}
inline void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) { put_le(out, v, 4); }
inline void put_i64(std::vector<std::uint8_t>& out, std::int64_t v) {
  put_le(out, static_cast<std::uint64_t>(v), 8);
}
inline void put_u64(std::vector<std::uint8_t>& out, std::uint64_t v) { put_le(out, v, 8); }
inline void put_f32(std::vector<std::uint8_t>& out, float v) {
  put_le(out, std::bit_cast<std::uint32_t>(v), 4);
}
inline void put_f64(std::vector<std::uint8_t>& out, double v) {
  put_le(out, std::bit_cast<std::uint64_t>(v), 8);
}
inline void put_bytes(std::vector<std::uint8_t>& out, std::span<const std::uint8_t> bytes) {
  out.insert(out.end(), bytes.begin(), bytes.end());
}
inline void put_text(std::vector<std::uint8_t>& out, std::string_view text) {
  out.insert(out.end(), text.begin(), text.end());
}
inline std::int32_t read_le32(const std::uint8_t* p) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
                                   static_cast<std::uint32_t>(p[2]) << 16 |
                                   static_cast<std::uint32_t>(p[3]) << 24);
}

// A length for the wire (int32), or std::invalid_argument when it does not fit.
std::int32_t wire_length(std::size_t n, std::string_view what);

// printf("%.*g") without the locale: what YARP's fp_to_string prints (precision 21 there).
std::string format_general(double v, int precision);
// The shortest text that reads back to v.
std::string format_shortest(double v);
std::string format_shortest(float v);

}  // namespace icv::hw::yarp::detail
