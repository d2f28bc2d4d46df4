// video:PATH through FFmpeg, and live sources that cannot open (no camera exists on the test machines).
#include <gtest/gtest.h>

#include <chrono>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "hw_test_util.hpp"
#include "icv/hw/source.hpp"

namespace {

using Kind = icv::hw::ReadResult::Kind;

// Smooth frames with a moving square: MJPG keeps them close to the original.
cv::Mat video_frame(int i) {
  cv::Mat image(48, 64, CV_8UC3);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      image.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(x * 4), static_cast<uchar>(y * 5), 90);
    }
  }
  cv::rectangle(image, cv::Rect(4 * i, 10, 12, 12), cv::Scalar(255, 255, 255), cv::FILLED);
  return image;
}

TEST(VideoSource, ReadsBackAWrittenMjpgVideo) {
  hw_test::TempDir tmp;
  const auto path = tmp / "clip.avi";
  {
    cv::VideoWriter writer(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0,
                           cv::Size(64, 48));
    if (!writer.isOpened()) GTEST_SKIP() << "OpenCV cannot write MJPG through FFmpeg here";
    for (int i = 0; i < 12; ++i) writer.write(video_frame(i));
  }
  auto source = icv::hw::open_source("video:" + path.string());
  EXPECT_EQ(source->info().kind, "video");
  EXPECT_FALSE(source->info().live);
  EXPECT_EQ(source->info().frame_count, 12);
  EXPECT_NEAR(source->info().nominal_fps, 10.0, 1e-6);
  for (int i = 0; i < 12; ++i) {
    const auto r = source->next();
    ASSERT_EQ(r.kind, Kind::Frame) << i << " " << r.reason;
    EXPECT_EQ(r.frame.index, i);
    EXPECT_EQ(r.frame.image.size(), cv::Size(64, 48));
    EXPECT_EQ(r.frame.image.type(), CV_8UC3);
    EXPECT_NEAR(r.frame.timestamp, i / 10.0, 1e-3);
    EXPECT_EQ(r.frame.origin, path.string() + "#" + std::to_string(i));
    // Lossy, but the square is where it was drawn: frame i is nearer its original than frame i+3's.
    const double own =
        cv::norm(r.frame.image, video_frame(i), cv::NORM_L1) / static_cast<double>(r.frame.image.total());
    const double other =
        cv::norm(r.frame.image, video_frame(i + 3), cv::NORM_L1) / static_cast<double>(r.frame.image.total());
    EXPECT_LT(own, 12.0) << i;  // L1 over 3 channels: about 2 grey levels a channel
    EXPECT_LT(own * 3, other) << i;
  }
  EXPECT_EQ(source->next().kind, Kind::End);
  EXPECT_EQ(source->next().kind, Kind::End);
}

TEST(VideoSource, MissingOrUnreadableFileIsAnError) {
  hw_test::TempDir tmp;
  try {
    icv::hw::open_source("video:" + (tmp / "none.avi").string());
    FAIL() << "no SourceError";
  } catch (const icv::hw::SourceError& e) {
    EXPECT_EQ(std::string(e.what()), "video:" + (tmp / "none.avi").string() + ": no such file");
  }
  hw_test::write_text(tmp / "text.avi", "not a video at all");
  try {
    icv::hw::open_source("video:" + (tmp / "text.avi").string());
    FAIL() << "no SourceError";
  } catch (const icv::hw::SourceError& e) {
    EXPECT_NE(std::string(e.what()).find(": cannot open"), std::string::npos) << e.what();
  }
}

TEST(LiveSource, AbsentCameraRetriesThenFails) {
  if (std::filesystem::exists("/dev/video63")) GTEST_SKIP() << "a /dev/video63 exists here";
  icv::hw::SourceOptions options;
  options.initial_backoff = std::chrono::milliseconds(5);
  options.max_backoff = std::chrono::milliseconds(10);
  options.max_reconnects = 2;
  std::vector<std::string> log;
  options.log = [&log](const std::string& line) { log.push_back(line); };
  try {
    icv::hw::open_source("camera:63", options);
    FAIL() << "no SourceError";
  } catch (const icv::hw::SourceError& e) {
    EXPECT_EQ(std::string(e.what()), "camera:63: cannot open");
  }
  ASSERT_EQ(log.size(), 3u);
  EXPECT_EQ(log[0], "camera:63: cannot open, reconnect attempt 1 of 2 in 5 ms");
  EXPECT_EQ(log[1], "camera:63: cannot open, reconnect attempt 2 of 2 in 10 ms");
  EXPECT_EQ(log[2], "camera:63: giving up after 2 reconnect attempts in a row");
}

TEST(LiveSource, UnreachableUrlFails) {
  icv::hw::SourceOptions options;
  options.initial_backoff = std::chrono::milliseconds(1);
  options.max_reconnects = 1;
  const auto start = std::chrono::steady_clock::now();
  // Port 1 on loopback refuses at once.
  EXPECT_THROW(icv::hw::open_source("rtsp://127.0.0.1:1/none", options), icv::hw::SourceError);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
}

}  // namespace
