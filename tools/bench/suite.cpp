// cgpip-bench suite: evolve, prune and score every task of a suite, with baselines.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cgpip/baselines.hpp>
#include <cgpip/committee.hpp>
#include <cgpip/evaluate.hpp>
#include <cgpip/genome.hpp>
#include <chrono>
#include <icv/prune.hpp>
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

nlohmann::json run_task(const Task& task, const Protocol& protocol, const SuiteOptions& options) {
  const auto train = cgpip::load_pairs(task.train, task.max_side);
  const auto test = cgpip::load_pairs(task.test, task.max_side);
  cgpip::require_both_classes(train, "task " + task.key + ": the training pairs");
  nlohmann::json runs = nlohmann::json::array();
  std::vector<double> test_mccs, train_mccs, ms, estimate_mccs;
  for (const std::uint64_t seed : protocol.seeds) {
    if (options.interrupt && options.interrupt->load()) break;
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
    cgpip::GeneralisationEstimate estimate;
    if (const auto tiles = evolution.estimate(winner); tiles.available)
      estimate.tiles_mcc = tiles.heldout_mcc;
    const cgpip::TrainingRecipe recipe{protocol.augment, protocol.holdout, protocol.pooling,
                                       protocol.committee, task.max_side};
    estimate.left_out = cgpip::leave_one_image_out(train, recipe, plan, config, {}, options.interrupt);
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
    runs.push_back({{"seed", seed},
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
                    {"genome", genome}});
    if (small.shape) {
      // What the shape step changed on the test pairs (docs/benchmarks.md measures it).
      cgpip::LoadedGenome unshaped = small;
      unshaped.shape.reset();
      runs.back()["test_without_shape"] = metrics_json(pooled_counts(unshaped, test, nullptr, nullptr));
    }
    if (const auto e = estimate.mcc()) {
      estimate_mccs.push_back(*e);
      runs.back()["estimate"] = estimate.to_json(train);
      runs.back()["estimate"]["error"] = *e - cgpip::mcc(test_counts);
    }
    test_mccs.push_back(cgpip::mcc(test_counts));
    train_mccs.push_back(cgpip::mcc(train_counts));
    ms.push_back(ms_per_frame);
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

  if (protocol.baselines) {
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
    out["baselines"] = baselines;
    out["baseline_seconds"] = seconds_since(start);
  }
  return out;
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
  for (const Task* task : chosen) {
    if (options.interrupt && options.interrupt->load()) break;
    try {
      tasks.push_back(run_task(*task, suite.protocol, options));
      baseline_seconds += tasks.back().value("baseline_seconds", 0.0);
    } catch (const std::exception& e) {
      // A task that fails is reported; the others still run.
      tasks.push_back({{"key", task->key},
                       {"status", "failed"},
                       {"error", e.what()},
                       {"max_side", task->max_side},
                       {"train", pair_list(task->train)},
                       {"test", pair_list(task->test)},
                       {"runs", nlohmann::json::array()}});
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
