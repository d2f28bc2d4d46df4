// Internal: the kernels behind the function table and the helpers they share. Not public API.
//
// Output policy (documented once here, relied on by the table's docs): every kernel that can
// produce a non-finite or huge value passes its result through a clamp that maps NaN to 0 and
// clamps to [-kLimit, kLimit]. Kernels whose output is a selection or ordering of input values
// (MIN, SHIFT, morphology, ...) or a fixed set ({0, 255}) need no clamp. All filters use
// BORDER_REPLICATE, which is defined for every image size down to 1x1.
#pragma once

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "cgpip/function_signatures.hpp"
#include "cgpip/functions.hpp"

namespace cgpip::detail {

inline constexpr float kLimit = 1e9f;
// ISOLATED: a view into a larger image is filtered as if it were the whole image.
inline constexpr int kBorder = cv::BORDER_REPLICATE | cv::BORDER_ISOLATED;

// NaN -> 0, then clamp to [-kLimit, kLimit]. Written as plain selects so loops vectorise.
inline float clampf(float v) {
  v = (v == v) ? v : 0.0f;
  v = v < -kLimit ? -kLimit : v;
  return v > kLimit ? kLimit : v;
}

// Real parameter as the kernels see it: NaN -> 0, clamped to [-kLimit, kLimit].
inline float real_param(float p0) { return clampf(p0); }

// Integer parameter clamped into its gene range (also keeps |p| from overflowing at INT_MIN).
inline int int_param(int p) { return std::clamp(p, kP12Min, kP12Max); }

// Shrink factor of RESCALE and RESIZE_THEN_GABOR: 1 - 0.75 * min(|p0|, 255) / 255, in [0.25, 1].
int shrink_factor(float p0);

// In-place clamp of an image this kernel owns (see the output policy above).
void sanitize(cv::Mat& m);

// d[i] = clampf(d[i]) for i < n with SSE / AVX2 min and max (GCC makes four compares and
// selects of the scalar clampf, and no AVX2 without a target); the same values as clampf.
void clamp_span(float* d, int n);

// The loops below first compute f over a block of at most kBlock pixels, then clamp the block
// while it is still in L1: two tight vectorised loops instead of one fused, select-heavy one.
inline constexpr int kBlock = 1024;

// out[i] = f(a[i]) (Clamp: then clampf), into a new continuous image. Without the clamp only for
// an f whose result is an input, a constant in range or a mean of inputs: with every input finite
// and within +-kLimit (the output policy) the clamp would return it unchanged, -0 included.
template <bool Clamp = true, class F>
cv::Mat map1(const cv::Mat& a, F f) {
  cv::Mat out(a.size(), CV_32FC1);
  const bool flat = a.isContinuous();
  const int rows = flat ? 1 : a.rows;
  const int cols = flat ? a.rows * a.cols : a.cols;
  for (int y = 0; y < rows; ++y) {
    const float* s = a.ptr<float>(y);
    float* d = out.ptr<float>(y);
    for (int x0 = 0; x0 < cols; x0 += kBlock) {
      const int n = std::min(kBlock, cols - x0);
      for (int x = x0; x < x0 + n; ++x) d[x] = f(s[x]);
      if constexpr (Clamp) clamp_span(d + x0, n);
    }
  }
  return out;
}

// out[i] = f(a[i], b[i]) (Clamp: then clampf, as map1), into a new continuous image.
template <bool Clamp = true, class F>
cv::Mat map2(const cv::Mat& a, const cv::Mat& b, F f) {
  cv::Mat out(a.size(), CV_32FC1);
  const bool flat = a.isContinuous() && b.isContinuous();
  const int rows = flat ? 1 : a.rows;
  const int cols = flat ? a.rows * a.cols : a.cols;
  for (int y = 0; y < rows; ++y) {
    const float* s = a.ptr<float>(y);
    const float* t = b.ptr<float>(y);
    float* d = out.ptr<float>(y);
    for (int x0 = 0; x0 < cols; x0 += kBlock) {
      const int n = std::min(kBlock, cols - x0);
      for (int x = x0; x < x0 + n; ++x) d[x] = f(s[x], t[x]);
      if constexpr (Clamp) clamp_span(d + x0, n);
    }
  }
  return out;
}

// d[i] = clampf(f(d[i], s[i])) in place, for temporaries this kernel owns (saves an allocation).
template <class F>
void combine_into(cv::Mat& dst, const cv::Mat& src, F f) {
  for (int y = 0; y < dst.rows; ++y) {
    float* d = dst.ptr<float>(y);
    const float* s = src.ptr<float>(y);
    for (int x0 = 0; x0 < dst.cols; x0 += kBlock) {
      const int n = std::min(kBlock, dst.cols - x0);
      for (int x = x0; x < x0 + n; ++x) d[x] = f(d[x], s[x]);
      clamp_span(d + x0, n);
    }
  }
}

// sqrt(x^2 + y^2) of two temporaries, written into x; finite and clamped.
void magnitude_into(cv::Mat& x, const cv::Mat& y);

// A saturated 8-bit copy (NaN -> 0), for the OpenCV paths that only take 8-bit images.
cv::Mat to_u8(const cv::Mat& a);

// Rectangular min / max / mean over a w x h window with the shared border (rect_filters.cpp):
// equal to cv::erode / cv::dilate with a w x h rectangle (up to the sign of a zero) and bit for
// bit to cv::boxFilter (CV_32F, normalised), all with kBorder.
cv::Mat local_min(const cv::Mat& a, int w, int h);
cv::Mat local_max(const cv::Mat& a, int w, int h);
cv::Mat local_mean(const cv::Mat& a, int w, int h);

// Magnitude of the cached 9x9 complex Gabor filter for these (raw) genes.
cv::Mat gabor_magnitude(const cv::Mat& a, int freq, int orient);

// Every kernel of cgpip/functions.def (defined in functions_arith.cpp, functions_filter.cpp and
// functions_misc.cpp), as a Kernel.
#define CGPIP_FUNCTION(NAME, METHOD, SIG, KERNEL, DOC) \
  cv::Mat KERNEL(const cv::Mat& a, const cv::Mat& b, const Params& p);
#include "cgpip/functions.def"
#undef CGPIP_FUNCTION

}  // namespace cgpip::detail
