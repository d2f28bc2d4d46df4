#include "cgpip/estimate.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "cgpip/rng.hpp"

namespace cgpip {

namespace {

// Run k's own seed, apart from the main search's and the committee members'.
std::uint64_t left_out_seed(std::uint64_t seed, int k) {
  Rng r(seed ^ (0x4c4f4f2dULL * static_cast<std::uint64_t>(k + 1)));
  return r.next();
}

}  // namespace

void validate_leave_one_out_share(double share) {
  if (!(share >= 0.0 && share <= kMaxLeaveOneOutShare)) {
    std::ostringstream s;
    s << "the leave-one-out share " << share << " is not in [0, " << kMaxLeaveOneOutShare << "]";
    throw InputError(s.str());
  }
}

LeaveOneOutPlan plan_leave_one_out(const std::vector<LabelledImage>& images, double share) {
  validate_leave_one_out_share(share);
  LeaveOneOutPlan plan{.share = share, .images = static_cast<int>(images.size())};
  for (const auto& li : images)
    if (cv::countNonZero(li.mask == 255) == 0 || cv::countNonZero(li.mask == 0) == 0) plan.images = 0;
  return plan;
}

EvolveConfig LeaveOneOutPlan::main_config(const EvolveConfig& run) const {
  EvolveConfig c = run;
  if (!active()) return c;
  if (run.max_evals >= 0)
    c.max_evals = std::max<std::int64_t>(
        1, static_cast<std::int64_t>(std::floor(static_cast<double>(run.max_evals) * (1.0 - share))));
  if (run.time_budget > 0) c.time_budget = run.time_budget * (1.0 - share);
  return c;
}

EvolveConfig LeaveOneOutPlan::left_out_config(const EvolveConfig& run, int k) const {
  EvolveConfig c = run;
  c.seed = left_out_seed(run.seed, k);
  // A run evaluates one image fewer, so n runs of n - 1 images do the work of n - 1 evaluations of
  // the whole set: the share of the evaluations is spread as share / (n - 1) each.
  if (run.max_evals >= 0)
    c.max_evals = std::max<std::int64_t>(
        1, static_cast<std::int64_t>(std::floor(static_cast<double>(run.max_evals) * share / (images - 1))));
  if (run.time_budget > 0) c.time_budget = std::max(1e-3, run.time_budget * share / images);
  return c;
}

std::vector<LeftOutImage> leave_one_image_out(const std::vector<LabelledImage>& images,
                                              const TrainingRecipe& recipe, const LeaveOneOutPlan& plan,
                                              const EvolveConfig& run, const LeftOutCallback& on_sync,
                                              const std::atomic<bool>* interrupt) {
  std::vector<LeftOutImage> out;
  if (!plan.active()) return out;
  const int n = static_cast<int>(images.size());
  for (int k = 0; k < n; ++k) {
    std::vector<LabelledImage> others;
    for (int i = 0; i < n; ++i)
      if (i != k) others.push_back(images[static_cast<std::size_t>(i)]);
    const EvolveConfig config = plan.left_out_config(run, k);
    const TrainingSet set =
        make_training_set(others, recipe.augment, config.seed, recipe.holdout, recipe.pooling);
    CommitteeEvolution evolution(set, config, recipe.committee);
    const StopReason reason = evolution.run(
        [&](int, const SyncRecord& r) {
          if (on_sync) on_sync(k, n, r);
        },
        interrupt);
    if (reason == StopReason::kInterrupted) return {};
    const LoadedGenome filter = evolution.result(recipe.max_side);
    const LabelledImage& left = images[static_cast<std::size_t>(k)];
    out.push_back({k, mcc(count_binary(apply_filter(filter, left.image), left.mask)),
                   evolution.stats().evaluations, filter});
  }
  return out;
}

std::optional<double> GeneralisationEstimate::left_out_mcc() const {
  if (left_out.empty()) return std::nullopt;
  double sum = 0.0;
  for (const auto& l : left_out) sum += l.mcc;
  return sum / static_cast<double>(left_out.size());
}

std::int64_t GeneralisationEstimate::left_out_evaluations() const {
  std::int64_t n = 0;
  for (const auto& l : left_out) n += l.evaluations;
  return n;
}

GeneralisationEstimate estimate_generalisation(const CommitteeEvolution& evolution,
                                               const LoadedGenome& result,
                                               const std::vector<LabelledImage>& images,
                                               const TrainingRecipe& recipe, const LeaveOneOutPlan& plan,
                                               const EvolveConfig& run, const LeftOutCallback& on_sync,
                                               const std::atomic<bool>* interrupt) {
  GeneralisationEstimate e;
  if (const auto tiles = evolution.estimate(result); tiles.available) e.tiles_mcc = tiles.heldout_mcc;
  e.left_out = leave_one_image_out(images, recipe, plan, run, on_sync, interrupt);
  return e;
}

std::optional<double> GeneralisationEstimate::mcc() const {
  const auto loo = left_out_mcc();
  if (tiles_mcc && loo) return 0.5 * (*tiles_mcc + *loo);
  return tiles_mcc ? tiles_mcc : loo;
}

std::string GeneralisationEstimate::method() const {
  const bool loo = !left_out.empty();
  if (tiles_mcc && loo) return "held-out tiles and leave-one-image-out";
  if (tiles_mcc) return "held-out tiles";
  return loo ? "leave-one-image-out" : "none";
}

nlohmann::json GeneralisationEstimate::to_json(const std::vector<LabelledImage>& images) const {
  nlohmann::json j = {{"method", method()}};
  const auto estimate = mcc();
  if (!estimate) return j;
  j["estimate_mcc"] = *estimate;
  if (tiles_mcc) j["heldout_mcc"] = *tiles_mcc;
  if (!left_out.empty()) {
    j["left_out_mcc"] = *left_out_mcc();
    nlohmann::json runs = nlohmann::json::array();
    for (const auto& l : left_out) {
      nlohmann::json r = {{"image", l.image}, {"mcc", l.mcc}, {"evaluations", l.evaluations}};
      if (l.image < static_cast<int>(images.size()))
        r["name"] = images[static_cast<std::size_t>(l.image)].name;
      runs.push_back(r);
    }
    j["left_out"] = runs;
  }
  j["poor"] = *estimate < kPoorEstimate;
  return j;
}

}  // namespace cgpip
