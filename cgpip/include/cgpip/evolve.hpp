// The island model: islands of (1 + lambda) evolution strategies, synchronised periodically.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cgpip/evaluate.hpp"
#include "cgpip/genome.hpp"
#include "cgpip/process_group.hpp"
#include "cgpip/rng.hpp"

namespace cgpip {

struct EvolveConfig {
  int nodes = 50;
  int islands = 8;
  int offspring = 4;            // lambda of each island's 1+lambda strategy
  double mutation_rate = 0.10;  // share of all genes redrawn in an offspring
  int sync_interval = 10;       // generations between synchronisations
  std::uint64_t seed = 1;
  int threads = 0;              // 0: all cores
  std::int64_t max_evals = -1;  // evaluations in all (initial parents included); -1: no limit
  double time_budget = 0.0;     // seconds; 0: no limit
  double target_fitness = 0.0;  // stop once the best fitness is at most this
  bool parsimony = true;        // among equally fit individuals prefer fewer active nodes
  // With held-out pixels in the training set: the result is the synchronisation champion that
  // scores best on them (early stopping), not the last champion.
  bool select_on_heldout = false;
  // With select_on_heldout: stop once that choice has not changed for this many synchronisations
  // (0: never).
  int patience = 0;
  // Stop evaluating an offspring once its first images prove it cannot replace its parent. The
  // search is the same either way (tests compare the genomes); off only to measure or test that.
  bool early_rejection = true;
  // The processes that share the islands (MPI ranks; not owned): each runs its block of islands
  // and they agree on every synchronisation. Null: this process runs them all.
  ProcessGroup* group = nullptr;
};

// Throws InputError naming the flag when a value is out of range.
void validate(const EvolveConfig& config);

struct SyncRecord {
  std::int64_t generation = 0;
  std::int64_t evaluations = 0;
  double best_fitness = 1.0;
  double best_mcc = 0.0;
  int active_nodes = 0;
  double elapsed = 0.0;
  bool has_validation = false;          // the training set holds out pixels
  double best_validation_mcc = 0.0;     // the champion's score on them (as read: inversion applied)
  double chosen_mcc = 0.0;              // the chosen genome's training score
  double chosen_validation_mcc = 0.0;   // ... and its score on the held-out pixels
  std::int64_t chosen_evaluations = 0;  // evaluations done when it was chosen
};

struct EvolveStats {
  std::int64_t evaluations = 0;        // individuals scored (skipped identical offspring included)
  std::int64_t evaluated = 0;          // individuals actually run on the images
  std::int64_t skipped_identical = 0;  // offspring whose active graph equals the parent's
  std::int64_t rejected_early = 0;     // of `evaluated`: stopped once known to be worse than the parent
  std::int64_t computed_nodes = 0;
  std::int64_t reused_nodes = 0;
  double wall_seconds = 0.0;
  double evaluations_per_second() const {
    return wall_seconds > 0 ? static_cast<double>(evaluations) / wall_seconds : 0.0;
  }
  // Adds another run's counts and seconds (runs one after another).
  EvolveStats& operator+=(const EvolveStats& other);
};

enum class StopReason { kMaxEvals, kTimeBudget, kTargetFitness, kInterrupted, kPatience };
const char* to_string(StopReason r);

class Evolution {
 public:
  // `set` must outlive the evolution.
  Evolution(const TrainingSet& set, EvolveConfig config);

  // Called after every synchronisation (and once at the end) with the state there.
  using SyncCallback = std::function<void(const SyncRecord&)>;

  // Runs until a stop condition; `interrupt` (may be null) is polled every generation.
  StopReason run(const SyncCallback& on_sync, const std::atomic<bool>* interrupt = nullptr);

  // The result: the best genome on the training pixels; with select_on_heldout (and held-out
  // pixels) the synchronisation champion that scored best on the held-out pixels.
  const Genome& best() const { return chosen().genome; }
  const Evaluation& best_evaluation() const { return chosen().eval; }
  // The current champion on the training pixels (the islands' parent after the last sync).
  const Genome& champion() const { return best_.genome; }
  const Evaluation& champion_evaluation() const { return best_.eval; }
  std::int64_t chosen_at_evaluations() const { return chosen_at_; }
  const EvolveStats& stats() const { return stats_; }
  std::int64_t generation() const { return generation_; }
  const EvolveConfig& config() const { return config_; }

  // The whole search state at the last synchronisation, for --checkpoint / --resume.
  nlohmann::json checkpoint() const;
  // Restores a checkpoint taken with the same training set and configuration (max_evals,
  // time_budget and threads may differ). Throws InputError when it does not fit.
  void restore(const nlohmann::json& j, const std::string& origin);
  void restore(const JsonValue& j);

 private:
  struct Individual {
    Genome genome;
    Phenotype phenotype;
    Evaluation eval;
    std::shared_ptr<const NodeCache> cache;  // shared by identical copies (after a sync)
  };
  struct Island {
    Individual parent;
    Rng rng;
    EvolveStats counts;  // this island's share of the epoch, summed at each synchronisation
    int generations_run = 0;
  };

  void initialise();
  void run_island_generations(Island& island, int island_index, int generations,
                              const std::function<bool()>& should_stop);
  bool better(const Evaluation& a, const Evaluation& b) const;
  bool better_or_equal(const Evaluation& a, const Evaluation& b) const;
  Individual make_individual(Genome genome, EvalCounters& counters) const;
  std::uint64_t training_fingerprint() const;
  int best_island() const;
  void synchronise();
  // With a process group: the islands this process runs, and the collectives of a synchronisation.
  IslandRange owned() const;
  // Every process's interrupt (any raised stops all) and rank 0's clock, which decides time budgets.
  double agree_stop_inputs(bool& interrupted, double now);
  // Gives every process the other islands' counts and generators, and makes the best island's
  // parent the champion on every process (the same one as best_island() would choose).
  void exchange_and_synchronise();
  int offspring_allowed(int island_index, std::int64_t generation_offset) const;
  bool selecting() const { return set_.has_validation() && config_.select_on_heldout; }
  const Individual& chosen() const { return selecting() ? chosen_ : best_; }
  void update_choice();

  const TrainingSet& set_;
  EvolveConfig config_;
  std::vector<Island> islands_;
  Individual best_;
  Individual chosen_;           // with held-out pixels: the champion best on them so far
  std::int64_t chosen_at_ = 0;  // evaluations done when chosen_ was taken
  int syncs_since_choice_ = 0;  // synchronisations since chosen_ last changed
  EvolveStats stats_;
  std::int64_t generation_ = 0;
  std::int64_t epoch_start_evaluations_ = 0;
  double elapsed_before_ = 0.0;  // wall seconds of the run before a resume
  double agreed_elapsed_ = 0.0;  // with a process group: rank 0's clock at the last agreement
  int mutations_ = 1;
};

}  // namespace cgpip
