// The float median of MEDIAN: cv::medianBlur's result, bit for bit, for 5x5 windows from min / max
// networks that share work between neighbouring windows (3x3 windows: cv::medianBlur itself, whose
// 3x3 network is as fast).
//
// Why any correct median gives OpenCV's bits: min and max select one of their inputs, so a median
// network returns a value of the window; two floats that compare equal are bitwise equal unless
// they are +0 and -0, and NaN compares with nothing. cgpip::median_blur therefore checks the image
// for -0 and NaN first and leaves such images to cv::medianBlur (whose sorting network decides
// which zero wins); on every other image the selected value is the same float.
//
// The networks below are written once over a lane type T with lo / hi (min / max): float for the
// filter, and a 64-bit word of 0 / 1 lanes (AND / OR) with which tests/cgpip/test_median.cpp checks
// them on every 0-1 input (by the 0-1 principle, a min / max network that selects the k-th smallest
// of every 0-1 input does so for every input).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <utility>

namespace cgpip {

// cv::medianBlur(src, out, ksize) for a CV_32FC1 image (any size, views included) and ksize 3 or 5.
cv::Mat median_blur(const cv::Mat& src, int ksize);

namespace median_net {

// Everything here is inlined into the filter's loops, which must stay free of calls and branches
// to be vectorised.
#define CGPIP_NET [[gnu::always_inline]] inline

// `a < b ? a : b` is exactly x86's minss / minps (and `>` maxss / maxps), as cv::medianBlur's
// std::min / std::max and v_min / v_max.
CGPIP_NET float lo(float a, float b) { return a < b ? a : b; }
CGPIP_NET float hi(float a, float b) { return a > b ? a : b; }
CGPIP_NET std::uint64_t lo(std::uint64_t a, std::uint64_t b) { return a & b; }
CGPIP_NET std::uint64_t hi(std::uint64_t a, std::uint64_t b) { return a | b; }

template <class T, std::size_t N>
using List = std::array<T, N>;  // ascending after a sort or merge

template <class T>
CGPIP_NET void order(T& a, T& b) {
  const T low = lo(a, b);
  b = hi(a, b);
  a = low;
}

template <class T>
CGPIP_NET List<T, 4> sort4(T a, T b, T c, T d) {
  order(a, b);
  order(c, d);
  order(a, c);
  order(b, d);
  order(b, c);
  return {a, b, c, d};
}

template <class T>
CGPIP_NET List<T, 5> sort5(T a, T b, T c, T d, T e) {
  order(a, b);
  order(d, e);
  order(c, e);
  order(c, d);
  order(a, d);
  order(a, c);
  order(b, e);
  order(b, d);
  order(b, c);
  return {a, b, c, d, e};
}

template <std::size_t Start, class T, std::size_t N>
CGPIP_NET List<T, (N + 1 - Start) / 2> every_second(const List<T, N>& a) {
  List<T, (N + 1 - Start) / 2> out{};
#pragma GCC unroll 16
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = a[Start + 2 * i];
  return out;
}

// Batcher's odd-even merge of two ascending lists of any lengths: merge the even-indexed and the
// odd-indexed elements separately, then one compare-exchange of each odd result with the next even
// one. Outputs nobody reads cost nothing once inlined (the compiler drops their min / max).
template <class T, std::size_t N, std::size_t M>
CGPIP_NET List<T, N + M> merge(const List<T, N>& a, const List<T, M>& b) {
  if constexpr (N == 0) {
    return b;
  } else if constexpr (M == 0) {
    return a;
  } else if constexpr (N == 1 && M == 1) {
    return {lo(a[0], b[0]), hi(a[0], b[0])};
  } else {
    const auto e = merge(every_second<0>(a), every_second<0>(b));
    const auto o = merge(every_second<1>(a), every_second<1>(b));
    constexpr std::size_t kEven = (N + 1) / 2 + (M + 1) / 2, kOdd = N / 2 + M / 2;
    constexpr std::size_t kPairs = std::min(kOdd, kEven - 1);
    List<T, N + M> c{};
    c[0] = e[0];
#pragma GCC unroll 16
    for (std::size_t i = 0; i < kPairs; ++i) {
      c[1 + 2 * i] = lo(o[i], e[i + 1]);
      c[2 + 2 * i] = hi(o[i], e[i + 1]);
    }
    // At most one of the lists has one element left over (kEven - kOdd is 0, 1 or 2).
    if constexpr (kOdd > kPairs) c[1 + 2 * kPairs] = o[kPairs];
    if constexpr (kEven > kPairs + 1) c[1 + 2 * kPairs] = e[kPairs + 1];
    return c;
  }
}

// 5x5: two vertically adjacent windows (output rows y and y + 1) share rows y - 1 .. y + 2. Each
// column of those four rows is sorted once (sort4), neighbouring columns are merged in pairs once
// (merge of two sorted fours: `pair`), and a window's 20 shared values are pair(x - 2), pair(x) and
// column x + 2. Its median, the 13th smallest of 25, is then
//   min over i of max(shared_(13 - i), extra_i), i = 0 .. 5 (1-based; extra_0 = -inf),
// with `extra` the sorted five of the window's own row (y - 2 or y + 3); only the shared values of
// rank 8 .. 13 are used, so only they are computed.
template <class T>
CGPIP_NET T select13(const List<T, 20>& shared, const List<T, 5>& extra) {
  T m = lo(shared[12], hi(shared[11], extra[0]));
  m = lo(m, hi(shared[10], extra[1]));
  m = lo(m, hi(shared[9], extra[2]));
  m = lo(m, hi(shared[8], extra[3]));
  return lo(m, hi(shared[7], extra[4]));
}

template <class T>
CGPIP_NET std::pair<T, T> median5_pair(const List<T, 8>& pair_left, const List<T, 8>& pair_mid,
                                       const List<T, 4>& right, const List<T, 5>& top_row,
                                       const List<T, 5>& bottom_row) {
  const List<T, 20> shared = merge(merge(pair_left, pair_mid), right);
  return {select13(shared, top_row), select13(shared, bottom_row)};
}

// The same composition on one 6x5 block (rows y - 2 .. y + 3, v[row * 5 + column]): the medians of
// its upper and lower 5x5 windows. For the tests; the filter runs the stages over whole rows.
template <class T>
CGPIP_NET std::pair<T, T> median5_pair_block(const List<T, 30>& v) {
  std::array<List<T, 4>, 5> column{};
#pragma GCC unroll 5
  for (std::size_t x = 0; x < 5; ++x) column[x] = sort4(v[5 + x], v[10 + x], v[15 + x], v[20 + x]);
  const auto top = sort5(v[0], v[1], v[2], v[3], v[4]);
  const auto bottom = sort5(v[25], v[26], v[27], v[28], v[29]);
  return median5_pair(merge(column[0], column[1]), merge(column[2], column[3]), column[4], top, bottom);
}

#undef CGPIP_NET

}  // namespace median_net
}  // namespace cgpip
