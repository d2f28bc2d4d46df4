#include "byte_io.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <system_error>

namespace icv::hw::yarp::detail {

void fail(std::string_view what, std::size_t offset) {
  throw ProtocolError("YARP: " + std::string(what) + " (at byte " + std::to_string(offset) + ")");
}

std::int32_t wire_length(std::size_t n, std::string_view what) {
  if (n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw std::invalid_argument("YARP: " + std::string(what) + " of " + std::to_string(n) +
                                " bytes or items does not fit the wire's int32");
  }
  return static_cast<std::int32_t>(n);
}

namespace {
// Any NaN prints as "nan": printf's "-nan" would not read back as a number.
template <typename F, typename... Args>
std::string format_with(F v, Args... args) {
  if (std::isnan(v)) return "nan";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, args...);
  return r.ec == std::errc() ? std::string(buf, r.ptr) : std::string("nan");
}
}  // namespace

// std::to_chars with a precision is printf's %.*g in the C locale, whatever the global locale.
std::string format_general(double v, int precision) {
  return format_with(v, std::chars_format::general, precision);
}
namespace {
// The shortest digits that read back to v, laid out as %g would with a large precision: fixed
// notation for exponents -5 < e < 21 (as %.21g), else scientific ("100000" not "1e+05").
template <typename F>
std::string shortest(F v) {
  if (std::isnan(v) || std::isinf(v)) return format_with(v);
  const std::string sci = format_with(v, std::chars_format::scientific);  // "-9.3e-01"
  const std::size_t e = sci.find('e');
  const int exponent = std::stoi(sci.substr(e + 1));
  if (exponent <= -5 || exponent >= 21) return sci;
  const std::size_t start = sci[0] == '-' ? 1 : 0;
  const int digits = static_cast<int>(e - start) - (e - start > 1 ? 1 : 0);  // without the '.'
  return format_with(v, std::chars_format::fixed, std::max(0, digits - 1 - exponent));
}
}  // namespace

std::string format_shortest(double v) { return shortest(v); }
std::string format_shortest(float v) { return shortest(v); }

}  // namespace icv::hw::yarp::detail
