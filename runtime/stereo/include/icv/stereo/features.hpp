// Sparse stereo features for the pre-segmentation of the publications: FAST corners, a
// Gabor-wavelet descriptor at each, and left-right matching by normalised inner product (best
// match, Lowe's ratio test, an epipolar band in y, a disparity range, a mutual check).
//
// Pixels here are the pixels of the images given (segment_at shrinks its input to a working width
// first; see segment.hpp).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace icv::stereo {

// The descriptor: at each of `scales` octaves (wavelengths wavelength, 2x, 4x ... px) and each
// orientation, the energy (modulus of the even/odd Gabor pair) sampled on a grid x grid lattice
// around the corner, `spacing` octave pixels apart; the vector is made zero-mean and unit-length,
// so that the inner product of two descriptors is their normalised cross-correlation.
struct GaborBank {
  std::vector<double> orientations_deg{0.0, 45.0, 90.0, 135.0};
  int scales = 3;
  double wavelength = 3.0;  // of the finest scale, pixels
  int grid = 3;             // odd
  double spacing = 2.0;     // pixels of the octave's own image
  int descriptor_size() const { return static_cast<int>(orientations_deg.size()) * scales * grid * grid; }
};

struct FeatureOptions {
  int fast_threshold = 20;  // FAST intensity threshold (8-bit grey), with non-maximum suppression
  int max_corners = 1000;   // the strongest by FAST response; 0 = all
  GaborBank gabor;
};

struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat1f descriptors;  // one unit-length row per keypoint
};

// Corners and descriptors of an 8-bit image (1 or 3 channels). Corners whose neighbourhood is flat
// (a descriptor of zero variance) are left out. Throws icv::InputError for an empty or
// non-8-bit image and std::invalid_argument for a bad bank.
Features detect_features(const cv::Mat& image, const FeatureOptions& options = {});

struct MatchOptions {
  double min_disparity = 0.0;  // x_left - x_right, pixels; negative for verging eyes (far points)
  double max_disparity = 96.0;
  double epipolar_band = 2.0;   // |y_left - y_right| at most, pixels
  double min_similarity = 0.7;  // normalised inner product of the best match, at least
  double ratio = 0.8;           // descriptor distance of the best over the second best, at most
  bool cross_check = true;      // the right feature's best left match must be this one
};

struct StereoMatch {
  int left = -1, right = -1;  // indices into the features
  cv::Point2f left_point, right_point;
  float disparity = 0.0f;  // left_point.x - right_point.x
  float similarity = 0.0f;
};

std::vector<StereoMatch> match_features(const Features& left, const Features& right,
                                        const MatchOptions& options = {});

}  // namespace icv::stereo
