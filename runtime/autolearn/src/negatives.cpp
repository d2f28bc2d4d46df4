#include "icv/autolearn/negatives.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "cgpip/evaluate.hpp"

namespace icv::autolearn {

cv::Mat1b oversized_detections(const cgpip::LoadedGenome& detector, const cv::Mat& image, double max_area) {
  const cv::Mat found = cgpip::apply_filter(detector, image) > 0;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(found, labels, stats, centroids, 8, CV_32S);
  cv::Mat1b mask(image.size(), uchar{128});
  bool any = false;
  for (int l = 1; l < n; ++l) {
    if (stats.at<int>(l, cv::CC_STAT_AREA) <= max_area) continue;
    mask.setTo(0, labels == l);
    any = true;
  }
  return any ? mask : cv::Mat1b();
}

int add_oversized_negatives(LearnedObject& object, const std::vector<View>& views) {
  const double area = cv::countNonZero(object.training.front().mask == 255);
  int added = 0;
  for (std::size_t k = 1; k < views.size(); ++k) {
    const int view = static_cast<int>(k);
    if (std::find(object.views.begin(), object.views.end(), view) != object.views.end()) continue;
    const cv::Mat1b left = oversized_detections(object.detector, views[k].left, kOversizedBlob * area);
    const cv::Mat1b right = oversized_detections(object.detector, views[k].right, kOversizedBlob * area);
    if (left.empty() && right.empty()) continue;
    const std::string tag = object.name + "/view" + std::to_string(k) + "-negatives";
    // An eye without an oversized blob adds no pixel: all don't care.
    const auto or_none = [&](const cv::Mat1b& m) {
      return m.empty() ? cv::Mat1b(views[k].left.size(), uchar{128}) : m;
    };
    object.training.push_back({views[k].left.clone(), or_none(left), tag + "/left"});
    object.training.push_back({views[k].right.clone(), or_none(right), tag + "/right"});
    object.negative_views.push_back(view);
    ++added;
  }
  return added;
}

}  // namespace icv::autolearn
