// cgpip::apply_at_working_scale: the one recipe that applies a filter to a frame.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "cgpip/apply.hpp"
#include "cgpip/dataset.hpp"

namespace {

cv::Mat gradient_frame(cv::Size size) {
  cv::Mat frame(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      frame.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(x % 256), static_cast<uchar>(y % 256), 90);
  return frame;
}

// Red above 128: a filter on the channels.
cv::Mat red_above_128(const cgpip::Channels& channels) { return channels[1] > 128.0f; }

TEST(ApplyAtWorkingScale, IsWorkingScaleThenChannelsThenTheFilterThenNearestBack) {
  const cv::Mat frame = gradient_frame({640, 480});
  cv::Size seen;
  const cv::Mat mask = cgpip::apply_at_working_scale(frame, 320, [&](const cgpip::Channels& channels) {
    seen = channels[0].size();
    return red_above_128(channels);
  });
  EXPECT_EQ(seen, cv::Size(320, 240));
  cv::Mat expected = red_above_128(cgpip::make_channels(cgpip::to_working_scale(frame, 320)));
  cv::resize(expected, expected, frame.size(), 0, 0, cv::INTER_NEAREST);
  ASSERT_EQ(mask.size(), frame.size());
  EXPECT_EQ(cv::norm(mask, expected, cv::NORM_INF), 0.0);
}

TEST(ApplyAtWorkingScale, RunsAtNativeSizeWhenTheFrameIsSmallEnoughOrTheScaleIsZero) {
  const cv::Mat frame = gradient_frame({200, 150});
  for (const int max_side : {0, 320}) {
    const cv::Mat mask = cgpip::apply_at_working_scale(frame, max_side, red_above_128);
    EXPECT_EQ(cv::norm(mask, red_above_128(cgpip::make_channels(frame)), cv::NORM_INF), 0.0) << max_side;
  }
}

}  // namespace
