// End-to-end tests of cgpip-evolve, cgpip-apply and cgpip-score: real runs and expected failures.
#include <csignal>
#include <nlohmann/json.hpp>
#include <thread>

#include "tool_runner.hpp"

namespace {

using icv_test::run_tool;
using icv_test::TempDir;

class EvolveTool : public ::testing::Test {
 protected:
  // Expects exit status 2, a single line on stderr containing `fragment`, and no output file.
  void expect_usage_error(const std::string& tool, const std::string& args, const std::string& fragment,
                          const std::string& must_not_exist = "") {
    const auto r = run_tool(tool, args, dir);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << "stderr: " << r.err << " expected: " << fragment;
    if (!must_not_exist.empty()) {
      EXPECT_FALSE(std::filesystem::exists(must_not_exist)) << must_not_exist;
    }
  }
  TempDir dir;
  const icv_test::TrainingPairs pairs{dir};
  const std::string& train = pairs.train;
  const std::string& unsolvable = pairs.unsolvable;
};

TEST_F(EvolveTool, HelpVersionAndFunctionList) {
  for (const char* tool : {"cgpip-evolve", "cgpip-apply", "cgpip-score"}) {
    auto r = run_tool(tool, "--help", dir);
    EXPECT_EQ(r.status, 0) << tool;
    EXPECT_NE(r.out.find("--"), std::string::npos);
    r = run_tool(tool, "--version", dir);
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.out.find(tool), std::string::npos);
  }
  const auto r = run_tool("cgpip-evolve", "--list-functions --json", dir);
  ASSERT_EQ(r.status, 0);
  const auto table = nlohmann::json::parse(r.out);
  EXPECT_GE(table.size(), 60u);
  EXPECT_EQ(table[0].count("name"), 1u);
}

TEST_F(EvolveTool, EvolvesWritesASchemaAndAppliesIt) {
  const std::string out = dir / "best.json";
  auto r = run_tool("cgpip-evolve",
                    train + " --max-evals 1500 --seed 3 --out " + out + " --log " + dir / "run.jsonl" +
                        " --stats " + dir / "stats.json",
                    dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto g = nlohmann::json::parse(icv_test::slurp(out));
  EXPECT_EQ(g["format"], "cgpip-genome");
  EXPECT_EQ(g["nodes"].size(), 50u);
  EXPECT_EQ(g["seed"], 3);
  EXPECT_GT(g["mcc"].get<double>(), 0.8);
  EXPECT_EQ(g["training"]["pairs"].size(), 2u);
  const auto stats = nlohmann::json::parse(icv_test::slurp(dir / "stats.json"));
  EXPECT_LE(stats["evaluations"].get<int>(), 1500);
  EXPECT_EQ(stats["evaluations"].get<int>(),
            stats["evaluated"].get<int>() + stats["skipped_identical"].get<int>());
  // Early rejection (issue 19) stops some of the evaluated offspring.
  EXPECT_GE(stats["rejected_early"].get<int>(), 0);
  EXPECT_LE(stats["rejected_early"].get<int>(), stats["evaluated"].get<int>());
  const std::string log = icv_test::slurp(dir / "run.jsonl");
  EXPECT_GE(icv_test::count_lines(log), 1);
  EXPECT_TRUE(nlohmann::json::parse(log.substr(0, log.find('\n'))).contains("best_mcc"));

  r = run_tool("cgpip-apply",
               out + " " + dir / "a.png" + " " + dir / "b.png" + " --out " + dir / "masks" + " --overlay",
               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const cv::Mat mask = cv::imread(dir / "masks/a.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(mask.empty());
  EXPECT_EQ(mask.size(), cv::Size(80, 60));
  EXPECT_EQ(cv::countNonZero(mask == 0) + cv::countNonZero(mask == 255), 80 * 60);
  EXPECT_TRUE(std::filesystem::exists(dir / "masks/b_overlay.png"));

  r = run_tool("cgpip-score", out + " --json --pair '" + dir / "a.png" + ":" + dir / "a_mask.png" + "'", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_GT(nlohmann::json::parse(r.out)["pooled_mcc"].get<double>(), 0.8);
}

TEST_F(EvolveTool, SameSeedSameGenomeForOneAndTwoThreads) {
  for (const char* threads : {"1", "2"}) {
    const auto r = run_tool("cgpip-evolve",
                            train + " --max-evals 700 --seed 5 --threads " + threads + " --out " +
                                dir / (std::string("t") + threads + ".json"),
                            dir);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  const auto a = nlohmann::json::parse(icv_test::slurp(dir / "t1.json"));
  const auto b = nlohmann::json::parse(icv_test::slurp(dir / "t2.json"));
  EXPECT_EQ(a["nodes"], b["nodes"]);
  EXPECT_EQ(a["threshold"], b["threshold"]);
  EXPECT_EQ(a["output"], b["output"]);
}

TEST_F(EvolveTool, MaxEvalsZeroWritesARandomGenome) {
  const auto r = run_tool("cgpip-evolve", train + " --max-evals 0 --seed 9 --out " + dir / "r.json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto g = nlohmann::json::parse(icv_test::slurp(dir / "r.json"));
  EXPECT_EQ(g["evaluations"], 8);  // the initial parents of the 8 islands
}

TEST_F(EvolveTool, KilledAndResumedRunEndsWithTheUninterruptedGenome) {
  const std::string common = unsolvable + " --max-evals 30000 --seed 21 --threads 2 --nodes 30 --quiet";
  auto r = run_tool("cgpip-evolve", common + " --out " + dir / "straight.json", dir);
  ASSERT_EQ(r.status, 0) << r.err;

  const std::string ck = dir / "ck.json", log = dir / "killed.jsonl";
  const std::string cmd = "exec '" + (icv_test::bin_dir() / "cgpip-evolve").string() + "' " + common +
                          " --out " + dir / "killed.json" + " --checkpoint " + ck + " --log " + log +
                          " >/dev/null 2>&1";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Killed a few synchronisations in (three logged, the checkpoint written): events, not delays,
  // so that a slow start on a loaded machine does not outlast them.
  for (int waited = 0; waited < 120000; ++waited) {
    if (std::filesystem::exists(ck) && std::filesystem::exists(log) &&
        icv_test::count_lines(icv_test::slurp(log)) >= 3)
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(std::filesystem::exists(ck)) << "no checkpoint was written before the kill";
  ASSERT_FALSE(std::filesystem::exists(dir / "killed.json")) << "the run finished before it was killed";

  r = run_tool("cgpip-evolve",
               common + " --resume " + ck + " --checkpoint " + ck + " --out " + dir / "resumed.json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto a = nlohmann::json::parse(icv_test::slurp(dir / "straight.json"));
  const auto b = nlohmann::json::parse(icv_test::slurp(dir / "resumed.json"));
  EXPECT_EQ(a["nodes"], b["nodes"]);
  EXPECT_EQ(a["threshold"], b["threshold"]);
  EXPECT_EQ(a["evaluations"], b["evaluations"]);
}

TEST_F(EvolveTool, SigintStopsCleanlyAndWritesTheBestSoFar) {
  const std::string out = dir / "int.json";
  const std::string log = dir / "int.jsonl";
  const std::string cmd = "exec '" + (icv_test::bin_dir() / "cgpip-evolve").string() + "' " + unsolvable +
                          " --time-budget 60 --quiet --log " + log + " --out " + out + " >/dev/null 2>&1";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Interrupted while it evolves: once the first synchronisation is logged (however loaded the
  // machine is), not after a fixed delay that a slow start may outlast.
  for (int waited = 0; waited < 600 && !(std::filesystem::exists(log) && std::filesystem::file_size(log) > 0);
       ++waited) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const auto g = nlohmann::json::parse(icv_test::slurp(out));
  EXPECT_EQ(g["search"]["stop_reason"], "interrupted");
}

TEST_F(EvolveTool, BadInputGetsOneLineAndStatusTwo) {
  const std::string out = dir / "never.json";
  const std::string o = " --max-evals 10 --out " + out;
  expect_usage_error("cgpip-evolve", "--max-evals 10", "--out is required");
  expect_usage_error("cgpip-evolve", "--out " + out, "no training data", out);
  expect_usage_error("cgpip-evolve", "--train " + dir / "missing.png:" + dir / "a_mask.png" + o,
                     "missing.png': no such file", out);
  expect_usage_error("cgpip-evolve", "--train nocolon" + o, "expected IMAGE:MASK", out);
  std::ofstream(dir / "garbage.png") << "not an image";
  expect_usage_error("cgpip-evolve", "--train " + dir / "garbage.png:" + dir / "a_mask.png" + o,
                     "not a readable image", out);
  cv::imwrite(dir / "small_mask.png", cv::Mat::zeros(10, 10, CV_8U));
  expect_usage_error("cgpip-evolve", "--train " + dir / "a.png:" + dir / "small_mask.png" + o,
                     "mask is 10x10 but image", out);
  cv::imwrite(dir / "empty_mask.png", cv::Mat::zeros(60, 80, CV_8U));
  expect_usage_error("cgpip-evolve", "--train " + dir / "a.png:" + dir / "empty_mask.png" + o,
                     "no mask has an object pixel", out);
  cv::imwrite(dir / "full_mask.png", cv::Mat(60, 80, CV_8U, cv::Scalar(255)));
  expect_usage_error("cgpip-evolve", "--train " + dir / "a.png:" + dir / "full_mask.png" + o,
                     "no mask has a background pixel", out);
  // One image without the object is a valid negative example beside a positive one.
  auto r = run_tool("cgpip-evolve",
                    "--train " + dir / "a.png:" + dir / "empty_mask.png" + " --train " + dir / "b.png:" +
                        dir / "b_mask.png" + " --max-evals 20 --quiet --out " + dir / "neg.json",
                    dir);
  EXPECT_EQ(r.status, 0) << r.err;

  std::ofstream(dir / "bad.json") << "{ not json";
  expect_usage_error("cgpip-evolve", "--dataset " + dir / "bad.json" + o, "not valid JSON", out);
  std::ofstream(dir / "empty.json") << R"({"format":"cgpip-dataset","version":1,"train":[]})";
  expect_usage_error("cgpip-evolve", "--dataset " + dir / "empty.json" + o, "no training pair", out);
  std::ofstream(dir / "wrong.json") << R"({"format":"cgpip-dataset","version":1,"train":[{"image":3}]})";
  expect_usage_error("cgpip-evolve", "--dataset " + dir / "wrong.json" + o,
                     "wrong.json': train[0].image: expected a string, got a number", out);
  expect_usage_error("cgpip-evolve", train + " --nodes 0" + o, "--nodes", out);
  expect_usage_error("cgpip-evolve", train + " --mutation-rate 2" + o, "--mutation-rate", out);
  expect_usage_error("cgpip-evolve", train + " --threads -1" + o, "--threads", out);
  expect_usage_error("cgpip-evolve", train + " --max-evals abc" + o, "--max-evals", out);
  expect_usage_error("cgpip-evolve", train + " --bogus-flag" + o, "bogus-flag", out);
  expect_usage_error("cgpip-evolve", train + " --max-evals 10 --out /nonexistent-dir/x.json",
                     "does not exist");
  expect_usage_error("cgpip-evolve", train + " --resume " + dir / "bad.json" + o, "--resume", out);
}

TEST_F(EvolveTool, BadGenomesAndImagesForApply) {
  auto r = run_tool("cgpip-evolve", train + " --max-evals 50 --quiet --out " + dir / "g.json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  auto g = nlohmann::json::parse(icv_test::slurp(dir / "g.json"));
  const std::string masks = dir / "masks";
  std::ofstream(dir / "broken.json") << "[1, 2";
  expect_usage_error("cgpip-apply", dir / "broken.json" + " " + dir / "a.png --out " + masks,
                     "not valid JSON", masks);
  auto bad = g;
  bad["nodes"][4]["function"] = "FROBNICATE";
  std::ofstream(dir / "unknown.json") << bad.dump();
  expect_usage_error("cgpip-apply", dir / "unknown.json" + " " + dir / "a.png --out " + masks,
                     "unknown function 'FROBNICATE'", masks);
  bad = g;
  bad["nodes"][3]["gabor_orientation"] = 9;
  std::ofstream(dir / "range.json") << bad.dump();
  expect_usage_error("cgpip-apply", dir / "range.json" + " " + dir / "a.png --out " + masks,
                     "range.json': nodes[3].gabor_orientation: expected an integer in [-8, 8], got 9", masks);
  // A missing image among good ones: nothing is written.
  expect_usage_error("cgpip-apply", dir / "g.json" + " " + dir / "a.png " + dir / "nope.png --out " + masks,
                     "nope.png': no such file", masks);
  expect_usage_error("cgpip-score", dir / "g.json", "nothing to score");
}

}  // namespace
