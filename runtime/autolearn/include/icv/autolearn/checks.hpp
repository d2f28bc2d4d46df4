// A check of what autolearn is about to learn (autolearn.cpp, issue 20): one object is learnt once.
// A region that is an object learnt already, or a part of one, is skipped; a region that holds an
// earlier object as its part (a lid, then the whole cylinder) replaces it.
#pragma once

#include <string>
#include <vector>

#include "icv/autolearn/autolearn.hpp"

namespace icv::autolearn {

// What a region is to the objects learnt so far.
struct Known {
  std::string again;      // why it is one of them, or a part of one, or holds several: skip it ("" none)
  int whole_of = -1;      // the index of the one object it holds as a part (a larger region): replace it
  std::string why_whole;  // "98% of object-01's rough mask lies in it (2.1x its area)"
};

// Compares the region `object` (255: its pixels in `image`, the left eye of the first view) with
// each learnt object's rough mask there (its core, 255), with F = `max_overlap`:
// - more than F of that rough mask lies in the region and the region is larger: the earlier region
//   was a part of this one (whole_of), unless it holds several objects so (again);
// - else more than F of the region lies in that rough mask, or in the blobs that object's detector
//   finds in `image` touching its rough mask (a part learnt first, whose detector finds the whole;
//   a blob elsewhere is another object it also fires on): that object again.
// F = 1 finds nothing.
Known compare_with_learnt(const cv::Mat1b& object, const cv::Mat& image,
                          const std::vector<LearnedObject>& learnt, double max_overlap);

}  // namespace icv::autolearn
