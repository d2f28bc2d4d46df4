// Huge numbers in JSON inputs are range errors before anything is allocated for them.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "bench/bench.hpp"
#include "cgpip/genome.hpp"
#include "cgpip/json_reader.hpp"
#include "cgpip/rng.hpp"
#include "error_of.hpp"
#include "icv/localisation/localiser.hpp"
#include "icv/sim/scene.hpp"
#include "test_support.hpp"

namespace {

using icv_test::error_of;
using nlohmann::json;

TEST(JsonLimits, ASceneCameraOfABillionPixelsIsARangeError) {
  json scene = cgpip::read_json_file(icv_test::source_dir() / "datasets/sim/scenes/teacher.json");
  const json camera = {{"w", 1e9}, {"h", 240}, {"fx", 220}, {"fy", 220}, {"cx", 160}, {"cy", 120}};
  scene["cameras"] = {{"left", camera}, {"right", camera}};
  EXPECT_EQ(error_of([&] { icv::sim::scene_from_json(scene, "scene.json"); }),
            "scene.json: cameras.left.w: expected an integer in [1, 8192], got 1e+09");
}

TEST(JsonLimits, AKernelRidgeOfATrillionRowsIsARangeError) {
  const json krr = {{"kernel", "rbf"}, {"rows", 1e12}, {"inputs", 2}, {"outputs", 1}};
  EXPECT_EQ(error_of([&] { icv::localisation::KernelRidge::from_json(krr, "model.json"); }),
            "model.json: kernel ridge: rows: expected an integer in [1, 16777216], got 1e+12");
}

TEST(JsonLimits, AModelImageSizeOfABillionIsARangeError) {
  const json model = {{"format", "icv-learn-loc model"},
                      {"version", 1},
                      {"method", "ann"},
                      {"inputs", {"a"}},
                      {"targets", {"x"}},
                      {"image_size", {1000000000, 480}}};
  EXPECT_EQ(error_of([&] { icv::localisation::Localiser::from_json(model, "model.json"); }),
            "model.json: image_size[0]: expected an integer in [1, 65536], got 1000000000");
}

TEST(JsonLimits, ASuiteOfABillionThreadsOrCopiesIsARangeError) {
  const std::filesystem::path file = icv_test::source_dir() / "datasets/suites/check.json";
  json suite = cgpip::read_json_file(file);
  suite["protocol"]["threads"] = 1000000000;
  EXPECT_EQ(error_of([&] { icv_bench::suite_from_json(cgpip::JsonValue(suite, "check.json"), file); }),
            "check.json: protocol.threads: expected an integer in [0, 1024], got 1000000000");
  suite = cgpip::read_json_file(file);
  suite["protocol"]["augment"] = 1e12;
  EXPECT_EQ(error_of([&] { icv_bench::suite_from_json(cgpip::JsonValue(suite, "check.json"), file); }),
            "check.json: protocol.augment: expected an integer in [0, 64], got 1e+12");
}

TEST(JsonLimits, AGenomeOutputBeyondItsNodesIsARangeError) {
  cgpip::Rng rng(1);
  json genome = cgpip::genome_to_json(cgpip::random_genome(10, rng), {});
  genome["output"] = 1e12;
  EXPECT_EQ(error_of([&] { cgpip::genome_from_json(genome, "g.json"); }),
            "g.json: output: expected an integer in [0, 9], got 1e+12");
}

}  // namespace
