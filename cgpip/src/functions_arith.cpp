// Pointwise kernels: constants, two-image arithmetic, arithmetic with p0, pointwise maths,
// global thresholds and global statistics. Most are one fused loop (map1 / map2): one pass, one
// allocation; the transcendental ones add one vectorised OpenCV pass (cv::log, cv::exp, cv::pow).
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "kernels.hpp"

namespace cgpip::detail {

using cv::Mat;

void sanitize(Mat& m) {
  const bool flat = m.isContinuous();
  const int rows = flat ? 1 : m.rows;
  const int cols = flat ? m.rows * m.cols : m.cols;
  for (int y = 0; y < rows; ++y) {
    float* d = m.ptr<float>(y);
    for (int x = 0; x < cols; ++x) d[x] = clampf(d[x]);
  }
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

Mat k_const(const Mat& a, const Mat&, const Params& p) {
  return Mat(a.size(), CV_32FC1, cv::Scalar(real_param(p.p0)));
}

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
    for (int x = 0; x < a.cols; ++x) d[x] = clampf(s[x] / d[x]);
  }
  return out;
}
// Halves first so the sum cannot overflow.
Mat k_avg(const Mat& a, const Mat& b, const Params&) {
  return map2(a, b, [](float x, float y) { return 0.5f * x + 0.5f * y; });
}
Mat k_absdiff(const Mat& a, const Mat& b, const Params&) {
  return map2(a, b, [](float x, float y) { return std::abs(x - y); });
}
Mat k_min(const Mat& a, const Mat& b, const Params&) {
  return map2(a, b, [](float x, float y) { return y < x ? y : x; });
}
Mat k_max(const Mat& a, const Mat& b, const Params&) {
  return map2(a, b, [](float x, float y) { return y > x ? y : x; });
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
  return map1(a, [c](float x) { return c < x ? c : x; });
}
Mat k_maxc(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  return map1(a, [c](float x) { return c > x ? c : x; });
}

// ---- pointwise maths (cv::log / cv::exp are vectorised and deterministic) ----

Mat k_log(const Mat& a, const Mat&, const Params&) {
  Mat t = map1(a, [](float x) { return 1.0f + std::abs(x); });
  Mat out;
  cv::log(t, out);
  return out;  // log(1 + |x|) of a clamped value is finite and <= 21
}

Mat k_exp(const Mat& a, const Mat&, const Params&) {
  Mat t = map1(a, [](float x) { return std::clamp(x, -87.0f, 20.0f); });
  Mat out;
  cv::exp(t, out);
  return out;  // at most e^20 ~ 4.9e8
}

// std::sqrt in a loop does not vectorise (errno); cv::sqrt does.
Mat k_sqrt(const Mat& a, const Mat&, const Params&) {
  Mat t = map1(a, [](float x) { return std::abs(x); });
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
  Mat t = map1(a, [lo](float x) { return std::max(std::abs(x), lo); });
  Mat out;
  cv::pow(t, e, out);
  sanitize(out);
  return out;
}

Mat k_abs(const Mat& a, const Mat&, const Params&) {
  return map1(a, [](float x) { return std::abs(x); });
}
Mat k_invert(const Mat& a, const Mat&, const Params&) {
  return map1(a, [](float x) { return 255.0f - x; });
}
Mat k_square(const Mat& a, const Mat&, const Params&) {
  return map1(a, [](float x) { return x * x; });
}
Mat k_clamp(const Mat& a, const Mat&, const Params&) {
  return map1(a, [](float x) {
    x = x < 0.0f ? 0.0f : x;
    return x > 255.0f ? 255.0f : x;
  });
}

Mat k_sigmoid(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  const float inv_s = -1.0f / static_cast<float>(2 * iterations_or_half(p.p1));
  Mat t = map1(a, [c, inv_s](float x) { return std::clamp((x - c) * inv_s, -87.0f, 87.0f); });
  cv::exp(t, t);  // t is ours: in place is fine
  return map1(t, [](float x) { return 255.0f / (1.0f + x); });
}

// ---- global thresholds ----

Mat k_threshold(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  return map1(a, [c](float x) { return x > c ? 255.0f : 0.0f; });
}
Mat k_threshold_inv(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  return map1(a, [c](float x) { return x > c ? 0.0f : 255.0f; });
}
Mat k_in_range(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  const float w = 8.0f * static_cast<float>(std::abs(int_param(p.p1)) + 1);
  return map1(a, [c, w](float x) { return std::abs(x - c) <= w ? 255.0f : 0.0f; });
}

// ---- global statistics ----

namespace {
// Min and max in double, ignoring nothing: inputs are finite by contract.
void min_max(const Mat& a, double& lo, double& hi) { cv::minMaxLoc(a, &lo, &hi); }
Mat filled(const Mat& a, double v) {
  return Mat(a.size(), CV_32FC1, cv::Scalar(clampf(static_cast<float>(v))));
}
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
  return map1(a, [lo, scale](float x) { return static_cast<float>((static_cast<double>(x) - lo) * scale); });
}

}  // namespace cgpip::detail
