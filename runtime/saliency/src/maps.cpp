#include "icv/saliency/maps.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/saliency.hpp>
#include <stdexcept>
#include <string>

#include "icv/base/error.hpp"

namespace icv::saliency {
namespace {

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

}  // namespace

cv::Mat1f spectral_residual(const cv::Mat& image) {
  if (image.empty()) throw icv::InputError("saliency: the image is empty");
  cv::Mat grey;
  switch (image.type()) {
    case CV_8UC1:
      grey = image;
      break;
    case CV_8UC3:
      cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
      break;
    case CV_8UC4:
      cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
      break;
    default:
      throw icv::InputError("saliency: expected an 8-bit grey, BGR or BGRA image");
  }
  auto sr = cv::saliency::StaticSaliencySpectralResidual::create();
  cv::Mat out;
  if (!sr->computeSaliency(grey, out) || out.empty()) return cv::Mat1f(image.size(), 0.0f);
  cv::Mat1f map;
  out.convertTo(map, CV_32F);
  // A constant image has no spectrum to speak of: OpenCV's normalisation then yields NaN.
  cv::patchNaNs(map, 0.0);
  return map;
}

cv::Mat1f centre_gaussian(cv::Size size, double sigma_fraction) {
  if (size.width <= 0 || size.height <= 0)
    throw std::invalid_argument("saliency: centre prior of an empty size");
  if (!(sigma_fraction > 0.0) || !std::isfinite(sigma_fraction))
    throw std::invalid_argument("saliency: centre prior sigma must be positive");
  const double sx = sigma_fraction * size.width, sy = sigma_fraction * size.height;
  const double cx = (size.width - 1) / 2.0, cy = (size.height - 1) / 2.0;
  cv::Mat1f g(size);
  for (int y = 0; y < size.height; ++y) {
    const double ey = (y - cy) * (y - cy) / (2.0 * sy * sy);
    for (int x = 0; x < size.width; ++x) {
      g(y, x) = static_cast<float>(std::exp(-(x - cx) * (x - cx) / (2.0 * sx * sx) - ey));
    }
  }
  return g;
}

cv::Mat1f apply_centre_prior(const cv::Mat1f& map, double weight, double sigma_fraction) {
  if (!(weight >= 0.0 && weight <= 1.0))
    throw std::invalid_argument("saliency: centre prior weight must be in [0, 1]");
  if (map.empty() || weight == 0.0) return map.clone();
  cv::Mat1f prior = centre_gaussian(map.size(), sigma_fraction);
  prior.convertTo(prior, CV_32F, weight, 1.0 - weight);
  cv::Mat1f out;
  cv::multiply(map, prior, out);
  return out;
}

cv::Mat1f combine_eyes(const cv::Mat1f& left, const cv::Mat1f& right, EyeCombination how,
                       double disparity_cells) {
  if (left.empty() || right.empty()) throw icv::InputError("saliency: a stereo pair with an empty map");
  if (left.size() != right.size()) {
    throw icv::InputError("saliency: the left and right maps differ in size (" + size_text(left.size()) +
                          " vs " + size_text(right.size()) + ")");
  }
  if (!std::isfinite(disparity_cells)) throw icv::InputError("saliency: the disparity is not finite");
  cv::Mat1f aligned = right;
  if (disparity_cells != 0.0) {
    const cv::Matx23d shift(1, 0, disparity_cells, 0, 1, 0);
    cv::Mat1f shifted;  // a fresh buffer: `aligned` shares the caller's right map
    cv::warpAffine(right, shifted, shift, right.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0.0);
    aligned = shifted;
  }
  cv::Mat out;
  if (how == EyeCombination::max) {
    cv::max(cv::Mat(left), cv::Mat(aligned), out);
  } else {
    cv::addWeighted(left, 0.5, aligned, 0.5, 0.0, out);
  }
  return out;
}

cv::Mat1f resize_map(const cv::Mat1f& map, cv::Size size) {
  if (map.empty()) return cv::Mat1f(size, 0.0f);
  if (map.size() == size) return map.clone();
  cv::Mat1f out;
  cv::resize(map, out, size, 0, 0, cv::INTER_CUBIC);
  return out;
}

cv::Mat to_8bit(const cv::Mat1f& map) {
  double hi = 0.0;
  cv::minMaxLoc(map, nullptr, &hi);
  cv::Mat out;
  map.convertTo(out, CV_8U, hi > 0.0 ? 255.0 / hi : 0.0);
  return out;
}

double pearson_cc(const cv::Mat1f& saliency_map, const cv::Mat& fixation_map) {
  if (saliency_map.empty() || fixation_map.empty()) throw icv::InputError("saliency: CC of an empty map");
  if (fixation_map.channels() != 1) throw icv::InputError("saliency: the fixation map must have one channel");
  cv::Mat1d fix, sal;
  fixation_map.convertTo(fix, CV_64F);
  resize_map(saliency_map, fixation_map.size()).convertTo(sal, CV_64F);
  cv::Scalar mf, sf, ms, ss;
  cv::meanStdDev(fix, mf, sf);
  cv::meanStdDev(sal, ms, ss);
  if (!(sf[0] > 0.0) || !(ss[0] > 0.0)) return 0.0;
  fix -= mf[0];
  sal -= ms[0];
  return fix.dot(sal) / (static_cast<double>(fix.total()) * sf[0] * ss[0]);
}

}  // namespace icv::saliency
