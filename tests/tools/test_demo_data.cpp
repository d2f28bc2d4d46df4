// icv-make-demo: the generated demo data set is complete, valid, and the same for a seed.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "cgpip/dataset.hpp"
#include "cgpip/version.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

fs::path tool() { return icv_test::bin_dir() / "icv-make-demo"; }

// Runs the tool with `args`; returns its exit code; stdout goes to `out` when given.
int run(const std::string& args, const fs::path& out = "/dev/null") {
  const std::string command = "'" + tool().string() + "' " + args + " >'" + out.string() + "' 2>/dev/null";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class DemoData : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(tool())) << tool() << " is missing: build the icv-make-demo target";
    root_ = fs::temp_directory_path() / ("icv-demo-test-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  fs::path root_;
};

}  // namespace

TEST_F(DemoData, WritesAValidDataSet) {
  const fs::path dir = root_ / "demo";
  ASSERT_EQ(run("--out '" + dir.string() + "' --seed 3"), 0);
  const cgpip::Manifest m = cgpip::load_manifest(dir / "manifest.json");
  EXPECT_EQ(m.name, "demo-teabox");
  ASSERT_EQ(m.train.size(), 2u);
  ASSERT_EQ(m.test.size(), 6u);  // --count defaults to 8
  EXPECT_EQ(m.train[0].image, dir / "images/000.png");
  EXPECT_EQ(m.train[1].mask, dir / "masks/001.png");
  EXPECT_EQ(m.test.back().image, dir / "images/007.png");

  std::vector<cgpip::PairPath> all = m.train;
  all.insert(all.end(), m.test.begin(), m.test.end());
  for (const auto& pair : all) {
    const cv::Mat image = cv::imread(pair.image.string(), cv::IMREAD_UNCHANGED);
    const cv::Mat mask = cv::imread(pair.mask.string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(image.empty()) << pair.image;
    ASSERT_FALSE(mask.empty()) << pair.mask;
    EXPECT_EQ(image.size(), cv::Size(320, 240)) << pair.image;
    EXPECT_EQ(image.type(), CV_8UC3) << pair.image;
    EXPECT_EQ(mask.size(), image.size()) << pair.mask;
    ASSERT_EQ(mask.type(), CV_8UC1) << pair.mask;
    const int object = cv::countNonZero(mask == 255), background = cv::countNonZero(mask == 0);
    const int band = cv::countNonZero(mask == 128);
    EXPECT_GT(object, 300) << pair.mask << ": the box should be clearly visible";
    EXPECT_GT(background, object) << pair.mask;
    EXPECT_GT(band, 0) << pair.mask << ": expected a don't-care border";
    EXPECT_EQ(object + background + band, static_cast<int>(mask.total()))
        << pair.mask << ": only 0, 128 and 255 are allowed";
  }
  // The data load through the library like any other data set.
  EXPECT_NO_THROW(cgpip::require_both_classes(cgpip::load_pairs(m.train, 320), "train"));
}

TEST_F(DemoData, SameSeedSameBytes) {
  const std::string common = " --seed 11 --count 3 --width 160 --height 120";
  ASSERT_EQ(run("--out '" + (root_ / "a").string() + "'" + common), 0);
  ASSERT_EQ(run("--out '" + (root_ / "b").string() + "'" + common), 0);
  ASSERT_EQ(run("--out '" + (root_ / "c").string() + "' --seed 12 --count 3 --width 160 --height 120"), 0);
  for (const char* file : {"manifest.json", "images/000.png", "images/001.png", "images/002.png",
                           "masks/000.png", "masks/001.png", "masks/002.png"}) {
    const std::string a = slurp(root_ / "a" / file);
    ASSERT_FALSE(a.empty()) << file;
    EXPECT_EQ(a, slurp(root_ / "b" / file)) << file << " differs between two runs with one seed";
  }
  EXPECT_NE(slurp(root_ / "a/images/002.png"), slurp(root_ / "c/images/002.png"))
      << "another seed should give another scene";
  EXPECT_EQ(cv::imread((root_ / "a/images/000.png").string()).size(), cv::Size(160, 120));
}

TEST_F(DemoData, ImageDoesNotDependOnCount) {
  ASSERT_EQ(run("--out '" + (root_ / "a").string() + "' --count 2 --width 160 --height 120"), 0);
  ASSERT_EQ(run("--out '" + (root_ / "b").string() + "' --count 4 --width 160 --height 120"), 0);
  EXPECT_EQ(slurp(root_ / "a/images/001.png"), slurp(root_ / "b/images/001.png"));
  EXPECT_EQ(cgpip::load_manifest(root_ / "a/manifest.json").test.size(), 0u);
  EXPECT_EQ(cgpip::load_manifest(root_ / "b/manifest.json").test.size(), 2u);
}

TEST_F(DemoData, BadFlagsExitWithTwo) {
  const std::string out = " --out '" + (root_ / "x").string() + "'";
  EXPECT_EQ(run("--bogus" + out), 2);
  EXPECT_EQ(run("--count abc" + out), 2);
  EXPECT_EQ(run("--count 1" + out), 2);
  EXPECT_EQ(run("--width 0" + out), 2);
  EXPECT_EQ(run(""), 2) << "--out is required";
  EXPECT_FALSE(fs::exists(root_ / "x" / "manifest.json"));
}

TEST_F(DemoData, HelpAndVersion) {
  EXPECT_EQ(run("--help", root_ / "help.txt"), 0);
  EXPECT_NE(slurp(root_ / "help.txt").find("--seed"), std::string::npos);
  EXPECT_EQ(run("--version", root_ / "version.txt"), 0);
  EXPECT_NE(slurp(root_ / "version.txt").find(cgpip::kVersion), std::string::npos);
}
