// icFilter::apply: the recipe of cgpip::apply_filter (cgpip::apply_at_working_scale) around
// runFilter().
#include <stdexcept>

#include "cgpip/apply.hpp"
#include "icv/icimage/icimage.hpp"

namespace icv {

icFilter::icFilter() = default;
icFilter::~icFilter() = default;

icImage run_on_channels(icFilter& filter, std::span<const cv::Mat, 7> channels) {
  for (std::size_t c = 0; c < channels.size(); ++c) filter.InputImages[c] = icImage(channels[c]);
  return filter.runFilter();
}

cv::Mat icFilter::apply(const cv::Mat& bgr8) {
  if (bgr8.empty()) throw std::invalid_argument("icFilter::apply: empty image");
  return cgpip::apply_at_working_scale(bgr8, maxSide(), [this](const cgpip::Channels& channels) {
    const icImage out = run_on_channels(*this, channels);
    if (out.size() != channels[0].size()) {
      throw std::invalid_argument(
          "icFilter::apply: runFilter() returned an image of another size than its inputs");
    }
    return cv::Mat(out.mat() != 0.0f);
  });
}

}  // namespace icv
