// icv-autolearn end to end on the project's simulated table scene: the detectors learnt without any
// human mask find their objects in other frames (new head poses, new light), scored against the
// simulator's exact masks; and the bad inputs of issue 8 are reported, never a made-up detector.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <set>

#include "autolearn_score.hpp"
#include "random_scene.hpp"
#include "tool_runner.hpp"

namespace {

using icv_test::run_tool;
using icv_test::TempDir;
namespace fs = std::filesystem;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

const fs::path kScene = fs::path(ICV_SOURCE_DIR) / "datasets/sim/scenes/autolearn-table.json";

void simulate(const TempDir& dir, int frames) {
  const auto r = run_tool("icv-sim",
                          "--scene " + q(kScene) + " --frames " + std::to_string(frames) +
                              " --seed 1 --out " + q(dir / "sim") + " --quiet",
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
}

TEST(IcvAutolearn, LearnsDetectorsWithoutAHumanThatFindTheirObjectsInOtherFrames) {
  TempDir dir;
  simulate(dir, 21);
  const auto r = run_tool(
      "icv-autolearn",
      "--left datadumper:" + q(dir / "sim/left") + " --right datadumper:" + q(dir / "sim/right") +
          " --frames 0,10 --objects 3 --max-evals 4000 --seed 1 --encoders datadumper:" +
          q(dir / "sim/head") + ",datadumper:" + q(dir / "sim/torso") + " --calibration " +
          q(dir / "sim/icubEyes.ini") + " --head-version 2 --out " + q(dir / "learned") + " --json --quiet",
      dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  for (const char* f : {"saliency.png", "attention.png", "summary.json"})
    EXPECT_TRUE(fs::exists(dir.path() / "learned" / f)) << f;
  std::vector<int> frames;
  for (int f = 0; f <= 20; ++f) frames.push_back(f);
  // Scored on the 19 frames it did not learn from: other head poses, other light.
  const auto scores = icv_autolearn_score::score(dir.path() / "sim", dir.path() / "learned", frames);
  ASSERT_GE(scores.size(), 2u) << r.out;
  std::set<std::string> found;
  for (const auto& s : scores) {
    // Every file a learnt object promises is there.
    for (const char* f : {"genome.json", "manifest.json", "overlay.png", "train/left.png",
                          "train/left-mask.png", "train/right.png", "train/right-mask.png"}) {
      EXPECT_TRUE(fs::exists(dir.path() / "learned" / s.learned / f)) << s.learned << "/" << f;
    }
    EXPECT_GT(s.coverage, 0.6) << s.learned << ": its rough mask is mostly on " << s.truth;
    EXPECT_EQ(s.test_frames, 19);
    EXPECT_GT(s.test_mcc, 0.5) << s.learned << " (" << s.truth << ") on 19 other frames";
    found.insert(s.truth);
  }
  EXPECT_EQ(found.size(), scores.size()) << "each detector is for another object";
  std::cout << icv_autolearn_score::to_json(scores).dump(1) << "\n";
}

// Issue 20: a random scene of the simulator (seed 101: three plain balls, a striped ball, a
// noise-textured cylinder), where the stereo features alone segmented nothing. The plain objects
// are segmented densely, in both views, and their detectors find them in the frames not learnt from.
TEST(IcvAutolearn, LearnsPlainObjectsOfARandomSceneAndTheSameSeedGivesTheSameDetector) {
  TempDir dir;
  const auto sim = icv_test::simulate_random_scene(dir, 101, 14);
  ASSERT_EQ(sim.status, 0) << sim.err;
  const std::string args = "--left datadumper:" + q(dir / "sim/left") +
                           " --right datadumper:" + q(dir / "sim/right") +
                           " --frames 0,10 --max-evals 3000 --seed 1 --json --quiet";
  const auto r = run_tool("icv-autolearn", args + " --objects 3 --out " + q(dir / "learned"), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  ASSERT_EQ(summary["objects"].size(), 3u) << r.out;
  for (const auto& a : summary["attempts"])
    EXPECT_GE(a["tried"].size(), 4u) << "the cluster and dense candidates";
  std::vector<int> frames;
  for (int f = 0; f <= 13; ++f) frames.push_back(f);
  const auto scores = icv_autolearn_score::score(dir.path() / "sim", dir.path() / "learned", frames);
  const auto scene = cgpip::read_json_file(dir.path() / "sim/scene.json", "scene");
  int plain = 0;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const auto& s = scores[i];
    EXPECT_GT(s.coverage, 0.95) << s.learned << " lies on " << s.truth;
    std::string texture;
    for (const auto& o : scene["objects"])
      if (o["name"] == s.truth) texture = o.value("texture", "");
    if (texture != "plain") continue;
    ++plain;
    const auto& object = summary["objects"][i];
    EXPECT_NE(object["segmentation"].get<std::string>(), "features") << s.truth;
    EXPECT_EQ(object["views"].size(), 2u) << s.truth << ": found again and segmented in the second view";
    // The rough mask's object is the object, not a part of it, with a don't-care border.
    const fs::path learned = dir.path() / "learned" / s.learned / "train/left-mask.png";
    const cv::Mat train = cv::imread(learned.string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat truth =
        cv::imread((dir.path() / "sim/masks" / s.truth / "left/00000000.png").string(), cv::IMREAD_GRAYSCALE);
    const double on = cv::countNonZero((train == 255) & (truth > 127)),
                 truth_px = cv::countNonZero(truth > 127);
    EXPECT_GT(on / truth_px, 0.6) << "of " << s.truth << "'s pixels are called object";
    EXPECT_GT(cv::countNonZero(train == 128), 0) << "a don't-care border";
    EXPECT_GT(s.test_mcc, 0.7) << s.truth << " on 12 other frames";
  }
  EXPECT_GE(plain, 2) << "plain objects learnt";
  // Deterministic for a seed: the first fixation again, alone, gives the same detector.
  const auto again = run_tool("icv-autolearn", args + " --objects 1 --out " + q(dir / "again"), dir);
  ASSERT_EQ(again.status, 0) << again.err;
  const auto a = cgpip::read_json_file(dir.path() / "learned/object-01/genome.json", "genome");
  const auto b = cgpip::read_json_file(dir.path() / "again/object-01/genome.json", "genome");
  EXPECT_EQ(a["nodes"], b["nodes"]);
  EXPECT_EQ(a["output"], b["output"]);
  EXPECT_EQ(nlohmann::json::parse(again.out)["attempts"][0], summary["attempts"][0]);
}

// Each detector is a committee of five by default; one that fits its rough mask worse than
// --committee-floor is set against one genome evolved with the whole budget, which is then the plain
// one-genome run (--committee 1) of the same attempt, and replaces it if it fits better by more than
// 0.05 and, where the committee fails --min-mcc, at least 0.9; else the committee fails it.
TEST(IcvAutolearn, ACommitteeUnderTheFloorIsSetAgainstOneGenomeWithTheWholeBudget) {
  TempDir dir;
  simulate(dir, 11);
  // Seed 4 at 1,500 evaluations has both cases: a committee of 0.60 against a genome of 0.84 (better,
  // not good: it replaces the committee at --min-mcc 0.5, not at 0.7) and one of 0.89 against 0.98.
  const std::string args = "--left datadumper:" + q(dir / "sim/left") +
                           " --right datadumper:" + q(dir / "sim/right") +
                           " --frames 0,10 --objects 3 --max-evals 1500 --seed 4 --json --quiet";
  const auto run = [&](const std::string& name, const std::string& flags) {
    const auto r = run_tool("icv-autolearn", args + " " + flags + " --out " + q(dir / name), dir);
    EXPECT_EQ(r.status, 0) << r.err;
    return r.status == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
  };
  const auto always = run("always", "--committee-floor 1 --min-mcc 0.5");
  const auto never = run("never", "--committee-floor 0 --min-mcc 0.5");
  const auto single = run("single", "--committee 1 --min-mcc 0.5");
  const auto strict = run("strict", "--committee-floor 1");
  const auto same_attempt = [](const nlohmann::json& summary, const nlohmann::json& o) {
    for (const auto& s : summary["objects"])
      if (s["attempt"] == o["attempt"]) return s;
    return nlohmann::json();
  };
  ASSERT_FALSE(never["objects"].empty());
  for (const auto& o : never["objects"]) {
    EXPECT_EQ(o["members"], 5) << o;
    EXPECT_EQ(o["committee_mcc"], 0.0) << o;
    EXPECT_EQ(o["one_genome_mcc"], 0.0) << o;
  }
  int compared = 0, replaced = 0, weak_refused = 0;
  for (const auto& o : always["objects"]) {
    const double committee_mcc = o["committee_mcc"];
    const auto committee = same_attempt(never, o), plain = same_attempt(single, o);
    ASSERT_FALSE(committee.is_null() || plain.is_null()) << "the same fixations: " << always.dump();
    if (committee_mcc == 0.0) {  // a committee that fits perfectly is not under the floor
      EXPECT_EQ(committee["training_mcc"], 1.0) << committee;
      continue;
    }
    ++compared;
    EXPECT_DOUBLE_EQ(committee_mcc, committee["training_mcc"].get<double>()) << "the default committee's";
    EXPECT_EQ(o["evaluations"], committee["evaluations"].get<int>() + plain["evaluations"].get<int>())
        << "both searches count: " << o;
    const double one_genome = std::abs(plain["training_mcc"].get<double>());
    EXPECT_DOUBLE_EQ(o["one_genome_mcc"].get<double>(), one_genome) << o;
    const bool better = one_genome > committee_mcc + 0.05;
    EXPECT_EQ(o["members"], better && (committee_mcc >= 0.5 || one_genome >= 0.9) ? 1 : 5)
        << "the clearly better fit: " << o;
    if (better && committee_mcc < 0.7 && one_genome < 0.9) {
      // At the default --min-mcc the committee fails, and the genome is not good enough to replace it.
      const int index = o["attempt"].get<int>() - 1;
      ASSERT_LT(index, static_cast<int>(strict["attempts"].size())) << strict.dump();
      const auto& attempt = strict["attempts"][static_cast<std::size_t>(index)];
      EXPECT_FALSE(attempt["learned"].get<bool>()) << attempt;
      EXPECT_NE(attempt["reason"].get<std::string>().find(
                    cv::format("one genome fits it %.3f, under the 0.90", one_genome)),
                std::string::npos)
          << attempt;
      ++weak_refused;
    }
    if (o["members"] == 5) continue;
    ++replaced;
    const auto mine = cgpip::read_json_file(dir.path() / "always" / o["genome"].get<std::string>(), "genome");
    const auto one =
        cgpip::read_json_file(dir.path() / "single" / plain["genome"].get<std::string>(), "genome");
    EXPECT_EQ(mine["nodes"], one["nodes"]) << "the plain run's genome";
    EXPECT_EQ(mine["threshold"], one["threshold"]);
  }
  EXPECT_GE(compared, 1) << always.dump();
  EXPECT_GE(replaced, 1) << always.dump();
  EXPECT_GE(weak_refused, 1) << always.dump();
}

TEST(IcvAutolearn, AnEmptySceneLearnsNothingAndSaysWhy) {
  TempDir dir;
  for (const char* eye : {"left", "right"}) {
    fs::create_directories(dir.path() / eye);
    cv::imwrite((dir.path() / eye / "000.png").string(),
                cv::Mat(240, 320, CV_8UC3, cv::Scalar(120, 120, 120)));
  }
  const auto r = run_tool("icv-autolearn",
                          "--left dir:" + q(dir / "left") + " --right dir:" + q(dir / "right") +
                              " --objects 2 --max-evals 200 --out " + q(dir / "learned") + " --json --quiet",
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_TRUE(summary["objects"].empty()) << r.out;
  EXPECT_FALSE(summary["stopped"].get<std::string>().empty());
  for (const auto& a : summary["attempts"]) EXPECT_FALSE(a["learned"].get<bool>());
}

TEST(IcvAutolearn, BadInputIsOneLineAndExitStatus2WithNothingWritten) {
  TempDir dir;
  simulate(dir, 1);
  fs::create_directories(dir / "small");
  cv::imwrite(dir / "small/000.png", cv::Mat(120, 160, CV_8UC3, cv::Scalar(10, 200, 30)));
  fs::create_directories(dir / "same");
  cv::imwrite(dir / "same/000.png", cv::Mat(240, 320, CV_8UC3, cv::Scalar(10, 200, 30)));
  fs::create_directories(dir / "full");
  std::ofstream(dir / "full/x.txt") << "x";
  const std::string sim =
      "--left datadumper:" + q(dir / "sim/left") + " --right datadumper:" + q(dir / "sim/right");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--left dir:" + q(dir / "small") + " --right dir:" + q(dir / "same") + " --out " + q(dir / "o"),
       "one size"},
      {sim + " --out " + q(dir / "full"), "not an empty folder"},
      {sim + " --out " + q(dir / "o") + " --frames 0,5", "--frames 5"},
      {sim + " --out " + q(dir / "o") + " --objects 0", "--objects"},
      {sim + " --out " + q(dir / "o") + " --segmentation regions", "--segmentation"},
      {sim + " --out " + q(dir / "o") + " --max-overlap 1.5", "--max-overlap"},
      {sim + " --out " + q(dir / "o") + " --pooling average", "--pooling"},
      {sim + " --out " + q(dir / "o") + " --shape some", "--shape"},
      {sim + " --out " + q(dir / "o") + " --committee-floor 2", "--committee-floor"},
      {sim + " --out " + q(dir / "o") + " --oversized-negatives maybe", "--oversized-negatives"},
      {"--left datadumper:" + q(dir / "nosuch") + " --right datadumper:" + q(dir / "sim/right") + " --out " +
           q(dir / "o"),
       "nosuch"},
      {sim + " --out " + q(dir / "o") + " --encoders datadumper:" + q(dir / "sim/head"), "--calibration"},
      // The torso's recording given as the head's: 3 values a reading, not 6.
      {sim + " --out " + q(dir / "o") + " --encoders datadumper:" + q(dir / "sim/torso") + " --calibration " +
           q(dir / "sim/icubEyes.ini"),
       "head recording has 3 values"},
  };
  for (const auto& [args, expected] : cases) {
    const auto r = run_tool("icv-autolearn", args + " --max-evals 100 --quiet", dir);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir / "o")) << args;
  }
}

}  // namespace
