#include "icv/autolearn/checks.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "cgpip/evaluate.hpp"

namespace icv::autolearn {

namespace {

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

Known compare_with_learnt(const cv::Mat1b& object, const cv::Mat& image,
                          const std::vector<LearnedObject>& learnt, double max_overlap) {
  Known known;
  const double object_px = cv::countNonZero(object);
  if (max_overlap >= 1.0 || object_px <= 0) return known;
  std::vector<std::string> parts;
  for (std::size_t i = 0; i < learnt.size(); ++i) {
    const LearnedObject& o = learnt[i];
    if (o.training.empty()) continue;
    // The first training image is the left eye of the first view, as `image`.
    const cv::Mat rough = o.training.front().mask == 255;
    const double rough_px = cv::countNonZero(rough), both = cv::countNonZero(object & rough);
    if (rough_px > 0 && both / rough_px > max_overlap && object_px > rough_px) {
      parts.push_back(o.name);
      known.whole_of = static_cast<int>(i);
      known.why_whole = cv::format("%.0f%% of %s's rough mask lies in it (%.1fx its area)",
                                   100 * both / rough_px, o.name.c_str(), object_px / rough_px);
      continue;
    }
    if (both / object_px > max_overlap) {
      known.again = cv::format("%.0f%% of it lies in %s's rough mask: learnt already", 100 * both / object_px,
                               o.name.c_str());
      break;
    }
    // The earlier region may have been a part of the object (a lid, one face of a box) whose
    // detector finds the whole. Only its blobs that touch its rough mask count: a blob elsewhere
    // is another object it also fires on, not this one.
    const cv::Mat found = blobs_touching(cgpip::apply_filter(o.detector, image) > 0, rough);
    if (const double share = cv::countNonZero(object & found) / object_px; share > max_overlap) {
      known.again = cv::format("%.0f%% of it lies in what %s's detector finds: learnt already", 100 * share,
                               o.name.c_str());
      break;
    }
  }
  if (known.again.empty() && parts.size() > 1)
    known.again = "it holds the rough masks of " + parts[0] + " and " + parts[1] + ": more than one object";
  if (!known.again.empty()) known.whole_of = -1;
  return known;
}

}  // namespace icv::autolearn
