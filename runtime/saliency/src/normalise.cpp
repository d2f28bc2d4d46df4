// N(.), the local maxima it counts, and the Gaussian pyramid.
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "icv/saliency/itti.hpp"

namespace icv::saliency {
namespace {

// Local maxima of a map already scaled to [0, 1]. A pixel counts when it reaches `threshold`, is
// >= the neighbours after it in raster order and > those before it: a plateau of equal values then
// counts once (from its first pixel) instead of once per pixel.
std::vector<cv::Point> maxima_of_scaled(const cv::Mat1f& m, float threshold) {
  std::vector<cv::Point> out;
  for (int y = 0; y < m.rows; ++y) {
    const float* row = m[y];
    for (int x = 0; x < m.cols; ++x) {
      const float v = row[x];
      if (!(v >= threshold)) continue;
      bool is_max = true;
      for (int dy = -1; dy <= 1 && is_max; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= m.rows) continue;
        const float* nrow = m[yy];
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx;
          if ((dx == 0 && dy == 0) || xx < 0 || xx >= m.cols) continue;
          const bool before = dy < 0 || (dy == 0 && dx < 0);
          const float n = nrow[xx];
          if (before ? !(v > n) : !(v >= n)) {
            is_max = false;
            break;
          }
        }
      }
      if (is_max) out.emplace_back(x, y);
    }
  }
  return out;
}

// The map scaled to [0, 1]; empty when it is empty, not finite or constant (a range not above
// `min_range`).
cv::Mat1f scaled_to_unit(const cv::Mat1f& map, double min_range) {
  if (map.empty()) return {};
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(map, &lo, &hi);
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi - lo > min_range) || !(hi > lo)) return {};
  cv::Mat1f scaled;
  map.convertTo(scaled, CV_32F, 1.0 / (hi - lo), -lo / (hi - lo));
  return scaled;
}

void check_threshold(double t) {
  if (!(t >= 0.0 && t < 1.0))
    throw std::invalid_argument("saliency: local maximum threshold must be in [0, 1)");
}

}  // namespace

std::vector<cv::Point> local_maxima(const cv::Mat1f& map, double local_max_threshold) {
  check_threshold(local_max_threshold);
  const cv::Mat1f scaled = scaled_to_unit(map, 0.0);
  if (scaled.empty()) return {};
  return maxima_of_scaled(scaled, static_cast<float>(local_max_threshold));
}

cv::Mat1f normalise(const cv::Mat1f& map, double local_max_threshold, double min_range) {
  check_threshold(local_max_threshold);
  cv::Mat1f scaled = scaled_to_unit(map, min_range);
  if (scaled.empty()) return cv::Mat1f(map.size(), 0.0f);
  const auto peaks = maxima_of_scaled(scaled, static_cast<float>(local_max_threshold));
  // The global maximum (value 1) is the first peak of the largest value; the others are averaged.
  std::size_t global = 0;
  for (std::size_t i = 1; i < peaks.size(); ++i) {
    if (scaled(peaks[i]) > scaled(peaks[global])) global = i;
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    if (i != global) sum += scaled(peaks[i]);
  }
  const double others = peaks.size() > 1 ? sum / static_cast<double>(peaks.size() - 1) : 0.0;
  const double weight = (1.0 - others) * (1.0 - others);
  scaled *= weight;
  return scaled;
}

namespace {

// Separable Gaussian blur with the kernel truncated at `half_width` and scaled to sum to `gain`,
// renormalised near the borders so that the kernel keeps its energy there (a normalised
// convolution: zero padding would weaken the inhibition at the borders and favour them).
cv::Mat1f blur_preserving_energy(const cv::Mat1f& m, double sigma, int half_width, double gain) {
  cv::Mat1f k(2 * half_width + 1, 1);
  for (int i = -half_width; i <= half_width; ++i)
    k(i + half_width) = static_cast<float>(std::exp(-i * i / (2.0 * sigma * sigma)));
  cv::Mat1f sum, weight;
  cv::sepFilter2D(m, sum, CV_32F, k, k, cv::Point(-1, -1), 0.0, cv::BORDER_CONSTANT);
  cv::sepFilter2D(cv::Mat1f(m.size(), 1.0f), weight, CV_32F, k, k, cv::Point(-1, -1), 0.0,
                  cv::BORDER_CONSTANT);
  cv::Mat1f out;
  cv::divide(sum, weight, out, gain);
  return out;
}

}  // namespace

cv::Mat1f normalise_iterative(const cv::Mat1f& map, int iterations, double min_range) {
  if (iterations < 1)
    throw std::invalid_argument("saliency: iterative normalisation needs at least one iteration");
  cv::Mat1f m;
  if (map.empty()) return m;
  cv::max(map, 0.0, m);
  m = scaled_to_unit(m, min_range);
  if (m.empty()) return cv::Mat1f(map.size(), 0.0f);
  // Itti & Koch (2001): M <- |M + M * DoG - C_inh|>=0 with the DoG's excitatory lobe sigma 2% and
  // inhibitory lobe 25% of the map's size, weights c_ex^2 = 0.25 and c_inh^2 = 2.25, and global
  // inhibition 2% of the current maximum.
  const double size = std::max(m.cols, m.rows);
  const int half_width = std::max(0, std::min(m.cols, m.rows) / 2 - 1);
  for (int i = 0; i < iterations; ++i) {
    const cv::Mat1f excitation = blur_preserving_energy(m, 0.02 * size, half_width, 0.25);
    const cv::Mat1f inhibition = blur_preserving_energy(m, 0.25 * size, half_width, 2.25);
    double hi = 0.0;
    cv::minMaxLoc(m, nullptr, &hi);
    cv::Mat1f next;
    cv::add(m, excitation, next);
    cv::subtract(next, inhibition, next);
    cv::subtract(next, cv::Scalar(0.02 * hi), next);
    cv::max(next, 0.0, m);
  }
  return m;
}

cv::Size level_size(cv::Size image, int level) {
  for (int k = 0; k < level; ++k) image = cv::Size((image.width + 1) / 2, (image.height + 1) / 2);
  return image;
}

cv::Mat1f pyramid_down(const cv::Mat1f& level) {
  // The 5-tap binomial (Burt & Adelson's a = 0.375 kernel, as cv::pyrDown) then 2x2 area averaging:
  // together the centred 6-tap binomial [1 5 10 10 5 1] / 32. Unlike pyrDown, which keeps every
  // second pixel and so anchors each level at the top-left corner, every level then spans the whole
  // image, the convention cv::resize uses between levels and back to the image.
  static const cv::Mat1f kernel = (cv::Mat1f(5, 1) << 1.f / 16, 4.f / 16, 6.f / 16, 4.f / 16, 1.f / 16);
  cv::Mat1f blurred, out;
  cv::sepFilter2D(level, blurred, CV_32F, kernel, kernel, cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
  cv::resize(blurred, out, level_size(level.size(), 1), 0, 0, cv::INTER_AREA);
  return out;
}

std::vector<cv::Mat1f> gaussian_pyramid(const cv::Mat1f& image, int levels) {
  if (levels < 1) throw std::invalid_argument("saliency: a pyramid needs at least one level");
  if (image.empty()) throw std::invalid_argument("saliency: a pyramid of an empty image");
  std::vector<cv::Mat1f> pyramid;
  pyramid.reserve(static_cast<std::size_t>(levels));
  pyramid.push_back(image);
  for (int k = 1; k < levels; ++k) pyramid.push_back(pyramid_down(pyramid.back()));
  return pyramid;
}

}  // namespace icv::saliency
