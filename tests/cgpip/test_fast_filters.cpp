// The neighbourhood kernels the evaluator runs most (morphology, local min / max / mean and what is
// built on them) have their own implementations. Saved genomes must keep meaning the same filter,
// so each one is checked against the OpenCV calls it replaces (bit for bit; for min and max up to
// the sign of a zero), on random images of every awkward size, with values from 0..255 up to
// +-FLT_MAX, and every kernel size.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "cgpip/functions.hpp"

namespace {

using cgpip::Params;

constexpr int kBorder = cv::BORDER_REPLICATE | cv::BORDER_ISOLATED;
constexpr float kLimit = 1e9f;

cv::Mat run(std::string_view name, const cv::Mat& a, const Params& p) {
  const int i = cgpip::function_index(name);
  EXPECT_GE(i, 0) << name;
  return cgpip::function_table()[static_cast<std::size_t>(i)].eval(a, a, p);
}

// The documented clamp of the function table: NaN -> 0, then [-1e9, 1e9].
float clampf(float v) {
  if (std::isnan(v)) return 0.0f;
  return std::min(std::max(v, -kLimit), kLimit);
}
cv::Mat sanitized(cv::Mat m) {
  m.forEach<float>([](float& v, const int*) { v = clampf(v); });
  return m;
}

cv::Mat rect(int w, int h) { return cv::getStructuringElement(cv::MORPH_RECT, cv::Size(w, h)); }
int k_of(int p) { return 2 * std::min(std::abs(p), 8) + 1; }
int side_of(int p1) { return 2 * std::min(std::max(1, std::abs(p1)), 8) + 1; }

// The OpenCV formulation of each kernel (what the function table computed before it had its own
// filters), for every gene the kernel reads.
cv::Mat reference(std::string_view name, const cv::Mat& a, const Params& p) {
  cv::Mat out;
  const int side = side_of(p.p1);
  const auto morph = [&](int op) {
    cv::morphologyEx(a, out, op, rect(side, side), cv::Point(-1, -1), 1, kBorder);
    return out;
  };
  const auto box = [&](const cv::Mat& x, int w, int h) {
    cv::Mat m;
    cv::boxFilter(x, m, CV_32F, cv::Size(w, h), cv::Point(-1, -1), true, kBorder);
    return m;
  };
  if (name == "DILATE") return morph(cv::MORPH_DILATE);
  if (name == "ERODE") return morph(cv::MORPH_ERODE);
  if (name == "OPEN") return morph(cv::MORPH_OPEN);
  if (name == "CLOSE") return morph(cv::MORPH_CLOSE);
  if (name == "MORPH_GRADIENT") return sanitized(morph(cv::MORPH_GRADIENT));
  if (name == "TOPHAT") return sanitized(morph(cv::MORPH_TOPHAT));
  if (name == "BLACKHAT") return sanitized(morph(cv::MORPH_BLACKHAT));
  const int w = k_of(p.p1), h = k_of(p.p2);
  if (name == "LOCAL_MIN") {
    cv::erode(a, out, rect(w, h), cv::Point(-1, -1), 1, kBorder);
    return out;
  }
  if (name == "LOCAL_MAX") {
    cv::dilate(a, out, rect(w, h), cv::Point(-1, -1), 1, kBorder);
    return out;
  }
  if (name == "LOCAL_AVG") return sanitized(box(a, w, h));
  if (name == "BLUR") return w == 1 ? a.clone() : sanitized(box(a, w, w));
  if (name == "ADAPTIVE_THRESHOLD") {
    const int k = 2 * std::max(1, std::abs(p.p1)) + 1;
    const cv::Mat m = box(a, k, k);
    out.create(a.size(), CV_32FC1);
    for (int y = 0; y < a.rows; ++y)
      for (int x = 0; x < a.cols; ++x)
        out.at<float>(y, x) = a.at<float>(y, x) > m.at<float>(y, x) - clampf(p.p0) ? 255.0f : 0.0f;
    return out;
  }
  if (name == "LOCAL_STD") {
    cv::Mat sq;
    cv::multiply(a, a, sq);
    cv::Mat m = box(a, w, h);
    const cv::Mat m2 = box(sq, w, h);
    for (int y = 0; y < a.rows; ++y)
      for (int x = 0; x < a.cols; ++x) {
        float v = m2.at<float>(y, x) - m.at<float>(y, x) * m.at<float>(y, x);
        v = v > 0.0f ? v : 0.0f;
        m.at<float>(y, x) = v < kLimit * kLimit ? v : kLimit * kLimit;
      }
    cv::sqrt(m, m);
    return m;
  }
  if (name == "LOCAL_NORMALISE") {
    cv::Mat lo, hi;
    cv::erode(a, lo, rect(w, h), cv::Point(-1, -1), 1, kBorder);
    cv::dilate(a, hi, rect(w, h), cv::Point(-1, -1), 1, kBorder);
    for (int y = 0; y < a.rows; ++y)
      for (int x = 0; x < a.cols; ++x) {
        const float r = hi.at<float>(y, x) - lo.at<float>(y, x);
        const float range = r > 0.0f ? r : 1.0f;
        lo.at<float>(y, x) = clampf(255.0f * ((a.at<float>(y, x) - lo.at<float>(y, x)) / range));
      }
    return lo;
  }
  ADD_FAILURE() << "no reference for " << name;
  return out;
}

bool identical(const cv::Mat& x, const cv::Mat& y) {
  if (x.size() != y.size() || x.type() != y.type()) return false;
  for (int r = 0; r < x.rows; ++r)
    if (std::memcmp(x.ptr(r), y.ptr(r), x.elemSize() * static_cast<std::size_t>(x.cols)) != 0) return false;
  return true;
}

// Min and max of -0 and +0 may return either zero, depending on the order of evaluation; no kernel
// tells the two apart (the genome hash, the comparisons and every other kernel treat them alike),
// so for the selecting filters equal means equal values.
bool same_values(const cv::Mat& x, const cv::Mat& y) {
  if (x.size() != y.size() || x.type() != y.type()) return false;
  for (int r = 0; r < x.rows; ++r)
    for (int c = 0; c < x.cols; ++c) {
      const float u = x.at<float>(r, c), v = y.at<float>(r, c);
      if (!(u == v || (std::isnan(u) && std::isnan(v)))) return false;
    }
  return true;
}

// Box means are sums in a fixed order: those must agree to the bit, signs of zero included.
bool equal(std::string_view name, const cv::Mat& x, const cv::Mat& y) {
  const bool sums =
      name == "LOCAL_AVG" || name == "BLUR" || name == "ADAPTIVE_THRESHOLD" || name == "LOCAL_STD";
  return sums ? identical(x, y) : same_values(x, y);
}

// Values of one of four kinds: grey levels, +-1e9, a wide log-uniform spread with signed zeros,
// and grey levels with +-FLT_MAX and +-1e30 sprinkled in.
cv::Mat random_image(std::mt19937& rng, cv::Size size, int kind) {
  std::uniform_real_distribution<float> grey(0.0f, 255.0f), wide(-1e9f, 1e9f), exponent(-30.0f, 30.0f);
  std::uniform_int_distribution<int> pick(0, 9);
  const float big[] = {FLT_MAX, -FLT_MAX, 1e30f, -1e30f, -0.0f};
  cv::Mat m(size, CV_32FC1);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      float& v = m.at<float>(y, x);
      switch (kind) {
        case 0:
          v = grey(rng);
          break;
        case 1:
          v = wide(rng);
          break;
        case 2:
          v = (pick(rng) < 2 ? -0.0f : 1.0f) * std::exp(exponent(rng)) * (pick(rng) < 5 ? -1.0f : 1.0f);
          break;
        default:
          v = pick(rng) < 5 ? big[pick(rng) % 5] : grey(rng);
          break;
      }
    }
  return m;
}

const char* const kNames[] = {
    "DILATE",    "ERODE",     "OPEN",      "CLOSE", "MORPH_GRADIENT",     "TOPHAT",    "BLACKHAT",
    "LOCAL_MIN", "LOCAL_MAX", "LOCAL_AVG", "BLUR",  "ADAPTIVE_THRESHOLD", "LOCAL_STD", "LOCAL_NORMALISE"};

TEST(FastFilters, EqualTheOpenCvFormulationBitForBit) {
  std::mt19937 rng(7);
  const cv::Size sizes[] = {{1, 1}, {1, 6}, {6, 1}, {2, 3}, {3, 2}, {9, 17}, {17, 9}, {67, 31}};
  int checked = 0;
  for (const cv::Size size : sizes) {
    for (int kind = 0; kind < 4; ++kind) {
      const cv::Mat a = random_image(rng, size, kind);
      for (const char* name : kNames) {
        // FLT_MAX squared is infinite, and OpenCV's running sums then depend on how its filter
        // engine cuts the image into strips. The evaluator never gets there: every image it
        // filters is within +-1e9 (the output policy), so the squares stay finite.
        if (kind == 3 && std::string_view(name) == "LOCAL_STD") continue;
        for (int p1 = 0; p1 <= 9; ++p1) {
          for (int p2 : {0, 1, 2, 4, 8}) {
            Params p;
            p.p1 = (p1 % 2 == 0) ? p1 : -p1;
            p.p2 = p2;
            p.p0 = 12.5f;
            SCOPED_TRACE(::testing::Message() << name << " on " << size.width << "x" << size.height
                                              << " kind " << kind << " p1=" << p.p1 << " p2=" << p.p2);
            ASSERT_TRUE(equal(name, run(name, a, p), reference(name, a, p)));
            ++checked;
          }
        }
      }
    }
  }
  EXPECT_EQ(checked, 8 * (4 * 14 - 1) * 10 * 5);
}

TEST(FastFilters, EqualOpenCvOnAFrameAndOnANonContinuousView) {
  std::mt19937 rng(11);
  const cv::Mat frame = random_image(rng, {320, 240}, 0);
  const cv::Mat view = random_image(rng, {100, 80}, 1)(cv::Rect(7, 5, 61, 43));
  ASSERT_FALSE(view.isContinuous());
  for (const char* name : kNames) {
    for (int p : {1, 3, 8, 16}) {
      Params q;
      q.p1 = p;
      q.p2 = 16 - p;
      SCOPED_TRACE(::testing::Message() << name << " p1=" << q.p1 << " p2=" << q.p2);
      EXPECT_TRUE(equal(name, run(name, frame, q), reference(name, frame, q)));
      EXPECT_TRUE(equal(name, run(name, view, q), reference(name, view, q)));
    }
  }
}

}  // namespace
