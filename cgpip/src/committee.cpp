#include "cgpip/committee.hpp"

#include <algorithm>

#include "cgpip/json_reader.hpp"

namespace cgpip {

void validate(const CommitteeConfig& c) {
  if (c.members < 1 || c.members > 64)
    throw icv::SettingError({icv::Setting{"committee"}, " must be in [1, 64]"});
  if (c.votes < 0 || c.votes > c.members)
    throw icv::SettingError(
        {icv::Setting{"votes"}, " must be in [1, ", icv::Setting{"committee"}, "] (or 0: more than half)"});
}

std::uint64_t member_seed(std::uint64_t seed, int member) {
  if (member == 0) return seed;
  Rng r(seed ^ (0x434f4d4dULL * static_cast<std::uint64_t>(member)));
  return r.next();
}

CommitteeEvolution::CommitteeEvolution(const TrainingSet& set, EvolveConfig config, CommitteeConfig committee)
    : set_(set), config_(config), committee_(committee) {
  validate(config_);
  validate(committee_);
  start_member(0);
}

EvolveConfig CommitteeEvolution::member_config(int member) const {
  EvolveConfig c = config_;
  c.seed = member_seed(config_.seed, member);
  const int left = committee_.members - member;
  if (config_.max_evals >= 0) {
    // An equal share; the first members take the remainder.
    const std::int64_t share = config_.max_evals / committee_.members;
    const std::int64_t extra = config_.max_evals % committee_.members;
    c.max_evals = share + (member < extra ? 1 : 0);
  }
  if (config_.time_budget > 0) {
    // What is left, shared by the members still to run (a member that stopped early leaves its time).
    c.time_budget = std::max(1e-3, (config_.time_budget - elapsed_before_) / left);
  }
  return c;
}

void CommitteeEvolution::start_member(int member) {
  evolutions_.push_back(std::make_unique<Evolution>(set_, member_config(member)));
  finished_.push_back(false);
}

StopReason CommitteeEvolution::run(const SyncCallback& on_sync, const std::atomic<bool>* interrupt) {
  StopReason reason = StopReason::kMaxEvals;
  for (;;) {
    const int member = static_cast<int>(evolutions_.size()) - 1;
    Evolution& evolution = *evolutions_.back();
    if (!finished_.back()) {
      // The members before this one, so that every record counts the whole run.
      SyncRecord before;
      for (std::size_t k = 0; k + 1 < evolutions_.size(); ++k) {
        before.evaluations += evolutions_[k]->stats().evaluations;
        before.generation += evolutions_[k]->generation();
      }
      reason = evolution.run(
          [&](const SyncRecord& r) {
            if (!on_sync) return;
            SyncRecord total = r;
            total.evaluations += before.evaluations;
            total.generation += before.generation;
            total.chosen_evaluations += before.evaluations;
            total.elapsed += elapsed_before_;
            on_sync(member, total);
          },
          interrupt);
      if (reason == StopReason::kInterrupted) return reason;
      finished_.back() = true;
      elapsed_before_ += evolution.stats().wall_seconds;
    }
    if (member + 1 >= committee_.members) return reason;
    start_member(member + 1);
  }
}

EvolveStats CommitteeEvolution::stats() const {
  EvolveStats total;
  for (const auto& e : evolutions_) total += e->stats();
  return total;
}

std::int64_t CommitteeEvolution::generations() const {
  std::int64_t g = 0;
  for (const auto& e : evolutions_) g += e->generation();
  return g;
}

LoadedGenome CommitteeEvolution::members_filter(int max_side) const {
  LoadedGenome out;
  out.max_side = max_side;
  out.genome = first().best();
  out.fitness = first().best_evaluation().fitness;
  out.mcc = first().best_evaluation().mcc;
  if (evolutions_.size() == 1) return out;
  for (std::size_t k = 1; k < evolutions_.size(); ++k)
    out.committee.push_back({evolutions_[k]->best(), evolutions_[k]->best_evaluation().mcc});
  // An interrupted run keeps the votes asked for, as far as the members evolved so far allow.
  out.votes = committee_.votes > 0 ? std::min(committee_.votes, out.members()) : majority(out.members());
  return out;
}

bool choose_shape(LoadedGenome& filter, const TrainingSet& set) {
  if (set.object_shares.empty()) return false;
  const DecodedFilter decoded(filter);
  const ShapeStep band = shape_band(set.object_shares);
  std::vector<Counts> plain, shaped;
  Counts shaped_all;
  for (std::size_t i = 0; i < set.inputs.size(); ++i) {
    const cv::Mat mask = decoded.run(set.inputs[i]);
    plain.push_back(count_binary(mask, set.masks[i]));
    shaped.push_back(count_binary(keep_blobs(mask, band), set.masks[i]));
    shaped_all += shaped.back();
  }
  // Kept only when it helps the training score as the fitness pools it: a filter that finds the
  // object alone gains nothing from it.
  if (pooled_score(shaped, set.pooling) <= pooled_score(plain, set.pooling) + kShapeMinGain) return false;
  filter.shape = band;
  filter.shaped_mcc = mcc(shaped_all);
  return true;
}

double heldout_score(const LoadedGenome& filter, const TrainingSet& set) {
  const DecodedFilter decoded(filter);
  std::vector<Counts> per_image;
  for (std::size_t i = 0; i < set.inputs.size(); ++i) {
    cv::Mat votes;
    decoded.run(set.inputs[i]).convertTo(votes, CV_32F);
    per_image.push_back(count_thresholded(votes, 127.5f, set.validation_masks[i]));
  }
  return pooled_score(per_image, set.pooling);
}

LoadedGenome CommitteeEvolution::result(int max_side) const {
  LoadedGenome out = members_filter(max_side);
  if (out.is_committee()) out.committee_mcc = mcc(count_filter(out, set_));
  if (committee_.shape == ShapeMode::kAuto) choose_shape(out, set_);
  return out;
}

CommitteeEvolution::Estimate CommitteeEvolution::estimate() const { return estimate(result(0)); }

CommitteeEvolution::Estimate CommitteeEvolution::estimate(const LoadedGenome& filter_result) const {
  Estimate e;
  if (!set_.has_validation()) return e;
  e.available = true;
  if (!filter_result.is_committee() && !filter_result.shape) {
    // In the direction the filter is read: an inverted filter's score is negated.
    e.heldout_mcc = 1.0 - first().best_evaluation().validation_fitness;
    return e;
  }
  e.heldout_mcc = heldout_score(filter_result, set_);
  return e;
}

nlohmann::json CommitteeEvolution::checkpoint() const {
  if (committee_.members == 1) return first().checkpoint();
  nlohmann::json states = nlohmann::json::array();
  for (const auto& e : evolutions_) states.push_back(e->checkpoint());
  return {{"format", "cgpip-committee-checkpoint"},
          {"version", 1},
          {"members", committee_.members},
          {"votes", committee_.votes},
          {"finished", finished_},
          {"elapsed_before", elapsed_before_},
          {"states", states}};
}

void CommitteeEvolution::restore(const nlohmann::json& j, const std::string& origin) {
  restore(JsonValue(j, origin));
}

void CommitteeEvolution::restore(const JsonValue& j) {
  const bool of_committee =
      j.raw().is_object() && j.optional<std::string>("format", "") == "cgpip-committee-checkpoint";
  if (committee_.members == 1) {
    if (of_committee)
      j.fail_setting({"the checkpoint is of a committee; give the same ", icv::Setting{"committee"}});
    evolutions_.front()->restore(j);
    return;
  }
  if (!of_committee || j.optional<int>("version", 0) != 1)
    j.fail_setting({"not a committee checkpoint; give the same ", icv::Setting{"committee"},
                    " as the run it was made by"});
  if (j.require<int>("members") != committee_.members || j.require<int>("votes") != committee_.votes)
    j.fail_setting(
        {"the checkpoint was made with another ", icv::Setting{"committee"}, " or ", icv::Setting{"votes"}});
  const auto states = j["states"].elements(1, static_cast<std::size_t>(committee_.members));
  const auto finished = j["finished"].elements(states.size(), states.size());
  evolutions_.clear();
  finished_.clear();
  elapsed_before_ = 0.0;
  for (std::size_t k = 0; k < states.size(); ++k) {
    start_member(static_cast<int>(k));
    evolutions_.back()->restore(states[k]);
    finished_.back() = finished[k].boolean();
    if (finished_.back()) elapsed_before_ += evolutions_.back()->stats().wall_seconds;
  }
}

}  // namespace cgpip
