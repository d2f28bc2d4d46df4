// Gabor filters, histogram equalisation, geometry (wrap-around shifts, rescale) and the distance
// transform.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "kernels.hpp"

namespace cgpip::detail {

using cv::Mat;

namespace {

constexpr int kGaborSide = 9;
constexpr int kFreqs = kGaborFreqMax - kGaborFreqMin + 1;
constexpr int kOrients = kGaborOrientMax - kGaborOrientMin + 1;

struct GaborPair {
  Mat re, im;
};

// A 9x9 complex Gabor kernel: wavelength 2 + f/2, sigma 1 + f/8, aspect 0.5, theta o pi/8,
// normalised so that the envelope sums to 1 (a flat image of value v then gives |g| <= v).
GaborPair make_gabor(int f, int o) {
  const double lambda = 2.0 + 0.5 * f, sigma = 1.0 + 0.125 * f, gamma = 0.5;
  const double theta = o * std::numbers::pi / 8.0;
  const double c = std::cos(theta), s = std::sin(theta);
  constexpr int r = kGaborSide / 2;
  cv::Mat_<double> re(kGaborSide, kGaborSide), im(kGaborSide, kGaborSide);
  double total = 0.0;
  for (int y = -r; y <= r; ++y) {
    for (int x = -r; x <= r; ++x) {
      const double xr = x * c + y * s, yr = -x * s + y * c;
      const double env = std::exp(-(xr * xr + gamma * gamma * yr * yr) / (2.0 * sigma * sigma));
      const double phase = 2.0 * std::numbers::pi * xr / lambda;
      re(y + r, x + r) = env * std::cos(phase);
      im(y + r, x + r) = env * std::sin(phase);
      total += env;
    }
  }
  GaborPair g;
  re.convertTo(g.re, CV_32F, 1.0 / total);
  im.convertTo(g.im, CV_32F, 1.0 / total);
  return g;
}

// Built once on first use; C++ guarantees thread-safe initialisation of function-local statics,
// and afterwards the kernels are only read.
const GaborPair& gabor_kernel(int freq, int orient) {
  static const std::array<GaborPair, kFreqs* kOrients> table = [] {
    std::array<GaborPair, kFreqs * kOrients> t;
    for (int f = 0; f < kFreqs; ++f)
      for (int o = 0; o < kOrients; ++o) t[f * kOrients + o] = make_gabor(f, o + kGaborOrientMin);
    return t;
  }();
  const int f = std::clamp(freq, kGaborFreqMin, kGaborFreqMax) - kGaborFreqMin;
  const int o = std::clamp(orient, kGaborOrientMin, kGaborOrientMax) - kGaborOrientMin;
  return table[f * kOrients + o];
}

// The shrunk size for a factor in [0.25, 1], at least 1x1.
// Area-averaged shrink by an integer factor; an image smaller than the factor stays as it is.
Mat shrink(const Mat& a, int factor) {
  if (a.cols < factor || a.rows < factor) return a;
  Mat s;
  cv::resize(a, s, cv::Size(), 1.0 / factor, 1.0 / factor, cv::INTER_AREA);
  return s;
}

// out(y, x) = a((y - dy) mod h, (x - dx) mod w): the content moves by (dx, dy) and wraps.
Mat shift_wrap(const Mat& a, int dx, int dy) {
  const int w = a.cols, h = a.rows;
  const int sx = ((dx % w) + w) % w, sy = ((dy % h) + h) % h;
  Mat out(a.size(), CV_32FC1);
  for (int y = 0; y < h; ++y) {
    const float* src = a.ptr<float>((y - sy + h) % h);
    float* dst = out.ptr<float>(y);
    std::memcpy(dst + sx, src, sizeof(float) * static_cast<size_t>(w - sx));
    std::memcpy(dst, src + (w - sx), sizeof(float) * static_cast<size_t>(sx));
  }
  return out;
}

}  // namespace

Mat gabor_magnitude(const Mat& a, int freq, int orient) {
  const GaborPair& g = gabor_kernel(freq, orient);
  Mat re, im;
  cv::filter2D(a, re, CV_32F, g.re, cv::Point(-1, -1), 0.0, kBorder);
  cv::filter2D(a, im, CV_32F, g.im, cv::Point(-1, -1), 0.0, kBorder);
  magnitude_into(re, im);
  return re;
}

Mat k_gabor(const Mat& a, const Mat&, const Params& p) {
  return gabor_magnitude(a, p.gabor_freq, p.gabor_orient);
}

Mat k_resize_then_gabor(const Mat& a, const Mat&, const Params& p) {
  const Mat s = shrink(a, shrink_factor(p.p0));
  if (s.size() == a.size()) return gabor_magnitude(a, p.gabor_freq, p.gabor_orient);
  Mat out;
  cv::resize(gabor_magnitude(s, p.gabor_freq, p.gabor_orient), out, a.size(), 0, 0, cv::INTER_LINEAR);
  sanitize(out);
  return out;
}

Mat k_equalise_hist(const Mat& a, const Mat&, const Params&) {
  Mat eq, out;
  cv::equalizeHist(to_u8(a), eq);
  eq.convertTo(out, CV_32F);
  return out;
}

Mat k_shift(const Mat& a, const Mat&, const Params& p) {
  return shift_wrap(a, int_param(p.p1), int_param(p.p2));
}
Mat k_shift_up(const Mat& a, const Mat&, const Params& p) {
  return shift_wrap(a, 0, -iterations_or_half(p.p1));
}
Mat k_shift_down(const Mat& a, const Mat&, const Params& p) {
  return shift_wrap(a, 0, iterations_or_half(p.p1));
}
Mat k_shift_left(const Mat& a, const Mat&, const Params& p) {
  return shift_wrap(a, -iterations_or_half(p.p1), 0);
}
Mat k_shift_right(const Mat& a, const Mat&, const Params& p) {
  return shift_wrap(a, iterations_or_half(p.p1), 0);
}

Mat k_rescale(const Mat& a, const Mat&, const Params& p) {
  const Mat s = shrink(a, shrink_factor(p.p0));
  if (s.size() == a.size()) return a.clone();
  Mat out;
  cv::resize(s, out, a.size(), 0, 0, cv::INTER_LINEAR);
  sanitize(out);
  return out;
}

Mat k_distance_transform(const Mat& a, const Mat&, const Params& p) {
  const float c = real_param(p.p0);
  Mat bin(a.size(), CV_8UC1);
  for (int y = 0; y < a.rows; ++y) {
    const float* s = a.ptr<float>(y);
    uchar* d = bin.ptr<uchar>(y);
    for (int x = 0; x < a.cols; ++x) d[x] = s[x] > c ? 255 : 0;  // vectorises without the count
  }
  const int zeros = static_cast<int>(bin.total()) - cv::countNonZero(bin);
  // No background pixel at all: every distance is "infinite"; define it as rows + cols.
  if (zeros == 0) return Mat(a.size(), CV_32FC1, cv::Scalar(a.rows + a.cols));
  Mat out;
  cv::distanceTransform(bin, out, cv::DIST_L2, 5, CV_32F);
  return out;
}

}  // namespace cgpip::detail
