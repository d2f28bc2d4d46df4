// The detection drawn over its image, as in the publications' figures: object pixels tinted red,
// the blob outlines in red. Shared by every tool that writes overlays.
#pragma once

#include <opencv2/core.hpp>

namespace icv_tools {

cv::Mat red_overlay(const cv::Mat& image_bgr8, const cv::Mat& mask8);

}  // namespace icv_tools
