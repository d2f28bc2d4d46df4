// Exact early rejection: an upper bound on a training score from the counts of some images.
#pragma once

#include <cstdint>
#include <span>

#include "cgpip/evaluate.hpp"

namespace cgpip {

// The counted pixels of an image not evaluated yet: its object and background pixels.
struct ClassSizes {
  std::int64_t objects = 0, background = 0;
};

// An upper bound on |pooled_score(known ++ rest, pooling)| over every outcome `rest` on images of
// the sizes `remaining`: every split of each image's objects into TP/FN and background into
// FP/TN. It holds for the floating-point score as computed (a small margin covers rounding), so
// 1 - bound is a lower bound on the fitness the evaluation can still reach.
double score_bound(std::span<const Counts> known, std::span<const ClassSizes> remaining, Pooling pooling);

}  // namespace cgpip
