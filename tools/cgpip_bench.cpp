// cgpip-bench: score filters on a dataset, or run a suite of evolution tasks against baselines;
// reports as JSON, Markdown, JUnit and HTML; gates on MCC, speed and regressions.
#include <cgpip/json_reader.hpp>
#include <csignal>
#include <thread>

#include "bench/bench.hpp"
#include "bench/report.hpp"
#include "common/cli.hpp"
#include "common/mpi_option.hpp"
#include "icv/base/interrupt.hpp"

namespace {

struct Outputs {
  std::string json, markdown, junit, html;
  std::optional<double> min_mcc, max_ms;
  std::string against;
  double tolerance = 0.02;
  bool quiet = false;
};

void add_outputs(CLI::App& app, Outputs& o) {
  app.add_option("--json", o.json, "The report as JSON to FILE (- for stdout)");
  app.add_option("--markdown", o.markdown,
                 "The table as Markdown to FILE (- for stdout; the default output)");
  app.add_option("--junit", o.junit,
                 "JUnit XML to FILE: one test case per task or filter, failing on a gate");
  app.add_option("--html", o.html, "A self-contained HTML page to FILE: table, overlays, curves, graphs");
  app.add_option("--min-mcc", o.min_mcc, "Gate: test MCC at least this (suite: median over seeds)")
      ->check(CLI::Range(-1.0, 1.0));
  app.add_option("--max-ms", o.max_ms, "Gate: ms a frame at most this")->check(CLI::Range(0.0, 1e9));
  app.add_option("--against", o.against,
                 "Gate: an earlier --json report; fail on a test MCC drop beyond --tolerance");
  app.add_option("--tolerance", o.tolerance, "Allowed test MCC drop against --against (default 0.02)")
      ->check(CLI::Range(0.0, 2.0));
  app.add_flag("--quiet,-q", o.quiet,
               "No progress (shown when stderr is a terminal) or gate messages on stderr");
}

void check_outputs(const Outputs& o) {
  for (const auto& [file, flag] :
       {std::pair{o.json, "--json"}, {o.markdown, "--markdown"}, {o.junit, "--junit"}, {o.html, "--html"}}) {
    if (!file.empty() && file != "-") icv_tools::require_writable_file(file, flag);
  }
}

void emit(const std::string& file, const std::string& text) {
  if (file == "-") {
    std::cout << text << std::flush;
  } else if (!file.empty()) {
    cgpip::write_file_atomically(file, text);
  }
}

icv_bench::Gates gates_of(const Outputs& o) {
  return icv_bench::read_gates(o.min_mcc, o.max_ms, o.against, o.tolerance);
}

int finish(nlohmann::json& report, const Outputs& o, const icv_bench::Gates& gates) {
  bool ok = true;
  if (gates.any()) ok = icv_bench::apply_gates(report, gates);
  if (report.contains("tasks")) {
    for (const auto& t : report["tasks"]) ok = ok && t["status"] == "ok";
  }
  report["written"] = cgpip::utc_timestamp();
  emit(o.json, report.dump(2) + "\n");
  emit(o.junit, icv_bench::render_junit(report));
  emit(o.html, icv_bench::render_html(report));
  const bool any_output = !o.json.empty() || !o.junit.empty() || !o.html.empty() || !o.markdown.empty();
  emit(any_output ? o.markdown : "-", icv_bench::render_markdown(report));
  if (!o.quiet && report.contains("tasks")) {
    for (const auto& t : report["tasks"]) {
      if (t["status"] != "ok")
        std::cerr << "cgpip-bench: task " << t["key"].get<std::string>()
                  << " failed: " << t.value("error", "") << "\n";
    }
  }
  if (!o.quiet && report.contains("gates")) {
    for (const auto& f : report["gates"]["failures"])
      std::cerr << "cgpip-bench: gate failed: " << f.get<std::string>() << "\n";
  }
  return ok ? icv_tools::kExitOk : icv_tools::kExitFailure;
}

nlohmann::json header(const std::string& kind) {
  return {{"schema", "cgpip-bench-report"},
          {"version", 1},
          {"kind", kind},
          {"tool", std::string("cgpip-bench ") + cgpip::kVersion},
          {"machine", {{"cores", std::thread::hardware_concurrency()}}}};
}

struct ScoreFlags {
  Outputs out;
  std::vector<std::string> filters;
  std::string dataset, cache;
  icv_bench::ScoreOptions options;
};

CLI::App* add_score_command(CLI::App& app, ScoreFlags& f) {
  CLI::App* score = app.add_subcommand(
      "score", "Score filters (genome .json, emitted .cpp, plugin .so) on a dataset's test pairs");
  score->add_option("--filter", f.filters, "NAME=PATH (repeatable), as icv-run takes them")->required();
  score->add_option("--dataset", f.dataset, "The dataset manifest (docs/dataset-manifest.md)")->required();
  score->add_option("--repeats", f.options.repeats, "Timing rounds over the images (median reported)")
      ->check(CLI::Range(1, 1000));
  score->add_option("--cache", f.cache, "Compiled-filter cache (as icv-run)");
  add_outputs(*score, f.out);
  return score;
}

// The suite file and the flags that override its protocol.
struct SuiteFlags {
  Outputs out;
  std::string suite_file;
  std::vector<std::string> only;
  std::optional<double> time_budget;
  std::optional<std::int64_t> max_evals;
  std::vector<std::uint64_t> seeds;
  std::optional<int> threads;
  bool no_baselines = false;
};

void add_suite_command(CLI::App& app, SuiteFlags& f, icv_tools::MpiOption& mpi) {
  CLI::App* suite =
      app.add_subcommand("suite", "Run a suite: evolve, prune and score every task, with baselines");
  suite->add_option("suite", f.suite_file, "The suite (JSON, docs/cgpip-bench.md)")->required();
  suite->add_option("--task", f.only, "Run only this task (repeatable)");
  suite->add_option("--time-budget", f.time_budget, "Override the protocol's seconds an evolution")
      ->check(CLI::Range(0.0, 1e7));
  suite->add_option("--max-evals", f.max_evals, "Override: evaluations an evolution (instead of time)")
      ->check(CLI::Range(std::int64_t{0}, INT64_MAX));
  suite->add_option("--seeds", f.seeds, "Override the protocol's seeds");
  suite->add_option("--threads", f.threads, "Override the protocol's threads (0: all cores)")
      ->check(CLI::Range(0, 1024));
  suite->add_flag("--no-baselines", f.no_baselines, "Skip the baselines");
  add_outputs(*suite, f.out);
  mpi.add_to(*suite);
}

int run_score(ScoreFlags& f) {
  check_outputs(f.out);
  const icv_bench::Gates gates = gates_of(f.out);
  if (!f.cache.empty()) f.options.compile.cache_dir = f.cache;
  const cgpip::Manifest m = cgpip::load_manifest(f.dataset);
  nlohmann::json report = header("score");
  const auto start = std::chrono::steady_clock::now();
  report.update(icv_bench::score_filters(f.filters, m, f.dataset, f.options));
  report["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return finish(report, f.out, gates);
}

void override_protocol(const SuiteFlags& f, icv_bench::Suite& s) {
  if (f.time_budget) s.protocol.time_budget = *f.time_budget;
  if (f.max_evals) {
    s.protocol.max_evals = *f.max_evals;
    if (!f.time_budget) s.protocol.time_budget = 0.0;
  }
  if (s.protocol.time_budget == 0.0 && s.protocol.max_evals < 0) {
    throw cgpip::InputError("--time-budget 0 needs --max-evals");
  }
  if (!f.seeds.empty()) s.protocol.seeds = f.seeds;
  if (f.threads) s.protocol.threads = *f.threads;
  if (f.no_baselines) s.protocol.baselines = false;
}

int run_suite(const SuiteFlags& f, icv_tools::MpiOption& mpi) {
  mpi.require();
  icv_bench::Gates gates;
  icv_bench::Suite s;
  // Every rank checks; the first failure is told by rank 0 and all exit 2 before any work.
  mpi.agree([&] {
    if (mpi.writes()) check_outputs(f.out);
    gates = gates_of(f.out);
    s = icv_bench::load_suite(f.suite_file);
  });
  override_protocol(f, s);
  icv_bench::SuiteOptions options;
  options.only = f.only;
  options.interrupt = &icv::stop_requested();
  if (!f.out.quiet && icv_tools::stderr_is_terminal()) {
    options.progress = [](const std::string& line) { std::cerr << "cgpip-bench: " << line << "\n"; };
  }
  // mpirun passes Ctrl-C on to the ranks as SIGTERM.
  options.group = mpi.group();
  if (options.group) {
    icv::install_stop_handler({SIGINT, SIGTERM});
  } else {
    icv::install_stop_handler({SIGINT});
  }
  if (!mpi.writes()) options.progress = nullptr;
  nlohmann::json report = header("suite");
  report.update(icv_bench::run_suite(s, options));
  // Rank 0 alone writes the report; the gates' outcome is the job's.
  return mpi.agreed(mpi.writes() ? finish(report, f.out, gates) : icv_tools::kExitOk);
}

}  // namespace

int main(int argc, char** argv) {
  icv_tools::MpiOption mpi(argc, argv);
  CLI::App app{"Benchmark CGP-IP filters and evolution: scores, speed, baselines, regression gates."};
  app.require_subcommand(1);
  ScoreFlags score_flags;
  const CLI::App* score = add_score_command(app, score_flags);
  SuiteFlags suite_flags;
  add_suite_command(app, suite_flags, mpi);
  return mpi.finish(icv_tools::run_tool("cgpip-bench", app, argc, argv, [&]() -> int {
    return score->parsed() ? run_score(score_flags) : run_suite(suite_flags, mpi);
  }));
}
