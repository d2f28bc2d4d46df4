// cgpip-bench end to end: score and suite on the project's demo data, reports, gates, failures.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tool_runner.hpp"

namespace {

namespace fs = std::filesystem;
using icv_test::run_tool;
using icv_test::TempDir;

std::string q(const std::string& s) { return "'" + s + "'"; }

// The demo data and a genome evolved on it, once per build folder.
struct Demo {
  fs::path manifest, genome;
};

Demo demo() {
  const fs::path dir = icv_test::bin_dir().parent_path() / "test-fixtures";
  fs::create_directories(dir);
  Demo d{dir / "bench-demo/manifest.json", dir / "bench-demo-genome.json"};
  TempDir scratch;
  if (!fs::exists(d.manifest)) {
    const auto r = run_tool("icv-make-demo",
                            "--out " + q((dir / "bench-demo").string()) + " --seed 2 --count 5", scratch);
    if (r.status != 0) throw std::runtime_error(r.err);
  }
  if (!fs::exists(d.genome)) {
    const auto r =
        run_tool("cgpip-evolve",
                 "--dataset " + q(d.manifest.string()) +
                     " --max-evals 1500 --seed 1 --threads 2 --quiet --out " + q(d.genome.string()),
                 scratch);
    if (r.status != 0) throw std::runtime_error(r.err);
  }
  return d;
}

// A suite of two tasks on the demo data: one from the manifest, one with pairs listed inline; a
// third whose training masks hold no object fails at run time.
fs::path write_suite(const TempDir& dir, const Demo& d, bool with_failing_task) {
  const fs::path data = d.manifest.parent_path();
  nlohmann::json tasks = nlohmann::json::array();
  tasks.push_back({{"key", "teabox"}, {"dataset", d.manifest.string()}});
  tasks.push_back(
      {{"key", "teabox_small"},
       {"max_side", 160},
       {"train",
        {{{"image", (data / "images/000.png").string()}, {"mask", (data / "masks/000.png").string()}}}},
       {"test",
        {{{"image", (data / "images/003.png").string()}, {"mask", (data / "masks/003.png").string()}}}}});
  if (with_failing_task) {
    cv::imwrite(dir / "empty_mask.png", cv::Mat::zeros(240, 320, CV_8U));
    tasks.push_back(
        {{"key", "no_object"},
         {"train", {{{"image", (data / "images/000.png").string()}, {"mask", dir / "empty_mask.png"}}}},
         {"test",
          {{{"image", (data / "images/003.png").string()}, {"mask", (data / "masks/003.png").string()}}}}});
  }
  const nlohmann::json suite = {
      {"format", "cgpip-bench-suite"},
      {"version", 1},
      {"name", "demo"},
      {"protocol", {{"max_evals", 400}, {"time_budget", 0}, {"seeds", {1, 2, 3}}, {"threads", 2}}},
      {"tasks", tasks}};
  std::ofstream(dir / "suite.json") << suite.dump(2);
  return dir / "suite.json";
}

TEST(BenchTool, SuiteReportsEveryTaskSeedAndBaselineAndAFailedTaskDoesNotStopTheOthers) {
  const Demo d = demo();
  TempDir dir;
  const fs::path suite = write_suite(dir, d, true);
  const auto r = run_tool("cgpip-bench",
                          "suite " + q(suite.string()) + " --json " + q(dir / "r.json") + " --markdown " +
                              q(dir / "r.md") + " --junit " + q(dir / "r.xml"),
                          dir);
  EXPECT_EQ(r.status, 1) << "a failed task fails the run\n" << r.err;
  const auto report = nlohmann::json::parse(icv_test::slurp(dir / "r.json"));
  EXPECT_EQ(report["schema"], "cgpip-bench-report");
  EXPECT_EQ(report["kind"], "suite");
  ASSERT_EQ(report["tasks"].size(), 3u);
  for (int t = 0; t < 2; ++t) {
    const auto& task = report["tasks"][t];
    ASSERT_EQ(task["status"], "ok") << task.dump();
    ASSERT_EQ(task["runs"].size(), 3u);
    const auto& s = task["summary"]["test_mcc"];
    EXPECT_LE(s["min"].get<double>(), s["median"].get<double>());
    EXPECT_LE(s["median"].get<double>(), s["max"].get<double>());
    EXPECT_GT(s["median"].get<double>(), 0.2) << "400 evaluations find the demo's tea box, roughly";
    for (const auto& run : task["runs"]) {
      if (task["train"].size() == 1) {
        EXPECT_EQ(run["evaluations"], 400);  // no image to leave out: the search has the whole budget
        EXPECT_FALSE(run["estimate"].contains("left_out"));
      } else {
        EXPECT_EQ(run["evaluations"], 300);  // the main search: 400 less the estimate's quarter
        ASSERT_EQ(run["estimate"]["left_out"].size(), task["train"].size());
        for (const auto& left : run["estimate"]["left_out"]) EXPECT_LE(left["evaluations"].get<int>(), 100);
      }
      EXPECT_LE(run["pruned_nodes"].get<int>(), run["active_nodes"].get<int>());
      ASSERT_FALSE(run["curve"].empty());
      double previous = 1.0;
      for (const auto& point : run["curve"]) {
        EXPECT_LE(point[1].get<double>(), previous) << "the best fitness never gets worse";
        previous = point[1].get<double>();
      }
      EXPECT_GT(run["ms_per_frame"].get<double>(), 0.0);
      EXPECT_EQ(run["genome"]["max_side"], t == 0 ? 320 : 160);
    }
    std::vector<std::string> names;
    for (const auto& b : task["baselines"]) names.push_back(b["name"]);
    EXPECT_EQ(names, (std::vector<std::string>{"otsu", "channel-box", "random-forest"}));
  }
  EXPECT_EQ(report["tasks"][0]["runs"][0]["images"].size(), 3u) << "the manifest's three test pairs";
  EXPECT_EQ(report["tasks"][2]["status"], "failed");
  EXPECT_NE(report["tasks"][2]["error"].get<std::string>().find("no_object"), std::string::npos);
  EXPECT_GT(report["baseline_seconds"].get<double>(), 0.0);

  const std::string md = icv_test::slurp(dir / "r.md");
  EXPECT_NE(md.find("| teabox |"), std::string::npos) << md;
  EXPECT_NE(md.find("| no_object | **failed**"), std::string::npos) << md;
  const std::string xml = icv_test::slurp(dir / "r.xml");
  EXPECT_NE(xml.find("tests=\"3\" failures=\"1\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("<testcase classname=\"cgpip-bench.demo\" name=\"teabox\""), std::string::npos) << xml;
}

TEST(BenchTool, TheSameSeedsGiveTheSameFigures) {
  const Demo d = demo();
  TempDir dir;
  const fs::path suite = write_suite(dir, d, false);
  const std::string args = "suite " + q(suite.string()) + " --no-baselines --task teabox --seeds 4 --json ";
  ASSERT_EQ(run_tool("cgpip-bench", args + q(dir / "a.json") + " --threads 1", dir).status, 0);
  ASSERT_EQ(run_tool("cgpip-bench", args + q(dir / "b.json") + " --threads 2", dir).status, 0);
  const auto a = nlohmann::json::parse(icv_test::slurp(dir / "a.json"));
  const auto b = nlohmann::json::parse(icv_test::slurp(dir / "b.json"));
  ASSERT_EQ(a["tasks"].size(), 1u);
  EXPECT_EQ(a["tasks"][0]["runs"][0]["genome"], b["tasks"][0]["runs"][0]["genome"]);
  EXPECT_EQ(a["tasks"][0]["runs"][0]["test"], b["tasks"][0]["runs"][0]["test"]);
  EXPECT_FALSE(a["tasks"][0].contains("baselines"));
}

TEST(BenchTool, TheProtocolSetsTheSearchAndRunsReportTheEstimate) {
  const Demo d = demo();
  TempDir dir;
  auto suite = nlohmann::json::parse(icv_test::slurp(write_suite(dir, d, false)));
  suite["protocol"] = {{"max_evals", 900}, {"time_budget", 0},   {"seeds", {1}},
                       {"threads", 2},     {"committee", 3},     {"pooling", "mean"},
                       {"holdout", 0.25},  {"holdout_tile", 16}, {"baselines", false}};
  std::ofstream(dir / "c.json") << suite.dump(2);
  const auto r = run_tool("cgpip-bench",
                          "suite " + q(dir / "c.json") + " --task teabox --json " + q(dir / "r.json") +
                              " --markdown " + q(dir / "r.md"),
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto report = nlohmann::json::parse(icv_test::slurp(dir / "r.json"));
  const auto& task = report["tasks"][0];
  const auto& run = task["runs"][0];
  EXPECT_EQ(run["members"], 3);
  EXPECT_GE(run["genome"]["version"], 2);  // 3 when the shape step was kept too
  EXPECT_EQ(run["genome"]["committee"]["members"].size(), 2u);
  ASSERT_TRUE(run.contains("estimate")) << run.dump();
  // The estimate brackets the filter between its held-out tiles and the images left out.
  EXPECT_EQ(run["estimate"]["method"], "held-out tiles and leave-one-image-out");
  const double heldout = run["estimate"]["estimate_mcc"].get<double>();
  EXPECT_DOUBLE_EQ(heldout, 0.5 * (run["estimate"]["heldout_mcc"].get<double>() +
                                   run["estimate"]["left_out_mcc"].get<double>()));
  EXPECT_DOUBLE_EQ(run["estimate"]["error"].get<double>(), heldout - run["test"]["mcc"].get<double>());
  EXPECT_DOUBLE_EQ(task["summary"]["estimate_mcc"]["median"].get<double>(), heldout);
  // The estimate stands beside the test MCC in the table.
  const std::string md = icv_test::slurp(dir / "r.md");
  EXPECT_NE(md.find("| estimate |"), std::string::npos) << md;
  char text[16];
  std::snprintf(text, sizeof text, "%.3f", heldout);
  EXPECT_NE(md.find(text), std::string::npos) << md;

  for (const auto& [field, value] :
       std::vector<std::pair<std::string, nlohmann::json>>{{"pooling", "average"},
                                                           {"committee", 0},
                                                           {"holdout", 0.9},
                                                           {"votes", 4},
                                                           {"leave_one_out", 0.8}}) {
    auto bad = suite;
    bad["protocol"][field] = value;
    std::ofstream(dir / "bad.json") << bad.dump(2);
    const auto e =
        run_tool("cgpip-bench", "suite " + q(dir / "bad.json") + " --json " + q(dir / "bad_r.json"), dir);
    EXPECT_EQ(e.status, 2) << field << "\n" << e.err;
    EXPECT_EQ(icv_test::count_lines(e.err), 1) << e.err;
    EXPECT_NE(e.err.find("protocol"), std::string::npos) << e.err;
    EXPECT_FALSE(fs::exists(dir / "bad_r.json"));
  }
}

TEST(BenchTool, ScoreGenomeAndEmittedCppAlikeWithPerImageFigures) {
  const Demo d = demo();
  TempDir dir;
  ASSERT_EQ(
      run_tool("cgpip-emit", q(d.genome.string()) + " --name Teabox --out " + q(dir / "src"), dir).status, 0);
  const auto r = run_tool("cgpip-bench",
                          "score --filter genome=" + q(d.genome.string()) +
                              " --filter cpp=" + q(dir / "src/Teabox.cpp") + " --cache " + q(dir / "cache") +
                              " --dataset " + q(d.manifest.string()) + " --repeats 2 --json -",
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto report = nlohmann::json::parse(r.out);
  ASSERT_EQ(report["filters"].size(), 2u);
  const auto& g = report["filters"][0];
  const auto& c = report["filters"][1];
  EXPECT_EQ(g["kind"], "genome");
  EXPECT_EQ(c["kind"], "cpp");
  EXPECT_EQ(g["pooled"], c["pooled"]) << "the emitted code computes the genome's masks";
  ASSERT_EQ(g["images"].size(), 3u);
  std::int64_t tp = 0;
  for (const auto& row : g["images"]) tp += row["metrics"]["tp"].get<std::int64_t>();
  EXPECT_EQ(tp, g["pooled"]["tp"].get<std::int64_t>()) << "pooled = the sum over images";
  for (const char* k : {"mcc", "iou", "f1", "precision", "recall"}) {
    EXPECT_GE(g["pooled"][k].get<double>(), 0.0) << k;
    EXPECT_LE(g["pooled"][k].get<double>(), 1.0) << k;
  }
  EXPECT_GT(g["ms_per_frame"].get<double>(), 0.0);
}

TEST(BenchTool, GatesFailTheRunWithExitStatus1) {
  const Demo d = demo();
  TempDir dir;
  const std::string base = "score --filter teabox=" + q(d.genome.string()) + " --dataset " +
                           q(d.manifest.string()) + " --repeats 1 --junit " + q(dir / "j.xml") + " --json " +
                           q(dir / "r.json");
  const auto pass = run_tool("cgpip-bench", base + " --min-mcc 0.1", dir);
  EXPECT_EQ(pass.status, 0) << pass.err;
  const auto previous = nlohmann::json::parse(icv_test::slurp(dir / "r.json"));
  const double mcc = previous["filters"][0]["pooled"]["mcc"];

  const auto too_strict = run_tool("cgpip-bench", base + " --min-mcc 1.0", dir);
  EXPECT_EQ(too_strict.status, 1);
  EXPECT_NE(too_strict.err.find("--min-mcc"), std::string::npos) << too_strict.err;
  EXPECT_NE(icv_test::slurp(dir / "j.xml").find("<failure"), std::string::npos);
  EXPECT_EQ(run_tool("cgpip-bench", base + " --max-ms 0.000001", dir).status, 1);

  // A regression against an earlier report that claims a better MCC.
  auto better = previous;
  better["filters"][0]["pooled"]["mcc"] = mcc + 0.1;
  std::ofstream(dir / "old.json") << better.dump();
  const auto regressed = run_tool("cgpip-bench", base + " --against " + q(dir / "old.json"), dir);
  EXPECT_EQ(regressed.status, 1);
  EXPECT_NE(regressed.err.find("old.json"), std::string::npos) << regressed.err;
  EXPECT_EQ(
      run_tool("cgpip-bench", base + " --against " + q(dir / "old.json") + " --tolerance 0.2", dir).status,
      0);
}

TEST(BenchTool, SetUpProblemsAreOneLineAndExitStatus2) {
  const Demo d = demo();
  TempDir dir;
  const fs::path suite = write_suite(dir, d, false);
  std::ofstream(dir / "bad.json") << "{\"format\": \"cgpip-bench-suite\", \"version\": 1, \"tasks\": []}";
  // Earlier reports for --against: checked before the suite runs, not after it.
  std::ofstream(dir / "old_bad_key.json")
      << R"({"schema": "cgpip-bench-report", "kind": "suite", "tasks": [{"key": 3, "status": "ok", "runs": []}]})";
  std::ofstream(dir / "old_not_report.json") << R"({"tasks": []})";
  std::ofstream(dir / "Broken.cpp")
      << "#include <icv/icimage.hpp>\nstruct Broken : icv::icFilter { int x = ; };\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"suite " + q(suite.string()) + " --task nosuch", "nosuch"},
      {"suite " + q(dir / "missing.json"), "missing.json"},
      {"suite " + q(dir / "bad.json"), "tasks"},
      {"suite " + q(suite.string()) + " --json " + q(dir / "no/dir/r.json"), "--json"},
      {"suite " + q(suite.string()) + " --json " + q(dir / "r.json") + " --against " +
           q(dir / "old_bad_key.json"),
       "old_bad_key.json': tasks[0].key: expected a string, got a number"},
      {"suite " + q(suite.string()) + " --json " + q(dir / "r.json") + " --against " +
           q(dir / "old_not_report.json"),
       "not a cgpip-bench JSON report"},
      {"score --filter x=" + q(dir / "Broken.cpp") + " --cache " + q(dir / "cache") + " --dataset " +
           q(d.manifest.string()),
       "does not compile"},
      {"score --filter x=" + q(d.genome.string()) + " --dataset " + q(dir / "none.json"), "none.json"},
      {"score --dataset " + q(d.manifest.string()), "--filter"},
      {"", "subcommand"},
  };
  for (const auto& [args, expected] : cases) {
    const auto r = run_tool("cgpip-bench", args, dir);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << args << "\n" << r.err;
    if (expected != "does not compile") {
      EXPECT_EQ(icv_test::count_lines(r.err), 1) << args << "\n" << r.err;
    }
  }
  EXPECT_FALSE(fs::exists(dir / "no"));
  EXPECT_FALSE(fs::exists(dir / "r.json")) << "nothing written for a bad --against";
}

}  // namespace
