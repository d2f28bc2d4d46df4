#include <gtest/gtest.h>

#include <cmath>

#include "cgpip/fitness.hpp"

namespace {

TEST(Mcc, PerfectInvertedAndDegenerate) {
  EXPECT_DOUBLE_EQ(cgpip::mcc({10, 0, 90, 0}), 1.0);
  EXPECT_DOUBLE_EQ(cgpip::mcc({0, 90, 0, 10}), -1.0);
  EXPECT_DOUBLE_EQ(cgpip::mcc({0, 0, 100, 0}), 0.0);  // denominator 0
  EXPECT_DOUBLE_EQ(cgpip::fitness_from_mcc(-0.75), 0.25);
  EXPECT_DOUBLE_EQ(cgpip::fitness_from_mcc(0.75), 0.25);
}

TEST(Mcc, MatchesTheFormula) {
  const cgpip::Counts c{30, 10, 50, 20};
  const double expected = (30.0 * 50 - 10.0 * 20) / std::sqrt(40.0 * 50 * 60 * 70);
  EXPECT_NEAR(cgpip::mcc(c), expected, 1e-12);
}

TEST(Counts, DontCarePixelsAreLeftOut) {
  cv::Mat values = (cv::Mat_<float>(1, 6) << 200, 200, 10, 10, 200, 10);
  cv::Mat mask = (cv::Mat_<unsigned char>(1, 6) << 255, 0, 0, 255, 128, 7);
  const cgpip::Counts c = cgpip::count_thresholded(values, 100.0f, mask);
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fp, 1);
  EXPECT_EQ(c.tn, 1);
  EXPECT_EQ(c.fn, 1);
  EXPECT_EQ(c.total(), 4);
  const cgpip::Counts b = cgpip::count_binary(values > 100.0f, mask);
  EXPECT_EQ(b.tp, c.tp);
  EXPECT_EQ(b.fp, c.fp);
  EXPECT_EQ(b.tn, c.tn);
  EXPECT_EQ(b.fn, c.fn);
}

TEST(Counts, ThresholdIsStrict) {
  cv::Mat values = (cv::Mat_<float>(1, 2) << 100.0f, 100.5f);
  cv::Mat mask = (cv::Mat_<unsigned char>(1, 2) << 255, 255);
  const cgpip::Counts c = cgpip::count_thresholded(values, 100.0f, mask);
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fn, 1);
}

}  // namespace
