// Dense disparity: OpenCV's semi-global block matching (StereoSGBM) with the iCub stereoVision
// defaults, scaled with the image width, and optional weighted-least-squares filtering
// (ximgproc::DisparityWLSFilter with its right-view matcher and left-right confidence).
//
// Disparities are left-image disparities in pixels (x_right = x_left - d) as float; a pixel without
// a disparity holds kUnknown (+infinity, the Middlebury convention). See docs/stereo.md.
#pragma once

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>

namespace icv::stereo {

// No disparity (an estimate) or no ground truth at a pixel.
inline constexpr float kUnknown = std::numeric_limits<float>::infinity();
inline bool known(float disparity) { return std::isfinite(disparity); }

// The width the iCub SGBM defaults are stated for (icub-facts.md, "Stereo disparity").
inline constexpr int kReferenceWidth = 320;

// StereoSGBM's parameters. Default-constructed: the iCub defaults at 320 px wide.
struct SgbmParams {
  int min_disparity = 0;
  int num_disparities = 96;  // a positive multiple of 16
  int block_size = 7;        // odd
  // P1 and P2 are 8*cn*block^2 and 32*cn*block^2 (cn: the images' channels) unless set (> 0).
  int p1 = 0;
  int p2 = 0;
  int pre_filter_cap = 63;
  int uniqueness_ratio = 15;  // percent
  int speckle_window = 50;    // pixels; 0 turns the speckle filter off
  int speckle_range = 16;     // disparity pixels within one speckle component
  int disp12_max_diff = -1;   // left-right check tolerance in pixels; negative: off (OpenCV's default)
  int mode = 0;               // cv::StereoSGBM::MODE_SGBM

  // These parameters, stated for images `from_width` wide, for images `to_width` wide: with
  // s = to_width / from_width, disparities (min, range rounded up to a multiple of 16, the speckle
  // range, the left-right tolerance) scale by s, the block side by s (odd, kept within 3..9: SGBM's
  // 16-bit costs overflow from 11 on colour images), the speckle window (an area) by s^2; P1/P2 follow the
  // block; the prefilter cap and uniqueness are unitless. Throws std::invalid_argument for a non-positive
  // width.
  SgbmParams scaled(int from_width, int to_width) const;
  // Throws icv::InputError naming the bad field.
  void validate() const;
};

struct WlsParams {
  double lambda = 8000.0;    // regularisation (OpenCV's typical value)
  double sigma_color = 1.5;  // sensitivity to image edges (OpenCV's typical range 0.8-2.0)
};

struct DisparityOptions {
  SgbmParams sgbm;                        // stated for images `reference_width` wide
  int reference_width = kReferenceWidth;  // 0: use `sgbm` as given, whatever the width
  bool wls = false;
  WlsParams wls_params;
  // SGBM matches a column only where every disparity of its range stays inside both images: without
  // this, the max(0, min + num) columns on the left and the max(0, -min) on the right get none (at
  // 320 px with -48..48, 30% of the image). With it both images are padded by those bands (black),
  // so that every column is matched against what the right image holds of it, and a band's
  // disparity is kept where the right image's own (a second SGBM) agrees within 1 px.
  bool full_width = false;
};

// The SGBM parameters compute_disparity uses for images `width` wide.
SgbmParams effective_params(const DisparityOptions& options, int width);

// Left-image disparity of a rectified pair (8-bit, 1 or 3 channels, same size and type), CV_32FC1,
// kUnknown where SGBM (or WLS, outside the region it can filter) gives none. Throws
// icv::InputError when the images are empty, of different sizes or types, or too narrow for the
// disparity range.
cv::Mat1f compute_disparity(const cv::Mat& left, const cv::Mat& right, const DisparityOptions& options = {});

// Share of known pixels, 0..1.
double density(const cv::Mat1f& disparity);

}  // namespace icv::stereo
