// icv-learn-loc end to end on the real iCub rows of reddot3d_all.csv: train/predict round trip,
// grouped cross-validation with bounded errors, and the bad-input exits.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "icv/base/files.hpp"
#include "icv/localisation/csv.hpp"
#include "tool_runner.hpp"

namespace loc = icv::localisation;

namespace {

const char* kSet = "icub-localisation-leitner/clean/reddot3d_all.csv";
const char* kCalibration =
    "icub-localisation-leitner/calibration/robots-configuration/2013-03-05_iCubLugano01__conf__icubEyes.ini";
const std::string kInputs =
    "img1_cx_px,img1_cy_px,img2_cx_px,img2_cy_px,head0_neck_pitch_deg,head3_eyes_tilt_deg,"
    "head4_eyes_version_deg,torso0_yaw_deg,torso1_roll_deg,torso2_pitch_deg";
const std::string kTargets = "katana_x_mm,katana_y_mm,katana_z_mm";

std::string q(const std::string& s) { return "'" + s + "'"; }

// predict's output: the targets (a Table), then the `source` column of each row (into `sources`).
loc::Table read_predictions(const std::string& file, std::vector<std::string>* sources = nullptr) {
  std::istringstream lines(icv_test::slurp(file));
  std::string numbers, line;
  for (int i = 0; std::getline(lines, line); ++i) {
    const auto comma = line.rfind(',');
    if (i == 0) {
      EXPECT_EQ(line.substr(comma + 1), "source");
    } else if (sources) {
      sources->push_back(line.substr(comma + 1));
    }
    numbers += line.substr(0, comma) + "\n";
  }
  return loc::parse_csv(numbers, file);
}

}  // namespace

TEST(LearnLocTool, TrainPredictRoundTrip) {
  ICV_REQUIRE_DATASET(data, kSet);
  icv_test::TempDir dir;
  const std::string model = dir / "model.json", pred = dir / "pred.csv";
  auto r = icv_test::run_tool("icv-learn-loc",
                              "train --data " + q(data.string()) + " --inputs " + kInputs + " --targets " +
                                  kTargets + " --group derived_katana_point_id --epochs 300 --seed 2 --out " +
                                  q(model),
                              dir);
  ASSERT_EQ(r.status, 0) << r.err;
  r = icv_test::run_tool("icv-learn-loc",
                         "predict --model " + q(model) + " --data " + q(data.string()) + " --out " + q(pred),
                         dir);
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<std::string> sources;
  const loc::Table p = read_predictions(pred, &sources), truth = loc::read_csv(data);
  EXPECT_EQ(p.names, loc::split_names(kTargets, "t"));
  EXPECT_EQ(sources, std::vector<std::string>(sources.size(), "learned")) << "a network's positions";
  ASSERT_EQ(p.rows(), truth.rows());
  // In-sample: the network has seen these targets.
  const Eigen::MatrixXd err = (p.values - truth.select(p.names)).cwiseAbs();
  for (int c = 0; c < 3; ++c) EXPECT_LT(err.col(c).mean(), 60.0) << p.names[static_cast<std::size_t>(c)];
  // Same seed, same model.
  const std::string model2 = dir / "model2.json";
  r = icv_test::run_tool("icv-learn-loc",
                         "train --data " + q(data.string()) + " --inputs " + kInputs + " --targets " +
                             kTargets + " --group derived_katana_point_id --epochs 300 --seed 2 --out " +
                             q(model2),
                         dir);
  ASSERT_EQ(r.status, 0) << r.err;
  auto a = nlohmann::json::parse(icv_test::slurp(model)), b = nlohmann::json::parse(icv_test::slurp(model2));
  EXPECT_EQ(a["networks"], b["networks"]);
}

TEST(LearnLocTool, GroupedCrossValidationOfEveryMethod) {
  ICV_REQUIRE_DATASET(data, kSet);
  ICV_REQUIRE_DATASET(calibration, kCalibration);
  icv_test::TempDir dir;
  const std::string predictions = dir / "oof.csv";
  const auto r = icv_test::run_tool(
      "icv-learn-loc",
      "compare --cv 5 --data " + q(data.string()) + " --inputs " + kInputs + " --targets " + kTargets +
          " --group derived_katana_point_id --refine" + " --epochs 300 --calibration " +
          q(calibration.string()) + " --json" + " --predictions " + q(predictions),
      dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["folds"], 5);
  EXPECT_EQ(j["rows"], 756);
  for (const char* m : {"geometric", "ann", "hybrid"}) {
    const auto& e = j["methods"][m]["abs_error"];
    for (const char* axis : {"katana_x_mm", "katana_y_mm", "katana_z_mm"}) {
      const double mean = e[axis]["mean"].get<double>();
      EXPECT_GT(mean, 5.0) << m << " " << axis;  // out of sample on real data: never near zero
      EXPECT_LT(mean, 100.0) << m << " " << axis;
      EXPECT_LE(e[axis]["median"].get<double>(), e[axis]["p90"].get<double>());
    }
    EXPECT_LT(e["3d"]["mean"].get<double>(), 150.0) << m;
  }
  EXPECT_LT(j["methods"]["hybrid"]["abs_error"]["3d"]["mean"].get<double>(),
            j["methods"]["geometric"]["abs_error"]["3d"]["mean"].get<double>());

  // The out-of-fold predictions: one row per data row, and the reported means follow from them.
  const loc::Table oof = loc::read_csv(predictions), truth = loc::read_csv(data);
  ASSERT_EQ(oof.rows(), truth.rows());
  ASSERT_EQ(oof.names.size(), 3u + 3u * 3u);
  EXPECT_EQ(oof.names[0], "row");
  EXPECT_EQ(oof.names[3], "geometric.katana_x_mm");
  const Eigen::MatrixXd targets = truth.select(loc::split_names(kTargets, "t"));
  const Eigen::VectorXd group = truth.select({"derived_katana_point_id"}).col(0);
  // One group number a target position, and all of a position's rows in one fold.
  std::map<double, std::pair<double, double>> group_of_id;  // id -> (group number, fold)
  for (Eigen::Index i = 0; i < oof.values.rows(); ++i) {
    ASSERT_EQ(oof.values(i, 0), static_cast<double>(i));
    const auto [it, fresh] = group_of_id.try_emplace(group(i), oof.values(i, 2), oof.values(i, 1));
    EXPECT_EQ(it->second, std::make_pair(oof.values(i, 2), oof.values(i, 1))) << "row " << i;
  }
  std::set<double> numbers;
  for (const auto& [id, g] : group_of_id) numbers.insert(g.first);
  EXPECT_EQ(numbers.size(), group_of_id.size()) << "distinct positions, distinct group numbers";
  for (std::size_t m = 0; m < 3; ++m) {
    const std::string method = oof.names[3 + 3 * m].substr(0, oof.names[3 + 3 * m].find('.'));
    for (int axis = 0; axis < 3; ++axis) {
      double sum = 0;
      int n = 0;
      for (Eigen::Index i = 0; i < oof.values.rows(); ++i) {
        const double p = oof.values(i, static_cast<Eigen::Index>(3 + 3 * m) + axis);
        if (!std::isfinite(p)) continue;
        sum += std::abs(p - targets(i, axis));
        ++n;
      }
      const std::string name = loc::split_names(kTargets, "t")[static_cast<std::size_t>(axis)];
      EXPECT_NEAR(sum / n, j["methods"][method]["abs_error"][name]["mean"].get<double>(), 1e-6)
          << method << " " << name;
    }
  }
}

namespace {

// icv-learn-loc ARGS exits 2 with one line on stderr that contains `needle`.
void expect_input_error(const icv_test::TempDir& dir, const std::string& args, const std::string& needle) {
  const auto r = icv_test::run_tool("icv-learn-loc", args, dir);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
  EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

}  // namespace

TEST(LearnLocTool, BadInputIsOneLineAndExitTwo) {
  icv_test::TempDir dir;
  const std::string rows = dir / "rows.csv";
  icv::write_file_atomically(rows, "a,b,t\n1,2,3\n4,nan,6\n7,8,9\n10,11,12\n");
  auto check = [&](const std::string& args, const std::string& needle) {
    expect_input_error(dir, args, needle);
  };
  const std::string out = " --out " + q(dir / "m.json");
  check("train --data " + q(rows) + " --inputs a,c --targets t" + out, "no column 'c'");
  check("train --data " + q(rows) + " --inputs a,b --targets t" + out,
        "line 3, column 'b': not a finite number");
  check("train --data " + q(dir / "none.csv") + " --inputs a --targets t" + out, "none.csv");
  check("train --data " + q(rows) + " --inputs a --targets t --method hybrid" + out, "--calibration");
  check("train --data " + q(rows) + " --inputs a --targets t --method magic" + out, "magic");
  check("train --data " + q(rows) + " --inputs a --targets t --hidden 4,x" + out, "--hidden");
  check("train --data " + q(rows) + " --inputs a --targets t --cv 5 --group t", "groups");
  check("predict --model " + q(rows) + " --data " + q(rows) + " --out " + q(dir / "p.csv"), "rows.csv");
  check("train --data " + q(rows) + " --targets t" + out, "--inputs");
  check("train --data " + q(rows) + " --inputs a --targets t --predictions " + q(dir / "p.csv") + out,
        "--predictions");
  check("compare --data " + q(rows) + " --inputs a --targets t --methods ann --predictions " +
            q(dir / "no/p.csv"),
        "--predictions");
  const auto help = icv_test::run_tool("icv-learn-loc", "--help", dir);
  EXPECT_EQ(help.status, 0);
  EXPECT_EQ(icv_test::run_tool("icv-learn-loc", "--version", dir).status, 0);
}

// The hybrid with a kernel ridge residual (hyper-parameters by inner grouped cross-validation):
// out of sample on the real rows it beats the refined geometry alone and the kernel ridge alone,
// and its model predicts the rows through `predict` as the cross-validation's models do.
TEST(LearnLocTool, HybridWithKernelRidgeResidual) {
  ICV_REQUIRE_DATASET(data, kSet);
  ICV_REQUIRE_DATASET(calibration, kCalibration);
  icv_test::TempDir dir;
  const std::string common = " --data " + q(data.string()) + " --inputs " + kInputs + " --targets " +
                             kTargets + " --group derived_katana_point_id --refine --calibration " +
                             q(calibration.string());
  auto r = icv_test::run_tool("icv-learn-loc",
                              "compare --cv 5 --methods geometric,krr,hybrid+krr --json" + common, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& m = j["methods"];
  for (const char* axis : {"katana_x_mm", "katana_y_mm", "katana_z_mm", "3d"}) {
    const double h = m["hybrid+krr"]["abs_error"][axis]["mean"].get<double>();
    EXPECT_GT(h, 5.0) << axis;
    EXPECT_LT(h, m["geometric"]["abs_error"][axis]["mean"].get<double>()) << axis;
    EXPECT_LT(h, m["krr"]["abs_error"][axis]["mean"].get<double>()) << axis;
  }
  const std::string model = dir / "model.json", pred = dir / "pred.csv";
  r = icv_test::run_tool("icv-learn-loc", "train --method hybrid --residual krr --out " + q(model) + common,
                         dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto mj = nlohmann::json::parse(icv_test::slurp(model));
  EXPECT_EQ(mj["residual"], "krr");
  EXPECT_FALSE(mj.contains("networks"));
  ASSERT_EQ(mj["kernel_ridge"]["choices"].size(), 3u);
  r = icv_test::run_tool("icv-learn-loc",
                         "predict --model " + q(model) + " --data " + q(data.string()) + " --out " + q(pred),
                         dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const loc::Table p = read_predictions(pred), truth = loc::read_csv(data);
  ASSERT_EQ(p.rows(), truth.rows());
  const Eigen::MatrixXd err = (p.values - truth.select(p.names)).cwiseAbs();
  // In sample: below the out-of-sample figures.
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(err.col(c).mean(),
              m["hybrid+krr"]["abs_error"][p.names[static_cast<std::size_t>(c)]]["mean"].get<double>());
  }
}

// The per-input-group length scales (--krr-kernel ard) are stored in the model, and `predict`
// uses them: in sample the hybrid is below the refined geometry alone on every axis.
TEST(LearnLocTool, ArdKernelRidgeModelPredicts) {
  ICV_REQUIRE_DATASET(data, kSet);
  ICV_REQUIRE_DATASET(calibration, kCalibration);
  icv_test::TempDir dir;
  const std::string common = " --data " + q(data.string()) + " --inputs " + kInputs + " --targets " +
                             kTargets + " --group derived_katana_point_id --refine --calibration " +
                             q(calibration.string());
  const std::string model = dir / "model.json", geo = dir / "geo.json";
  auto r = icv_test::run_tool(
      "icv-learn-loc",
      "train --method hybrid+krr --krr-kernel ard --krr-length-scales 0.5,1 --krr-ridges 0.03"
      " --krr-folds 3 --out " +
          q(model) + common,
      dir);
  ASSERT_EQ(r.status, 0) << r.err;
  r = icv_test::run_tool("icv-learn-loc", "train --method geometric --out " + q(geo) + common, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto mj = nlohmann::json::parse(icv_test::slurp(model));
  EXPECT_EQ(mj["kernel_ridge"]["kernel"], "rbf-ard");
  const auto inputs = mj["kernel_ridge"]["inputs"].get<std::size_t>();
  ASSERT_EQ(mj["kernel_ridge"]["choices"].size(), 3u);
  for (const auto& c : mj["kernel_ridge"]["choices"]) {
    ASSERT_EQ(c["length_scales"].size(), inputs);
    // The 4 blob centres (the first inputs) share one length scale.
    for (int i = 1; i < 4; ++i) EXPECT_EQ(c["length_scales"][i], c["length_scales"][0]);
  }
  auto mean_error = [&](const std::string& m) {
    const std::string pred = dir / "pred.csv";
    const auto p = icv_test::run_tool(
        "icv-learn-loc", "predict --model " + q(m) + " --data " + q(data.string()) + " --out " + q(pred),
        dir);
    EXPECT_EQ(p.status, 0) << p.err;
    const loc::Table t = read_predictions(pred), truth = loc::read_csv(data);
    return Eigen::VectorXd((t.values - truth.select(t.names)).cwiseAbs().colwise().mean().transpose());
  };
  const Eigen::VectorXd h = mean_error(model), g = mean_error(geo);
  for (int c = 0; c < 3; ++c) EXPECT_LT(h(c), g(c)) << c;
  EXPECT_LT(h.sum(), 0.85 * g.sum());
}

TEST(LearnLocTool, BadKernelRidgeFlagsExitTwo) {
  icv_test::TempDir dir;
  const std::string rows = dir / "rows.csv";
  icv::write_file_atomically(rows, "a,b,t\n1,2,3\n4,5,6\n7,8,9\n10,11,12\n");
  auto check = [&](const std::string& args, const std::string& needle) {
    expect_input_error(dir, args, needle);
    EXPECT_FALSE(std::filesystem::exists(dir / "m.json")) << args;
  };
  const std::string base = "train --data " + q(rows) + " --inputs a,b --targets t --out " + q(dir / "m.json");
  check(base + " --method krr --krr-ridges 0.1,x", "--krr-ridges");
  check(base + " --method krr --krr-length-scales -1", "--krr-length-scales");
  check(base + " --method krr --krr-loss l1", "--krr-loss");
  check(base + " --method krr --krr-folds 1", "--krr-folds");
  check(base + " --method krr --krr-kernel sum", "--krr-kernel");
  check(base + " --method ann+krr", "only hybrid");
  check(base + " --method hybrid+magic", "--residual 'magic'");
  check(base + " --method hybrid --residual magic", "--residual 'magic'");
}
