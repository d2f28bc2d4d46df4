// A check of what autolearn is about to learn (autolearn.cpp, issue 20): one object is learnt once,
// not a part of it and then the whole.
#pragma once

#include <string>
#include <vector>

#include "icv/autolearn/autolearn.hpp"

namespace icv::autolearn {

// Why the region `object` (255: its pixels in `image`, the left eye of the first view) is an object
// learnt already: more than `max_overlap` of the smaller of it and an earlier object's rough mask
// lies in both, or more than `max_overlap` of it lies in the blobs that object's detector finds in
// `image` touching its rough mask (a part learnt first, whose detector finds the whole). "" when
// it is new.
std::string learnt_already(const cv::Mat1b& object, const cv::Mat& image,
                           const std::vector<LearnedObject>& learnt, double max_overlap);

}  // namespace icv::autolearn
