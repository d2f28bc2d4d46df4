// The rectangular min / max filters as they were at c66bf4b: the reference of test_rect_filters.cpp.
#pragma once

#include <opencv2/core.hpp>

namespace rect_reference {

cv::Mat local_min(const cv::Mat& a, int w, int h);
cv::Mat local_max(const cv::Mat& a, int w, int h);

}  // namespace rect_reference
