// Natural order of file names, so that frame2.png comes before frame10.png.
#include <cstddef>
#include <string>
#include <string_view>

#include "icv/hw/source.hpp"

namespace icv::hw {
namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }

std::size_t digit_run_end(std::string_view s, std::size_t i) {
  while (i < s.size() && is_digit(s[i])) ++i;
  return i;
}

// <0, 0, >0 as the digit runs compare by value, then the shorter (fewer leading zeros) first.
// Compared as text without the leading zeros so that runs of any length work (no overflow).
int compare_runs(std::string_view a, std::string_view b) {
  const auto strip = [](std::string_view s) {
    const std::size_t nz = s.find_first_not_of('0');
    return nz == std::string_view::npos ? std::string_view() : s.substr(nz);
  };
  const std::string_view va = strip(a), vb = strip(b);
  if (va.size() != vb.size()) return va.size() < vb.size() ? -1 : 1;
  if (const int c = va.compare(vb); c != 0) return c;
  if (a.size() != b.size()) return a.size() < b.size() ? -1 : 1;
  return 0;
}

}  // namespace

// Lexicographic over tokens (a digit run, or one other byte). Digit runs sort among single bytes by
// their first byte, which keeps the order total: every byte is either below '0' or above '9'.
bool natural_less(const std::string& a, const std::string& b) {
  const std::string_view sa(a), sb(b);
  std::size_t i = 0, j = 0;
  while (i < sa.size() && j < sb.size()) {
    if (is_digit(sa[i]) && is_digit(sb[j])) {
      const std::size_t ei = digit_run_end(sa, i), ej = digit_run_end(sb, j);
      if (const int c = compare_runs(sa.substr(i, ei - i), sb.substr(j, ej - j)); c != 0) return c < 0;
      i = ei;
      j = ej;
      continue;
    }
    const auto ca = static_cast<unsigned char>(sa[i]), cb = static_cast<unsigned char>(sb[j]);
    if (ca != cb) return ca < cb;
    ++i;
    ++j;
  }
  return (sa.size() - i) < (sb.size() - j);
}

}  // namespace icv::hw
