// Neighbourhood kernels: morphology, smoothing, edges, adaptive threshold and local statistics.
// All use BORDER_REPLICATE (kBorder). OpenCV's filters used here compute each output pixel
// independently of how rows are split across threads, so results do not depend on thread count.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "cgpip/median.hpp"
#include "kernels.hpp"

namespace cgpip::detail {

using cv::Mat;

namespace {

// Side of the square structuring element: 2 n(p1) + 1, at most 17 (the cost grows with the side
// and wider squares rarely pay on 320x240 frames).
int morph_side(int p1) { return 2 * std::min(iterations_or_half(p1), 8) + 1; }

// Sobel / Laplacian aperture: 2 min(|p1|, 3) + 1, one of 1, 3, 5, 7.
int aperture(int p1) { return 2 * std::min(std::abs(int_param(p1)), 3) + 1; }

}  // namespace

// ---- morphology (min / max select input values: no clamp needed, except for differences) ----

// cv::morphologyEx with a square is these compositions of cv::erode / cv::dilate (which
// local_min / local_max equal bit for bit), and its differences are plain float subtractions.
Mat k_dilate(const Mat& a, const Mat&, const Params& p) {
  const int k = morph_side(p.p1);
  return local_max(a, k, k);
}
Mat k_erode(const Mat& a, const Mat&, const Params& p) {
  const int k = morph_side(p.p1);
  return local_min(a, k, k);
}
Mat k_open(const Mat& a, const Mat&, const Params& p) {
  const int k = morph_side(p.p1);
  return local_max(local_min(a, k, k), k, k);
}
Mat k_close(const Mat& a, const Mat&, const Params& p) {
  const int k = morph_side(p.p1);
  return local_min(local_max(a, k, k), k, k);
}
Mat k_morph_gradient(const Mat& a, const Mat&, const Params& p) {
  const int k = morph_side(p.p1);
  Mat out = local_max(a, k, k);
  combine_into(out, local_min(a, k, k), [](float dilated, float eroded) { return dilated - eroded; });
  return out;
}
Mat k_tophat(const Mat& a, const Mat&, const Params& p) {
  const int k = morph_side(p.p1);
  Mat out = local_max(local_min(a, k, k), k, k);
  combine_into(out, a, [](float opened, float x) { return x - opened; });
  return out;
}
Mat k_blackhat(const Mat& a, const Mat&, const Params& p) {
  const int k = morph_side(p.p1);
  Mat out = local_min(local_max(a, k, k), k, k);
  combine_into(out, a, [](float closed, float x) { return closed - x; });
  return out;
}

// ---- smoothing ----

Mat k_gauss(const Mat& a, const Mat&, const Params& p) {
  const int k = odd_kernel_size(p.p1);
  if (k == 1) return a.clone();
  Mat out;
  cv::GaussianBlur(a, out, cv::Size(k, k), 0, 0, kBorder);
  sanitize(out);
  return out;
}

Mat k_gauss2(const Mat& a, const Mat&, const Params& p) {
  const int kx = odd_kernel_size(p.p1), ky = odd_kernel_size(p.p2);
  if (kx == 1 && ky == 1) return a.clone();
  Mat out;
  cv::GaussianBlur(a, out, cv::Size(kx, ky), 0, 0, kBorder);
  sanitize(out);
  return out;
}

Mat k_blur(const Mat& a, const Mat&, const Params& p) {
  const int k = odd_kernel_size(p.p1);
  if (k == 1) return a.clone();
  Mat out = local_mean(a, k, k);
  sanitize(out);
  return out;
}

// OpenCV's float median supports apertures 3 and 5 only; cgpip::median_blur is cv::medianBlur bit
// for bit (cgpip/median.hpp).
Mat k_median(const Mat& a, const Mat&, const Params& p) {
  const int k = std::abs(int_param(p.p1)) <= 1 ? 3 : 5;
  return median_blur(a, k);
}

// Any aperture, on a saturated 8-bit copy (the only depth OpenCV supports above 5).
// A large-window median is too slow at full resolution (2 ms a frame at 7x7 and above), so it is
// taken at a scale where a 3x3 median covers about the same window.
Mat k_local_median(const Mat& a, const Mat&, const Params& p) {
  const int n = std::min(iterations_or_half(p.p1), 8);
  const Mat u8 = to_u8(a);
  Mat m;
  if (n == 1) {
    cv::medianBlur(u8, m, 3);
  } else {
    const cv::Size small(std::max(1, a.cols / n), std::max(1, a.rows / n));
    Mat shrunk, filtered;
    cv::resize(u8, shrunk, small, 0, 0, cv::INTER_AREA);
    cv::medianBlur(shrunk, filtered, 3);
    cv::resize(filtered, m, a.size(), 0, 0, cv::INTER_LINEAR);
  }
  Mat out;
  m.convertTo(out, CV_32F);
  return out;
}

// On 8 bits and at most 5 wide: float bilateral costs 1.4 ms at d = 5 and 6.4 ms at d = 11.
Mat k_bilateral(const Mat& a, const Mat&, const Params& p) {
  const int d = std::abs(int_param(p.p1)) <= 1 ? 3 : 5;
  const double sigma_color = 10.0 * (std::abs(int_param(p.p2)) + 1);
  Mat filtered;
  cv::bilateralFilter(to_u8(a), filtered, d, sigma_color, 0.5 * d, kBorder);
  Mat out;
  filtered.convertTo(out, CV_32F);
  return out;
}

Mat k_unsharpen(const Mat& a, const Mat&, const Params& p) {
  const int k = odd_kernel_size(p.p1);
  if (k == 1) return a.clone();
  Mat g;
  cv::GaussianBlur(a, g, cv::Size(k, k), 0, 0, kBorder);
  combine_into(g, a, [](float blurred, float x) { return x + 1.5f * (x - blurred); });
  return g;
}

// ---- edges ----

Mat k_laplace(const Mat& a, const Mat&, const Params& p) {
  Mat out;
  cv::Laplacian(a, out, CV_32F, aperture(p.p1), 1.0, 0.0, kBorder);
  sanitize(out);
  return out;
}

Mat k_sobel(const Mat& a, const Mat&, const Params& p) {
  const int k = aperture(p.p1);
  Mat dx, dy;
  cv::Sobel(a, dx, CV_32F, 1, 0, k, 1.0, 0.0, kBorder);
  cv::Sobel(a, dy, CV_32F, 0, 1, k, 1.0, 0.0, kBorder);
  magnitude_into(dx, dy);
  return dx;
}

Mat k_sobelx(const Mat& a, const Mat&, const Params& p) {
  Mat out;
  cv::Sobel(a, out, CV_32F, 1, 0, aperture(p.p1), 1.0, 0.0, kBorder);
  sanitize(out);
  return out;
}

Mat k_sobely(const Mat& a, const Mat&, const Params& p) {
  Mat out;
  cv::Sobel(a, out, CV_32F, 0, 1, aperture(p.p1), 1.0, 0.0, kBorder);
  sanitize(out);
  return out;
}

Mat k_canny(const Mat& a, const Mat&, const Params& p) {
  const double lo = std::min(std::abs(static_cast<double>(real_param(p.p0))), 1000.0);
  const double hi = lo + 16.0 * std::abs(int_param(p.p1));
  Mat edges;
  cv::Canny(to_u8(a), edges, lo, hi, 3, false);
  Mat out;
  edges.convertTo(out, CV_32F);
  return out;
}

// ---- adaptive threshold and local statistics ----

// Float version of ADAPTIVE_THRESH_MEAN_C (no 8-bit rounding): x > mean - C.
Mat k_adaptive_threshold(const Mat& a, const Mat&, const Params& p) {
  const int k = 2 * iterations_or_half(p.p1) + 1;
  const float c = real_param(p.p0);
  Mat m = local_mean(a, k, k);
  combine_into(m, a, [c](float mean, float x) { return x > mean - c ? 255.0f : 0.0f; });
  return m;
}

Mat k_local_min(const Mat& a, const Mat&, const Params& p) {
  return local_min(a, odd_kernel_size(p.p1), odd_kernel_size(p.p2));
}

Mat k_local_max(const Mat& a, const Mat&, const Params& p) {
  return local_max(a, odd_kernel_size(p.p1), odd_kernel_size(p.p2));
}

Mat k_local_avg(const Mat& a, const Mat&, const Params& p) {
  Mat out = local_mean(a, odd_kernel_size(p.p1), odd_kernel_size(p.p2));
  sanitize(out);
  return out;
}

Mat k_local_std(const Mat& a, const Mat&, const Params& p) {
  const cv::Size k(odd_kernel_size(p.p1), odd_kernel_size(p.p2));
  // Not cv::sqrBoxFilter: OpenCV 4.6 rejects BORDER_ISOLATED there.
  Mat sq;
  cv::multiply(a, a, sq);
  Mat m = local_mean(a, k.width, k.height);
  const Mat m2 = local_mean(sq, k.width, k.height);
  // Variance into m, NaN (from inf - inf) as 0 and at most kLimit^2, so the sqrt is <= kLimit.
  for (int y = 0; y < m.rows; ++y) {
    float* e = m.ptr<float>(y);
    const float* e2 = m2.ptr<float>(y);
    for (int x = 0; x < m.cols; ++x) {
      float v = e2[x] - e[x] * e[x];
      v = v > 0.0f ? v : 0.0f;
      e[x] = v < kLimit * kLimit ? v : kLimit * kLimit;
    }
  }
  cv::sqrt(m, m);
  return m;
}

Mat k_local_normalise(const Mat& a, const Mat&, const Params& p) {
  const int w = odd_kernel_size(p.p1), h = odd_kernel_size(p.p2);
  Mat lo = local_min(a, w, h);
  Mat hi = local_max(a, w, h);
  // 255 (x - min) / (max - min), into lo (ours). A flat window has x == min, so dividing by 1
  // there gives 0. Two plain loops so GCC vectorises them (see k_div).
  for (int y = 0; y < a.rows; ++y) {
    const float* s = a.ptr<float>(y);
    float* range = hi.ptr<float>(y);
    float* d = lo.ptr<float>(y);
    for (int x = 0; x < a.cols; ++x) {
      const float r = range[x] - d[x];
      range[x] = r > 0.0f ? r : 1.0f;
    }
    for (int x = 0; x < a.cols; ++x) d[x] = 255.0f * ((s[x] - d[x]) / range[x]);
    clamp_span(d, a.cols);
  }
  return lo;
}

}  // namespace cgpip::detail
