#include "icv/autolearn/checks.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "cgpip/evaluate.hpp"

namespace icv::autolearn {

namespace {

// The share of the smaller of two masks that lies in both (1: one holds the other).
double overlap(const cv::Mat& a, const cv::Mat& b) {
  const double na = cv::countNonZero(a), nb = cv::countNonZero(b);
  if (na <= 0 || nb <= 0) return 0.0;
  return cv::countNonZero(a & b) / std::min(na, nb);
}

}  // namespace

std::string learnt_already(const cv::Mat1b& object, const cv::Mat& image,
                           const std::vector<LearnedObject>& learnt, int max_side, double max_overlap) {
  for (const auto& o : learnt) {
    if (o.training.empty()) continue;
    // The first training image is the left eye of the first view, as `image`.
    const cv::Mat rough = o.training.front().mask == 255;
    if (const double share = overlap(object, rough); share > max_overlap) {
      return cv::format("%.0f%% of the smaller lies in %s's rough mask: learnt already", 100 * share,
                        o.name.c_str());
    }
    // The earlier region may have been a part of the object (a lid, one face of a box) whose
    // detector finds the whole; or the whole, of which this is a part.
    cgpip::LoadedGenome filter;
    filter.genome = o.genome;
    filter.max_side = max_side;
    filter.mcc = o.evaluation.mcc;
    const cv::Mat found = cgpip::apply_filter(filter, image) > 0;
    if (const double share = overlap(object, found); share > max_overlap) {
      return cv::format("%.0f%% of the smaller lies in what %s's detector finds: learnt already", 100 * share,
                        o.name.c_str());
    }
  }
  return "";
}

}  // namespace icv::autolearn
