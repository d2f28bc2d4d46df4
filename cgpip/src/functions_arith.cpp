// Pointwise kernels: constants, two-image arithmetic, arithmetic with p0, pointwise maths,
// global thresholds and global statistics. Most are one fused loop (map1 / map2): one pass, one
// allocation; the transcendental ones add one vectorised OpenCV pass (cv::log, cv::exp, cv::pow).
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "kernels.hpp"

namespace cgpip::detail {

using cv::Mat;

namespace {

// cmpord + and: NaN -> +0; max(v, lo) = v > lo ? v : lo; min(v, hi) = v < hi ? v : hi. For every
// non-NaN v that is clampf's result (at v == -kLimit or kLimit both give the bound).
void clamp_span_baseline(float* d, int n) {
  int x = 0;
#if defined(__SSE2__)
  const __m128 lo = _mm_set1_ps(-kLimit), hi = _mm_set1_ps(kLimit);
  for (; x + 4 <= n; x += 4) {
    __m128 v = _mm_loadu_ps(d + x);
    v = _mm_and_ps(v, _mm_cmpord_ps(v, v));
    _mm_storeu_ps(d + x, _mm_min_ps(_mm_max_ps(v, lo), hi));
  }
#endif
  for (; x < n; ++x) d[x] = clampf(d[x]);
}

#if defined(__x86_64__) && defined(__GNUC__)
[[gnu::target("avx2")]] void clamp_span_avx2(float* d, int n) {
  int x = 0;
  const __m256 lo = _mm256_set1_ps(-kLimit), hi = _mm256_set1_ps(kLimit);
  for (; x + 8 <= n; x += 8) {
    __m256 v = _mm256_loadu_ps(d + x);
    v = _mm256_and_ps(v, _mm256_cmp_ps(v, v, _CMP_ORD_Q));
    _mm256_storeu_ps(d + x, _mm256_min_ps(_mm256_max_ps(v, lo), hi));
  }
  for (; x < n; ++x) d[x] = clampf(d[x]);
}
#endif

using ClampSpan = void (*)(float*, int);
ClampSpan pick_clamp_span() {
#if defined(__x86_64__) && defined(__GNUC__)
  if (__builtin_cpu_supports("avx2")) return clamp_span_avx2;
#endif
  return clamp_span_baseline;
}

}  // namespace

void clamp_span(float* d, int n) {
  static const ClampSpan impl = pick_clamp_span();
  impl(d, n);
}

void sanitize(Mat& m) {
  const bool flat = m.isContinuous();
  const int rows = flat ? 1 : m.rows;
  const int cols = flat ? m.rows * m.cols : m.cols;
  for (int y = 0; y < rows; ++y) clamp_span(m.ptr<float>(y), cols);
}

// The integer shrink factor 2, 3 or 4 from |p0| (thirds of [0, 255]). Integer factors take
// OpenCV's fast area-averaging path: 40 us a 320x240 frame instead of 300 us for a fraction.
int shrink_factor(float p0) {
  const float m = std::min(std::abs(real_param(p0)), 255.0f);
  return m < 85.0f ? 2 : (m < 170.0f ? 3 : 4);
}

// convertTo saturates (huge values to 0 / 255) and is vectorised; inputs are finite by contract.
Mat to_u8(const Mat& a) {
  Mat out;
  a.convertTo(out, CV_8U);
  return out;
}

// ---- input / constant ----

namespace {
// An image filled with v (std::fill vectorises; Mat(size, type, Scalar) converts per pixel).
Mat constant_image(cv::Size size, float v) {
  Mat out(size, CV_32FC1);
  std::fill_n(out.ptr<float>(), out.total(), v);
  return out;
}
}  // namespace

Mat k_const(const Mat& a, const Mat&, const Params& p) { return constant_image(a.size(), real_param(p.p0)); }

// Outputs are immutable by convention, so the identity may share the input's buffer (copied only
// when it is a non-continuous view, since outputs must be continuous).
Mat k_nop(const Mat& a, const Mat&, const Params&) { return a.isContinuous() ? a : a.clone(); }

// ---- two-image arithmetic ----

Mat k_add(const Mat& a, const Mat& b, const Params&) {
  return map2(a, b, [](float x, float y) { return x + y; });
}
Mat k_sub(const Mat& a, const Mat& b, const Params&) {
  return map2(a, b, [](float x, float y) { return x - y; });
}
Mat k_mul(const Mat& a, const Mat& b, const Params&) {
  return map2(a, b, [](float x, float y) { return x * y; });
}
Mat k_div(const Mat& a, const Mat& b, const Params&) {
  // Dividing by 1 where protected gives exactly a. Two plain loops: GCC will not vectorise the
  // fused version (a division fed by a select), these it does.
  Mat out(a.size(), CV_32FC1);
  for (int y = 0; y < a.rows; ++y) {
    const float* s = a.ptr<float>(y);
    const float* t = b.ptr<float>(y);
    float* d = out.ptr<float>(y);
    for (int x = 0; x < a.cols; ++x) d[x] = std::abs(t[x]) < 1e-6f ? 1.0f : t[x];
    for (int x = 0; x < a.cols; ++x) d[x] = s[x] / d[x];
    clamp_span(d, a.cols);
  }
  return out;
}
// Halves first so the sum cannot overflow (nor leave the inputs' range: no clamp).
Mat k_avg(const Mat& a, const Mat& b, const Params&) {
  return map2<false>(a, b, [](float x, float y) { return 0.5f * x + 0.5f * y; });
}
Mat k_absdiff(const Mat& a, const Mat& b, const Params&) {
  return map2(a, b, [](float x, float y) { return std::abs(x - y); });
}
Mat k_min(const Mat& a, const Mat& b, const Params&) {
  return map2<false>(a, b, [](float x, float y) { return y < x ? y : x; });
}
Mat k_max(const Mat& a, const Mat& b, const Params&) {
  return map2<false>(a, b, [](float x, float y) { return y > x ? y : x; });
}

// ---- arithmetic with p0 ----

Mat k_addc(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  return map1(a, [c](float x) { return x + c; });
}
Mat k_subc(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  return map1(a, [c](float x) { return x - c; });
}
Mat k_mulc(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  return map1(a, [c](float x) { return x * c; });
}
Mat k_minc(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  return map1<false>(a, [c](float x) { return c < x ? c : x; });
}
Mat k_maxc(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  return map1<false>(a, [c](float x) { return c > x ? c : x; });
}

// ---- pointwise maths (cv::log / cv::exp are vectorised and deterministic) ----

Mat k_log(const Mat& a, const Mat&, const Params&) {
  Mat t = map1<false>(a, [](float x) { return 1.0f + std::abs(x); });
  Mat out;
  cv::log(t, out);
  return out;  // log(1 + |x|) of a clamped value is finite and <= 21
}

Mat k_exp(const Mat& a, const Mat&, const Params&) {
  Mat t = map1<false>(a, [](float x) { return std::clamp(x, -87.0f, 20.0f); });
  Mat out;
  cv::exp(t, out);
  return out;  // at most e^20 ~ 4.9e8
}

// std::sqrt in a loop does not vectorise (errno); cv::sqrt does.
Mat k_sqrt(const Mat& a, const Mat&, const Params&) {
  Mat t = map1<false>(a, [](float x) { return std::abs(x); });
  cv::sqrt(t, t);
  return t;
}

void magnitude_into(Mat& x, const Mat& y) {
  cv::magnitude(x, y, x);
  sanitize(x);
}

Mat k_pow(const Mat& a, const Mat&, const Params& p) {
  const double e = std::clamp(static_cast<double>(real_param(p.p0)) / 64.0, -4.0, 4.0);
  // A negative exponent gets a base of at least 1e-3, so 0^e stays finite.
  const float lo = e < 0.0 ? 1e-3f : 0.0f;
  Mat t = map1<false>(a, [lo](float x) { return std::max(std::abs(x), lo); });
  Mat out;
  cv::pow(t, e, out);
  sanitize(out);
  return out;
}

Mat k_abs(const Mat& a, const Mat&, const Params&) {
  return map1<false>(a, [](float x) { return std::abs(x); });
}
Mat k_invert(const Mat& a, const Mat&, const Params&) {
  return map1(a, [](float x) { return 255.0f - x; });
}
Mat k_square(const Mat& a, const Mat&, const Params&) {
  return map1(a, [](float x) { return x * x; });
}
Mat k_clamp(const Mat& a, const Mat&, const Params&) {
  return map1<false>(a, [](float x) {
    x = x < 0.0f ? 0.0f : x;
    return x > 255.0f ? 255.0f : x;
  });
}

Mat k_sigmoid(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  const float inv_s = -1.0f / static_cast<float>(2 * iterations_or_half(p.p1));
  Mat t = map1<false>(a, [c, inv_s](float x) { return std::clamp((x - c) * inv_s, -87.0f, 87.0f); });
  cv::exp(t, t);  // t is ours: in place is fine
  return map1<false>(t, [](float x) { return 255.0f / (1.0f + x); });
}

// ---- global thresholds ----

Mat k_threshold(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  return map1<false>(a, [c](float x) { return x > c ? 255.0f : 0.0f; });
}
Mat k_threshold_inv(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  return map1<false>(a, [c](float x) { return x > c ? 0.0f : 255.0f; });
}
Mat k_in_range(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  const float w = 8.0f * static_cast<float>(std::abs(int_param(p.p1)) + 1);
  return map1<false>(a, [c, w](float x) { return std::abs(x - c) <= w ? 255.0f : 0.0f; });
}

// ---- global statistics ----

namespace {
// Min and max in double, ignoring nothing: inputs are finite by contract.
void min_max(const Mat& a, double& lo, double& hi) { cv::minMaxLoc(a, &lo, &hi); }
Mat filled(const Mat& a, double v) { return constant_image(a.size(), clampf(static_cast<float>(v))); }
}  // namespace

Mat k_min_value(const Mat& a, const Mat&, const Params&) {
  double lo = 0, hi = 0;
  min_max(a, lo, hi);
  return filled(a, lo);
}
Mat k_max_value(const Mat& a, const Mat&, const Params&) {
  double lo = 0, hi = 0;
  min_max(a, lo, hi);
  return filled(a, hi);
}
// cv::mean accumulates in double sequentially: deterministic for any thread count.
Mat k_avg_value(const Mat& a, const Mat&, const Params&) { return filled(a, cv::mean(a)[0]); }

Mat k_normalise(const Mat& a, const Mat&, const Params&) {
  double lo = 0, hi = 0;
  min_max(a, lo, hi);
  const double range = hi - lo;
  if (!(range > 0.0) || !std::isfinite(range)) return Mat::zeros(a.size(), CV_32FC1);
  const double scale = 255.0 / range;
  return map1<false>(
      a, [lo, scale](float x) { return static_cast<float>((static_cast<double>(x) - lo) * scale); });
}

}  // namespace cgpip::detail
