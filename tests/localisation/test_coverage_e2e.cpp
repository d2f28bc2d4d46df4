// Issue 17 on the real iCub rows of icub-localisation-leitner (vergence encoder at 0 throughout):
// every method gives every row a position, with and without the refined geometry, and the hybrid
// is no worse than the better of the geometry and its learner alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tool_runner.hpp"

namespace {

const char* kCalibration =
    "icub-localisation-leitner/calibration/robots-configuration/2013-03-05_iCubLugano01__conf__icubEyes.ini";
const std::string kInputs =
    "img1_cx_px,img1_cy_px,img2_cx_px,img2_cy_px,head0_neck_pitch_deg,head3_eyes_tilt_deg,"
    "head4_eyes_version_deg,torso0_yaw_deg,torso1_roll_deg,torso2_pitch_deg";
const char* kAxes[] = {"katana_x_mm", "katana_y_mm", "katana_z_mm", "3d"};

std::string q(const std::string& s) { return "'" + s + "'"; }

std::string common(const std::string& data, const std::string& calibration) {
  return " --data " + q(data) + " --inputs " + kInputs +
         " --targets katana_x_mm,katana_y_mm,katana_z_mm --group derived_katana_point_id --calibration " +
         q(calibration);
}

void expect_every_row_covered(const nlohmann::json& j, const std::vector<std::string>& methods) {
  for (const auto& m : methods) {
    const auto& r = j["methods"][m];
    EXPECT_EQ(r["missing"], 0) << m;
    EXPECT_EQ(r["rows"], j["rows"]) << m;
    EXPECT_DOUBLE_EQ(r["coverage"].get<double>(), 1.0) << m;
    EXPECT_EQ(r["sources"].value("none", 0), 0) << m;
  }
}

}  // namespace

// With --refine (the geometry the docs recommend), on the three sets with 3D targets.
TEST(LearnLocCoverage, EveryRealRowHasAPositionAndTheHybridIsNoWorse) {
  ICV_REQUIRE_DATASET(calibration, kCalibration);
  for (const char* set : {"reddot3d_all", "reddot3d_all_b", "reddot3d_dec6"}) {
    ICV_REQUIRE_DATASET(data, std::string("icub-localisation-leitner/clean/") + set + ".csv");
    icv_test::TempDir dir;
    const auto r = icv_test::run_tool(
        "icv-learn-loc",
        "compare --cv 5 --json --refine --methods geometric,krr,hybrid+krr" + common(data, calibration), dir);
    ASSERT_EQ(r.status, 0) << set << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    expect_every_row_covered(j, {"geometric", "krr", "hybrid+krr"});
    for (const char* axis : kAxes) {
      const auto mean = [&](const char* m) {
        return j["methods"][m]["abs_error"][axis]["mean"].get<double>();
      };
      EXPECT_LE(mean("hybrid+krr"), std::min(mean("geometric"), mean("krr")))
          << set << " " << axis << ": " << j["methods"].dump();
    }
  }
}

// As calibrated, the rays of almost every row diverge (the eyes converged while the encoder read
// 0): too few meet to fit the geometry, and the hybrid is its learner alone, for every row.
TEST(LearnLocCoverage, DivergingRaysOfTheRealRowsGetTheFallback) {
  ICV_REQUIRE_DATASET(calibration, kCalibration);
  ICV_REQUIRE_DATASET(data, "icub-localisation-leitner/clean/reddot3d_all.csv");
  icv_test::TempDir dir;
  auto r = icv_test::run_tool(
      "icv-learn-loc", "compare --cv 5 --json --methods krr,hybrid+krr" + common(data, calibration), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  expect_every_row_covered(j, {"krr", "hybrid+krr"});
  EXPECT_EQ(j["methods"]["hybrid+krr"]["sources"].value("learned", 0), 756) << j.dump();
  // The fallback is the kernel ridge on the same rows, with the same options: the same figures.
  EXPECT_EQ(j["methods"]["hybrid+krr"]["abs_error"], j["methods"]["krr"]["abs_error"]);

  // The plain geometry alone cannot fit its frame to 10 rows: one line, exit 2.
  r = icv_test::run_tool("icv-learn-loc", "train --method geometric --cv 5" + common(data, calibration), dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("fewer than 3 rows meet"), std::string::npos) << r.err;

  const std::string model = dir / "model.json", pred = dir / "pred.csv";
  r = icv_test::run_tool("icv-learn-loc",
                         "train --method hybrid+krr --out " + q(model) + common(data, calibration), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("learned fallback alone"), std::string::npos) << r.err;
  r = icv_test::run_tool("icv-learn-loc",
                         "predict --model " + q(model) + " --data " + q(data) + " --out " + q(pred), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "") << "no row without a position";
  std::istringstream csv(icv_test::slurp(pred));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "katana_x_mm,katana_y_mm,katana_z_mm,source");
  std::map<std::string, int> count;
  while (std::getline(csv, line)) {
    ++count[line.substr(line.rfind(',') + 1)];
    EXPECT_EQ(line.find("nan"), std::string::npos) << line;
  }
  EXPECT_EQ(count["learned"], 756);
}
