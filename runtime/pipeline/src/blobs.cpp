#include "icv/pipeline/blobs.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace icv {

std::vector<Blob> find_blobs(const cv::Mat& mask, const BlobOptions& options) {
  if (mask.type() != CV_8UC1) throw std::invalid_argument("find_blobs: the mask must be CV_8UC1");
  if (mask.empty()) return {};
  cv::Mat clean = mask;
  const auto square = [](int r) { return cv::getStructuringElement(cv::MORPH_RECT, {2 * r + 1, 2 * r + 1}); };
  if (options.open_radius > 0) cv::morphologyEx(clean, clean, cv::MORPH_OPEN, square(options.open_radius));
  if (options.close_radius > 0) cv::morphologyEx(clean, clean, cv::MORPH_CLOSE, square(options.close_radius));
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(clean, labels, stats, centroids, 8, CV_32S);
  std::vector<Blob> blobs;
  for (int i = 1; i < count; ++i) {  // 0 is the background
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < std::max(1, options.min_area)) continue;
    blobs.push_back({{centroids.at<double>(i, 0), centroids.at<double>(i, 1)},
                     {stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                      stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT)},
                     area});
  }
  std::sort(blobs.begin(), blobs.end(), [](const Blob& a, const Blob& b) {
    if (a.area != b.area) return a.area > b.area;
    if (a.box.y != b.box.y) return a.box.y < b.box.y;
    return a.box.x < b.box.x;
  });
  if (options.max_blobs > 0 && blobs.size() > static_cast<std::size_t>(options.max_blobs)) {
    blobs.resize(static_cast<std::size_t>(options.max_blobs));
  }
  return blobs;
}

}  // namespace icv
