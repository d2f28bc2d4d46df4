// cgpip-evolve's generalisation options end to end: committees (genome version 2, prune, emit,
// apply), per-image pooling, held-out tiles and the estimate, a killed and resumed committee, and
// their bad input.
#include <sys/wait.h>

#include <csignal>
#include <nlohmann/json.hpp>
#include <thread>

#include "tool_runner.hpp"

namespace {

using icv_test::run_tool;
using icv_test::TempDir;

class GeneraliseTool : public ::testing::Test {
 protected:
  nlohmann::json json_file(const std::string& name) {
    return nlohmann::json::parse(icv_test::slurp(dir / name));
  }
  TempDir dir;
  const icv_test::TrainingPairs pairs{dir};
  const std::string& train = pairs.train;
  const std::string& unsolvable = pairs.unsolvable;
};

TEST_F(GeneraliseTool, CommitteeWithHeldOutTilesRecordsItsEstimate) {
  const std::string out = dir / "c.json";
  auto r = run_tool("cgpip-evolve",
                    train +
                        " --max-evals 1800 --seed 4 --committee 3 --pooling mean --holdout 0.25 "
                        "--holdout-tile 8 --out " +
                        out + " --stats " + dir / "s.json" + " --log " + dir / "log.jsonl",
                    dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto g = json_file("c.json");
  EXPECT_EQ(g["version"], 2);
  EXPECT_EQ(g["committee"]["members"].size(), 2u);  // after the first
  EXPECT_EQ(g["committee"]["votes"], 2);
  EXPECT_EQ(g["search"]["committee"], 3);
  EXPECT_EQ(g["search"]["pooling"], "mean");
  const auto& generalisation = g["generalisation"];
  EXPECT_EQ(generalisation["method"], "held-out tiles and leave-one-image-out");
  const double estimate = generalisation["estimate_mcc"].get<double>();
  EXPECT_GT(generalisation["heldout_mcc"].get<double>(), 0.3);  // the boxes are easy to find in the tiles
  ASSERT_EQ(generalisation["left_out"].size(), 2u);             // a committee evolved without each image
  EXPECT_DOUBLE_EQ(estimate, 0.5 * (generalisation["heldout_mcc"].get<double>() +
                                    generalisation["left_out_mcc"].get<double>()));
  const auto stats = json_file("s.json");
  // The main search has 1800 less the estimate's quarter, shared by the members, not multiplied.
  EXPECT_LE(stats["evaluations"].get<int>(), 1350);
  EXPECT_GT(stats["left_out_evaluations"].get<int>(), 0);
  EXPECT_EQ(stats["committee"], 3);
  EXPECT_DOUBLE_EQ(stats["generalisation"]["estimate_mcc"].get<double>(), estimate);
  // The closing summary states the estimate on a line of its own.
  EXPECT_NE(r.err.find("\ncgpip-evolve: estimated MCC on other frames "), std::string::npos) << r.err;
  // The log says which member each synchronisation belongs to.
  const std::string log = icv_test::slurp(dir / "log.jsonl");
  EXPECT_NE(log.find("\"member\":2"), std::string::npos);

  // Prune keeps every member's masks; apply, score and emit read the committee.
  r = run_tool("cgpip-prune", out + " " + train + " --out " + dir / "p.json" + " --json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_TRUE(summary["masks_identical"].get<bool>());
  EXPECT_EQ(summary["members"], 3);
  EXPECT_EQ(json_file("p.json")["committee"]["members"].size(), 2u);
  r = run_tool("cgpip-apply", out + " " + dir / "a.png" + " --out " + dir / "m", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_tool("cgpip-apply", dir / "p.json" + " " + dir / "a.png" + " --out " + dir / "mp", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const cv::Mat m = cv::imread(dir / "m/a.png", cv::IMREAD_UNCHANGED);
  const cv::Mat mp = cv::imread(dir / "mp/a.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(cv::countNonZero(m != mp), 0);
  r = run_tool("cgpip-score", out + " --json --pair '" + dir / "b.png" + ":" + dir / "b_mask.png" + "'", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_GT(nlohmann::json::parse(r.out)["pooled_mcc"].get<double>(), 0.5);
  r = run_tool("cgpip-emit", out + " --name BoxCommittee --out " + dir / "src", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string cpp = icv_test::slurp(dir / "src/BoxCommittee.cpp");
  EXPECT_NE(cpp.find("icImage::vote({member0(), member1(), member2()}, 2)"), std::string::npos) << cpp;
  r = run_tool("cgpip-emit", out + " --name BoxCommittee --lang dot --out " + dir / "dot", dir);
  ASSERT_EQ(r.status, 0) << r.err;
}

TEST_F(GeneraliseTool, SameSeedSameCommitteeForOneAndTwoThreads) {
  for (const char* threads : {"1", "2"}) {
    const auto r = run_tool("cgpip-evolve",
                            train + " --max-evals 900 --committee 3 --seed 6 --threads " + threads +
                                " --out " + dir / (std::string("t") + threads + ".json"),
                            dir);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  const auto a = json_file("t1.json"), b = json_file("t2.json");
  EXPECT_EQ(a["nodes"], b["nodes"]);
  EXPECT_EQ(a["committee"], b["committee"]);
}

TEST_F(GeneraliseTool, KilledAndResumedCommitteeEndsWithTheUninterruptedOne) {
  const std::string common = unsolvable + " --max-evals 60000 --committee 3 --seed 8 --nodes 30 --quiet";
  auto r = run_tool("cgpip-evolve", common + " --out " + dir / "straight.json", dir);
  ASSERT_EQ(r.status, 0) << r.err;

  // Killed once the second member has logged a synchronisation (an event, not a delay).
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
  for (int waited = 0; waited < 120000; ++waited) {
    if (std::filesystem::exists(log) && icv_test::slurp(log).find("\"member\":1") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(std::filesystem::exists(ck)) << "no checkpoint was written before the kill";
  ASSERT_FALSE(std::filesystem::exists(dir / "killed.json")) << "the run finished before it was killed";
  EXPECT_EQ(json_file("ck.json")["format"], "cgpip-committee-checkpoint");

  r = run_tool("cgpip-evolve", common + " --resume " + ck + " --out " + dir / "resumed.json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto a = json_file("straight.json"), b = json_file("resumed.json");
  EXPECT_EQ(a["nodes"], b["nodes"]);
  EXPECT_EQ(a["committee"]["members"], b["committee"]["members"]);
  EXPECT_EQ(a["evaluations"], b["evaluations"]);
  // A committee checkpoint does not resume a single-filter run.
  r = run_tool(
      "cgpip-evolve",
      unsolvable + " --max-evals 60000 --seed 8 --nodes 30 --resume " + ck + " --out " + dir / "never.json",
      dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--committee"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "never.json"));
}

// Two dark frames with a bright 20x20 object (labelled) and a bright 120x120 region labelled
// background: a filter by brightness finds both; the shape step keeps the object only.
void write_cluttered_pair(const TempDir& dir, const std::string& name, int x) {
  cv::Mat image(200, 200, CV_8UC3, cv::Scalar::all(20)), mask = cv::Mat::zeros(200, 200, CV_8U);
  image(cv::Rect(x, 10, 20, 20)).setTo(cv::Scalar::all(230));
  mask(cv::Rect(x, 10, 20, 20)).setTo(255);
  image(cv::Rect(60, 60, 120, 120)).setTo(cv::Scalar::all(230));
  cv::imwrite(dir / (name + ".png"), image);
  cv::imwrite(dir / (name + "_mask.png"), mask);
}

TEST_F(GeneraliseTool, TheShapeStepDropsBlobsOfAnotherSizeAndTravelsWithTheGenome) {
  write_cluttered_pair(dir, "c1", 10);
  write_cluttered_pair(dir, "c2", 30);
  const std::string cluttered = "--train '" + dir / "c1.png" + ":" + dir / "c1_mask.png" + "' --train '" +
                                dir / "c2.png" + ":" + dir / "c2_mask.png" +
                                "' --max-evals 300 --seed 2 --quiet --leave-one-out 0";
  auto r = run_tool("cgpip-evolve", cluttered + " --shape off --out " + dir / "off.json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_tool("cgpip-evolve", cluttered + " --out " + dir / "auto.json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto off = json_file("off.json"), shaped = json_file("auto.json");
  EXPECT_EQ(off["search"]["shape"], "off");
  EXPECT_EQ(shaped["search"]["shape"], "auto");
  EXPECT_EQ(off["nodes"], shaped["nodes"]);  // the step is chosen on the result; the search is the same
  EXPECT_FALSE(off.contains("shape"));
  // The premise: 300 evaluations find the bright pixels, not the object alone.
  ASSERT_LT(std::abs(off["mcc"].get<double>()), 0.9) << "the search separated the object alone";
  ASSERT_TRUE(shaped.contains("shape")) << shaped.dump();
  EXPECT_EQ(shaped["version"], 3);
  EXPECT_GT(shaped["shape"]["mcc"].get<double>(), std::abs(off["mcc"].get<double>()));

  // Apply, prune and emit carry it: the distractor is gone from the mask.
  r = run_tool("cgpip-apply", dir / "auto.json" + " " + dir / "c1.png" + " --out " + dir / "m", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const cv::Mat m = cv::imread(dir / "m/c1.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(cv::countNonZero(m(cv::Rect(60, 60, 120, 120))), 0);
  EXPECT_GT(cv::countNonZero(m(cv::Rect(10, 10, 20, 20))), 200);
  r = run_tool("cgpip-prune",
               dir / "auto.json" + " " + cluttered.substr(0, cluttered.find(" --max-evals")) + " --out " +
                   dir / "p.json",
               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_file("p.json")["shape"]["min_share"], shaped["shape"]["min_share"]);
  r = run_tool("cgpip-emit", dir / "auto.json" + " --name BrickShape --out " + dir / "src", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(icv_test::slurp(dir / "src/BrickShape.cpp").find("icImage::keepBlobs(member0(), "),
            std::string::npos);
}

TEST_F(GeneraliseTool, BadGeneralisationFlagsGetOneLineAndStatusTwo) {
  const std::string out = dir / "never.json";
  const std::string o = " --max-evals 10 --out " + out;
  const auto expect_error = [&](const std::string& args, const std::string& fragment) {
    const auto r = run_tool("cgpip-evolve", train + " " + args + o, dir);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << "stderr: " << r.err << " expected: " << fragment;
    EXPECT_FALSE(std::filesystem::exists(out));
  };
  expect_error("--pooling average", "--pooling");
  expect_error("--shape blobs", "--shape");
  expect_error("--holdout 0.7", "--holdout");
  expect_error("--holdout -0.1", "--holdout");
  expect_error("--holdout 0.25 --holdout-tile 2", "--holdout-tile");
  expect_error("--committee 0", "--committee");
  expect_error("--committee 65", "--committee");
  expect_error("--committee 3 --votes 4", "--votes");
  expect_error("--holdout 0 --select-on-heldout", "--select-on-heldout needs held-out pixels");
  expect_error("--holdout 0.25 --patience 3", "--patience needs --select-on-heldout");
  expect_error("--holdout 0.25 --select-on-heldout --patience -1", "--patience");
  expect_error("--leave-one-out 0.8", "--leave-one-out");
  expect_error("--leave-one-out -0.1", "--leave-one-out");
  expect_error("--leave-one-out half", "--leave-one-out");
}

TEST_F(GeneraliseTool, TheEstimateTakesItsShareOnlyWhenThereIsAnImageToLeaveOut) {
  // Without leave-one-out runs the main search has the whole budget and the tiles alone estimate.
  auto r = run_tool("cgpip-evolve",
                    train + " --max-evals 600 --seed 3 --quiet --leave-one-out 0 --out " + dir / "t.json" +
                        " --stats " + dir / "ts.json",
                    dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_file("t.json")["generalisation"]["method"], "held-out tiles");
  EXPECT_FALSE(json_file("t.json")["generalisation"].contains("left_out"));
  EXPECT_EQ(json_file("ts.json")["left_out_evaluations"], 0);
  // One training image: nothing to leave out, so nothing is taken from the search.
  const std::string one = train.substr(0, train.find(" --train", 1));
  ASSERT_NE(one, train) << "the pairs are two --train flags: " << train;
  r = run_tool(
      "cgpip-evolve",
      one + " --max-evals 600 --seed 3 --quiet --out " + dir / "o.json" + " --stats " + dir / "os.json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_file("o.json")["generalisation"]["method"], "held-out tiles");
  EXPECT_EQ(json_file("o.json")["search"]["leave_one_out"], 0.25);
  // Neither tiles nor images to leave out: no estimate, and no warning made up.
  r = run_tool("cgpip-evolve", one + " --max-evals 300 --seed 3 --holdout 0 --out " + dir / "n.json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_file("n.json")["generalisation"], nlohmann::json({{"method", "none"}}));
  EXPECT_EQ(r.err.find("estimated MCC"), std::string::npos) << r.err;
}

TEST_F(GeneraliseTool, OldGenomesStillLoadAndGiveTheSameMasks) {
  // A version 1 genome as cgpip-evolve 0.x wrote it (no committee): object where R - G > 40.5 (between
  // integer differences, away from float rounding).
  std::ofstream(dir / "old.json") << R"({"format":"cgpip-genome","version":1,
    "channels":["grey","R","G","B","H","S","V"],
    "nodes":[{"function":"SUB","in":[1,2],"p0":0.0,"p1":0,"p2":0,"gabor_frequency":0,"gabor_orientation":0}],
    "output":0,"threshold":40.5,"max_side":0,"fitness":0.1,"mcc":0.9,"inverted":false,
    "active_nodes":[0],"seed":1,"evaluations":8})";
  const auto r =
      run_tool("cgpip-apply", dir / "old.json" + " " + dir / "a.png" + " --out " + dir / "old", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const cv::Mat mask = cv::imread(dir / "old/a.png", cv::IMREAD_UNCHANGED);
  const cv::Mat image = cv::imread(dir / "a.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(mask.empty());
  cv::Mat bgr[3];
  cv::split(image, bgr);
  cv::Mat r_minus_g;
  cv::subtract(bgr[2], bgr[1], r_minus_g, cv::noArray(), CV_32F);
  const cv::Mat expected = r_minus_g > 40.5f;
  EXPECT_EQ(cv::countNonZero(mask != expected), 0);
  EXPECT_GT(cv::countNonZero(expected), 0);
}

}  // namespace
