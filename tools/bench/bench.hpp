// cgpip-bench: score filters on a dataset, run suites of evolution tasks against baselines, and
// gate the results. Every function returns or amends the report document of report.hpp.
#pragma once

#include <atomic>
#include <cgpip/committee.hpp>
#include <cgpip/dataset.hpp>
#include <cgpip/estimate.hpp>
#include <cgpip/fitness.hpp>
#include <cgpip/process_group.hpp>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <icv/pipeline/filters.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace icv_bench {

nlohmann::json metrics_json(const cgpip::Counts& counts);

struct ScoreOptions {
  int repeats = 5;  // timing rounds over the images; the median ms a frame is reported
  icv::CompileOptions compile;
};

// Every filter ("NAME=PATH", as icv-run takes them) on every test pair of the manifest, at the
// images' own size: metrics per image and pooled, and the median ms a frame on one thread.
// Throws cgpip::InputError for a filter or pair that cannot be loaded.
nlohmann::json score_filters(const std::vector<std::string>& filters, const cgpip::Manifest& dataset,
                             const std::filesystem::path& dataset_file, const ScoreOptions& options);

struct Protocol {
  double time_budget = 60.0;    // seconds an evolution (0: none; then max_evals must be set)
  std::int64_t max_evals = -1;  // evaluations an evolution (-1: none)
  std::vector<std::uint64_t> seeds{1};
  int threads = 2;
  int max_side = 320;
  bool baselines = true;
  // The search, as cgpip-evolve's flags of the same names; the defaults are cgpip-evolve's.
  cgpip::CommitteeConfig committee{.shape = cgpip::kDefaultShapeMode};
  cgpip::HoldoutConfig holdout = cgpip::kDefaultHoldout;
  cgpip::Pooling pooling = cgpip::kDefaultPooling;
  cgpip::AugmentConfig augment;
  double leave_one_out = cgpip::kDefaultLeaveOneOutShare;  // share of the budget for the estimate
};

struct Task {
  std::string key;
  std::vector<cgpip::PairPath> train, test;
  int max_side = 320;
};

struct Suite {
  std::string name;
  std::filesystem::path file;
  Protocol protocol;
  std::vector<Task> tasks;
};

// Reads a suite (format "cgpip-bench-suite", version 1; docs/cgpip-bench.md). Tasks name a dataset
// manifest ("dataset") or list "train" and "test" pairs; paths are relative to the suite file.
// Throws cgpip::InputError naming the file and the problem.
Suite load_suite(const std::filesystem::path& file);
// The same from a parsed suite; `file` is where it was read (paths resolve against its folder).
Suite suite_from_json(const cgpip::JsonValue& document, const std::filesystem::path& file);

struct SuiteOptions {
  std::vector<std::string> only;  // task keys to run (empty: all); an unknown key is an InputError
  std::function<void(const std::string&)> progress;
  const std::atomic<bool>* interrupt = nullptr;
  // With MPI: the processes the tasks' seeds and baselines are spread over; every process returns
  // the same report (null: this process runs them all).
  cgpip::ProcessGroup* group = nullptr;
};

// For each task and seed: evolve in-process, prune, score the test pairs; the spread over seeds;
// the baselines on the same split. A task that fails is reported as failed and the rest still run.
nlohmann::json run_suite(const Suite& suite, const SuiteOptions& options);

struct Gates {
  std::optional<double> min_mcc;          // a task's median test MCC (a filter's pooled MCC) at least this
  std::optional<double> max_ms;           // its ms a frame at most this
  std::optional<nlohmann::json> against;  // an earlier report: no task/filter may lose more than
  std::string against_file;               // `tolerance` of test MCC against it
  double tolerance = 0.02;
  bool any() const { return min_mcc || max_ms || against; }
};

// The gates of cgpip-bench's flags, the --against report read and checked (InputError naming the
// file and the field), so that a bad file is told before a suite runs, not after.
Gates read_gates(std::optional<double> min_mcc, std::optional<double> max_ms, const std::string& against_file,
                 double tolerance);

// Adds "gates" to the report and "gate_failures" to each failing task or filter; returns whether
// every gate passed (failed tasks fail every gate).
bool apply_gates(nlohmann::json& report, const Gates& gates);

}  // namespace icv_bench
