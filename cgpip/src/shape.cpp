#include "cgpip/shape.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <string>

#include "cgpip/dataset.hpp"

namespace cgpip {

const char* to_string(ShapeMode mode) { return mode == ShapeMode::kAuto ? "auto" : "off"; }

ShapeMode shape_mode_from_string(const std::string& text, const std::string& flag) {
  if (text == "auto") return ShapeMode::kAuto;
  if (text == "off") return ShapeMode::kOff;
  throw InputError(flag + " must be auto or off, not '" + text + "'");
}

ShapeStep shape_band(const std::vector<double>& object_shares) {
  if (object_shares.empty()) throw InputError("the shape band needs at least one training mask");
  const auto [smallest, largest] = std::minmax_element(object_shares.begin(), object_shares.end());
  return {.min_share = *smallest / (kShapeGrowth * kShapeGrowth),
          .max_share = std::min(1.0, *largest * kShapeGrowth)};
}

void validate(const ShapeStep& shape, const std::string& origin) {
  if (!(shape.min_share >= 0.0 && shape.min_share <= shape.max_share && shape.max_share <= 1.0)) {
    throw InputError(origin + ": the shape band [" + std::to_string(shape.min_share) + ", " +
                     std::to_string(shape.max_share) + "] is not within 0 <= min_share <= max_share <= 1");
  }
}

cv::Mat keep_blobs(const cv::Mat& mask8, const ShapeStep& shape) {
  CV_Assert(mask8.type() == CV_8UC1);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask8, labels, stats, centroids, 8, CV_32S);
  const double total = static_cast<double>(mask8.total());
  // Label 0 is the background; a lookup table of kept labels, then one pass over the pixels.
  std::vector<unsigned char> keep(static_cast<std::size_t>(n), 0);
  for (int label = 1; label < n; ++label) {
    const double share = stats.at<int>(label, cv::CC_STAT_AREA) / total;
    keep[static_cast<std::size_t>(label)] = share >= shape.min_share && share <= shape.max_share ? 255 : 0;
  }
  cv::Mat out(mask8.size(), CV_8U);
  for (int y = 0; y < mask8.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    unsigned char* o = out.ptr<unsigned char>(y);
    for (int x = 0; x < mask8.cols; ++x) o[x] = keep[static_cast<std::size_t>(l[x])];
  }
  return out;
}

}  // namespace cgpip
