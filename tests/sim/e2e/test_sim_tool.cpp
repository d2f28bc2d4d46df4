// icv-sim end to end: icv-run finds the red ball of a simulated recording with a colour filter and
// localises it within 2 cm of truth.jsonl (and a vergence encoder offset moves it by centimetres);
// teacher rows train icv-learn-loc as they are; the same seed gives the same bytes on 1 and 2
// threads; bad input is one line, exit status 2 and nothing written.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "tool_runner.hpp"

namespace {

namespace fs = std::filesystem;
using icv_test::run_tool;
using icv_test::TempDir;
using nlohmann::json;

std::string q(const std::string& s) { return "'" + s + "'"; }

std::vector<json> json_lines(const std::string& text) {
  std::vector<json> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(json::parse(line));
  return lines;
}

// A plain red ball among a blue box and a green can, on a grey table, under a light that changes
// in brightness and colour; the head looks about the table.
const char* kScene = R"({
  "table": {"colour": [150, 150, 150], "accent": [120, 120, 120], "texture": "checker", "texture_period": 0.05},
  "light": {"keys": [{"t": 0, "intensity": 1.0, "kelvin": 6500}, {"t": 0.2, "intensity": 0.8, "kelvin": 4500},
                     {"t": 0.4, "intensity": 1.2, "kelvin": 7500}]},
  "objects": [
    {"name": "red_ball", "kind": "ball", "radius": 0.03, "position": [-0.42, 0.02], "colour": [210, 30, 30]},
    {"name": "blue_box", "kind": "box", "size": [0.05, 0.07, 0.09], "position": [-0.38, -0.12], "yaw_deg": 25,
     "colour": [35, 60, 200], "texture": "stripes", "accent": [90, 110, 230]},
    {"name": "green_can", "kind": "cylinder", "radius": 0.03, "height": 0.1, "position": [-0.5, 0.14],
     "colour": [40, 170, 50]}
  ],
  "motion": {"head": [[-32, -22], [-2, 2], [-6, 6], [-12, -4], [-4, 4], [8, 16]],
             "torso": [[-4, 4], [-2, 2], [0, 8]]}
})";

// Red minus the larger of green and blue, above 60.
const char* kRedBallCpp = R"(#include <icv/icimage.hpp>

struct RedBall : icv::icFilter {
  icv::icImage runFilter() override {
    return InputImages[Red].sub(InputImages[Green].max(InputImages[Blue])).threshold(60.0f);
  }
};
)";

struct Localised {
  int frames = 0;
  std::vector<double> errors;            // metres, frames where the ball is whole in both eyes
  std::vector<int> scored;               // the frames of `errors`
  std::vector<double> speeds;            // deg/s, the fastest joint's, of those frames
  std::vector<std::string> reasons;      // of the whole-ball frames without a position
  std::vector<double> centroid_offsets;  // px, the filter's blob vs the exact mask
};

// Simulates `frames` frames with `extra` flags, runs icv-run --localiser geometric on them, and
// compares with truth.jsonl.
Localised simulate_and_localise(const TempDir& dir, const std::string& name, const std::string& extra,
                                int frames, const std::string& run_extra = "",
                                const std::string& scene = kScene) {
  std::ofstream(dir / "scene.json") << scene;
  std::ofstream(dir / "RedBall.cpp") << kRedBallCpp;
  const std::string rec = dir / name;
  auto r = run_tool("icv-sim",
                    "--scene " + q(dir / "scene.json") + " --frames " + std::to_string(frames) +
                        " --seed 4 --out " + q(rec) + " " + extra + " --quiet",
                    dir);
  EXPECT_EQ(r.status, 0) << r.err;
  r = run_tool("icv-run",
               "--filter ball=" + q(dir / "RedBall.cpp") + " --cache " + q(dir / "cache") +
                   " --left datadumper:" + q(rec + "/left") + " --right datadumper:" + q(rec + "/right") +
                   " --localiser geometric --head-version 2 --calibration " + q(rec + "/icubEyes.ini") +
                   " --encoders datadumper:" + q(rec + "/head") + ",datadumper:" + q(rec + "/torso") +
                   " --detections - --quiet " + run_extra,
               dir);
  EXPECT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(r.out);
  std::vector<json> truth;
  std::ifstream in(rec + "/truth.jsonl");
  for (std::string line; std::getline(in, line);) truth.push_back(json::parse(line));
  EXPECT_EQ(lines.size(), truth.size());
  Localised out;
  out.frames = static_cast<int>(lines.size());
  for (std::size_t f = 0; f < lines.size() && f < truth.size(); ++f) {
    const json& ball = truth[f]["objects"][0];
    EXPECT_EQ(ball["name"], "red_ball");
    const json& loc = lines[f]["localisation"]["ball"];
    const bool whole =
        ball["left"]["visible_px"].get<int>() > 100 && ball["right"]["visible_px"].get<int>() > 100 &&
        !ball["left"]["truncated"].get<bool>() && !ball["right"]["truncated"].get<bool>() &&
        ball["left"]["occluded"].get<double>() == 0 && ball["right"]["occluded"].get<double>() == 0;
    if (!whole) continue;
    if (!loc.contains("x")) {
      out.reasons.push_back(loc.value("reason", ""));
      continue;
    }
    if (loc.contains("joint_speed_dps")) out.speeds.push_back(loc["joint_speed_dps"].get<double>());
    const double dx = loc["x"].get<double>() - ball["centre"][0].get<double>();
    const double dy = loc["y"].get<double>() - ball["centre"][1].get<double>();
    const double dz = loc["z"].get<double>() - ball["centre"][2].get<double>();
    out.errors.push_back(std::sqrt(dx * dx + dy * dy + dz * dz));
    out.scored.push_back(static_cast<int>(f));
    for (int e = 0; e < 2; ++e) {
      const char* eye = e == 0 ? "left" : "right";
      const auto& px = loc[e == 0 ? "left_px" : "right_px"];
      out.centroid_offsets.push_back(
          std::hypot(px[0].get<double>() - ball[eye]["centroid"][0].get<double>(),
                     px[1].get<double>() - ball[eye]["centroid"][1].get<double>()));
    }
  }
  return out;
}

TEST(IcvSimTool, IcvRunLocalisesTheSimulatedBallWithin2cmOfTheTruth) {
  TempDir dir;
  const Localised l = simulate_and_localise(dir, "rec", "--pixel-noise 2", 12);
  EXPECT_EQ(l.frames, 12);
  EXPECT_TRUE(l.reasons.empty()) << l.reasons.front();
  ASSERT_GE(l.errors.size(), 6u) << "the ball is in view in most frames";
  for (double e : l.errors) EXPECT_LT(e, 0.01);  // the brief asks for 2 cm; it is about 2 mm
  for (double o : l.centroid_offsets) EXPECT_LT(o, 0.5) << "the colour filter finds the exact mask's blob";
}

TEST(IcvSimTool, AVergenceEncoderOffsetMovesThePositionByCentimetres) {
  TempDir dir;
  const Localised l = simulate_and_localise(dir, "rec", "--vergence-offset 1.5", 12);
  ASSERT_GE(l.errors.size(), 6u);
  double mean = 0;
  for (double e : l.errors) mean += e / static_cast<double>(l.errors.size());
  // About 3 cm a degree at 35 cm, more at the ball's 45-55 cm (icub-facts.md).
  EXPECT_GT(mean, 0.03);
  EXPECT_LT(mean, 0.15);
}

double mean_of(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

// The scene of kScene, its head sweeping from one pose to the next over 12 frames (0.4 s): the
// joints move linearly (datasets/sim/scenes/sweep.json, which docs/benchmarks.md's figures use).
std::string sweeping_scene() {
  return icv_test::slurp(icv_test::source_dir() / "datasets/sim/scenes/sweep.json");
}

// Encoders at 20 Hz between 30 Hz frames while the head moves: the nearest reading is up to 25 ms
// off the frame; interpolating between the readings either side gives the frame's pose.
TEST(IcvSimTool, EncodersBetweenFramesAreInterpolatedToTheFramesTime) {
  TempDir dir;
  const std::string smooth = sweeping_scene();
  const Localised linear = simulate_and_localise(dir, "rec", "--encoder-rate 20", 12, "", smooth);
  const Localised nearest =
      simulate_and_localise(dir, "rec2", "--encoder-rate 20", 12, "--encoder-sync nearest", smooth);
  ASSERT_GE(linear.errors.size(), 6u);
  ASSERT_EQ(linear.scored, nearest.scored);
  EXPECT_TRUE(linear.reasons.empty() && nearest.reasons.empty());
  // Frame 0 has readings on one side only (the first is 25 ms after it, the second beyond the
  // 50 ms tolerance): both take that reading. Every other frame lies between two readings.
  std::vector<double> between_linear, between_nearest;
  for (std::size_t i = 0; i < linear.errors.size(); ++i) {
    if (linear.scored[i] == 0) continue;
    between_linear.push_back(linear.errors[i]);
    between_nearest.push_back(nearest.errors[i]);
    EXPECT_LT(linear.errors[i], 0.005) << "frame " << linear.scored[i];
  }
  ASSERT_GE(between_linear.size(), 6u);
  EXPECT_LT(mean_of(between_linear) * 2, mean_of(between_nearest)) << "nearest: the pose of another instant";
  // Every position says how fast the joints turn, but frame 0's (one reading within the tolerance).
  EXPECT_GE(linear.speeds.size(), between_linear.size());
  for (double s : linear.speeds) EXPECT_GT(s, 0.1) << "the head moves in every frame";

  // A joint-speed limit below the head's speed: no position, and the reason says why.
  const Localised gated =
      simulate_and_localise(dir, "rec3", "--encoder-rate 20", 12, "--max-joint-speed 0.05", smooth);
  EXPECT_TRUE(gated.errors.empty());
  ASSERT_EQ(gated.reasons.size(), linear.errors.size());
  EXPECT_NE(gated.reasons.front().find("--max-joint-speed"), std::string::npos) << gated.reasons.front();
}

// Images stamped 30 ms after the instant they show (exposure, readout): looked up at the stamp,
// the joints are those of 30 ms later; --camera-latency looks them up at the image's instant.
TEST(IcvSimTool, ACameraLatencyIsTakenOffTheFrameStampBeforeTheJointsAreLookedUp) {
  TempDir dir;
  const std::string smooth = sweeping_scene();
  const std::string sim = "--encoder-rate 100 --camera-latency 0.03";
  const Localised late = simulate_and_localise(dir, "rec", sim, 12, "", smooth);
  const Localised compensated = simulate_and_localise(dir, "rec2", sim, 12, "--camera-latency 0.03", smooth);
  ASSERT_GE(compensated.errors.size(), 6u);
  ASSERT_EQ(late.scored, compensated.scored);
  std::vector<double> late_between, compensated_between;  // frame 0: no reading before its instant
  for (std::size_t i = 0; i < late.errors.size(); ++i) {
    if (late.scored[i] == 0) continue;
    late_between.push_back(late.errors[i]);
    compensated_between.push_back(compensated.errors[i]);
    EXPECT_LT(compensated.errors[i], 0.005) << "frame " << compensated.scored[i];
  }
  EXPECT_GT(mean_of(late_between), 4 * mean_of(compensated_between));
}

TEST(IcvSimTool, TeacherRowsTrainIcvLearnLocAsTheyAre) {
  TempDir dir;
  auto r = run_tool("icv-sim",
                    "--objects 3 --frames 120 --seed 2 --out " + q(dir / "rec") + " --teacher " +
                        q(dir / "rows.csv") + " --poses-per-target 6 --teacher-noise 0.5 --json",
                    dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const json summary = json::parse(r.out);
  EXPECT_EQ(summary["teacher"]["rows"], 120);
  EXPECT_EQ(summary["frames"], 120);
  const std::string common =
      " --data " + q(dir / "rows.csv") +
      " --targets target_x_mm,target_y_mm,target_z_mm --group target_id --calibration " +
      q(dir / "rec/icubEyes.ini") + " --image-size 320x240 --head-version 2";
  r = run_tool("icv-learn-loc", "train --method geometric --cv 4 --json" + common, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const json cv = json::parse(r.out);
  const json& geometric = cv["methods"]["geometric"];
  EXPECT_EQ(geometric["rows"], 120);
  EXPECT_LT(geometric["abs_error"]["3d"]["mean"].get<double>(), 20.0) << cv.dump();
  // A network on the same rows, trained and applied: one prediction a row.
  const std::string inputs =
      " --inputs img1_cx_px,img1_cy_px,img2_cx_px,img2_cy_px,head0_neck_pitch_deg,head3_eyes_tilt_deg,"
      "head4_eyes_version_deg,head5_eyes_vergence_deg,torso0_yaw_deg,torso1_roll_deg,torso2_pitch_deg";
  r = run_tool(
      "icv-learn-loc",
      "train --method hybrid --epochs 60 --hidden 8 --out " + q(dir / "model.json") + inputs + common, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_tool("icv-learn-loc",
               "predict --model " + q(dir / "model.json") + " --data " + q(dir / "rows.csv") + " --out " +
                   q(dir / "pred.csv"),
               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(icv_test::count_lines(icv_test::slurp(dir / "pred.csv")), 121);
}

TEST(IcvSimTool, TheSameSeedGivesTheSameBytesOnOneAndTwoThreads) {
  TempDir dir;
  for (const char* threads : {"1", "2"}) {
    const auto r = run_tool("icv-sim",
                            std::string("--objects 4 --frames 5 --seed 9 --pixel-noise 3 --antialias 2 "
                                        "--encoder-noise 0.2 --threads ") +
                                threads + " --out " + q(dir / (std::string("t") + threads)) + " --quiet",
                            dir);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  std::map<std::string, std::string> one, two;
  for (const auto& [name, files] : {std::pair{"t1", &one}, std::pair{"t2", &two}}) {
    const fs::path root = dir / name;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
      if (e.is_regular_file()) (*files)[fs::relative(e.path(), root).string()] = icv_test::slurp(e.path());
    }
  }
  EXPECT_EQ(one.size(), 5u * 2 + 4u * 2 * 5 + 8 + 3);  // frames, masks, info/data logs, truth/ini/scene
  EXPECT_TRUE(one == two);
}

TEST(IcvSimTool, BadInputIsOneLineExitStatus2AndNothingWritten) {
  TempDir dir;
  std::ofstream(dir / "broken.json") << "{\"objects\": [";
  std::ofstream(dir / "pyramid.json")
      << R"({"objects": [{"name": "p", "kind": "pyramid", "radius": 0.1, "position": [0, 0]}]})";
  std::ofstream(dir / "ok.json")
      << R"({"objects": [{"name": "b", "kind": "ball", "radius": 0.03, "position": [-0.4, 0]}]})";
  std::ofstream(dir / "nocams.ini") << "[SOMETHING]\nw 320\n";
  fs::create_directories(dir / "full");
  std::ofstream(dir.path() / "full" / "x") << "x";
  const std::string out = " --out " + q(dir / "out");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--scene " + q(dir / "broken.json") + out, "broken.json"},
      {"--scene " + q(dir / "pyramid.json") + out, "unknown kind 'pyramid'"},
      {"--scene " + q(dir / "nosuch.json") + out, "--scene"},
      {"--scene " + q(dir / "ok.json") + " --objects 3" + out, "give one of them"},
      {"--objects 0" + out, "--objects"},
      {"--objects 13" + out, "--objects"},
      {"--frames 0" + out, "--frames"},
      {"--frames 100001" + out, "--frames"},
      {"--objects 2 --out " + q(dir / "full"), "is not empty"},
      {"--objects 2 --out " + q(dir / "nosuch/out"), "no such folder"},
      {"--objects 2 --image-size 10x10" + out, "--image-size"},
      {"--objects 2 --head-offsets 1,2" + out, "--head-offsets: expected 6"},
      {"--objects 2 --torso-offsets 1,x,3" + out, "'x' is not a number"},
      {"--objects 2 --teacher-noise 1" + out, "need --teacher"},
      {"--objects 2 --teacher " + q(dir / "nosuch/rows.csv") + out, "--teacher"},
      {"--objects 2 --teacher " + q(dir / "rows.csv") + " --teacher-object nobody" + out,
       "no object 'nobody'"},
      {"--objects 2 --teacher " + q(dir / "rows.csv") + " --distance 0.6,0.4" + out, "--distance"},
      {"--objects 2 --calibration " + q(dir / "nocams.ini") + out, "nocams.ini"},
      {"--objects 2 --head-version 3" + out, "--head-version"},
      {"--objects 2 --antialias 5" + out, "--antialias"},
      {"--objects 2 --encoder-rate 0" + out, "--encoder-rate"},
      {"--objects 2 --camera-latency -0.1" + out, "--camera-latency"},
      {"--objects 2 --vergence 51" + out, "--vergence"},
      {"--scene " + q(std::string(ICV_SOURCE_DIR) + "/datasets/sim/scenes/autolearn-table.json") +
           " --vergence 0" + out,
       "--vergence: only for a random motion"},
      {"--objects 2 --teacher " + q(dir / "rows.csv") + " --encoder-rate 100" + out, "not in teacher mode"},
      {"--objects 2", "--out"},
  };
  for (const auto& [args, expected] : cases) {
    const auto r = run_tool("icv-sim", args, dir);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(icv_test::count_lines(r.err), 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir / "out")) << args;
    EXPECT_FALSE(fs::exists(dir / "rows.csv")) << args;
  }
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir.path())) names.push_back(e.path().filename().string());
  for (const auto& n : names)
    EXPECT_EQ(n.find(".icv-sim-"), std::string::npos) << "a temporary folder was left: " << n;
  EXPECT_EQ(run_tool("icv-sim", "--help", dir).status, 0);
  const auto v = run_tool("icv-sim", "--version", dir);
  EXPECT_EQ(v.status, 0);
  EXPECT_NE(v.out.find("icv-sim"), std::string::npos);
}

}  // namespace
