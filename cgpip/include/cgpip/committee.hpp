// Committees: several filters evolved apart on the same training set, combined by vote. Filters
// evolved from two images fit them in different ways; where they agree they are mostly right, so
// the vote keeps what holds on other frames and drops each member's own false detections.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "cgpip/evolve.hpp"

namespace cgpip {

struct CommitteeConfig {
  int members = 1;                    // 1: a single genome, as without a committee
  int votes = 0;                      // votes a pixel needs to be object; 0: more than half the members
  ShapeMode shape = ShapeMode::kOff;  // whether the result may keep only blobs of the object's size
  int effective_votes() const { return votes > 0 ? votes : majority(members); }
};
// Throws InputError naming the flag when a value is out of range.
void validate(const CommitteeConfig& committee);

// Gives `filter` (which must have no shape step yet) the shape band of the set's training masks
// when that raises its training score under the set's pooling by more than kShapeMinGain; returns
// whether it did.
bool choose_shape(LoadedGenome& filter, const TrainingSet& set);

// The filter's score (its vote and shape step included) on the set's held-out pixels, pooled as
// the set's fitness and in the direction the filter is read; the set must have held-out pixels.
double heldout_score(const LoadedGenome& filter, const TrainingSet& set);

// The seed of member k: the run's own seed for the first, so that a one-member committee is the
// plain run.
std::uint64_t member_seed(std::uint64_t seed, int member);

// The members evolve one after another, each with its own seed and an equal share of the
// evaluation or time budget; the same seed gives the same committee for any thread count.
class CommitteeEvolution {
 public:
  // `set` must outlive the evolution.
  CommitteeEvolution(const TrainingSet& set, EvolveConfig config, CommitteeConfig committee);

  // Called after every synchronisation of the member being evolved (numbered from 0), with the
  // run's totals: evaluations, generations and seconds count the members before it too.
  using SyncCallback = std::function<void(int member, const SyncRecord&)>;
  // Runs every member to its stop condition; an interrupt ends the run after the current member's
  // generation, and the result is the committee of the members evolved so far.
  StopReason run(const SyncCallback& on_sync, const std::atomic<bool>* interrupt = nullptr);

  // The result at the working scale `max_side`: one genome, or the committee and its votes, with
  // the committee's MCC on the training set's counted pixels; with ShapeMode::kAuto, the shape
  // band of the training masks when it raises the training score by kShapeMinGain.
  LoadedGenome result(int max_side) const;
  // The result's score on the training set's held-out pixels (validation_mcc is 0 without them),
  // its shape step included:
  // the estimate of its MCC on other frames, since no member was fitted to those pixels.
  struct Estimate {
    bool available = false;
    double heldout_mcc = 0.0;
  };
  Estimate estimate() const;
  // The same for the result already taken from result() (not chosen again).
  Estimate estimate(const LoadedGenome& filter_result) const;
  // The first member's evolution (the only one for a single genome).
  const Evolution& first() const { return *evolutions_.front(); }
  // Every member's evolution so far (finished ones and the current one).
  const std::vector<std::unique_ptr<Evolution>>& evolutions() const { return evolutions_; }
  // Summed over the members.
  EvolveStats stats() const;
  std::int64_t generations() const;
  const CommitteeConfig& committee() const { return committee_; }

  // The search state: a plain Evolution checkpoint for one member; otherwise the finished members
  // and the current member's state. restore() takes what checkpoint() gave for the same settings.
  nlohmann::json checkpoint() const;
  void restore(const nlohmann::json& j, const std::string& origin);
  void restore(const JsonValue& j);

 private:
  EvolveConfig member_config(int member) const;
  // The members evolved so far as one filter (committee_mcc not yet measured).
  LoadedGenome members_filter(int max_side) const;
  void start_member(int member);

  const TrainingSet& set_;
  EvolveConfig config_;
  CommitteeConfig committee_;
  std::vector<std::unique_ptr<Evolution>> evolutions_;  // members 0 .. current
  std::vector<bool> finished_;
  double elapsed_before_ = 0.0;  // wall seconds of the finished members
};

}  // namespace cgpip
