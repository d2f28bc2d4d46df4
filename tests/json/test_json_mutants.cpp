// Property tests of every JSON format the tools read: thousands of mutants of a valid document
// (tests/json/json_mutator.hpp), read through the library functions the tools use, either load or
// throw one cgpip::InputError whose one-line message starts with the file's name; nothing else
// (no nlohmann type_error, no crash, no other exception, no long stall).
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "bench/bench.hpp"
#include "cgpip/committee.hpp"
#include "cgpip/evaluate.hpp"
#include "cgpip/genome.hpp"
#include "cgpip/json_reader.hpp"
#include "cgpip/rng.hpp"
#include "icv/geometry/stereo.hpp"
#include "icv/localisation/localiser.hpp"
#include "icv/pipeline/plugin_toolchain.hpp"
#include "icv/sim/scene.hpp"
#include "json_mutator.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
namespace loc = icv::localisation;
namespace geo = icv::geometry;
using nlohmann::json;

json read(const fs::path& file) { return cgpip::read_json_file(file); }

// Reads `mutants` mutants of `valid` with `reader`; returns how many loaded. Each failure must be
// an InputError starting with `origin`, on one line, without nlohmann's text.
template <typename Reader>
int check_mutants(const json& valid, const std::string& origin, int mutants, std::uint64_t seed,
                  Reader&& reader) {
  EXPECT_NO_THROW(reader(valid)) << "the valid document must load";
  icv_test::JsonMutator mutator(seed);
  int loaded = 0;
  for (int m = 0; m < mutants; ++m) {
    const json mutant = mutator.mutate(valid);
    const auto start = std::chrono::steady_clock::now();
    try {
      reader(mutant);
      ++loaded;
    } catch (const cgpip::InputError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind(origin, 0), 0u) << "mutant " << m << ": " << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << "mutant " << m << ": " << message;
      EXPECT_EQ(message.find("json.exception"), std::string::npos) << "mutant " << m << ": " << message;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "mutant " << m << " threw " << e.what() << "\n" << mutant.dump().substr(0, 2000);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LT(seconds, 2.0) << "mutant " << m << " took " << seconds << " s";
    if (::testing::Test::HasFailure()) break;  // one mutant's report is enough
  }
  return loaded;
}

TEST(JsonMutants, Genomes) {
  cgpip::Rng rng(5);
  cgpip::LoadedGenome committee;
  committee.genome = cgpip::random_genome(20, rng);
  committee.committee = {{cgpip::random_genome(20, rng), 0.4}, {cgpip::random_genome(20, rng), -0.2}};
  committee.votes = 2;
  json v2 = cgpip::genome_to_json(committee.genome, {.max_side = 320, .mcc = 0.5});
  cgpip::add_committee_json(v2, committee);
  const json v1 = cgpip::genome_to_json(cgpip::random_genome(30, rng), {.max_side = 160, .mcc = -0.3});
  const auto reader = [](const json& j) { cgpip::genome_from_json(j, "'g.json'"); };
  const int loaded =
      check_mutants(v1, "'g.json'", 1500, 1, reader) + check_mutants(v2, "'g.json'", 1500, 2, reader);
  EXPECT_GT(loaded, 0);  // some mutants only change what the reader ignores
}

TEST(JsonMutants, DatasetManifests) {
  const fs::path file = icv_test::source_dir() / "datasets/grabcut-50/banana.json";
  check_mutants(read(file), "'banana.json'", 2000, 3, [&](const json& j) {
    cgpip::manifest_from_json(cgpip::JsonValue(j, "'banana.json'"), file.parent_path(), "banana");
  });
}

TEST(JsonMutants, Suites) {
  const fs::path file = icv_test::source_dir() / "datasets/suites/check.json";
  check_mutants(read(file), "check.json", 600, 4,
                [&](const json& j) { icv_bench::suite_from_json(cgpip::JsonValue(j, "check.json"), file); });
}

TEST(JsonMutants, Scenes) {
  const fs::path file = icv_test::source_dir() / "datasets/sim/scenes/teacher.json";
  check_mutants(read(file), "teacher.json", 2000, 5,
                [&](const json& j) { icv::sim::scene_from_json(j, "teacher.json", file.parent_path()); });
}

TEST(JsonMutants, PluginToolchain) {
  const fs::path file = icv_test::bin_dir().parent_path() / "share/icvision/plugin-toolchain.json";
  check_mutants(read(file), "toolchain", 2000, 6,
                [&](const json& j) { icv::plugin_toolchain_from_json(cgpip::JsonValue(j, "toolchain")); });
}

TEST(JsonMutants, CommitteeCheckpoints) {
  cv::Mat image(12, 12, CV_8UC3, cv::Scalar(30, 60, 90)), mask(12, 12, CV_8U, cv::Scalar(0));
  cv::rectangle(image, {3, 3, 5, 5}, cv::Scalar(200, 40, 40), cv::FILLED);
  cv::rectangle(mask, {3, 3, 5, 5}, cv::Scalar(255), cv::FILLED);
  const cgpip::TrainingSet set = cgpip::make_training_set({{image, mask, "a"}}, {}, 1);
  const cgpip::EvolveConfig config{.nodes = 8, .islands = 2, .offspring = 1, .threads = 1, .max_evals = 30};
  const cgpip::CommitteeConfig committee{.members = 2, .votes = 1};
  cgpip::CommitteeEvolution run(set, config, committee);
  run.run(nullptr);
  const json checkpoint = run.checkpoint();
  check_mutants(checkpoint, "ckpt", 800, 7, [&](const json& j) {
    cgpip::CommitteeEvolution fresh(set, config, committee);
    fresh.restore(j, "ckpt");
  });
}

TEST(JsonMutants, BenchReportsAgainst) {
  // What cgpip-bench score writes, reduced to what --against reads.
  const json earlier = json::parse(R"({"schema": "cgpip-bench-report", "kind": "score", "filters": [
      {"name": "a", "pooled": {"mcc": 0.5}, "ms_per_frame": 1.5},
      {"name": "b", "pooled": {"mcc": 0.7}, "ms_per_frame": 2.5}]})");
  check_mutants(earlier, "--against 'old.json'", 2000, 8, [&](const json& j) {
    json report = earlier;
    icv_bench::Gates gates;
    gates.against = j;
    gates.against_file = "old.json";
    icv_bench::apply_gates(report, gates);
  });
}

// A hybrid model with every part: cameras, correction, transform, networks and kernel ridge.
json hybrid_model() {
  const geo::StereoCalibration cams{
      geo::PinholeCamera(320, 240, 220.0, 220.0, 160.0, 120.0, {-0.3, 0.1, 0, 0}),
      geo::PinholeCamera(320, 240, 222.0, 221.0, 158.0, 122.0, {-0.3, 0.1, 0, 0}), std::nullopt, "synthetic"};
  const geo::EyeKinematics kinematics(geo::HeadVersion::v1, geo::LimitPolicy::ignore);
  loc::LocaliserSpec spec;
  spec.method = loc::Method::hybrid;
  spec.residual = loc::Residual::both;
  spec.geometry.cameras = cams;
  spec.geometry.refine = true;
  spec.inputs = {"img1_cx_px", "img1_cy_px", "img2_cx_px", "img2_cy_px", "head5_eyes_vergence_deg"};
  spec.targets = {"x_mm", "y_mm", "z_mm"};
  spec.training.hidden = {4};
  spec.training.epochs = 5;
  spec.krr.length_scales = {0.5};
  spec.krr.ridges = {0.1};
  loc::Table t;
  t.names = spec.geometry.left_px;
  for (const auto* v : {&spec.geometry.right_px, &spec.geometry.head, &spec.geometry.torso})
    t.names.insert(t.names.end(), v->begin(), v->end());
  t.names.insert(t.names.end(), {"x_mm", "y_mm", "z_mm"});
  std::vector<Eigen::VectorXd> rows;
  cgpip::Rng rng(9);
  while (rows.size() < 40) {
    geo::Encoders e;
    e.torso_deg << 0, 0, 10;
    e.head_deg << -15, 0, rng.uniform(-10, 10), -5, rng.uniform(-10, 10), rng.uniform(3, 8);
    const geo::StereoView view(kinematics, cams, e);
    const Eigen::Vector3d p = view.point_at_depth(
        geo::Eye::left, {rng.uniform(100, 220), rng.uniform(80, 160)}, rng.uniform(0.3, 0.6));
    const auto l = view.project(geo::Eye::left, p), r = view.project(geo::Eye::right, p);
    if (!l || !r || !cams.right.contains(*r)) continue;
    Eigen::VectorXd row(static_cast<Eigen::Index>(t.names.size()));
    row << (*l)(0), (*l)(1), (*r)(0), (*r)(1), e.head_deg, e.torso_deg, 1000.0 * p;
    rows.push_back(row);
  }
  t.values.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(t.names.size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    t.values.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
  return loc::Localiser::train(t, spec, {}).to_json();
}

TEST(JsonMutants, LocaliserModels) {
  const json model = hybrid_model();
  ASSERT_TRUE(model.contains("kernel_ridge") && model.contains("networks") && model.contains("transform"));
  ASSERT_TRUE(model["geometry"].contains("correction") && model["geometry"].contains("cameras"));
  check_mutants(model, "model.json", 1500, 10,
                [](const json& j) { loc::Localiser::from_json(j, "model.json"); });
}

}  // namespace
