// The detection drawn over its image, as in the publications' figures: object pixels tinted red,
// the blob outlines in red. Shared by the tools that write overlays and icv-autolearn's results.
#pragma once

#include <opencv2/core.hpp>

namespace cgpip {

cv::Mat red_overlay(const cv::Mat& image_bgr8, const cv::Mat& mask8);

}  // namespace cgpip
