// One object, one detector (icv-autolearn --max-overlap, issue 20), end to end on random icv-sim
// scene 200: its first fixation segments a part of a cylinder, its second the whole, which is then
// learnt under the part's name and replaces its detector; with the check off the cylinder is learnt
// twice.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "random_scene.hpp"
#include "tool_runner.hpp"

namespace {

using icv_test::run_tool;
using icv_test::TempDir;
namespace fs = std::filesystem;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

int object_pixels(const fs::path& mask) {
  return cv::countNonZero(cv::imread(mask.string(), cv::IMREAD_GRAYSCALE) == 255);
}

TEST(IcvAutolearn, AWholeFixatedAfterItsPartReplacesThePartsDetector) {
  TempDir dir;
  const auto sim = icv_test::simulate_random_scene(dir, 200, 11);
  ASSERT_EQ(sim.status, 0) << sim.err;
  const std::string args =
      "--left datadumper:" + q(dir / "sim/left") + " --right datadumper:" + q(dir / "sim/right") +
      " --frames 0,10 --objects 2 --max-evals 500 --committee 1 --threads 1 --json --quiet";

  const auto r = run_tool("icv-autolearn", args + " --out " + q(dir / "one"), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  const auto& attempts = summary["attempts"];
  ASSERT_GE(attempts.size(), 3u) << r.out;
  EXPECT_FALSE(attempts[0]["learned"].get<bool>());
  EXPECT_EQ(
      attempts[0]["reason"].get<std::string>().rfind("a part of the region of fixation 2, which replaces it "
                                                     "(100% of object-01's rough mask lies in it (",
                                                     0),
      0u)
      << attempts[0]["reason"];
  EXPECT_TRUE(attempts[1]["learned"].get<bool>());
  ASSERT_EQ(summary["objects"].size(), 2u) << r.out;
  EXPECT_EQ(summary["objects"][0]["name"], "object-01");
  EXPECT_EQ(summary["objects"][0]["attempt"], 2) << "the whole, under the part's name";
  EXPECT_EQ(summary["objects"][1]["name"], "object-02");
  EXPECT_EQ(summary["objects"][1]["attempt"], 3);

  // The check off: the part and the whole are two objects, and the whole's mask holds the part's.
  const auto off = run_tool("icv-autolearn", args + " --max-overlap 1 --out " + q(dir / "twice"), dir);
  ASSERT_EQ(off.status, 0) << off.err;
  const auto twice = nlohmann::json::parse(off.out);
  ASSERT_EQ(twice["objects"].size(), 2u) << off.out;
  EXPECT_EQ(twice["objects"][0]["attempt"], 1);
  EXPECT_EQ(twice["objects"][1]["attempt"], 2);
  const fs::path part = dir.path() / "twice/object-01/train/left-mask.png",
                 whole = dir.path() / "twice/object-02/train/left-mask.png";
  EXPECT_GT(object_pixels(whole), 2 * object_pixels(part));
  // With the check on, object-01 is that whole, written as such.
  EXPECT_EQ(object_pixels(dir.path() / "one/object-01/train/left-mask.png"), object_pixels(whole));
}

}  // namespace
