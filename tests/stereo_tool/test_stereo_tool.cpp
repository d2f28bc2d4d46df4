// icv-stereo end to end: disparity files, errors against the ground truth as JSON, the
// segmentation's training mask, and bad input (exit 2, a one-line error naming the file or flag,
// no output written).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "icv/stereo/ground_truth.hpp"
#include "tool_runner.hpp"

namespace {

namespace fs = std::filesystem;
namespace st = icv::stereo;
using icv_test::TempDir;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

TEST(StereoTool, HelpAndVersion) {
  TempDir dir;
  const auto help = icv_test::run_tool("icv-stereo", "--help", dir);
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("--wls"), std::string::npos);
  EXPECT_NE(help.out.find("--full-width"), std::string::npos);
  EXPECT_NE(help.out.find("--segment"), std::string::npos);
  EXPECT_EQ(icv_test::run_tool("icv-stereo", "--version", dir).status, 0);
}

TEST(StereoTool, MotorcycleDisparityErrorsAndMask) {
  ICV_REQUIRE_DATASET(data, "stereo-middlebury2014-motorcycle-skimage");
  TempDir dir;
  const std::string pair = q(data / "motorcycle_left.png") + " " + q(data / "motorcycle_right.png");
  const auto r =
      icv_test::run_tool("icv-stereo",
                         pair + " --gt " + q(data / "motorcycle_disp.pfm") + " --nonocc --out " +
                             q(dir / "d.png") + " --segment 405,324 --mask " + q(dir / "m.png") + " --json",
                         dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["sgbm"]["num_disparities"], 224);
  EXPECT_LT(j["errors"]["all"]["bad_percent"].get<double>(), 10.0);
  EXPECT_LT(j["errors"]["nonoccluded"]["bad_percent"].get<double>(),
            j["errors"]["all"]["bad_percent"].get<double>());
  EXPECT_TRUE(j["segment"]["ok"].get<bool>());
  const cv::Mat1f d = st::read_disparity_png(dir / "d.png", 256.0);
  EXPECT_EQ(d.size(), cv::Size(741, 500));
  const cv::Mat mask = cv::imread(dir / "m.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.size(), cv::Size(741, 500));
  EXPECT_EQ(cv::countNonZero(mask == 0) + cv::countNonZero(mask == 128) + cv::countNonZero(mask == 255),
            741 * 500);
  EXPECT_GT(cv::countNonZero(mask == 255), 10000);

  // WLS and a PFM file.
  const auto w = icv_test::run_tool("icv-stereo", pair + " --wls --out " + q(dir / "w.pfm"), dir);
  ASSERT_EQ(w.status, 0) << w.err;
  EXPECT_NE(w.out.find("WLS"), std::string::npos);
  EXPECT_EQ(st::read_pfm(dir / "w.pfm").size(), cv::Size(741, 500));

  // The full width: the left band matched too, more of the pixels at a like error rate.
  const auto full = icv_test::run_tool("icv-stereo",
                                       pair + " --full-width --gt " + q(data / "motorcycle_disp.pfm") +
                                           " --out " + q(dir / "f.pfm") + " --json",
                                       dir);
  ASSERT_EQ(full.status, 0) << full.err;
  const auto jf = nlohmann::json::parse(full.out);
  EXPECT_TRUE(jf["full_width"].get<bool>());
  EXPECT_GT(jf["errors"]["all"]["coverage_percent"].get<double>(),
            j["errors"]["all"]["coverage_percent"].get<double>() + 10.0);
  EXPECT_LT(jf["errors"]["all"]["bad_percent"].get<double>(), 10.0);
  const cv::Mat1f f = st::read_pfm(dir / "f.pfm");
  ASSERT_EQ(f.size(), cv::Size(741, 500));
  EXPECT_GT(cv::countNonZero(f(cv::Rect(0, 0, 200, 500)) < 1e6f), 200 * 500 / 2);
}

TEST(StereoTool, BadInputExitsTwoWithoutOutput) {
  TempDir dir;
  cv::imwrite(dir / "l.png", cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(90)));
  cv::imwrite(dir / "r.png", cv::Mat(240, 300, CV_8UC3, cv::Scalar::all(90)));
  cv::imwrite(dir / "r2.png", cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(90)));
  const std::string l = q(dir / "l.png"), out = q(dir / "d.png");
  struct Case {
    std::string args, words;
  };
  const std::vector<Case> cases = {
      {l + " " + q(dir / "r.png") + " --out " + out, "a stereo pair must be one size"},
      {l + " " + q(dir / "absent.png") + " --out " + out, "absent.png': no such file"},
      {l + " " + q(dir / "r2.png") + " --gt " + q(dir / "gt.pfm") + " --out " + out, "gt.pfm': no such file"},
      {l + " " + q(dir / "r2.png") + " --out " + q(dir / "d.jpg"), "must end in .png or .pfm"},
      {l + " " + q(dir / "r2.png"), "nothing to do"},
      {l + " " + q(dir / "r2.png") + " --segment 10 --out " + out, "expected X,Y"},
      {l + " " + q(dir / "r2.png") + " --segment 400,10 --out " + out, "outside the 320x240 image"},
      {l + " " + q(dir / "r2.png") + " --mask " + q(dir / "m.png"), "--mask and --overlay need --segment"},
      {l, "right is required"},
  };
  for (const Case& c : cases) {
    const auto r = icv_test::run_tool("icv-stereo", c.args, dir);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.words), std::string::npos) << r.err;
    EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir / "d.png")) << c.args;
  }
}

TEST(StereoTool, AFailedSegmentationWritesNoMask) {
  TempDir dir;
  cv::imwrite(dir / "l.png", cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(90)));
  const auto r = icv_test::run_tool(
      "icv-stereo",
      q(dir / "l.png") + " " + q(dir / "l.png") + " --segment 160,120 --mask " + q(dir / "m.png"), dir);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("no usable FAST corners"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "m.png"));
}

}  // namespace
