#include "cgpip/channels.hpp"

#include <opencv2/imgproc.hpp>

namespace cgpip {

Channels make_channels(const cv::Mat& image) {
  CV_Assert(!image.empty() && image.depth() == CV_8U);
  cv::Mat bgr;
  if (image.channels() == 1) {
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
  } else {
    bgr = image;
  }
  cv::Mat unit;  // BGR float in [0, 1], the range OpenCV's float HSV conversion expects
  bgr.convertTo(unit, CV_32F, 1.0 / 255.0);

  Channels out;
  cv::Mat bgr_planes[3];
  cv::split(unit, bgr_planes);
  cv::Mat grey;
  cv::cvtColor(unit, grey, cv::COLOR_BGR2GRAY);
  out[0] = grey * 255.0f;
  out[1] = bgr_planes[2] * 255.0f;
  out[2] = bgr_planes[1] * 255.0f;
  out[3] = bgr_planes[0] * 255.0f;

  cv::Mat hsv;
  cv::cvtColor(unit, hsv, cv::COLOR_BGR2HSV);
  cv::Mat hsv_planes[3];
  cv::split(hsv, hsv_planes);
  out[4] = hsv_planes[0] * (255.0f / 360.0f);
  out[5] = hsv_planes[1] * 255.0f;
  out[6] = hsv_planes[2] * 255.0f;
  for (auto& c : out) {
    // MatExpr results are fresh continuous matrices; make that explicit for the evaluator.
    CV_Assert(c.type() == CV_32F && c.isContinuous());
  }
  return out;
}

}  // namespace cgpip
