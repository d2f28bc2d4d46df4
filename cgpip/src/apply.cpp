#include "cgpip/apply.hpp"

#include <opencv2/imgproc.hpp>

#include "cgpip/dataset.hpp"

namespace cgpip {

cv::Mat apply_at_working_scale(const cv::Mat& bgr8, int max_side, const ChannelFilter& run) {
  cv::Mat mask = run(make_channels(to_working_scale(bgr8, max_side)));
  if (mask.size() != bgr8.size()) cv::resize(mask, mask, bgr8.size(), 0, 0, cv::INTER_NEAREST);
  return mask;
}

}  // namespace cgpip
