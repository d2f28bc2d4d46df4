// cgpip-bench suite: evolve, prune and score every task of a suite, with baselines.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cgpip/baselines.hpp>
#include <cgpip/committee.hpp>
#include <cgpip/evaluate.hpp>
#include <cgpip/genome.hpp>
#include <chrono>
#include <icv/codegen/prune.hpp>
#include <map>
#include <optional>
#include <set>

#include "bench/bench.hpp"

namespace icv_bench {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

nlohmann::json pair_list(const std::vector<cgpip::PairPath>& pairs) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& p : pairs) {
    out.push_back({{"image", fs::absolute(p.image).lexically_normal().string()},
                   {"mask", fs::absolute(p.mask).lexically_normal().string()}});
  }
  return out;
}

nlohmann::json spread(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  const double median = n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
  return {{"median", median}, {"min", n ? v.front() : 0.0}, {"max", n ? v.back() : 0.0}};
}

// Scored in parallel over the images; pooled and per-image rows in image order.
cgpip::Counts pooled_counts(const cgpip::LoadedGenome& g, const std::vector<cgpip::LabelledImage>& images,
                            nlohmann::json* rows, const std::vector<cgpip::PairPath>* paths) {
  std::vector<cgpip::Counts> counts(images.size());
  tbb::parallel_for(std::size_t{0}, images.size(), [&](std::size_t i) {
    counts[i] = cgpip::count_binary(cgpip::apply_filter(g, images[i].image), images[i].mask);
  });
  cgpip::Counts total;
  for (std::size_t i = 0; i < images.size(); ++i) {
    total += counts[i];
    if (rows) {
      rows->push_back({{"image", fs::absolute((*paths)[i].image).lexically_normal().string()},
                       {"mask", fs::absolute((*paths)[i].mask).lexically_normal().string()},
                       {"metrics", metrics_json(counts[i])}});
    }
  }
  return total;
}

// One evolution of a task (its "runs" entry) with the figures its summary takes: {"run",
// "test_mcc", "train_mcc", "ms", "estimate_mcc" (when there is an estimate)}.
nlohmann::json run_seed(const Task& task, const Protocol& protocol, const SuiteOptions& options,
                        const std::vector<cgpip::LabelledImage>& train,
                        const std::vector<cgpip::LabelledImage>& test, std::uint64_t seed) {
  if (options.progress) options.progress(task.key + ": evolving, seed " + std::to_string(seed));
  cgpip::EvolveConfig config;
  config.seed = seed;
  config.threads = protocol.threads;
  config.time_budget = protocol.time_budget;
  config.max_evals = protocol.max_evals;
  const cgpip::TrainingSet set =
      cgpip::make_training_set(train, protocol.augment, seed, protocol.holdout, protocol.pooling);
  const cgpip::LeaveOneOutPlan plan = cgpip::plan_leave_one_out(train, protocol.leave_one_out);
  cgpip::CommitteeEvolution evolution(set, plan.main_config(config), protocol.committee);
  nlohmann::json curve = nlohmann::json::array();
  evolution.run(
      [&](int, const cgpip::SyncRecord& r) {
        curve.push_back({r.evaluations, r.best_fitness});
      },
      options.interrupt);
  const cgpip::LoadedGenome winner = evolution.result(task.max_side);
  const cgpip::TrainingRecipe recipe{protocol.augment, protocol.holdout, protocol.pooling, protocol.committee,
                                     task.max_side};
  const cgpip::GeneralisationEstimate estimate =
      cgpip::estimate_generalisation(evolution, winner, train, recipe, plan, config, {}, options.interrupt);
  // Pruned against the training images themselves (no augmentation): same masks, fewer nodes.
  const cgpip::TrainingSet plain = cgpip::make_training_set(train, cgpip::AugmentConfig{.copies = 0}, 0);
  const auto pruned = icv::codegen::prune_filter(winner, plain, {});
  const cgpip::LoadedGenome& small = pruned.filter;
  nlohmann::json rows = nlohmann::json::array();
  const cgpip::Counts train_counts = pooled_counts(small, train, nullptr, nullptr);
  const cgpip::Counts test_counts = pooled_counts(small, test, &rows, &task.test);
  std::vector<cv::Mat> frames;
  for (const auto& li : test) frames.push_back(li.image);
  const double ms_per_frame = icv::codegen::median_ms_per_frame(small, frames, 3);
  cgpip::GenomeInfo info;
  info.max_side = small.max_side;
  info.fitness = small.fitness;
  info.mcc = small.mcc;
  info.seed = seed;
  info.evaluations = evolution.stats().evaluations;
  nlohmann::json genome = cgpip::genome_to_json(small.genome, info);
  cgpip::add_committee_json(genome, small);
  cgpip::add_shape_json(genome, small);
  nlohmann::json run = {{"seed", seed},
                        {"evaluations", evolution.stats().evaluations},
                        {"seconds", evolution.stats().wall_seconds},
                        {"members", small.members()},
                        {"active_nodes", pruned.active_before},
                        {"pruned_nodes", pruned.active_after},
                        {"train", metrics_json(train_counts)},
                        {"test", metrics_json(test_counts)},
                        {"ms_per_frame", ms_per_frame},
                        {"images", rows},
                        {"curve", curve},
                        {"genome", genome}};
  if (small.shape) {
    // What the shape step changed on the test pairs (docs/benchmarks.md measures it).
    cgpip::LoadedGenome unshaped = small;
    unshaped.shape.reset();
    run["test_without_shape"] = metrics_json(pooled_counts(unshaped, test, nullptr, nullptr));
  }
  nlohmann::json out = {
      {"test_mcc", cgpip::mcc(test_counts)}, {"train_mcc", cgpip::mcc(train_counts)}, {"ms", ms_per_frame}};
  if (const auto e = estimate.mcc()) {
    out["estimate_mcc"] = *e;
    run["estimate"] = estimate.to_json(train);
    run["estimate"]["error"] = *e - cgpip::mcc(test_counts);
  }
  out["run"] = std::move(run);
  return out;
}

nlohmann::json run_baselines(const Task& task, const SuiteOptions& options,
                             const std::vector<cgpip::LabelledImage>& train,
                             const std::vector<cgpip::LabelledImage>& test) {
  if (options.progress) options.progress(task.key + ": baselines");
  const Clock::time_point start = Clock::now();
  nlohmann::json baselines = nlohmann::json::array();
  for (const auto& b : cgpip::run_baselines(train, test, cgpip::BaselineOptions{})) {
    baselines.push_back({{"name", b.name},
                         {"detail", b.detail},
                         {"train_mcc", b.train_mcc},
                         {"test", metrics_json(b.test)},
                         {"seconds", b.seconds}});
  }
  return {{"baselines", baselines}, {"baseline_seconds", seconds_since(start)}};
}

// The task's entry from its seeds' results (run_seed) and its baselines (null without).
nlohmann::json assemble_task(const Task& task, const std::vector<nlohmann::json>& seeds,
                             const nlohmann::json& baselines) {
  nlohmann::json runs = nlohmann::json::array();
  std::vector<double> test_mccs, train_mccs, ms, estimate_mccs;
  for (const nlohmann::json& s : seeds) {
    runs.push_back(s["run"]);
    if (s.contains("estimate_mcc")) estimate_mccs.push_back(s["estimate_mcc"].get<double>());
    test_mccs.push_back(s["test_mcc"].get<double>());
    train_mccs.push_back(s["train_mcc"].get<double>());
    ms.push_back(s["ms"].get<double>());
  }
  nlohmann::json out = {
      {"key", task.key},
      {"status", "ok"},
      {"max_side", task.max_side},
      {"train", pair_list(task.train)},
      {"test", pair_list(task.test)},
      {"runs", runs},
      {"summary",
       {{"test_mcc", spread(test_mccs)}, {"train_mcc", spread(train_mccs)}, {"ms_per_frame", spread(ms)}}}};
  if (!estimate_mccs.empty()) out["summary"]["estimate_mcc"] = spread(estimate_mccs);
  // The run whose test MCC is the median (the lower middle one for an even count) stands for the task.
  std::vector<std::size_t> order(test_mccs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return test_mccs[a] < test_mccs[b]; });
  out["best_run"] = order.empty() ? 0 : order[(order.size() - 1) / 2];
  if (!baselines.is_null()) {
    out["baselines"] = baselines["baselines"];
    out["baseline_seconds"] = baselines["baseline_seconds"];
  }
  return out;
}

struct LoadedTask {
  std::vector<cgpip::LabelledImage> train, test;
};

LoadedTask load_task(const Task& task) {
  LoadedTask t{cgpip::load_pairs(task.train, task.max_side), cgpip::load_pairs(task.test, task.max_side)};
  cgpip::require_both_classes(t.train, "task " + task.key + ": the training pairs");
  return t;
}

nlohmann::json run_task(const Task& task, const Protocol& protocol, const SuiteOptions& options) {
  const LoadedTask data = load_task(task);
  std::vector<nlohmann::json> seeds;
  for (const std::uint64_t seed : protocol.seeds) {
    if (options.interrupt && options.interrupt->load()) break;
    seeds.push_back(run_seed(task, protocol, options, data.train, data.test, seed));
  }
  return assemble_task(
      task, seeds,
      protocol.baselines ? run_baselines(task, options, data.train, data.test) : nlohmann::json());
}

nlohmann::json failed_task(const Task& task, const std::string& error) {
  return {{"key", task.key},
          {"status", "failed"},
          {"error", error},
          {"max_side", task.max_side},
          {"train", pair_list(task.train)},
          {"test", pair_list(task.test)},
          {"runs", nlohmann::json::array()}};
}

// The tasks' evolutions (one unit a seed) and baselines (one unit a task) dealt round-robin to
// the group's processes, run there, and gathered on every process in the order run_task() takes.
nlohmann::json run_tasks_on_group(const std::vector<const Task*>& chosen, const Protocol& protocol,
                                  const SuiteOptions& options) {
  cgpip::ProcessGroup& group = *options.group;
  struct Unit {
    std::size_t task;
    std::optional<std::uint64_t> seed;  // none: the baselines
  };
  std::vector<Unit> units;
  for (std::size_t t = 0; t < chosen.size(); ++t) {
    for (const std::uint64_t seed : protocol.seeds) units.push_back({t, seed});
    if (protocol.baselines) units.push_back({t, std::nullopt});
  }
  nlohmann::json mine = nlohmann::json::array();
  std::map<std::size_t, LoadedTask> loaded;
  for (std::size_t u = static_cast<std::size_t>(group.rank()); u < units.size();
       u += static_cast<std::size_t>(group.size())) {
    const Task& task = *chosen[units[u].task];
    nlohmann::json result;
    try {
      if (options.interrupt && options.interrupt->load()) {
        result = {{"skipped", true}};
      } else {
        auto it = loaded.find(units[u].task);
        if (it == loaded.end()) it = loaded.emplace(units[u].task, load_task(task)).first;
        result = {{"ok", units[u].seed ? run_seed(task, protocol, options, it->second.train, it->second.test,
                                                  *units[u].seed)
                                       : run_baselines(task, options, it->second.train, it->second.test)}};
      }
    } catch (const std::exception& e) {
      result = {{"error", e.what()}};
    }
    mine.push_back({u, result});
  }
  std::vector<nlohmann::json> results(units.size());
  for (const std::string& bytes : group.all_gather(mine.dump()))
    for (const auto& entry : nlohmann::json::parse(bytes)) results[entry[0].get<std::size_t>()] = entry[1];

  nlohmann::json tasks = nlohmann::json::array();
  std::size_t u = 0;
  for (std::size_t t = 0; t < chosen.size(); ++t) {
    std::vector<nlohmann::json> seeds;
    nlohmann::json baselines;
    std::string error;
    bool skipped = false;
    for (; u < units.size() && units[u].task == t; ++u) {
      const nlohmann::json& r = results[u];
      // A task's first failure in run_task()'s order is its error, as in one process.
      if (r.contains("error") && error.empty()) error = r["error"].get<std::string>();
      if (r.contains("skipped")) skipped = true;
      if (!r.contains("ok")) continue;
      if (units[u].seed)
        seeds.push_back(r["ok"]);
      else
        baselines = r["ok"];
    }
    if (!error.empty()) {
      tasks.push_back(failed_task(*chosen[t], error));
      if (options.progress) options.progress(chosen[t]->key + ": failed: " + error);
    } else if (!(skipped && seeds.empty())) {
      tasks.push_back(assemble_task(*chosen[t], seeds, baselines));
    }
  }
  return tasks;
}

}  // namespace

nlohmann::json run_suite(const Suite& suite, const SuiteOptions& options) {
  std::vector<const Task*> chosen;
  for (const auto& key : options.only) {
    const auto it =
        std::find_if(suite.tasks.begin(), suite.tasks.end(), [&](const Task& t) { return t.key == key; });
    if (it == suite.tasks.end()) {
      std::string known;
      for (const auto& t : suite.tasks) known += (known.empty() ? "" : ", ") + t.key;
      throw cgpip::InputError("--task " + key + ": no such task in " + suite.file.string() +
                              " (tasks: " + known + ")");
    }
  }
  for (const auto& t : suite.tasks) {
    if (options.only.empty() ||
        std::find(options.only.begin(), options.only.end(), t.key) != options.only.end()) {
      chosen.push_back(&t);
    }
  }
  const Clock::time_point start = Clock::now();
  nlohmann::json tasks = nlohmann::json::array();
  double baseline_seconds = 0.0;
  if (options.group) {
    tasks = run_tasks_on_group(chosen, suite.protocol, options);
    for (const auto& t : tasks) baseline_seconds += t.value("baseline_seconds", 0.0);
  }
  for (const Task* task : options.group ? std::vector<const Task*>{} : chosen) {
    if (options.interrupt && options.interrupt->load()) break;
    try {
      tasks.push_back(run_task(*task, suite.protocol, options));
      baseline_seconds += tasks.back().value("baseline_seconds", 0.0);
    } catch (const std::exception& e) {
      // A task that fails is reported; the others still run.
      tasks.push_back(failed_task(*task, e.what()));
      if (options.progress) options.progress(task->key + ": failed: " + e.what());
    }
  }
  const Protocol& p = suite.protocol;
  return {{"suite", {{"name", suite.name}, {"file", fs::absolute(suite.file).lexically_normal().string()}}},
          {"protocol",
           {{"time_budget", p.time_budget},
            {"max_evals", p.max_evals},
            {"seeds", p.seeds},
            {"threads", p.threads},
            {"max_side", p.max_side},
            {"baselines", p.baselines},
            {"leave_one_out", p.leave_one_out}}},
          {"tasks", tasks},
          {"seconds", seconds_since(start)},
          {"baseline_seconds", baseline_seconds}};
}

}  // namespace icv_bench
