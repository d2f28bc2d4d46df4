// The rectangular min / max filters of cgpip/src/rect_filters.cpp as they were at c66bf4b (before
// issue 19's fourth round), kept verbatim (but for this header, the namespace and the box mean,
// which is not here) as the reference that test_rect_filters.cpp compares the current code with,
// bit for bit, -0 included. Compiled with the tests' flags: the selections do not depend on them.
#include "rect_filters_c66bf4b.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>
#include <vector>

#define CGPIP_CLONES

namespace rect_reference {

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
  std::vector<float> row, row2, column;
  std::vector<double> drows;
  std::vector<double> ring;
  std::vector<double> sum;
  cv::Mat ring_rows;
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

// Down the columns: op over rows j .. j + m - 1 (one such window a row, kept in a ring), then, when
// n > 5, op over up to five of those windows starting m apart and at n - m, with the m in 2..5
// that needs the fewest operations: at most two levels (and 7 operations a value) for n <= 25.
struct RowPlan {
  int first = 1;                // rows in a first-pass window
  std::array<int, 5> second{};  // offsets of the second pass's windows
  int second_count = 0;         // 0: one pass
};
RowPlan plan_rows(int n) {
  RowPlan best;
  best.first = std::min(n, 5);
  if (n <= 5) return best;
  int best_ops = 1 << 30;
  for (int m = 5; m >= 2; --m) {
    RowPlan p;
    p.first = m;
    for (int o = 0; o < n - m && p.second_count < 5; o += m)
      p.second[static_cast<std::size_t>(p.second_count++)] = o;
    if (p.second_count == 5) continue;  // would need more than five windows
    p.second[static_cast<std::size_t>(p.second_count++)] = n - m;
    const int ops = (m - 1) + (p.second_count - 1);
    if (ops < best_ops) {
      best = p;
      best_ops = ops;
    }
  }
  return best;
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

// The first pass along a row, straight from the source: d[j] = op over b[j + offsets] for
// j < n, where b is the row with `left` replicated pixels before it and as many as needed after.
template <class Op>
void first_row_pass(float* d, const float* s, int width, int left, int n, const Step3& st) {
  const int r = reach(st);
  const auto at = [&](int j) { return s[std::clamp(j - left, 0, width - 1)]; };
  const auto one = [&](int j) {
    const float v = Op::apply(at(j), at(j + st.o1));
    return st.o2 > 0 ? Op::apply(v, at(j + st.o2)) : v;
  };
  // Interior: every read inside the row.
  const int lo = std::min(left, n), hi = std::max(lo, std::min(n, width - r + left));
  for (int j = 0; j < lo; ++j) d[j] = one(j);
  if (hi > lo) run_pass<Op>(d + lo, s + (lo - left), hi - lo, st);
  for (int j = hi; j < n; ++j) d[j] = one(j);
}

// One output row at a time, every intermediate in a few rows of L1: the vertical window of row y
// (from the source rows, with the first-pass windows in a ring), then the horizontal passes on
// that row. Max and min over a rectangle can take the two directions in either order.
template <class Op>
cv::Mat rect_filter(const cv::Mat& a, int w, int h) {
  CV_Assert(a.type() == CV_32FC1);
  if (w == 1 && h == 1) return a.clone();  // what cv::erode / cv::dilate do for a 1x1 element
  const int width = a.cols, height = a.rows, rx = w / 2, ry = h / 2;
  cv::Mat out(a.size(), CV_32FC1);
  Scratch& sc = scratch();
  const RowPlan plan = plan_rows(h);
  const auto source_row = [&](int j) {
    return static_cast<const float*>(a.ptr<float>(std::clamp(j - ry, 0, height - 1)));
  };
  // Vertical windows of plan.first source rows: row j covers source rows j - ry .. j - ry + first - 1.
  const auto first_pass = [&](float* dst, int j) {
    std::array<const float*, 5> r{};
    for (int i = 0; i < plan.first; ++i) r[static_cast<std::size_t>(i)] = source_row(j + i);
    combine_rows<Op>(dst, r.data(), plan.first, width);
  };
  const int ring = h;  // first-pass rows y .. y + h - first are live at output row y
  if (plan.second_count > 0) sc.ring_rows.create(ring, width, CV_32FC1);
  int computed = 0;  // first-pass rows [0, computed) have been made
  std::array<Step3, 4> steps{};
  const int n_steps = w > 1 ? window_steps(w, steps) : 0;
  sc.row.resize(static_cast<std::size_t>(width + w));
  sc.row2.resize(sc.row.size());
  sc.column.resize(static_cast<std::size_t>(width));
  for (int y = 0; y < height; ++y) {
    float* dst = out.ptr<float>(y);
    // The vertical window of row y, into `column` (or straight into the output when w == 1).
    float* column = w == 1 ? dst : sc.column.data();
    const float* vertical = column;
    if (h == 1) {
      vertical = a.ptr<float>(y);
      if (w == 1) std::copy(vertical, vertical + width, dst);
    } else if (plan.second_count == 0) {
      first_pass(column, y);
    } else {
      for (; computed <= y + h - plan.first; ++computed)
        first_pass(sc.ring_rows.ptr<float>(computed % ring), computed);
      std::array<const float*, 5> r{};
      for (int i = 0; i < plan.second_count; ++i)
        r[static_cast<std::size_t>(i)] =
            sc.ring_rows.ptr<float>((y + plan.second[static_cast<std::size_t>(i)]) % ring);
      combine_rows<Op>(column, r.data(), plan.second_count, width);
    }
    if (w == 1) continue;
    // Horizontal passes between two row buffers, the last into the output row.
    if (n_steps == 1) {
      first_row_pass<Op>(dst, vertical, width, rx, width, steps[0]);
      continue;
    }
    float* cur = sc.row.data();
    float* next = sc.row2.data();
    int len = width + w - 1 - reach(steps[0]);
    first_row_pass<Op>(cur, vertical, width, rx, len, steps[0]);
    for (int k = 1; k + 1 < n_steps; ++k) {
      const Step3& st = steps[static_cast<std::size_t>(k)];
      len -= reach(st);
      run_pass<Op>(next, cur, len, st);
      std::swap(cur, next);
    }
    run_pass<Op>(dst, cur, width, steps[static_cast<std::size_t>(n_steps - 1)]);
  }
  return out;
}

}  // namespace

cv::Mat local_min(const cv::Mat& a, int w, int h) { return rect_filter<MinOp>(a, w, h); }
cv::Mat local_max(const cv::Mat& a, int w, int h) { return rect_filter<MaxOp>(a, w, h); }

}  // namespace rect_reference
