// The segmentation chosen at a fixation (autolearn.cpp): the stereo-feature cluster or one of the
// dense region candidates (icv/autolearn/region.hpp), by their agreement across the eyes and views.
#pragma once

#include <string>
#include <vector>

#include "icv/autolearn/autolearn.hpp"

namespace icv::autolearn {

struct Choice {
  std::string method;  // "features", a region method, or "" (nothing usable: see reason)
  std::string reason;
  cv::Mat1b left;                         // the dense region in views[0] (empty for features)
  cv::Point2f shift;                      // its right-eye shift
  std::vector<RegionCandidate> in_views;  // the same method in each view (index 0: views[0])
};

// Every candidate is described in `tried`, one line each.
Choice choose(const std::vector<View>& views, const saliency::Winner& winner, cv::Point fixation,
              const stereo::SegmentResult& features, const Options& options, std::vector<std::string>& tried);

// `segment` describes the dense region `mask` (box, rough box, hull, training mask) from now on.
void describe(stereo::SegmentResult& segment, const cv::Mat1b& mask, int margin);

// Where the object fixated in views[0] (`first`, its mask there `object`) is in another view: its
// 3D point re-projected when both views have a pose, else where it is found again by its looks.
std::optional<cv::Point> fixation_in(const View& view, const saliency::Winner& w, const View& first,
                                     const cv::Mat1b& object);

}  // namespace icv::autolearn
