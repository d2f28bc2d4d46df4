#include "icv/stereo/metrics.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace icv::stereo {

ErrorStats error_stats(const cv::Mat1f& estimate, const cv::Mat1f& truth, double threshold,
                       const cv::Mat1b& region) {
  if (estimate.size() != truth.size())
    throw std::invalid_argument("error_stats: estimate and truth differ in size");
  if (!region.empty() && region.size() != truth.size()) {
    throw std::invalid_argument("error_stats: region and truth differ in size");
  }
  if (!(threshold > 0.0) || !std::isfinite(threshold)) {
    throw std::invalid_argument("error_stats: the bad-pixel threshold must be positive");
  }
  std::int64_t truth_n = 0, evaluated = 0, bad = 0;
  double sum_abs = 0.0, sum_sq = 0.0;
  for (int y = 0; y < truth.rows; ++y) {
    const float* t = truth.ptr<float>(y);
    const float* e = estimate.ptr<float>(y);
    const unsigned char* r = region.empty() ? nullptr : region.ptr<unsigned char>(y);
    for (int x = 0; x < truth.cols; ++x) {
      if (!std::isfinite(t[x]) || (r && r[x] == 0)) continue;
      ++truth_n;
      if (!std::isfinite(e[x])) continue;
      ++evaluated;
      const double err = std::abs(static_cast<double>(e[x]) - t[x]);
      bad += err > threshold;
      sum_abs += err;
      sum_sq += err * err;
    }
  }
  ErrorStats s;
  s.truth_pixels = truth_n;
  s.evaluated_pixels = evaluated;
  const auto percent = [](std::int64_t num, std::int64_t den) {
    return den == 0 ? 0.0 : 100.0 * static_cast<double>(num) / static_cast<double>(den);
  };
  s.coverage = percent(evaluated, truth_n);
  s.bad_percent = percent(bad, evaluated);
  s.bad_or_missing_percent = percent(bad + (truth_n - evaluated), truth_n);
  if (evaluated > 0) {
    s.average_error = sum_abs / static_cast<double>(evaluated);
    s.rms_error = std::sqrt(sum_sq / static_cast<double>(evaluated));
  } else {
    // Nothing to average: not a perfect score.
    s.average_error = s.rms_error = std::numeric_limits<double>::quiet_NaN();
  }
  return s;
}

DisparityErrors evaluate(const cv::Mat1f& estimate, const cv::Mat1f& truth, double threshold,
                         const cv::Mat1b& nonoccluded) {
  DisparityErrors out;
  out.threshold = threshold;
  out.all = error_stats(estimate, truth, threshold);
  if (!nonoccluded.empty()) out.nonoccluded = error_stats(estimate, truth, threshold, nonoccluded);
  return out;
}

cv::Mat1b nonoccluded_from_truth(const cv::Mat1f& truth, double tolerance) {
  cv::Mat1b out(truth.size(), static_cast<unsigned char>(0));
  for (int y = 0; y < truth.rows; ++y) {
    const float* t = truth.ptr<float>(y);
    unsigned char* o = out.ptr<unsigned char>(y);
    // Right to left, the leftmost right-image column any pixel to the right has landed on so far.
    double leftmost = std::numeric_limits<double>::infinity();
    for (int x = truth.cols - 1; x >= 0; --x) {
      if (!std::isfinite(t[x])) continue;
      const double xr = x - static_cast<double>(t[x]);
      o[x] = (xr >= 0.0 && !(leftmost < xr + tolerance)) ? 255 : 0;
      if (xr < leftmost) leftmost = xr;
    }
  }
  return out;
}

}  // namespace icv::stereo
