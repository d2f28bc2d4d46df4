// icFilter::apply: the same steps, in the same order, as cgpip::apply_filter.
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "cgpip/channels.hpp"
#include "cgpip/dataset.hpp"
#include "icv/icimage/icimage.hpp"

namespace icv {

icFilter::icFilter() = default;
icFilter::~icFilter() = default;

cv::Mat icFilter::apply(const cv::Mat& bgr8) {
  if (bgr8.empty()) throw std::invalid_argument("icFilter::apply: empty image");
  const cv::Mat working = cgpip::to_working_scale(bgr8, maxSide());
  const cgpip::Channels channels = cgpip::make_channels(working);
  for (std::size_t c = 0; c < channels.size(); ++c) InputImages[c] = icImage(channels[c]);
  const icImage out = runFilter();
  if (out.size() != working.size()) {
    throw std::invalid_argument(
        "icFilter::apply: runFilter() returned an image of another size than its inputs");
  }
  cv::Mat mask = out.mat() != 0.0f;
  if (mask.size() != bgr8.size()) cv::resize(mask, mask, bgr8.size(), 0, 0, cv::INTER_NEAREST);
  return mask;
}

}  // namespace icv
