#include "cgpip/score_bound.hpp"

#include <algorithm>
#include <cmath>

namespace cgpip {

namespace {

// Far above the rounding of a sum of a few MCCs or of one MCC (about 1e-15), far below any
// difference in fitness the search acts on.
constexpr double kMargin = 1e-9;

bool both_classes(std::int64_t objects, std::int64_t background) { return objects > 0 && background > 0; }

// The pooled MCC with the remaining pixels still free: MCC rises with TP at fixed FP and falls with
// FP at fixed TP, so its extremes over the box of completions lie at its corners (all remaining
// objects found or missed, all remaining background marked or not).
double pooled_bound(const Counts& known, std::int64_t objects, std::int64_t background) {
  double bound = 0.0;
  for (const std::int64_t found : {std::int64_t{0}, objects}) {
    for (const std::int64_t marked : {std::int64_t{0}, background}) {
      Counts c = known;
      c.tp += found;
      c.fn += objects - found;
      c.fp += marked;
      c.tn += background - marked;
      bound = std::max(bound, std::abs(mcc(c)));
    }
  }
  return bound;
}

}  // namespace

double score_bound(std::span<const Counts> known, std::span<const ClassSizes> remaining, Pooling pooling) {
  Counts all;
  for (const Counts& c : known) all += c;
  std::int64_t objects = 0, background = 0;
  int free_scores = 0;  // remaining images that will have an MCC of their own
  for (const ClassSizes& r : remaining) {
    objects += r.objects;
    background += r.background;
    free_scores += both_classes(r.objects, r.background);
  }
  double sum = 0.0, lowest = 0.0, highest = 0.0;
  int scores = 0;
  for (const Counts& c : known) {
    if (!both_classes(c.tp + c.fn, c.tn + c.fp)) continue;
    const double s = mcc(c);
    sum += s;
    lowest = scores == 0 ? s : std::min(lowest, s);
    highest = scores == 0 ? s : std::max(highest, s);
    ++scores;
  }
  const int n = scores + free_scores;
  // No image with both classes: pooled_score falls back to the pooled MCC.
  if (pooling == Pooling::kPooled || n == 0) return pooled_bound(all, objects, background) + kMargin;
  if (pooling == Pooling::kMean) {
    // Each remaining image adds an MCC in [-1, 1].
    return (std::abs(sum) + free_scores) / n + kMargin;
  }
  // kMin: the score is the lowest MCC when the mean is >= 0 (the highest otherwise). Read as
  // positive: a remaining image's MCC t below the known lowest has |t| <= that lowest when t >= 0,
  // and -t <= the sum of the others (the sum is >= 0), at most sum + free_scores - 1, when t < 0.
  if (scores == 0) return 1.0 + kMargin;
  const auto below = [&](double signed_sum) {
    return free_scores > 0 ? std::clamp(signed_sum + (free_scores - 1), 0.0, 1.0) : 0.0;
  };
  const double as_positive = std::max(std::abs(lowest), below(sum));
  const double as_negative = std::max(std::abs(highest), below(-sum));
  return std::max(as_positive, as_negative) + kMargin;
}

}  // namespace cgpip
