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

}  // namespace

int main(int argc, char** argv) {
  icv_tools::MpiOption mpi(argc, argv);
  CLI::App app{"Benchmark CGP-IP filters and evolution: scores, speed, baselines, regression gates."};
  app.require_subcommand(1);

  Outputs score_out, suite_out;
  std::vector<std::string> filters;
  std::string dataset;
  icv_bench::ScoreOptions score_options;
  std::string cache;
  CLI::App* score = app.add_subcommand(
      "score", "Score filters (genome .json, emitted .cpp, plugin .so) on a dataset's test pairs");
  score->add_option("--filter", filters, "NAME=PATH (repeatable), as icv-run takes them")->required();
  score->add_option("--dataset", dataset, "The dataset manifest (docs/dataset-manifest.md)")->required();
  score->add_option("--repeats", score_options.repeats, "Timing rounds over the images (median reported)")
      ->check(CLI::Range(1, 1000));
  score->add_option("--cache", cache, "Compiled-filter cache (as icv-run)");
  add_outputs(*score, score_out);

  std::string suite_file;
  std::vector<std::string> only;
  std::optional<double> time_budget;
  std::optional<std::int64_t> max_evals;
  std::vector<std::uint64_t> seeds;
  std::optional<int> threads;
  bool no_baselines = false;
  CLI::App* suite =
      app.add_subcommand("suite", "Run a suite: evolve, prune and score every task, with baselines");
  suite->add_option("suite", suite_file, "The suite (JSON, docs/cgpip-bench.md)")->required();
  suite->add_option("--task", only, "Run only this task (repeatable)");
  suite->add_option("--time-budget", time_budget, "Override the protocol's seconds an evolution")
      ->check(CLI::Range(0.0, 1e7));
  suite->add_option("--max-evals", max_evals, "Override: evaluations an evolution (instead of time)")
      ->check(CLI::Range(std::int64_t{0}, INT64_MAX));
  suite->add_option("--seeds", seeds, "Override the protocol's seeds");
  suite->add_option("--threads", threads, "Override the protocol's threads (0: all cores)")
      ->check(CLI::Range(0, 1024));
  suite->add_flag("--no-baselines", no_baselines, "Skip the baselines");
  add_outputs(*suite, suite_out);
  mpi.add_to(*suite);

  return mpi.finish(icv_tools::run_tool("cgpip-bench", app, argc, argv, [&]() -> int {
    if (score->parsed()) {
      check_outputs(score_out);
      const icv_bench::Gates gates = gates_of(score_out);
      if (!cache.empty()) score_options.compile.cache_dir = cache;
      const cgpip::Manifest m = cgpip::load_manifest(dataset);
      nlohmann::json report = header("score");
      const auto start = std::chrono::steady_clock::now();
      report.update(icv_bench::score_filters(filters, m, dataset, score_options));
      report["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return finish(report, score_out, gates);
    }
    mpi.require();
    icv_bench::Gates gates;
    icv_bench::Suite s;
    // Every rank checks; the first failure is told by rank 0 and all exit 2 before any work.
    mpi.agree([&] {
      if (mpi.writes()) check_outputs(suite_out);
      gates = gates_of(suite_out);
      s = icv_bench::load_suite(suite_file);
    });
    if (time_budget) s.protocol.time_budget = *time_budget;
    if (max_evals) {
      s.protocol.max_evals = *max_evals;
      if (!time_budget) s.protocol.time_budget = 0.0;
    }
    if (s.protocol.time_budget == 0.0 && s.protocol.max_evals < 0) {
      throw cgpip::InputError("--time-budget 0 needs --max-evals");
    }
    if (!seeds.empty()) s.protocol.seeds = seeds;
    if (threads) s.protocol.threads = *threads;
    if (no_baselines) s.protocol.baselines = false;
    icv_bench::SuiteOptions options;
    options.only = only;
    options.interrupt = &icv::stop_requested();
    if (!suite_out.quiet && icv_tools::stderr_is_terminal()) {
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
    return mpi.agreed(mpi.writes() ? finish(report, suite_out, gates) : icv_tools::kExitOk);
  }));
}
