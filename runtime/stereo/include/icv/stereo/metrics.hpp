// The Middlebury disparity metrics: bad-N (share of pixels whose error exceeds N px), average
// absolute error and RMS error, over a region of the pixels with known ground truth ("all", and
// "non-occluded" when a mask of those is given).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>

namespace icv::stereo {

struct ErrorStats {
  std::int64_t truth_pixels = 0;      // pixels of the region with known ground truth
  std::int64_t evaluated_pixels = 0;  // of those, where the estimate is known too
  double coverage = 0.0;              // evaluated / truth, percent
  double bad_percent = 0.0;           // of the evaluated pixels, percent with |error| > threshold
  // Of the truth pixels, percent that are bad or have no estimate: a hole counts as an error, so a
  // sparse map cannot look good by leaving out the hard pixels.
  double bad_or_missing_percent = 0.0;
  double average_error = 0.0;  // mean |error| over the evaluated pixels, pixels
  double rms_error = 0.0;      // root mean square error over the evaluated pixels, pixels
};

struct DisparityErrors {
  double threshold = 2.0;
  ErrorStats all;
  std::optional<ErrorStats> nonoccluded;  // when a non-occlusion mask was given
};

// `estimate` and `truth` CV_32FC1 of one size; non-finite = unknown in either. `region`: empty or
// CV_8UC1 of that size, non-zero = counted. Throws std::invalid_argument on a size or type mismatch
// or a threshold that is not positive.
ErrorStats error_stats(const cv::Mat1f& estimate, const cv::Mat1f& truth, double threshold = 2.0,
                       const cv::Mat1b& region = {});

// "all" over every known truth pixel and, when `nonoccluded` is non-empty, over those it marks.
DisparityErrors evaluate(const cv::Mat1f& estimate, const cv::Mat1f& truth, double threshold = 2.0,
                         const cv::Mat1b& nonoccluded = {});

// The pixels of a left-image disparity map that the right camera sees, derived from that map
// alone: a pixel x of disparity d is occluded when it falls outside the right image (x - d < 0) or
// when a known pixel x' > x lands in the right image within `tolerance` of it or left of it
// (x' - d' < x - d + tolerance; such a pixel is nearer, d' > d, and hides it). The datasets here ship
// no occlusion masks; Middlebury's own masks also use the right view's map, so this approximates
// them. 255 = non-occluded, 0 = occluded or unknown.
cv::Mat1b nonoccluded_from_truth(const cv::Mat1f& truth, double tolerance = 0.5);

}  // namespace icv::stereo
