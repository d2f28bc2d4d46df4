// Negatives from the views an object was not segmented in: a detector learnt from one view has
// never seen what the other views show (a wall the first view looked below), and marks it if it
// shares the object's colour. What it marks there in blobs far larger than the object cannot be
// the object, so those pixels become background and the detector is evolved again.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "icv/autolearn/autolearn.hpp"

namespace icv::autolearn {

// A blob this many times the object's area (its pixels in the first training mask) is not it.
inline constexpr double kOversizedBlob = 4.0;

// A training mask of `image`: 0 (background) on the detector's blobs larger than `max_area`
// pixels, 128 (don't care) elsewhere; empty when there is no such blob.
cv::Mat1b oversized_detections(const cgpip::LoadedGenome& detector, const cv::Mat& image, double max_area);

// Adds both eyes of every view the object has no training pair of whose oversized detections
// (above) are not empty, and records them in object.negative_views; returns how many views it added.
int add_oversized_negatives(LearnedObject& object, const std::vector<View>& views);

}  // namespace icv::autolearn
