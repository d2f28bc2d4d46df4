#include "icv/stereo/disparity.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/ximgproc/disparity_filter.hpp>
#include <stdexcept>
#include <string>

#include "icv/base/error.hpp"

namespace icv::stereo {
namespace {

std::string size_text(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

// SGBM keeps its matching and path costs in 16 bits: on colour images a block of 11 or more (with
// P1/P2 grown by its area) overflows them. Measured on aloe (1282 px) and motorcycle (741 px):
// bad-2.0 about 5% and 6% with block 9, 14% and 32% with 11, 75% with 29.
constexpr int kMaxScaledBlock = 9;

// The odd side nearest `side`, within 3..kMaxScaledBlock.
int scaled_block(double side) {
  int s = static_cast<int>(std::lround(side));
  if (s % 2 == 0) s += (side >= s) ? 1 : -1;
  return std::clamp(s, 3, kMaxScaledBlock);
}

cv::Ptr<cv::StereoSGBM> make_matcher(const SgbmParams& p, int channels) {
  const int area = p.block_size * p.block_size;
  const int p1 = p.p1 > 0 ? p.p1 : 8 * channels * area;
  const int p2 = p.p2 > 0 ? p.p2 : 32 * channels * area;
  return cv::StereoSGBM::create(p.min_disparity, p.num_disparities, p.block_size, p1, p2, p.disp12_max_diff,
                                p.pre_filter_cap, p.uniqueness_ratio, p.speckle_window, p.speckle_range,
                                p.mode);
}

// SGBM's fixed-point output (disparity * 16, below min_disparity * 16 = none) as float pixels.
cv::Mat1f to_float(const cv::Mat& fixed16, int min_disparity) {
  CV_Assert(fixed16.type() == CV_16SC1);
  cv::Mat1f out(fixed16.size());
  const int invalid_below = min_disparity * 16;
  for (int y = 0; y < fixed16.rows; ++y) {
    const short* s = fixed16.ptr<short>(y);
    float* d = out.ptr<float>(y);
    for (int x = 0; x < fixed16.cols; ++x) d[x] = s[x] < invalid_below ? kUnknown : s[x] / 16.0f;
  }
  return out;
}

}  // namespace

SgbmParams SgbmParams::scaled(int from_width, int to_width) const {
  if (from_width <= 0 || to_width <= 0)
    throw std::invalid_argument("SgbmParams::scaled: widths must be positive");
  const double s = static_cast<double>(to_width) / from_width;
  SgbmParams out = *this;
  out.min_disparity = static_cast<int>(std::lround(min_disparity * s));
  out.num_disparities = std::max(16, static_cast<int>(std::ceil(num_disparities * s / 16.0)) * 16);
  out.block_size = scaled_block(block_size * s);
  // Explicit P1/P2 were chosen for the old block area; keep their ratio to it.
  const double area_ratio = static_cast<double>(out.block_size * out.block_size) / (block_size * block_size);
  if (p1 > 0) out.p1 = static_cast<int>(std::lround(p1 * area_ratio));
  if (p2 > 0) out.p2 = static_cast<int>(std::lround(p2 * area_ratio));
  out.speckle_window = static_cast<int>(std::lround(speckle_window * s * s));
  out.speckle_range = std::max(1, static_cast<int>(std::lround(speckle_range * s)));
  if (disp12_max_diff > 0)
    out.disp12_max_diff = std::max(1, static_cast<int>(std::lround(disp12_max_diff * s)));
  return out;
}

void SgbmParams::validate() const {
  auto fail = [](const std::string& what) { throw icv::InputError("SGBM parameters: " + what); };
  if (num_disparities <= 0 || num_disparities % 16 != 0) {
    fail("num_disparities must be a positive multiple of 16, not " + std::to_string(num_disparities));
  }
  if (block_size < 1 || block_size % 2 == 0)
    fail("block_size must be odd and positive, not " + std::to_string(block_size));
  if (p1 < 0 || p2 < 0 || (p1 > 0 && p2 > 0 && p2 <= p1)) fail("P2 must exceed P1 (and both be >= 0)");
  if (pre_filter_cap < 1 || pre_filter_cap > 63) fail("pre_filter_cap must be 1..63");
  if (uniqueness_ratio < 0 || uniqueness_ratio > 100) fail("uniqueness_ratio must be 0..100");
  if (speckle_window < 0 || speckle_range < 0) fail("speckle window and range must be >= 0");
  if (mode < 0 || mode > 3) fail("mode must be 0..3 (cv::StereoSGBM modes)");
}

SgbmParams effective_params(const DisparityOptions& options, int width) {
  if (options.reference_width <= 0) return options.sgbm;
  return options.sgbm.scaled(options.reference_width, width);
}

namespace {

// The disparity of a pair already checked, by `p` (validated), with WLS where asked for.
cv::Mat1f sgbm_disparity(const cv::Mat& left, const cv::Mat& right, const SgbmParams& p,
                         const DisparityOptions& options) {
  cv::Ptr<cv::StereoSGBM> matcher = make_matcher(p, left.channels());
  cv::Mat left16;
  matcher->compute(left, right, left16);
  if (!options.wls) return to_float(left16, p.min_disparity);

  // WLS with left-right confidence: the right view's disparity from the matching right matcher.
  cv::Ptr<cv::StereoMatcher> right_matcher = cv::ximgproc::createRightMatcher(matcher);
  cv::Mat right16;
  right_matcher->compute(right, left, right16);
  cv::Ptr<cv::ximgproc::DisparityWLSFilter> wls = cv::ximgproc::createDisparityWLSFilter(matcher);
  wls->setLambda(options.wls_params.lambda);
  wls->setSigmaColor(options.wls_params.sigma_color);
  cv::Mat filtered16;
  wls->filter(left16, left, filtered16, right16);
  cv::Mat1f out = to_float(filtered16, p.min_disparity);
  // Outside the filter's region (the left band SGBM cannot match, the block's border) there is
  // nothing it could have filtered: unknown, as in SGBM's own output.
  const cv::Rect roi = wls->getROI();
  cv::Mat1b outside(out.size(), 255);
  outside(roi & cv::Rect(0, 0, out.cols, out.rows)).setTo(0);
  out.setTo(kUnknown, outside);
  return out;
}

// sgbm_disparity of the pair padded with black by the bands SGBM cannot match, cropped back.
cv::Mat1f padded_disparity(const cv::Mat& left, const cv::Mat& right, const SgbmParams& p,
                           const DisparityOptions& options, int left_band, int right_band) {
  cv::Mat padded_left, padded_right;
  cv::copyMakeBorder(left, padded_left, 0, 0, left_band, right_band, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  cv::copyMakeBorder(right, padded_right, 0, 0, left_band, right_band, cv::BORDER_CONSTANT,
                     cv::Scalar::all(0));
  return sgbm_disparity(padded_left, padded_right, p, options)(cv::Rect(left_band, 0, left.cols, left.rows))
      .clone();
}

// Leaves a band pixel's disparity d (columns under `left_band` or within `right_band` of the right
// side) only where `from_right`, the right image's own, holds d within 1 px at x - d.
void keep_where_the_right_agrees(cv::Mat1f& out, const cv::Mat1f& from_right, int left_band, int right_band) {
  for (int y = 0; y < out.rows; ++y) {
    for (int x = 0; x < out.cols; ++x) {
      if (x >= left_band && x < out.cols - right_band) continue;
      const float d = out(y, x);
      if (!known(d)) continue;
      const long xr = std::lround(static_cast<float>(x) - d);
      const bool agrees = xr >= 0 && xr < out.cols && known(from_right(y, static_cast<int>(xr))) &&
                          std::abs(from_right(y, static_cast<int>(xr)) - d) <= 1.0f;
      if (!agrees) out(y, x) = kUnknown;
    }
  }
}

}  // namespace

cv::Mat1f compute_disparity(const cv::Mat& left, const cv::Mat& right, const DisparityOptions& options) {
  if (left.empty() || right.empty()) throw icv::InputError("stereo pair: an image is empty");
  if (left.size() != right.size()) {
    throw icv::InputError("stereo pair: the left image is " + size_text(left) + " but the right is " +
                          size_text(right) + "; they must be the same size");
  }
  if (left.type() != right.type() || left.depth() != CV_8U ||
      (left.channels() != 1 && left.channels() != 3)) {
    throw icv::InputError("stereo pair: both images must be 8-bit with 1 or 3 channels, of one type");
  }
  const SgbmParams p = effective_params(options, left.cols);
  p.validate();
  const int left_band = std::max(0, p.min_disparity + p.num_disparities);
  const int right_band = std::max(0, -p.min_disparity);
  const int needed = options.full_width ? p.block_size : p.min_disparity + p.num_disparities + p.block_size;
  if (left.cols <= needed) {
    throw icv::InputError("stereo pair: images " + size_text(left) + " are too narrow for " +
                          std::to_string(p.num_disparities) + " disparities");
  }
  if (!options.full_width) return sgbm_disparity(left, right, p, options);
  cv::Mat1f out = padded_disparity(left, right, p, options, left_band, right_band);
  // In the bands a pixel's match often lies outside the other image, and SGBM then picks a wrong
  // one inside it: a band's disparity is kept only where the right image's own agrees within 1 px.
  DisparityOptions plain = options;
  plain.wls = false;
  cv::Mat flipped_left, flipped_right, right_disparity;
  cv::flip(left, flipped_left, 1);
  cv::flip(right, flipped_right, 1);
  cv::flip(padded_disparity(flipped_right, flipped_left, p, plain, left_band, right_band), right_disparity,
           1);
  keep_where_the_right_agrees(out, right_disparity, left_band, right_band);
  return out;
}

double density(const cv::Mat1f& disparity) {
  if (disparity.empty()) return 0.0;
  std::int64_t n = 0;
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    for (int x = 0; x < disparity.cols; ++x) n += known(d[x]);
  }
  return static_cast<double>(n) / static_cast<double>(disparity.total());
}

}  // namespace icv::stereo
