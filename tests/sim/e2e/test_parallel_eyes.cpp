// Issue 17: icv-learn-loc on icv-sim teacher recordings whose encoders say the eyes are parallel
// (vergence held at 0): every method gives every row a position, and the hybrid is no worse than
// the better of the geometry and its learner alone; predict says where each position came from.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_support.hpp"
#include "tool_runner.hpp"

namespace {

using icv_test::run_tool;
using icv_test::TempDir;
using nlohmann::json;

std::string q(const std::string& s) { return "'" + s + "'"; }

const std::string kInputs =
    " --inputs img1_cx_px,img1_cy_px,img2_cx_px,img2_cy_px,head0_neck_pitch_deg,head1_neck_roll_deg,"
    "head2_neck_yaw_deg,head3_eyes_tilt_deg,head4_eyes_version_deg,torso0_yaw_deg,torso1_roll_deg,"
    "torso2_pitch_deg";
const char* kAxes[] = {"target_x_mm", "target_y_mm", "target_z_mm", "3d"};

// Teacher rows of datasets/sim/scenes/teacher.json with `flags` (the vergence), then a grouped
// 4-fold comparison of geometric, krr and hybrid+krr on them (JSON).
json compare_on_teacher_rows(const TempDir& dir, const std::string& flags) {
  const std::string scene = std::string(ICV_SOURCE_DIR) + "/datasets/sim/scenes/teacher.json";
  auto r =
      run_tool("icv-sim",
               "--scene " + q(scene) + " --frames 320 --seed 3 --poses-per-target 8 --teacher-noise 0.5 " +
                   "--distance 0.45,1.0 --quiet --out " + q(dir / "rec") + " --teacher " +
                   q(dir / "rows.csv") + " " + flags,
               dir);
  EXPECT_EQ(r.status, 0) << r.err;
  r = run_tool("icv-learn-loc",
               "compare --cv 4 --json --methods geometric,krr,hybrid+krr --data " + q(dir / "rows.csv") +
                   kInputs +
                   " --targets target_x_mm,target_y_mm,target_z_mm --group target_id --calibration " +
                   q(dir / "rec/icubEyes.ini") + " --image-size 320x240 --head-version 2",
               dir);
  EXPECT_EQ(r.status, 0) << r.err;
  return r.status == 0 ? json::parse(r.out) : json::object();
}

// `slack`: the share by which the hybrid may exceed the better of the two (where the geometry is
// exact, both sit at the noise floor and its residual learner has nothing to learn).
void expect_full_coverage_and_no_worse_hybrid(const json& j, double slack = 0.0) {
  ASSERT_TRUE(j.contains("methods")) << j.dump();
  for (const char* m : {"geometric", "krr", "hybrid+krr"}) {
    const json& r = j["methods"][m];
    EXPECT_EQ(r["missing"], 0) << m;
    EXPECT_EQ(r["rows"], 320) << m;
    EXPECT_DOUBLE_EQ(r["coverage"].get<double>(), 1.0) << m;
  }
  for (const char* axis : kAxes) {
    const auto mean = [&](const char* m) { return j["methods"][m]["abs_error"][axis]["mean"].get<double>(); };
    EXPECT_LE(mean("hybrid+krr"), (1.0 + slack) * std::min(mean("geometric"), mean("krr")))
        << axis << ": " << j["methods"].dump();
  }
}

}  // namespace

// Parallel eyes, encoders exact: the rays meet (the ball is at 0.45-1 m), every row is triangulated,
// and the geometry is at the noise floor (the hybrid within 2% of it).
TEST(IcvSimParallelEyes, EveryMethodCoversEveryRowAtVergenceZero) {
  TempDir dir;
  const json j = compare_on_teacher_rows(dir, "--vergence 0");
  expect_full_coverage_and_no_worse_hybrid(j, 0.02);
  EXPECT_LT(j["methods"]["geometric"]["abs_error"]["3d"]["mean"].get<double>(), 20.0) << j.dump();
  EXPECT_EQ(j["methods"]["hybrid+krr"]["sources"].value("hybrid", 0), 320) << j.dump();
}

// The encoders read parallel eyes while the eyes converge by 5 degrees (the Leitner data's case):
// the rays of the rows beyond about 0.8 m diverge. They are clamped (geometric) or get the learned
// fallback (hybrid), and still every row has a position.
TEST(IcvSimParallelEyes, RowsWhoseRaysDivergeStillGetAPosition) {
  TempDir dir;
  const json j = compare_on_teacher_rows(dir, "--vergence 5 --vergence-offset -5");
  expect_full_coverage_and_no_worse_hybrid(j);
  const json& hybrid = j["methods"]["hybrid+krr"]["sources"];
  const int clamped = j["methods"]["geometric"]["sources"].value("clamped", 0);
  EXPECT_GT(clamped, 320 / 10) << "the test needs rows whose rays do not meet: " << j.dump();
  EXPECT_EQ(hybrid.value("learned", 0), clamped);
  EXPECT_EQ(hybrid.value("hybrid", 0) + hybrid.value("learned", 0), 320);

  // A trained model's predictions: every row a position, and a source column saying which.
  auto r = run_tool("icv-learn-loc",
                    "train --method hybrid+krr --data " + q(dir / "rows.csv") + kInputs +
                        " --targets target_x_mm,target_y_mm,target_z_mm --group target_id --calibration " +
                        q(dir / "rec/icubEyes.ini") + " --image-size 320x240 --head-version 2 --out " +
                        q(dir / "model.json"),
                    dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("learned fallback"), std::string::npos) << r.err;
  r = run_tool("icv-learn-loc",
               "predict --model " + q(dir / "model.json") + " --data " + q(dir / "rows.csv") + " --out " +
                   q(dir / "pred.csv"),
               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  std::istringstream csv(icv_test::slurp(dir / "pred.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "target_x_mm,target_y_mm,target_z_mm,source");
  std::map<std::string, int> sources;
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    ++sources[line.substr(line.rfind(',') + 1)];
    EXPECT_EQ(line.find("nan"), std::string::npos) << line;
  }
  EXPECT_EQ(rows, 320);
  EXPECT_GT(sources["learned"], 0);
  EXPECT_GT(sources["hybrid"], 0);
  EXPECT_EQ(sources["learned"] + sources["hybrid"], 320);
}
