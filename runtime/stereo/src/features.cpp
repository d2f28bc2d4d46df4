#include "icv/stereo/features.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "icv/base/error.hpp"

namespace icv::stereo {
namespace {

// The complex Gabor kernel of one orientation, g(x) g(y) exp(i (u x + v y)) with a round Gaussian
// envelope g (sigma = 0.56 wavelength: a one-octave bandwidth, cut at 3 sigma), is separable:
// a(x) b(y) with a = g e^{iux}, b = g e^{ivy}. Its real (even) and imaginary (odd) parts are
// then two sums of separable filters each, some 20 times cheaper than 2D filtering.
struct SeparablePair {
  cv::Mat1f ar, ai, br, bi;  // real and imaginary parts of a (along x) and b (along y)
  double even_mean = 0.0;    // the even kernel's mean over its square, removed so flat patches give 0
};

struct Bank {
  int half = 0;
  std::vector<SeparablePair> orientations;
};

Bank make_bank(const GaborBank& bank) {
  Bank k;
  const double sigma = 0.56 * bank.wavelength;
  k.half = static_cast<int>(std::ceil(3.0 * sigma));
  const int n = 2 * k.half + 1;
  for (double deg : bank.orientations_deg) {
    const double theta = deg * std::numbers::pi / 180.0;
    const double u = 2.0 * std::numbers::pi * std::cos(theta) / bank.wavelength;
    const double v = 2.0 * std::numbers::pi * std::sin(theta) / bank.wavelength;
    SeparablePair p{cv::Mat1f(n, 1), cv::Mat1f(n, 1), cv::Mat1f(n, 1), cv::Mat1f(n, 1), 0.0};
    double sar = 0, sai = 0, sbr = 0, sbi = 0;
    for (int i = 0; i < n; ++i) {
      const double x = i - k.half;
      const double g = std::exp(-x * x / (2.0 * sigma * sigma));
      p.ar(i) = static_cast<float>(g * std::cos(u * x));
      p.ai(i) = static_cast<float>(g * std::sin(u * x));
      p.br(i) = static_cast<float>(g * std::cos(v * x));
      p.bi(i) = static_cast<float>(g * std::sin(v * x));
      sar += p.ar(i), sai += p.ai(i), sbr += p.br(i), sbi += p.bi(i);
    }
    p.even_mean = (sar * sbr - sai * sbi) / (static_cast<double>(n) * n);
    k.orientations.push_back(p);
  }
  return k;
}

// |even + i odd| over the whole image, for each orientation.
std::vector<cv::Mat1f> energies(const cv::Mat1f& image, const Bank& bank) {
  const auto sep = [&](const cv::Mat1f& kx, const cv::Mat1f& ky) {
    cv::Mat1f out;
    cv::sepFilter2D(image, out, CV_32F, kx, ky, cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
    return out;
  };
  cv::Mat1f box;
  const int n = 2 * bank.half + 1;
  cv::boxFilter(image, box, CV_32F, cv::Size(n, n), cv::Point(-1, -1), false, cv::BORDER_REPLICATE);
  std::vector<cv::Mat1f> out;
  for (const SeparablePair& p : bank.orientations) {
    const cv::Mat even = sep(p.ar, p.br) - sep(p.ai, p.bi) - p.even_mean * box;
    const cv::Mat odd = sep(p.ar, p.bi) + sep(p.ai, p.br);
    cv::Mat1f energy;
    cv::magnitude(even, odd, energy);
    out.push_back(energy);
  }
  return out;
}

void validate(const GaborBank& bank) {
  if (bank.orientations_deg.empty() || bank.scales < 1 || bank.scales > 6 || bank.grid < 1 ||
      bank.grid % 2 == 0 || !(bank.wavelength >= 2.0) || !(bank.spacing > 0.0)) {
    throw std::invalid_argument(
        "Gabor bank: needs orientations, 1..6 scales, an odd grid, a wavelength >= 2 px and a positive "
        "spacing");
  }
}

}  // namespace

Features detect_features(const cv::Mat& image, const FeatureOptions& options) {
  if (image.empty()) throw icv::InputError("features: the image is empty");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw icv::InputError("features: the image must be 8-bit with 1 or 3 channels");
  }
  const GaborBank& bank = options.gabor;
  validate(bank);
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image;
  }

  std::vector<cv::KeyPoint> corners;
  cv::FAST(grey, corners, options.fast_threshold, true);
  if (options.max_corners > 0 && static_cast<int>(corners.size()) > options.max_corners) {
    cv::KeyPointsFilter::retainBest(corners, options.max_corners);
    // retainBest keeps ties at the cut; make the count exact and the order deterministic.
    std::stable_sort(corners.begin(), corners.end(),
                     [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
    corners.resize(static_cast<std::size_t>(options.max_corners));
  }
  Features out;
  if (corners.empty()) return out;

  // The energy maps of every octave and orientation.
  const Bank kernels = make_bank(bank);
  std::vector<std::vector<cv::Mat1f>> maps;
  cv::Mat1f level;
  grey.convertTo(level, CV_32F);
  for (int s = 0; s < bank.scales; ++s) {
    if (s > 0) cv::pyrDown(level, level);
    maps.push_back(energies(level, kernels));
  }

  const int dims = bank.descriptor_size();
  const int g = bank.grid / 2;
  std::vector<float> d(static_cast<std::size_t>(dims));
  for (const cv::KeyPoint& kp : corners) {
    std::size_t i = 0;
    for (int s = 0; s < bank.scales; ++s) {
      const double f = std::ldexp(1.0, -s);
      const std::vector<cv::Mat1f>& oct = maps[static_cast<std::size_t>(s)];
      const int w = oct.front().cols, h = oct.front().rows;
      for (int gy = -g; gy <= g; ++gy) {
        for (int gx = -g; gx <= g; ++gx) {
          // Sample points beyond the octave's image are clamped to it.
          const int x = std::clamp(static_cast<int>(std::lround(kp.pt.x * f + gx * bank.spacing)), 0, w - 1);
          const int y = std::clamp(static_cast<int>(std::lround(kp.pt.y * f + gy * bank.spacing)), 0, h - 1);
          for (const cv::Mat1f& energy : oct) d[i++] = energy(y, x);
        }
      }
    }
    double mean = 0.0;
    for (float v : d) mean += v;
    mean /= dims;
    double norm = 0.0;
    for (float& v : d) {
      v = static_cast<float>(v - mean);
      norm += static_cast<double>(v) * v;
    }
    norm = std::sqrt(norm);
    if (norm < 1e-6 * dims) continue;  // a flat neighbourhood: nothing to match on
    cv::Mat1f row(1, dims);
    for (int j = 0; j < dims; ++j) row(0, j) = static_cast<float>(d[static_cast<std::size_t>(j)] / norm);
    out.descriptors.push_back(row);
    out.keypoints.push_back(kp);
  }
  return out;
}

namespace {

struct Best {
  int index = -1;
  float similarity = -2.0f;
  float second = -2.0f;  // best similarity among the candidates away from the best one
};

// The best candidate of `from[i]` among `to`, within the band and disparity range (disparity =
// sign * (from.x - to.x)), and the best of the others away from it.
Best best_candidate(const Features& from, int i, const Features& to, double sign, const MatchOptions& o) {
  const cv::Point2f p = from.keypoints[static_cast<std::size_t>(i)].pt;
  const float* a = from.descriptors.ptr<float>(i);
  const int dims = from.descriptors.cols;
  std::vector<std::pair<float, int>> candidates;
  for (int j = 0; j < static_cast<int>(to.keypoints.size()); ++j) {
    const cv::Point2f q = to.keypoints[static_cast<std::size_t>(j)].pt;
    if (std::abs(q.y - p.y) > o.epipolar_band) continue;
    const double disparity = sign * (p.x - q.x);
    if (disparity < o.min_disparity || disparity > o.max_disparity) continue;
    const float* b = to.descriptors.ptr<float>(j);
    float s = 0.0f;
    for (int k = 0; k < dims; ++k) s += a[k] * b[k];
    candidates.emplace_back(s, j);
  }
  Best best;
  for (const auto& [s, j] : candidates) {
    if (s > best.similarity) best = {j, s, -2.0f};
  }
  if (best.index < 0) return best;
  // Corners a pixel or two apart sit on one structure and look alike: they do not make a match
  // ambiguous.
  const cv::Point2f b = to.keypoints[static_cast<std::size_t>(best.index)].pt;
  for (const auto& [s, j] : candidates) {
    const cv::Point2f q = to.keypoints[static_cast<std::size_t>(j)].pt;
    if (j != best.index && std::hypot(q.x - b.x, q.y - b.y) > 3.0f) best.second = std::max(best.second, s);
  }
  return best;
}

// Lowe's test on unit vectors: distance sqrt(2 - 2 s).
bool distinctive(const Best& b, double ratio) {
  if (b.second < -1.5f) return true;  // the only candidate
  const double d1 = std::sqrt(std::max(0.0, 2.0 - 2.0 * b.similarity));
  const double d2 = std::sqrt(std::max(0.0, 2.0 - 2.0 * b.second));
  return d1 <= ratio * d2;
}

}  // namespace

std::vector<StereoMatch> match_features(const Features& left, const Features& right,
                                        const MatchOptions& options) {
  if (!(options.max_disparity >= options.min_disparity) || !(options.epipolar_band >= 0.0) ||
      !(options.ratio > 0.0)) {
    throw std::invalid_argument(
        "match_features: needs min_disparity <= max_disparity, a band >= 0, a ratio > 0");
  }
  std::vector<StereoMatch> out;
  if (left.keypoints.empty() || right.keypoints.empty()) return out;
  if (left.descriptors.cols != right.descriptors.cols) {
    throw std::invalid_argument("match_features: the two sides' descriptors differ in length");
  }
  for (int i = 0; i < static_cast<int>(left.keypoints.size()); ++i) {
    const Best b = best_candidate(left, i, right, 1.0, options);
    if (b.index < 0 || b.similarity < options.min_similarity || !distinctive(b, options.ratio)) continue;
    if (options.cross_check && best_candidate(right, b.index, left, -1.0, options).index != i) continue;
    StereoMatch m;
    m.left = i;
    m.right = b.index;
    m.left_point = left.keypoints[static_cast<std::size_t>(i)].pt;
    m.right_point = right.keypoints[static_cast<std::size_t>(b.index)].pt;
    m.disparity = m.left_point.x - m.right_point.x;
    m.similarity = b.similarity;
    out.push_back(m);
  }
  return out;
}

}  // namespace icv::stereo
