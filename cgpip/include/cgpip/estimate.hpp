// The generalisation estimate: what a filter's MCC on frames it was not trained on is likely to
// be, from its training images alone. Two measures bracket it. The filter's MCC on its held-out
// tiles overrates it: the tiles come from the frames it was fitted on (+0.23 on average over 51
// runs, docs/benchmarks.md). Leave-one-image-out, a filter evolved on the other images and scored
// on the one left out, underrates it: one image less, and a view it never saw (-0.13). Their mean
// is the estimate (+0.05, within 0.1 of the test MCC twice as often as either).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cgpip/committee.hpp"
#include "cgpip/dataset.hpp"
#include "cgpip/evaluate.hpp"

namespace cgpip {

// The share of a run's budget (evaluations and seconds) spent on the leave-one-image-out runs.
inline constexpr double kDefaultLeaveOneOutShare = 0.25;
inline constexpr double kMaxLeaveOneOutShare = 0.75;

// How a run builds its training set and result, so that the leave-one-out runs do the same
// without one image.
struct TrainingRecipe {
  AugmentConfig augment;
  HoldoutConfig holdout;
  Pooling pooling = kDefaultPooling;
  CommitteeConfig committee;
  int max_side = 0;
};

struct LeaveOneOutPlan {
  double share = kDefaultLeaveOneOutShare;  // 0: no leave-one-out runs
  int images = 0;                           // the training images (a run per image)
  // Whether there are runs to make: a share and at least two images.
  bool active() const { return share > 0 && images >= 2; }
  // The main search's budget: the run's budget less the share (the whole of it when inactive).
  EvolveConfig main_config(const EvolveConfig& run) const;
  // Run k's budget and seed: an equal part of the share's seconds; of its evaluations,
  // share / (images - 1) each, since each run evaluates one image fewer.
  EvolveConfig left_out_config(const EvolveConfig& run, int k) const;
};
// Throws InputError naming the value when the share is outside [0, kMaxLeaveOneOutShare].
void validate_leave_one_out_share(double share);
// The plan for these training images: inactive unless there are two or more and each has object
// and background pixels (an image without an object says nothing about finding it).
LeaveOneOutPlan plan_leave_one_out(const std::vector<LabelledImage>& images, double share);

struct LeftOutImage {
  int image = 0;     // its index among the training images
  double mcc = 0.0;  // of the filter evolved without it, on every labelled pixel of it
  std::int64_t evaluations = 0;
  LoadedGenome filter;  // the filter evolved without it
};

// Called after every synchronisation of run k (of `runs`).
using LeftOutCallback = std::function<void(int k, int runs, const SyncRecord&)>;

// For each training image in turn, evolves a filter on the others by `recipe` with the budget
// and seed of plan.left_out_config(run, k), and scores it on the image left out. Empty when the
// plan is inactive or when `interrupt` is raised (a partial bracket would mislead).
std::vector<LeftOutImage> leave_one_image_out(const std::vector<LabelledImage>& images,
                                              const TrainingRecipe& recipe, const LeaveOneOutPlan& plan,
                                              const EvolveConfig& run, const LeftOutCallback& on_sync = {},
                                              const std::atomic<bool>* interrupt = nullptr);

struct GeneralisationEstimate {
  std::optional<double> tiles_mcc;  // the result's MCC on its held-out tiles
  std::vector<LeftOutImage> left_out;

  std::optional<double> left_out_mcc() const;  // the mean over the images left out
  std::int64_t left_out_evaluations() const;   // of the leave-one-out runs together
  // The mean of the two measures, or the one there is; none without held-out tiles and
  // leave-one-out runs.
  std::optional<double> mcc() const;
  // "held-out tiles", "leave-one-image-out", "held-out tiles and leave-one-image-out" or "none".
  std::string method() const;
  // {"method", "estimate_mcc", "heldout_mcc", "left_out_mcc", "left_out": [{image, name, mcc,
  // evaluations}], "poor"}; the fields of a measure that was not taken are left out.
  nlohmann::json to_json(const std::vector<LabelledImage>& images) const;
};

// The estimate of a run's result: its score on the run's held-out tiles (when the set has them)
// and the plan's leave-one-out runs with the budget and seed of `run` (none when interrupted).
GeneralisationEstimate estimate_generalisation(const CommitteeEvolution& evolution,
                                               const LoadedGenome& result,
                                               const std::vector<LabelledImage>& images,
                                               const TrainingRecipe& recipe, const LeaveOneOutPlan& plan,
                                               const EvolveConfig& run, const LeftOutCallback& on_sync = {},
                                               const std::atomic<bool>* interrupt = nullptr);

// Below this estimate cgpip-evolve warns that the filter is unlikely to find the object in other
// frames.
inline constexpr double kPoorEstimate = 0.5;

}  // namespace cgpip
