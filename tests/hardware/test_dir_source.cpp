// dir:PATH: natural order, real iCub frames, and every kind of unusable file skipped with a reason.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "hw_test_util.hpp"
#include "icv/hw/source.hpp"

namespace {

using icv::hw::ReadResult;
using Kind = icv::hw::ReadResult::Kind;

std::vector<ReadResult> read_all(icv::hw::FrameSource& source, int limit = 1000) {
  std::vector<ReadResult> out;
  for (int i = 0; i < limit; ++i) {
    ReadResult r = source.next();
    if (r.kind == Kind::End) break;
    out.push_back(std::move(r));
  }
  return out;
}

TEST(DirSource, ReadsTheIcubStreamInOrder) {
  HW_REQUIRE_SHARED(dir, "datasets/icub-camera-fingers-sample/Left_Camera_Stream_1-30");
  auto source = icv::hw::open_source("dir:" + dir.string());
  EXPECT_EQ(source->info().kind, "dir");
  EXPECT_EQ(source->info().spec, "dir:" + dir.string());
  EXPECT_FALSE(source->info().live);
  EXPECT_EQ(source->info().frame_count, 30);
  EXPECT_DOUBLE_EQ(source->info().nominal_fps, 30.0);

  const auto results = read_all(*source);
  ASSERT_EQ(results.size(), 30u);
  for (int i = 0; i < 30; ++i) {
    const ReadResult& r = results[static_cast<std::size_t>(i)];
    ASSERT_EQ(r.kind, Kind::Frame) << r.reason;
    char name[16];
    std::snprintf(name, sizeof name, "%04d.jpg", i + 1);
    EXPECT_EQ(std::filesystem::path(r.frame.origin).filename().string(), name);
    EXPECT_EQ(r.frame.index, i);
    EXPECT_EQ(r.frame.sequence, -1);
    EXPECT_DOUBLE_EQ(r.frame.timestamp, i / 30.0);
    EXPECT_EQ(r.frame.image.size(), cv::Size(640, 480));
    EXPECT_EQ(r.frame.image.type(), CV_8UC3);
  }
  // The pixels are cv::imread's, first and last.
  EXPECT_TRUE(hw_test::same_pixels(results[0].frame.image, cv::imread((dir / "0001.jpg").string())));
  EXPECT_TRUE(hw_test::same_pixels(results[29].frame.image, cv::imread((dir / "0030.jpg").string())));
  EXPECT_FALSE(hw_test::same_pixels(results[0].frame.image, results[29].frame.image));
  EXPECT_EQ(source->next().kind, Kind::End);
  EXPECT_EQ(source->next().kind, Kind::End);
}

TEST(DirSource, SkipsUnusableFilesWithReasonsAndDeliversTheRest) {
  hw_test::TempDir tmp;
  const cv::Mat a = hw_test::pattern({64, 48}, CV_8UC3, 1);
  const cv::Mat b = hw_test::pattern({64, 48}, CV_8UC3, 2);
  const cv::Mat c = hw_test::pattern({64, 48}, CV_8UC3, 3);
  ASSERT_TRUE(cv::imwrite((tmp / "frame1.png").string(), a));
  hw_test::write_text(tmp / "frame2.png", "");  // zero bytes
  {
    std::vector<uchar> jpg;
    ASSERT_TRUE(cv::imencode(".jpg", b, jpg));
    jpg.resize(jpg.size() / 2);  // cut mid-scan
    hw_test::write_text(tmp / "frame3.jpg", std::string(jpg.begin(), jpg.end()));
  }
  hw_test::write_text(tmp / "frame4.png", "this is not an image\n");
  ASSERT_TRUE(cv::imwrite((tmp / "frame5.png").string(), hw_test::pattern({32, 24}, CV_8UC3, 4)));
  {
    std::vector<uchar> png;
    ASSERT_TRUE(cv::imencode(".png", b, png));
    png.resize(png.size() * 2 / 3);
    hw_test::write_text(tmp / "frame6.png", std::string(png.begin(), png.end()));
  }
  ASSERT_TRUE(cv::imwrite((tmp / "frame10.png").string(), b));
  ASSERT_TRUE(cv::imwrite((tmp / "frame11.PNG").string(), c));  // extension case does not matter
  hw_test::write_text(tmp / "notes.txt", "not listed");
  std::filesystem::create_directory(tmp / "sub.png");  // a folder: not a frame, not entered
  ASSERT_TRUE(cv::imwrite((tmp / "sub.png" / "frame0.png").string(), a));

  icv::hw::SourceOptions options;
  options.dir_fps = 10.0;
  auto source = icv::hw::open_source("dir:" + tmp.path().string(), options);
  EXPECT_EQ(source->info().frame_count, 8);
  const auto results = read_all(*source);
  ASSERT_EQ(results.size(), 8u);

  const std::vector<std::pair<std::string, std::string>> expected = {
      {"frame1.png", ""},
      {"frame2.png", "frame2.png: empty file (0 bytes)"},
      {"frame3.jpg", "frame3.jpg: truncated JPEG"},
      {"frame4.png", "frame4.png: cannot decode image"},
      {"frame5.png", "frame5.png is 32x24, the stream is 64x48"},
      {"frame6.png", "frame6.png: cannot decode image"},
      {"frame10.png", ""},
      {"frame11.PNG", ""},
  };
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const ReadResult& r = results[i];
    SCOPED_TRACE(expected[i].first);
    EXPECT_EQ(std::filesystem::path(r.frame.origin).filename().string(), expected[i].first);
    EXPECT_EQ(r.frame.index, static_cast<std::int64_t>(i));
    EXPECT_DOUBLE_EQ(r.frame.timestamp, static_cast<double>(i) / 10.0);
    if (expected[i].second.empty()) {
      EXPECT_EQ(r.kind, Kind::Frame) << r.reason;
    } else {
      EXPECT_EQ(r.kind, Kind::Skipped);
      EXPECT_NE(r.reason.find(expected[i].second), std::string::npos) << r.reason;
      EXPECT_TRUE(r.frame.image.empty());
    }
  }
  EXPECT_TRUE(hw_test::same_pixels(results[0].frame.image, a));
  EXPECT_TRUE(hw_test::same_pixels(results[6].frame.image, b));
  EXPECT_TRUE(hw_test::same_pixels(results[7].frame.image, c));
}

TEST(DirSource, KeepsGreyAndConvertsDeepAndAlphaImages) {
  hw_test::TempDir grey_dir, deep_dir, alpha_dir;
  const cv::Mat grey = hw_test::pattern({20, 10}, CV_8UC1, 5);
  ASSERT_TRUE(cv::imwrite((grey_dir / "g.pgm").string(), grey));
  cv::Mat deep(10, 20, CV_16UC1);
  for (int y = 0; y < deep.rows; ++y) {
    for (int x = 0; x < deep.cols; ++x)
      deep.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(y * 6000 + x * 255 + 0x80);
  }
  ASSERT_TRUE(cv::imwrite((deep_dir / "d.png").string(), deep));
  const cv::Mat bgra = hw_test::pattern({20, 10}, CV_8UC4, 6);
  ASSERT_TRUE(cv::imwrite((alpha_dir / "a.png").string(), bgra));

  auto g = icv::hw::open_source("dir:" + grey_dir.path().string())->next();
  ASSERT_EQ(g.kind, Kind::Frame) << g.reason;
  EXPECT_TRUE(hw_test::same_pixels(g.frame.image, grey));

  auto d = icv::hw::open_source("dir:" + deep_dir.path().string())->next();
  ASSERT_EQ(d.kind, Kind::Frame) << d.reason;
  ASSERT_EQ(d.frame.image.type(), CV_8UC1);
  for (int y = 0; y < deep.rows; ++y) {
    for (int x = 0; x < deep.cols; ++x) {
      ASSERT_EQ(d.frame.image.at<std::uint8_t>(y, x), deep.at<std::uint16_t>(y, x) >> 8) << y << "," << x;
    }
  }

  auto a = icv::hw::open_source("dir:" + alpha_dir.path().string())->next();
  ASSERT_EQ(a.kind, Kind::Frame) << a.reason;
  cv::Mat bgr;
  cv::cvtColor(bgra, bgr, cv::COLOR_BGRA2BGR);
  EXPECT_TRUE(hw_test::same_pixels(a.frame.image, bgr));
}

TEST(DirSource, GreyFrameInAColourStreamIsSkipped) {
  hw_test::TempDir tmp;
  ASSERT_TRUE(cv::imwrite((tmp / "1.png").string(), hw_test::pattern({16, 8}, CV_8UC3, 1)));
  ASSERT_TRUE(cv::imwrite((tmp / "2.png").string(), hw_test::pattern({16, 8}, CV_8UC1, 2)));
  auto source = icv::hw::open_source("dir:" + tmp.path().string());
  EXPECT_EQ(source->next().kind, Kind::Frame);
  const auto r = source->next();
  ASSERT_EQ(r.kind, Kind::Skipped);
  EXPECT_NE(r.reason.find("is 16x8 grey, the stream is 16x8 BGR"), std::string::npos) << r.reason;
}

TEST(DirSource, MissingOrImagelessFolderIsAnError) {
  hw_test::TempDir tmp;
  const std::string missing = (tmp / "nope").string();
  try {
    icv::hw::open_source("dir:" + missing);
    FAIL() << "no SourceError";
  } catch (const icv::hw::SourceError& e) {
    EXPECT_EQ(std::string(e.what()), "dir:" + missing + ": no such folder");
  }
  hw_test::write_text(tmp / "readme.txt", "x");
  try {
    icv::hw::open_source("dir:" + tmp.path().string());
    FAIL() << "no SourceError";
  } catch (const icv::hw::SourceError& e) {
    EXPECT_EQ(std::string(e.what()), "dir:" + tmp.path().string() + ": no image files");
  }
  icv::hw::SourceOptions zero_fps;
  zero_fps.dir_fps = 0.0;
  ASSERT_TRUE(cv::imwrite((tmp / "1.png").string(), hw_test::pattern({4, 4}, CV_8UC3, 1)));
  EXPECT_THROW(icv::hw::open_source("dir:" + tmp.path().string(), zero_fps), icv::hw::SourceError);
}

}  // namespace
