#include "cgpip/overlay.hpp"

#include <opencv2/imgproc.hpp>
#include <vector>

namespace cgpip {

cv::Mat red_overlay(const cv::Mat& image, const cv::Mat& mask) {
  cv::Mat overlay = image.clone();
  cv::Mat red(image.size(), image.type(), cv::Scalar(0, 0, 255));
  cv::Mat blended;
  cv::addWeighted(image, 0.45, red, 0.55, 0.0, blended);
  blended.copyTo(overlay, mask);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(overlay, contours, -1, cv::Scalar(0, 0, 255), 1);
  return overlay;
}

}  // namespace cgpip
