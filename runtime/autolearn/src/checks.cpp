#include "icv/autolearn/checks.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "cgpip/evaluate.hpp"

namespace icv::autolearn {

namespace {

// The share of the smaller of two masks that lies in both (1: one holds the other).
double overlap(const cv::Mat& a, const cv::Mat& b) {
  const double na = cv::countNonZero(a), nb = cv::countNonZero(b);
  if (na <= 0 || nb <= 0) return 0.0;
  return cv::countNonZero(a & b) / std::min(na, nb);
}

// The 8-connected blobs of `mask` that share a pixel with `seed`.
cv::Mat blobs_touching(const cv::Mat& mask, const cv::Mat& seed) {
  cv::Mat labels;
  const int n = cv::connectedComponents(mask, labels, 8, CV_32S);
  std::vector<uchar> keep(static_cast<std::size_t>(n), 0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const uchar* s = seed.ptr<uchar>(y);
    for (int x = 0; x < labels.cols; ++x)
      if (s[x] && l[x] > 0) keep[static_cast<std::size_t>(l[x])] = 255;
  }
  cv::Mat out(mask.size(), CV_8U);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    uchar* o = out.ptr<uchar>(y);
    for (int x = 0; x < labels.cols; ++x) o[x] = keep[static_cast<std::size_t>(l[x])];
  }
  return out;
}

}  // namespace

std::string learnt_already(const cv::Mat1b& object, const cv::Mat& image,
                           const std::vector<LearnedObject>& learnt, double max_overlap) {
  for (const auto& o : learnt) {
    if (o.training.empty()) continue;
    // The first training image is the left eye of the first view, as `image`.
    const cv::Mat rough = o.training.front().mask == 255;
    if (const double share = overlap(object, rough); share > max_overlap) {
      return cv::format("%.0f%% of the smaller lies in %s's rough mask: learnt already", 100 * share,
                        o.name.c_str());
    }
    // The earlier region may have been a part of the object (a lid, one face of a box) whose
    // detector finds the whole. Only its blobs that touch its rough mask count: a blob elsewhere
    // is another object it also fires on, not this one.
    const cv::Mat found = blobs_touching(cgpip::apply_filter(o.detector, image) > 0, rough);
    const double object_px = cv::countNonZero(object);
    if (const double share = object_px > 0 ? cv::countNonZero(object & found) / object_px : 0.0;
        share > max_overlap) {
      return cv::format("%.0f%% of it lies in what %s's detector finds: learnt already", 100 * share,
                        o.name.c_str());
    }
  }
  return "";
}

}  // namespace icv::autolearn
