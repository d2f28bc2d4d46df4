#include "cgpip/evolve.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/core/utility.hpp>

namespace cgpip {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::uint64_t island_seed(std::uint64_t seed, int island) {
  Rng r(seed);
  for (int i = 0; i < island; ++i) r.next();
  return r.next() ^ (0x49534c414e44ULL + static_cast<std::uint64_t>(island));
}

// Restores OpenCV's own thread count when the run ends: the islands are the parallelism.
class OpenCvSingleThreaded {
 public:
  OpenCvSingleThreaded() : previous_(cv::getNumThreads()) { cv::setNumThreads(1); }
  ~OpenCvSingleThreaded() { cv::setNumThreads(previous_); }
  OpenCvSingleThreaded(const OpenCvSingleThreaded&) = delete;
  OpenCvSingleThreaded& operator=(const OpenCvSingleThreaded&) = delete;

 private:
  int previous_;
};

}  // namespace

EvolveStats& EvolveStats::operator+=(const EvolveStats& other) {
  evaluations += other.evaluations;
  evaluated += other.evaluated;
  skipped_identical += other.skipped_identical;
  rejected_early += other.rejected_early;
  computed_nodes += other.computed_nodes;
  reused_nodes += other.reused_nodes;
  wall_seconds += other.wall_seconds;
  return *this;
}

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::kMaxEvals:
      return "max-evals";
    case StopReason::kTimeBudget:
      return "time-budget";
    case StopReason::kTargetFitness:
      return "target-fitness";
    case StopReason::kInterrupted:
      return "interrupted";
    case StopReason::kPatience:
      return "patience";
  }
  return "unknown";
}

void validate(const EvolveConfig& c) {
  if (c.nodes < 1 || c.nodes > 10000)
    throw icv::SettingError({icv::Setting{"nodes"}, " must be in [1, 10000]"});
  if (c.islands < 1 || c.islands > 1024)
    throw icv::SettingError({icv::Setting{"islands"}, " must be in [1, 1024]"});
  if (c.offspring < 1 || c.offspring > 1024)
    throw icv::SettingError({icv::Setting{"offspring"}, " must be in [1, 1024]"});
  if (!(c.mutation_rate > 0.0 && c.mutation_rate <= 1.0))
    throw icv::SettingError({icv::Setting{"mutation_rate"}, " must be in (0, 1]"});
  if (c.sync_interval < 1 || c.sync_interval > 1000000)
    throw icv::SettingError({icv::Setting{"sync_interval"}, " must be at least 1"});
  if (c.threads < 0 || c.threads > 1024)
    throw icv::SettingError({icv::Setting{"threads"}, " must be in [0, 1024]"});
  if (c.max_evals < -1) throw icv::SettingError({icv::Setting{"max_evals"}, " must not be negative"});
  if (!(c.time_budget >= 0.0) || !std::isfinite(c.time_budget))
    throw icv::SettingError({icv::Setting{"time_budget"}, " must be a non-negative number of seconds"});
  if (!(c.target_fitness >= 0.0 && c.target_fitness <= 1.0))
    throw icv::SettingError({icv::Setting{"target_fitness"}, " must be in [0, 1]"});
  if (c.patience < 0 || c.patience > 1000000)
    throw icv::SettingError({icv::Setting{"patience"}, " must be in [0, 1000000]"});
}

Evolution::Evolution(const TrainingSet& set, EvolveConfig config) : set_(set), config_(config) {
  validate(config_);
  const int genes = config_.nodes * kGenesPerNode + 2;
  mutations_ = std::max(1, static_cast<int>(std::lround(config_.mutation_rate * genes)));
  initialise();
}

Evolution::Individual Evolution::make_individual(Genome genome, EvalCounters& counters) const {
  Individual ind;
  ind.genome = std::move(genome);
  ind.phenotype = decode(ind.genome);
  auto cache = std::make_shared<NodeCache>();
  ind.eval = evaluate(ind.phenotype, set_, nullptr, cache.get(), counters);
  ind.cache = std::move(cache);
  return ind;
}

void Evolution::initialise() {
  islands_.clear();
  islands_.resize(static_cast<std::size_t>(config_.islands));
  EvalCounters counters;
  for (int i = 0; i < config_.islands; ++i) {
    Island& island = islands_[static_cast<std::size_t>(i)];
    island.rng.reseed(island_seed(config_.seed, i));
    island.parent = make_individual(random_genome(config_.nodes, island.rng), counters);
  }
  stats_.evaluations = stats_.evaluated = config_.islands;
  stats_.computed_nodes = counters.computed_nodes;
  stats_.reused_nodes = counters.reused_nodes;
  best_ = islands_[static_cast<std::size_t>(best_island())].parent;
  chosen_ = best_;
  chosen_at_ = stats_.evaluations;
  syncs_since_choice_ = 0;
}

void Evolution::update_choice() {
  if (!selecting()) return;
  const Evaluation& b = best_.eval;
  const Evaluation& c = chosen_.eval;
  // Strictly better on the held-out pixels, or as good there and better on the fitted ones.
  const bool take = b.validation_fitness < c.validation_fitness ||
                    (b.validation_fitness == c.validation_fitness && better(b, c));
  if (take) {
    chosen_ = best_;
    chosen_at_ = stats_.evaluations;
    syncs_since_choice_ = 0;
  } else {
    ++syncs_since_choice_;
  }
}

bool Evolution::better(const Evaluation& a, const Evaluation& b) const {
  if (a.fitness != b.fitness) return a.fitness < b.fitness;
  return config_.parsimony && a.active_nodes < b.active_nodes;
}

bool Evolution::better_or_equal(const Evaluation& a, const Evaluation& b) const { return !better(b, a); }

int Evolution::best_island() const {
  int best = 0;
  for (int i = 1; i < config_.islands; ++i) {
    if (better(islands_[static_cast<std::size_t>(i)].parent.eval,
               islands_[static_cast<std::size_t>(best)].parent.eval))
      best = i;
  }
  return best;
}

int Evolution::offspring_allowed(int island_index, std::int64_t generation_offset) const {
  if (config_.max_evals < 0) return config_.offspring;
  const std::int64_t per_generation = static_cast<std::int64_t>(config_.islands) * config_.offspring;
  const std::int64_t remaining = config_.max_evals -
                                 (epoch_start_evaluations_ + generation_offset * per_generation) -
                                 static_cast<std::int64_t>(island_index) * config_.offspring;
  return static_cast<int>(std::clamp<std::int64_t>(remaining, 0, config_.offspring));
}

void Evolution::run_island_generations(Island& island, int island_index, int generations,
                                       const std::function<bool()>& should_stop) {
  EvalCounters counters;
  island.generations_run = 0;
  for (int g = 0; g < generations && !should_stop(); ++g) {
    const int lambda = offspring_allowed(island_index, g);
    if (lambda == 0) break;
    ++island.generations_run;
    // Mutations are drawn in order from the island's generator, then the offspring are evaluated
    // in parallel (nested in the islands' loop, which balances the islands' uneven costs), then
    // selected in order: the result does not depend on the thread count.
    std::vector<Individual> children(static_cast<std::size_t>(lambda));
    for (auto& child : children) {
      child.genome = island.parent.genome;
      mutate(child.genome, mutations_, island.rng);
      child.phenotype = decode(child.genome);
    }
    std::vector<EvalCounters> child_counters(children.size());
    const std::vector<std::size_t> order = rejection_order(island.parent.eval);
    tbb::parallel_for(std::size_t{0}, children.size(), [&](std::size_t k) {
      Individual& child = children[k];
      if (child.phenotype.key == island.parent.phenotype.key) {
        // Same active graph: same output, so the parent's fitness and node outputs stand.
        child.eval = island.parent.eval;
        child.cache = island.parent.cache;
        return;
      }
      // To replace the parent the offspring must be at least as good: at least as fit, and
      // fitter when parsimony prefers the parent's fewer nodes (better_or_equal()).
      const Evaluation& p = island.parent.eval;
      const Acceptance need{
          .fitness = p.fitness,
          .strict = config_.parsimony && p.active_nodes < static_cast<int>(child.phenotype.steps.size()),
          .order = order};
      auto cache = std::make_shared<NodeCache>();
      child.eval = evaluate(child.phenotype, set_, island.parent.cache.get(), cache.get(), child_counters[k],
                            config_.early_rejection ? &need : nullptr);
      // A rejected offspring (fitness +infinity) loses to the parent and to every offspring that
      // could replace it, so the selection below is the same as with its full evaluation.
      child.cache = child.eval.rejected ? nullptr : std::move(cache);
    });
    std::size_t best = 0;
    for (std::size_t k = 0; k < children.size(); ++k) {
      ++island.counts.evaluations;
      if (children[k].cache == island.parent.cache) {
        ++island.counts.skipped_identical;
      } else {
        ++island.counts.evaluated;
        island.counts.rejected_early += children[k].eval.rejected;
      }
      counters.computed_nodes += child_counters[k].computed_nodes;
      counters.reused_nodes += child_counters[k].reused_nodes;
      if (k > 0 && better(children[k].eval, children[best].eval)) best = k;
    }
    Individual& best_child = children[best];
    // Ties go to the offspring: neutral drift.
    if (better_or_equal(best_child.eval, island.parent.eval)) island.parent = std::move(best_child);
  }
  island.counts.computed_nodes += counters.computed_nodes;
  island.counts.reused_nodes += counters.reused_nodes;
}

void Evolution::synchronise() {
  best_ = islands_[static_cast<std::size_t>(best_island())].parent;
  for (auto& island : islands_) island.parent = best_;
}

StopReason Evolution::run(const SyncCallback& on_sync, const std::atomic<bool>* interrupt) {
  const OpenCvSingleThreaded opencv_single_threaded;
  const auto start = Clock::now();
  const auto elapsed = [&] { return elapsed_before_ + seconds_since(start); };
  tbb::task_arena arena(config_.threads > 0 ? config_.threads : tbb::task_arena::automatic);
  std::atomic<bool> stop{false};

  const auto record = [&] {
    SyncRecord r;
    r.generation = generation_;
    r.evaluations = stats_.evaluations;
    r.best_fitness = best_.eval.fitness;
    r.best_mcc = best_.eval.mcc;
    r.active_nodes = best_.eval.active_nodes;
    r.elapsed = elapsed();
    r.has_validation = set_.has_validation();
    // Held-out scores in the direction the filter is read (an inverted filter's are negated).
    r.best_validation_mcc = 1.0 - best_.eval.validation_fitness;
    r.chosen_mcc = chosen().eval.mcc;
    r.chosen_validation_mcc = 1.0 - chosen().eval.validation_fitness;
    r.chosen_evaluations = selecting() ? chosen_at_ : stats_.evaluations;
    return r;
  };

  const IslandRange mine = owned();
  StopReason reason;
  for (;;) {
    bool interrupted = interrupt && interrupt->load();
    // With a process group every stop below is decided on the same inputs by every process.
    const double now = config_.group ? agree_stop_inputs(interrupted, elapsed()) : elapsed();
    if (interrupted) {
      reason = StopReason::kInterrupted;
      break;
    }
    if (best_.eval.fitness <= config_.target_fitness) {
      reason = StopReason::kTargetFitness;
      break;
    }
    if (config_.max_evals >= 0 && stats_.evaluations >= config_.max_evals) {
      reason = StopReason::kMaxEvals;
      break;
    }
    if (config_.time_budget > 0 && now >= config_.time_budget) {
      reason = StopReason::kTimeBudget;
      break;
    }
    if (config_.patience > 0 && selecting() && syncs_since_choice_ >= config_.patience) {
      reason = StopReason::kPatience;
      break;
    }

    epoch_start_evaluations_ = stats_.evaluations;
    for (auto& island : islands_) island.counts = EvolveStats{};
    const auto should_stop = [&] {
      // Only time and interrupts cut an epoch short, and they are not reproducible anyway;
      // evaluation budgets are split exactly by offspring_allowed().
      if ((interrupt && interrupt->load()) || (config_.time_budget > 0 && elapsed() >= config_.time_budget)) {
        stop = true;
      }
      return stop.load();
    };
    arena.execute([&] {
      tbb::parallel_for(
          mine.begin, mine.end,
          [&](int i) {
            run_island_generations(islands_[static_cast<std::size_t>(i)], i, config_.sync_interval,
                                   should_stop);
          },
          tbb::simple_partitioner());
    });
    if (config_.group) exchange_and_synchronise();
    int generations_run = 0;
    for (auto& island : islands_) {
      stats_.evaluations += island.counts.evaluations;
      stats_.evaluated += island.counts.evaluated;
      stats_.skipped_identical += island.counts.skipped_identical;
      stats_.rejected_early += island.counts.rejected_early;
      stats_.computed_nodes += island.counts.computed_nodes;
      stats_.reused_nodes += island.counts.reused_nodes;
      generations_run = std::max(generations_run, island.generations_run);
    }
    generation_ += generations_run;
    if (!config_.group) synchronise();
    update_choice();
    stats_.wall_seconds = elapsed();
    if (on_sync) on_sync(record());
  }
  // With a process group, rank 0's clock: the committee shares time budgets by it.
  stats_.wall_seconds = config_.group ? agreed_elapsed_ : elapsed();
  return reason;
}

}  // namespace cgpip
