// Rectangular neighbourhood filters written for the evaluator's hot path (morphology, LOCAL_MIN /
// MAX / AVG, BLUR, ADAPTIVE_THRESHOLD, LOCAL_STD, LOCAL_NORMALISE): min / max over a w x h window
// and OpenCV's float box mean, without the FilterEngine's per-row copies and with the independent
// rows and columns vectorised.
// - Min / max equal cv::erode / cv::dilate (rectangle, BORDER_REPLICATE): they select input values,
//   so the order of evaluation only decides which zero min(-0, +0) returns. That zero is kept as
//   the code of c66bf4b returned it (every bracketing below keeps the windows' order, see
//   rect_filter), so that a seed still gives the same genome; tests/cgpip/test_rect_filters.cpp
//   checks it against a copy of that code.
// - The box mean is cv::boxFilter(CV_32F, normalised) operation by operation: the same double sums
//   in the same order, hence bit for bit the same floats (for every input whose sums are finite,
//   i.e. every image the evaluator makes: they are within +-1e9).
// tests/cgpip/test_fast_filters.cpp checks both against OpenCV.
//
// The loops are compiled twice (AVX2 and the x86-64 baseline) and picked at load time. Neither
// clone may use FMA, which would round differently from the separate multiply and add.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>
#include <vector>

#include "kernels.hpp"
#include "target_clones.hpp"

namespace cgpip::detail {

namespace {

// `a > b ? a : b` is exactly x86's maxps (and the scalar maxss); likewise min.
struct MaxOp {
  template <class T>
  static T apply(T a, T b) {
    return a > b ? a : b;
  }
};
struct MinOp {
  template <class T>
  static T apply(T a, T b) {
    return a < b ? a : b;
  }
};

// Reused between calls on the same thread: a few rows of scratch, so no call allocates more than
// its output.
struct Scratch {
  std::vector<float> row, row2, column, column2, suffix, prefix;
  std::vector<double> drows;
  std::vector<double> ring;
  std::vector<double> sum;
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// One pass of the window scheme below: d[i] = op(s[i], s[i + o1]) or op(s[i], s[i + o1], s[i + o2])
// for i < n. d must not overlap what is read (or GCC's run-time alias check picks the scalar loop).
template <class Op>
CGPIP_CLONES void pass2(float* d, const float* s, int n, int o1) {
  for (int i = 0; i < n; ++i) d[i] = Op::apply(s[i], s[i + o1]);
}
template <class Op>
CGPIP_CLONES void pass3(float* d, const float* s, int n, int o1, int o2) {
  for (int i = 0; i < n; ++i) d[i] = Op::apply(Op::apply(s[i], s[i + o1]), s[i + o2]);
}
// The same over separate rows.
template <class Op>
CGPIP_CLONES void combine2(float* d, const float* a, const float* b, int n) {
  for (int i = 0; i < n; ++i) d[i] = Op::apply(a[i], b[i]);
}
template <class Op>
CGPIP_CLONES void combine3(float* d, const float* a, const float* b, const float* c, int n) {
  for (int i = 0; i < n; ++i) d[i] = Op::apply(Op::apply(a[i], b[i]), c[i]);
}

template <class Op>
CGPIP_CLONES void combine4(float* d, const float* a, const float* b, const float* c, const float* e, int n) {
  for (int i = 0; i < n; ++i) d[i] = Op::apply(Op::apply(Op::apply(a[i], b[i]), c[i]), e[i]);
}
template <class Op>
CGPIP_CLONES void combine5(float* d, const float* a, const float* b, const float* c, const float* e,
                           const float* f, int n) {
  for (int i = 0; i < n; ++i) d[i] = Op::apply(Op::apply(Op::apply(Op::apply(a[i], b[i]), c[i]), e[i]), f[i]);
}

// d = op over the rows r[0 .. count - 1] (1 < count <= 5).
template <class Op>
void combine_rows(float* d, const float* const* r, int count, int n) {
  switch (count) {
    case 2:
      combine2<Op>(d, r[0], r[1], n);
      break;
    case 3:
      combine3<Op>(d, r[0], r[1], r[2], n);
      break;
    case 4:
      combine4<Op>(d, r[0], r[1], r[2], r[3], n);
      break;
    default:
      combine5<Op>(d, r[0], r[1], r[2], r[3], r[4], n);
      break;
  }
}

// Two neighbouring vertical windows of m rows at once (2 < m <= 5): d0 = op over r[0 .. m - 1],
// d1 = op over r[1 .. m], sharing s = op over r[1 .. m - 1]: m operations for two rows instead of
// 2 (m - 1). Bit for bit the fold of combine_rows: both ops return their right operand on a tie
// (equal values, or -0 against +0), so any bracketing of the same left-to-right sequence of rows
// returns the same float, the last of the extreme ones (for every input without NaN).
template <class Op>
CGPIP_CLONES void pair3(float* __restrict d0, float* __restrict d1, const float* __restrict a,
                        const float* __restrict b, const float* __restrict c, const float* __restrict e,
                        int n) {
  for (int i = 0; i < n; ++i) {
    const float m = Op::apply(b[i], c[i]);
    d0[i] = Op::apply(a[i], m);
    d1[i] = Op::apply(m, e[i]);
  }
}
template <class Op>
CGPIP_CLONES void pair4(float* __restrict d0, float* __restrict d1, const float* __restrict a,
                        const float* __restrict b, const float* __restrict c, const float* __restrict e,
                        const float* __restrict f, int n) {
  for (int i = 0; i < n; ++i) {
    const float m = Op::apply(Op::apply(b[i], c[i]), e[i]);
    d0[i] = Op::apply(a[i], m);
    d1[i] = Op::apply(m, f[i]);
  }
}
template <class Op>
CGPIP_CLONES void pair5(float* __restrict d0, float* __restrict d1, const float* __restrict a,
                        const float* __restrict b, const float* __restrict c, const float* __restrict e,
                        const float* __restrict f, const float* __restrict g, int n) {
  for (int i = 0; i < n; ++i) {
    const float m = Op::apply(Op::apply(Op::apply(b[i], c[i]), e[i]), f[i]);
    d0[i] = Op::apply(a[i], m);
    d1[i] = Op::apply(m, g[i]);
  }
}

// d0 = op over r[0 .. count - 1], d1 = op over r[1 .. count] (1 < count <= 5).
template <class Op>
void combine_rows_pair(float* d0, float* d1, const float* const* r, int count, int n) {
  switch (count) {
    case 2:
      combine2<Op>(d0, r[0], r[1], n);
      combine2<Op>(d1, r[1], r[2], n);
      break;
    case 3:
      pair3<Op>(d0, d1, r[0], r[1], r[2], r[3], n);
      break;
    case 4:
      pair4<Op>(d0, d1, r[0], r[1], r[2], r[3], r[4], n);
      break;
    default:
      pair5<Op>(d0, d1, r[0], r[1], r[2], r[3], r[4], r[5], n);
      break;
  }
}

// The passes that turn a line of values into op over windows of n: windows of q grow to 3q
// (offsets q, 2q) while 3q <= n, then two or three windows of q cover n. At most three passes for
// n <= 17 (3 and 9 take one and two), against n - 1 operations a value done directly.
struct Step3 {
  int o1, o2;  // o2 == 0: a two-input pass
};
int window_steps(int n, std::array<Step3, 4>& steps) {
  int count = 0, q = 1;
  for (; 3 * q <= n; q *= 3) steps[static_cast<std::size_t>(count++)] = {q, 2 * q};
  if (q < n) steps[static_cast<std::size_t>(count++)] = n <= 2 * q ? Step3{n - q, 0} : Step3{q, n - q};
  return count;
}

template <class Op>
void run_pass(float* d, const float* s, int n, const Step3& st) {
  if (st.o2 == 0) {
    pass2<Op>(d, s, n, st.o1);
  } else {
    pass3<Op>(d, s, n, st.o1, st.o2);
  }
}

// How far a step reads ahead.
int reach(const Step3& st) { return st.o2 > 0 ? st.o2 : st.o1; }

// The edges of a padded row: `left` copies of its first value before it and `right` copies of its
// last after it (p points at the first of the row's `width` values).
void replicate_edges(float* p, int width, int left, int right) {
  std::fill(p - left, p, p[0]);
  std::fill(p + width, p + width + right, p[width - 1]);
}

// Taller windows (van Herk / Gil-Werman): the virtual rows in blocks of h from 0; for output row
// y = y0 + k of the block starting at y0, S_k = op over rows y0 + k .. y0 + h - 1 (made from the
// bottom up: S_k = op(row, S_(k+1))) and P_k = op over rows y0 + h .. y0 + h + k (from the top
// down: P_k = op(P_(k-1), row)); the window is S_0 for k = 0 and op(S_k, P_(k-1)) otherwise.
// About three operations a value for any h, against five to seven for two levels of windows.
// vrow(v): virtual row v; column_for(y, 0): where row y's vertical window goes; finish(y, column):
// its horizontal passes.
template <class Op, class VRow, class ColumnFor, class Finish>
void tall_windows(int height, int width, int h, Scratch& sc, const VRow& vrow, const ColumnFor& column_for,
                  const Finish& finish) {
  sc.suffix.resize(static_cast<std::size_t>(h) * width);
  sc.prefix.resize(2 * static_cast<std::size_t>(width));
  const auto suffix_row = [&](int k) { return sc.suffix.data() + static_cast<std::size_t>(k) * width; };
  for (int y0 = 0; y0 < height; y0 += h) {
    const int outs = std::min(h, height - y0);
    const auto suffix = [&](int k) {
      return k == h - 1 ? vrow(y0 + h - 1) : static_cast<const float*>(suffix_row(k));
    };
    for (int k = h - 2; k >= 1; --k) combine2<Op>(suffix_row(k), vrow(y0 + k), suffix(k + 1), width);
    float* column = column_for(y0, 0);
    combine2<Op>(column, vrow(y0), suffix(1), width);
    finish(y0, column);
    const float* prefix = vrow(y0 + h);  // P_0
    for (int k = 1; k < outs; ++k) {
      if (k >= 2) {  // P_(k-1), into the prefix row P_(k-2) is not in
        float* p = sc.prefix.data() + static_cast<std::size_t>(k % 2) * width;
        combine2<Op>(p, prefix, vrow(y0 + h + k - 1), width);
        prefix = p;
      }
      column = column_for(y0 + k, 0);
      combine2<Op>(column, suffix(k), prefix, width);
      finish(y0 + k, column);
    }
  }
}

// One or two output rows at a time, every intermediate in a few rows of L1: the vertical windows
// (for h <= 5 straight from the source rows, two neighbouring windows at once; for taller ones by
// van Herk / Gil-Werman, below), then the horizontal passes on each row. Max and min over a
// rectangle can take the two directions in either order. Every bracketing here keeps the rows and
// then the columns in their order, and both ops return their right operand on a tie, so each output
// is the last extreme value of its window in that order: the float the fold of c66bf4b's code
// returned, -0 against +0 included (for every input without NaN; tests/cgpip/test_rect_filters.cpp).
template <class Op>
cv::Mat rect_filter(const cv::Mat& a, int w, int h) {
  CV_Assert(a.type() == CV_32FC1);
  if (w == 1 && h == 1) return a.clone();  // what cv::erode / cv::dilate do for a 1x1 element
  const int width = a.cols, height = a.rows, rx = w / 2, ry = h / 2;
  cv::Mat out(a.size(), CV_32FC1);
  Scratch& sc = scratch();
  // Virtual row v is source row v - ry, clamped (the replicated border): output row y is op over
  // the virtual rows y .. y + h - 1.
  const auto vrow = [&](int v) {
    return static_cast<const float*>(a.ptr<float>(std::clamp(v - ry, 0, height - 1)));
  };
  std::array<Step3, 4> steps{};
  const int n_steps = w > 1 ? window_steps(w, steps) : 0;
  sc.row.resize(static_cast<std::size_t>(width + w));
  sc.row2.resize(sc.row.size());
  // The vertical windows' rows with their replicated border (rx values before, w - 1 - rx after),
  // so that every horizontal pass is one vectorised loop over in-range reads.
  sc.column.resize(sc.row.size());
  sc.column2.resize(sc.row.size());
  // The horizontal passes of one output row from its padded vertical row, between two row buffers,
  // the last into the output row. Each output is the same expression of the same (clamped) inputs
  // as without the padding: op(op(b[j], b[j + o1]), b[j + o2]) with b the bordered row.
  const auto horizontal = [&](float* dst, float* column) {
    replicate_edges(column, width, rx, w - 1 - rx);
    const float* padded = column - rx;
    if (n_steps == 1) {
      run_pass<Op>(dst, padded, width, steps[0]);
      return;
    }
    float* cur = sc.row.data();
    float* next = sc.row2.data();
    int len = width + w - 1 - reach(steps[0]);
    run_pass<Op>(cur, padded, len, steps[0]);
    for (int k = 1; k + 1 < n_steps; ++k) {
      const Step3& st = steps[static_cast<std::size_t>(k)];
      len -= reach(st);
      run_pass<Op>(next, cur, len, st);
      std::swap(cur, next);
    }
    run_pass<Op>(dst, cur, width, steps[static_cast<std::size_t>(n_steps - 1)]);
  };
  // Where output row y's vertical window goes: the padded row (or the output itself when w == 1).
  const auto column_for = [&](int y, int which) {
    return w == 1 ? out.ptr<float>(y) : (which == 0 ? sc.column.data() : sc.column2.data()) + rx;
  };
  const auto finish = [&](int y, float* column) {
    if (w > 1) horizontal(out.ptr<float>(y), column);
  };
  if (h <= 5) {  // else van Herk / Gil-Werman, tall_windows
    for (int y = 0; y < height;) {
      float* c0 = column_for(y, 0);
      if (h == 1) {
        std::copy(a.ptr<float>(y), a.ptr<float>(y) + width, c0);
        finish(y, c0);
        ++y;
        continue;
      }
      std::array<const float*, 6> r{};
      for (int i = 0; i <= h; ++i) r[static_cast<std::size_t>(i)] = vrow(y + i);
      if (y + 1 == height) {
        combine_rows<Op>(c0, r.data(), h, width);
        finish(y, c0);
        break;
      }
      float* c1 = column_for(y + 1, 1);
      combine_rows_pair<Op>(c0, c1, r.data(), h, width);
      finish(y, c0);
      finish(y + 1, c1);
      y += 2;
    }
    return out;
  }
  tall_windows<Op>(height, width, h, sc, vrow, column_for, finish);
  return out;
}

// ---- box mean: cv::boxFilter(CV_32F, normalize) as OpenCV 4 computes it ----
// Row sums in double: kernels of width 3 and 5 add their terms left to right; wider ones keep a
// running sum s (0, then the first w terms; then s += new - old). The column pass keeps a running
// double sum per column over the row sums: SUM = 0 + the first h - 1 rows; then for every row
// s0 = SUM + newest, out = float(s0 * scale), SUM = s0 - oldest.

// Row sums of `count` (1..4) bordered rows b[k] (doubles, width + w - 1 long) into d[k].
CGPIP_CLONES void row_sums(const double* const* b, double* const* d, int count, int width, int w) {
  if (w == 3) {
    for (int k = 0; k < count; ++k)
      for (int x = 0; x < width; ++x) d[k][x] = b[k][x] + b[k][x + 1] + b[k][x + 2];
    return;
  }
  if (w == 5) {
    for (int k = 0; k < count; ++k)
      for (int x = 0; x < width; ++x)
        d[k][x] = b[k][x] + b[k][x + 1] + b[k][x + 2] + b[k][x + 3] + b[k][x + 4];
    return;
  }
  // Running sums: each row is one long dependency chain, so four rows advance together.
  double s[4] = {0, 0, 0, 0};
  for (int k = 0; k < count; ++k) {
    for (int i = 0; i < w; ++i) s[k] += b[k][i];
    d[k][0] = s[k];
  }
  if (count == 4) {
    const double *b0 = b[0], *b1 = b[1], *b2 = b[2], *b3 = b[3];
    double *d0 = d[0], *d1 = d[1], *d2 = d[2], *d3 = d[3];
    double s0 = s[0], s1 = s[1], s2 = s[2], s3 = s[3];
    for (int x = 0; x + 1 < width; ++x) {
      s0 += b0[x + w] - b0[x];
      s1 += b1[x + w] - b1[x];
      s2 += b2[x + w] - b2[x];
      s3 += b3[x + w] - b3[x];
      d0[x + 1] = s0;
      d1[x + 1] = s1;
      d2[x + 1] = s2;
      d3[x + 1] = s3;
    }
    return;
  }
  for (int k = 0; k < count; ++k) {
    double sk = s[k];
    for (int x = 0; x + 1 < width; ++x) {
      sk += b[k][x + w] - b[k][x];
      d[k][x + 1] = sk;
    }
  }
}

// The row with `left` and `right` replicated pixels, widened to double.
CGPIP_CLONES void bordered_row(const float* s, int width, int left, int right, double* b) {
  for (int j = 0; j < left; ++j) b[j] = s[0];
  for (int x = 0; x < width; ++x) b[left + x] = s[x];
  for (int j = 0; j < right; ++j) b[left + width + j] = s[width - 1];
}

CGPIP_CLONES void column_prefill(double* sum, const double* r, int width) {
  for (int x = 0; x < width; ++x) sum[x] += r[x];
}

CGPIP_CLONES void column_step(double* sum, const double* newest, const double* oldest, double scale,
                              int width, float* out) {
  for (int x = 0; x < width; ++x) {
    const double s0 = sum[x] + newest[x];
    out[x] = static_cast<float>(s0 * scale);
    sum[x] = s0 - oldest[x];
  }
}

}  // namespace

cv::Mat local_min(const cv::Mat& a, int w, int h) { return rect_filter<MinOp>(a, w, h); }
cv::Mat local_max(const cv::Mat& a, int w, int h) { return rect_filter<MaxOp>(a, w, h); }

cv::Mat local_mean(const cv::Mat& a, int w, int h) {
  CV_Assert(a.type() == CV_32FC1);
  const int width = a.cols, height = a.rows;
  // cv::boxFilter's rule for one-pixel-wide images with a non-constant border.
  if (height == 1) h = 1;
  if (width == 1) w = 1;
  const int rx = w / 2, ry = h / 2;
  const double scale = 1. / (w * h);
  Scratch& sc = scratch();
  const std::size_t bw = static_cast<std::size_t>(width + w - 1);
  sc.drows.resize(4 * bw);
  // Ring of row sums, indexed by source row: at most h + 3 rows are live at once.
  // (Rows are computed four at a time up to the newest needed; the oldest is h - 1 before it.)
  const int ring = h + 4;
  sc.ring.resize(static_cast<std::size_t>(ring) * width);
  sc.sum.assign(static_cast<std::size_t>(width), 0.0);
  const auto ring_row = [&](int y) { return sc.ring.data() + static_cast<std::size_t>(y % ring) * width; };
  int computed = 0;  // source rows [0, computed) have their row sums in the ring
  const auto need = [&](int y) {
    while (computed <= y) {
      const int count = std::min(4, height - computed);
      const double* b[4];
      double* d[4];
      for (int k = 0; k < count; ++k) {
        double* bk = sc.drows.data() + k * bw;
        const float* s = a.ptr<float>(computed + k);
        bordered_row(s, width, rx, w - 1 - rx, bk);
        b[k] = bk;
        d[k] = ring_row(computed + k);
      }
      row_sums(b, d, count, width, w);
      computed += count;
    }
    return static_cast<const double*>(ring_row(y));
  };
  const auto src_row = [&](int y) { return std::clamp(y, 0, height - 1); };
  cv::Mat out(a.size(), CV_32FC1);
  for (int i = 0; i < h - 1; ++i) column_prefill(sc.sum.data(), need(src_row(i - ry)), width);
  for (int y = 0; y < height; ++y) {
    const double* newest = need(src_row(y - ry + h - 1));
    const double* oldest = ring_row(src_row(y - ry));
    column_step(sc.sum.data(), newest, oldest, scale, width, out.ptr<float>(y));
  }
  return out;
}

}  // namespace cgpip::detail
