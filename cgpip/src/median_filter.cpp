// cgpip::median_blur: cv::medianBlur for float images and 5x5 windows, bit for bit (see
// cgpip/median.hpp for why), from the networks of median.hpp run over whole rows so that the
// work shared by neighbouring windows is done once (3x3 windows stay with cv::medianBlur). The
// border is cv::medianBlur's: rows and columns outside the image repeat the nearest one (also for
// images 1 or 2 pixels wide or high).
//
// The loops are compiled twice (AVX2 and the x86-64 baseline) and picked at load time; each is a
// straight run of min / max on independent pixels, which the compiler vectorises.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "cgpip/median.hpp"
#include "target_clones.hpp"

namespace cgpip {

namespace {

using median_net::List;

// Whether any value is -0 or NaN: the images whose median cv::medianBlur's own network must pick.
CGPIP_CLONES bool row_has_signed_zero_or_nan(const float* s, int n) {
  unsigned found = 0;
  for (int i = 0; i < n; ++i) {
    const auto u = std::bit_cast<std::uint32_t>(s[i]);
    found |= static_cast<unsigned>(u == 0x80000000u) | static_cast<unsigned>((u & 0x7fffffffu) > 0x7f800000u);
  }
  return found != 0;
}

bool has_signed_zero_or_nan(const cv::Mat& a) {
  const bool flat = a.isContinuous();
  const int rows = flat ? 1 : a.rows;
  const int cols = flat ? a.rows * a.cols : a.cols;
  for (int y = 0; y < rows; ++y)
    if (row_has_signed_zero_or_nan(a.ptr<float>(y), cols)) return true;
  return false;
}

// Row buffers, reused between calls on the same thread. Padded rows hold columns -2 .. w + 1 (the
// outer ones repeating the first and last column) at indices 0 .. w + 3.
struct Scratch {
  std::vector<float> data;
  int width = 0;
  float* row(int i) { return data.data() + static_cast<std::ptrdiff_t>(i) * (width + 4); }
  void reserve(int w, int count) {
    width = w;
    data.resize(static_cast<std::size_t>(count) * static_cast<std::size_t>(w + 4));
  }
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// Repeat the first and last of the w values at p[2 .. w + 1] into p[0], p[1] and p[w + 2], p[w + 3].
void pad(float* p, int w) {
  p[0] = p[1] = p[2];
  p[w + 2] = p[w + 3] = p[w + 1];
}

// ---- 5x5 ----

// q[r][x + 2] = the r-th smallest of column x of rows a..d.
CGPIP_CLONES void sort_columns4(float* const* q, const float* a, const float* b, const float* c,
                                const float* d, int w) {
  float* q0 = q[0] + 2;
  float* q1 = q[1] + 2;
  float* q2 = q[2] + 2;
  float* q3 = q[3] + 2;
#pragma GCC ivdep
  for (int x = 0; x < w; ++x) {
    const auto s = median_net::sort4(a[x], b[x], c[x], d[x]);
    q0[x] = s[0];
    q1[x] = s[1];
    q2[x] = s[2];
    q3[x] = s[3];
  }
}

// m[r][p] = the r-th smallest of the padded columns p and p + 1 (two sorted fours merged).
CGPIP_CLONES void merge_column_pairs(float* const* m, const float* const* q, int n) {
#pragma GCC ivdep
  for (int p = 0; p < n; ++p) {
    const List<float, 4> left{q[0][p], q[1][p], q[2][p], q[3][p]};
    const List<float, 4> right{q[0][p + 1], q[1][p + 1], q[2][p + 1], q[3][p + 1]};
    const auto s = median_net::merge(left, right);
#pragma GCC unroll 8
    for (int r = 0; r < 8; ++r) m[r][p] = s[static_cast<std::size_t>(r)];
  }
}

[[gnu::always_inline]] inline List<float, 8> pair_at(const float* const* m, int p) {
  return {m[0][p], m[1][p], m[2][p], m[3][p], m[4][p], m[5][p], m[6][p], m[7][p]};
}

// The medians of output rows y (extra row `top`) and y + 1 (extra row `bottom`), both padded.
CGPIP_CLONES void medians5(float* out_top, float* out_bottom, const float* const* m, const float* const* q,
                           const float* top, const float* bottom, int w) {
#pragma GCC ivdep
  for (int x = 0; x < w; ++x) {
    const List<float, 4> right{q[0][x + 4], q[1][x + 4], q[2][x + 4], q[3][x + 4]};
    const auto t = median_net::sort5(top[x], top[x + 1], top[x + 2], top[x + 3], top[x + 4]);
    const auto b = median_net::sort5(bottom[x], bottom[x + 1], bottom[x + 2], bottom[x + 3], bottom[x + 4]);
    const auto [upper, lower] = median_net::median5_pair(pair_at(m, x), pair_at(m, x + 2), right, t, b);
    out_top[x] = upper;
    out_bottom[x] = lower;
  }
}

void copy_padded(float* p, const float* row, int w) {
  std::copy(row, row + w, p + 2);
  pad(p, w);
}

cv::Mat median5(const cv::Mat& a) {
  const int w = a.cols, h = a.rows;
  cv::Mat out(a.size(), CV_32FC1);
  Scratch& s = scratch();
  // Rows 0-3: sorted columns; 4-11: merged pairs; 12, 13: the extra rows; 14: a spare output row.
  s.reserve(w, 15);
  float* q[4] = {s.row(0), s.row(1), s.row(2), s.row(3)};
  float* m[8] = {s.row(4), s.row(5), s.row(6), s.row(7), s.row(8), s.row(9), s.row(10), s.row(11)};
  const auto src = [&](int y) { return a.ptr<float>(std::clamp(y, 0, h - 1)); };
  for (int y = 0; y < h; y += 2) {
    sort_columns4(q, src(y - 1), src(y), src(y + 1), src(y + 2), w);
    for (float* r : q) pad(r, w);
    merge_column_pairs(m, q, w + 2);
    copy_padded(s.row(12), src(y - 2), w);
    copy_padded(s.row(13), src(y + 3), w);
    float* lower = y + 1 < h ? out.ptr<float>(y + 1) : s.row(14);
    medians5(out.ptr<float>(y), lower, m, q, s.row(12), s.row(13), w);
  }
  return out;
}

}  // namespace

cv::Mat median_blur(const cv::Mat& src, int ksize) {
  CV_Assert(src.type() == CV_32FC1 && (ksize == 3 || ksize == 5));
  // OpenCV's 3x3 network is already as fast as a shared one (51 against 50 us a 320x240 frame).
  if (ksize == 3 || src.empty() || has_signed_zero_or_nan(src)) {
    cv::Mat out;
    cv::medianBlur(src, out, ksize);
    return out;
  }
  return median5(src);
}

}  // namespace cgpip
