// The pointwise kernels that skip the output clamp (issue 19): their result is an input, a
// constant in range or a mean of inputs, so on every image the evaluator makes (finite, within
// +-1e9: the output policy) they must equal the previous implementation, which clamped, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <random>
#include <span>
#include <string>

#include "cgpip/functions.hpp"

namespace {

using cgpip::Params;

constexpr float kLimit = 1e9f;

float clampf(float v) {
  if (std::isnan(v)) return 0.0f;
  return std::min(std::max(v, -kLimit), kLimit);
}

cv::Mat run(std::string_view name, const cv::Mat& a, const cv::Mat& b, const Params& p) {
  const int i = cgpip::function_index(name);
  EXPECT_GE(i, 0) << name;
  return cgpip::function_table()[static_cast<std::size_t>(i)].eval(a, b, p);
}

// Values the evaluator can pass: small, huge, the limits, signed zeros and subnormals.
cv::Mat random_image(std::mt19937& rng, cv::Size size, int kind) {
  cv::Mat m(size, CV_32FC1);
  std::uniform_real_distribution<float> small(-300.0f, 300.0f), huge(-kLimit, kLimit);
  std::uniform_int_distribution<int> pick(0, 9);
  const float special[] = {0.0f, -0.0f, kLimit, -kLimit, 1e-40f, -1e-40f, 255.0f, 87.0f, -87.0f, 1.0f};
  // A plain loop: forEach runs in parallel, and one engine shared by threads is a data race
  // (and a different image on every run).
  for (int r = 0; r < m.rows; ++r)
    for (float& v : std::span(m.ptr<float>(r), static_cast<std::size_t>(m.cols)))
      v = kind == 0 ? small(rng) : (kind == 1 ? huge(rng) : special[pick(rng)]);
  return m;
}

bool bitwise_equal(const cv::Mat& x, const cv::Mat& y) {
  if (x.size() != y.size() || x.type() != y.type()) return false;
  for (int r = 0; r < x.rows; ++r)
    if (std::memcmp(x.ptr(r), y.ptr(r), static_cast<std::size_t>(x.cols) * sizeof(float)) != 0) return false;
  return true;
}

template <class F>
cv::Mat clamped1(const cv::Mat& a, F f) {
  cv::Mat out(a.size(), CV_32FC1);
  for (int r = 0; r < a.rows; ++r)
    for (int c = 0; c < a.cols; ++c) out.at<float>(r, c) = clampf(f(a.at<float>(r, c)));
  return out;
}
template <class F>
cv::Mat clamped2(const cv::Mat& a, const cv::Mat& b, F f) {
  cv::Mat out(a.size(), CV_32FC1);
  for (int r = 0; r < a.rows; ++r)
    for (int c = 0; c < a.cols; ++c) out.at<float>(r, c) = clampf(f(a.at<float>(r, c), b.at<float>(r, c)));
  return out;
}

// The kernels as they were: the same formulas, every map followed by the clamp.
cv::Mat previous(std::string_view name, const cv::Mat& a, const cv::Mat& b, const Params& p) {
  const float c = clampf(p.p0);
  if (name == "AVG") return clamped2(a, b, [](float x, float y) { return 0.5f * x + 0.5f * y; });
  if (name == "MIN") return clamped2(a, b, [](float x, float y) { return y < x ? y : x; });
  if (name == "MAX") return clamped2(a, b, [](float x, float y) { return y > x ? y : x; });
  if (name == "MINC") return clamped1(a, [c](float x) { return c < x ? c : x; });
  if (name == "MAXC") return clamped1(a, [c](float x) { return c > x ? c : x; });
  if (name == "ABS") return clamped1(a, [](float x) { return std::abs(x); });
  if (name == "CLAMP") return clamped1(a, [](float x) { return std::min(std::max(x, 0.0f), 255.0f); });
  if (name == "THRESHOLD") return clamped1(a, [c](float x) { return x > c ? 255.0f : 0.0f; });
  if (name == "THRESHOLD_INV") return clamped1(a, [c](float x) { return x > c ? 0.0f : 255.0f; });
  if (name == "IN_RANGE") {
    const float w = 8.0f * static_cast<float>(std::abs(std::clamp(p.p1, -16, 16)) + 1);
    return clamped1(a, [c, w](float x) { return std::abs(x - c) <= w ? 255.0f : 0.0f; });
  }
  cv::Mat out;
  if (name == "LOG") {
    cv::log(clamped1(a, [](float x) { return 1.0f + std::abs(x); }), out);
    return out;
  }
  if (name == "EXP") {
    cv::exp(clamped1(a, [](float x) { return std::clamp(x, -87.0f, 20.0f); }), out);
    return out;
  }
  if (name == "SQRT") {
    cv::sqrt(clamped1(a, [](float x) { return std::abs(x); }), out);
    return out;
  }
  if (name == "POW") {
    const double e = std::clamp(static_cast<double>(c) / 64.0, -4.0, 4.0);
    const float lo = e < 0.0 ? 1e-3f : 0.0f;
    cv::pow(clamped1(a, [lo](float x) { return std::max(std::abs(x), lo); }), e, out);
    return clamped1(out, [](float x) { return x; });
  }
  if (name == "SIGMOID") {
    const float inv_s = -1.0f / static_cast<float>(2 * std::max(1, std::abs(std::clamp(p.p1, -16, 16))));
    cv::Mat t = clamped1(a, [c, inv_s](float x) { return std::clamp((x - c) * inv_s, -87.0f, 87.0f); });
    cv::exp(t, t);
    return clamped1(t, [](float x) { return 255.0f / (1.0f + x); });
  }
  if (name == "NORMALISE") {
    double lo = 0, hi = 0;
    cv::minMaxLoc(a, &lo, &hi);
    const double range = hi - lo;
    if (!(range > 0.0) || !std::isfinite(range)) return cv::Mat::zeros(a.size(), CV_32FC1);
    const double scale = 255.0 / range;
    return clamped1(
        a, [lo, scale](float x) { return static_cast<float>((static_cast<double>(x) - lo) * scale); });
  }
  ADD_FAILURE() << "no reference for " << name;
  return {};
}

TEST(UnclampedKernels, EqualTheClampedImplementationBitForBit) {
  const char* const names[] = {"AVG",   "MIN",       "MAX",           "MINC",     "MAXC", "ABS",
                               "CLAMP", "THRESHOLD", "THRESHOLD_INV", "IN_RANGE", "LOG",  "EXP",
                               "SQRT",  "POW",       "SIGMOID",       "NORMALISE"};
  const cv::Size sizes[] = {{1, 1}, {1, 9}, {9, 1}, {3, 5}, {67, 31}, {321, 241}};
  const float p0s[] = {0.0f, 12.5f, -300.0f, 255.0f, 1e9f, -1e9f, 3e9f, NAN, -256.0f, 64.0f};
  std::mt19937 rng(19);
  int checked = 0;
  for (const cv::Size size : sizes) {
    for (int kind = 0; kind < 3; ++kind) {
      const cv::Mat a = random_image(rng, size, kind), b = random_image(rng, size, (kind + 1) % 3);
      for (const char* name : names) {
        for (const float p0 : p0s) {
          for (const int p1 : {0, 1, -5, 16}) {
            Params p;
            p.p0 = p0;
            p.p1 = p1;
            SCOPED_TRACE(::testing::Message()
                         << name << " " << size << " kind " << kind << " p0=" << p0 << " p1=" << p1);
            ASSERT_TRUE(bitwise_equal(run(name, a, b, p), previous(name, a, b, p)));
            ++checked;
          }
        }
      }
    }
  }
  EXPECT_EQ(checked, 6 * 3 * 16 * 10 * 4);
}

}  // namespace
