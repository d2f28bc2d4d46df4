// Blobs of a filter's binary output: connected components, largest first.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace icv {

struct Blob {
  cv::Point2d centroid;  // pixel coordinates of the frame
  cv::Rect box;          // bounding box
  int area = 0;          // pixels
};

struct BlobOptions {
  int min_area = 1;      // smaller components are ignored
  int max_blobs = 5;     // at most this many, largest first (0: all)
  int open_radius = 0;   // morphological clean-up before labelling: opening, then closing, with
  int close_radius = 0;  // a (2r+1)-square; 0 leaves the mask as it is
};

// 8-connected components of the non-zero pixels of `mask` (CV_8UC1), largest first; equal areas
// are ordered by position (top, then left), so the order is deterministic.
std::vector<Blob> find_blobs(const cv::Mat& mask, const BlobOptions& options);

}  // namespace icv
