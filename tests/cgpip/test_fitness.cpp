#include <gtest/gtest.h>

#include <cmath>
#include <random>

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

// The evaluator counts against a mask prepared once (bits); the counts must be those of the mask.
TEST(Counts, CodedMaskGivesTheSameCounts) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> value(0.0f, 255.0f);
  std::uniform_int_distribution<int> label(0, 9);
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(63, 2), cv::Size(64, 3), cv::Size(65, 5),
                              cv::Size(129, 7), cv::Size(320, 240)}) {
    cv::Mat values(size, CV_32FC1), mask(size, CV_8UC1);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        values.at<float>(y, x) = value(rng);
        const int l = label(rng);
        mask.at<unsigned char>(y, x) = static_cast<unsigned char>(l < 4 ? 0 : (l < 8 ? 255 : 17 * l));
      }
    const cgpip::CodedMask coded = cgpip::code_mask(mask);
    for (const float t : {-1.0f, 0.0f, 100.0f, 127.5f, 254.9f, 255.0f}) {
      const cgpip::Counts want = cgpip::count_thresholded(values, t, mask);
      const cgpip::Counts got = cgpip::count_thresholded(values, t, coded);
      EXPECT_EQ(got.tp, want.tp) << size << " t=" << t;
      EXPECT_EQ(got.fp, want.fp) << size << " t=" << t;
      EXPECT_EQ(got.tn, want.tn) << size << " t=" << t;
      EXPECT_EQ(got.fn, want.fn) << size << " t=" << t;
    }
  }
  // A view that is not continuous, and values exactly at the threshold (strict).
  cv::Mat big(40, 200, CV_32FC1, cv::Scalar(100.0f)), big_mask(40, 200, CV_8UC1, cv::Scalar(255));
  big(cv::Rect(0, 0, 100, 40)).setTo(101.0f);
  big_mask(cv::Rect(0, 20, 200, 20)).setTo(0);
  const cv::Mat view = big(cv::Rect(30, 3, 130, 30)), view_mask = big_mask(cv::Rect(30, 3, 130, 30));
  ASSERT_FALSE(view.isContinuous());
  const cgpip::Counts c = cgpip::count_thresholded(view, 100.0f, cgpip::code_mask(view_mask));
  EXPECT_EQ(c.tp, 70 * 17);
  EXPECT_EQ(c.fn, 60 * 17);
  EXPECT_EQ(c.fp, 70 * 13);
  EXPECT_EQ(c.tn, 60 * 13);
}

// The evaluator counts the training and the held-out mask in one pass: the same counts as two.
TEST(Counts, TwoCodedMasksInOnePassGiveTheSameCounts) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> value(0.0f, 255.0f);
  std::uniform_int_distribution<int> label(0, 9);
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(1, 77), cv::Size(77, 1), cv::Size(63, 2),
                              cv::Size(64, 3), cv::Size(65, 5), cv::Size(129, 7), cv::Size(321, 241)}) {
    cv::Mat values(size, CV_32FC1), first(size, CV_8UC1), second(size, CV_8UC1);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        values.at<float>(y, x) = value(rng);
        const int l = label(rng);
        first.at<unsigned char>(y, x) = static_cast<unsigned char>(l < 4 ? 0 : (l < 8 ? 255 : 128));
        second.at<unsigned char>(y, x) =
            static_cast<unsigned char>(l % 3 == 0 ? 0 : (l % 3 == 1 ? 255 : 128));
      }
    const cgpip::CodedMask a = cgpip::code_mask(first), b = cgpip::code_mask(second);
    for (const float t : {-1.0f, 0.0f, 100.0f, 127.5f, 255.0f}) {
      cgpip::Counts got_a, got_b;
      cgpip::count_thresholded(values, t, a, b, got_a, got_b);
      const cgpip::Counts want_a = cgpip::count_thresholded(values, t, a);
      const cgpip::Counts want_b = cgpip::count_thresholded(values, t, b);
      EXPECT_EQ(got_a.tp, want_a.tp) << size << " t=" << t;
      EXPECT_EQ(got_a.fp, want_a.fp) << size << " t=" << t;
      EXPECT_EQ(got_a.tn, want_a.tn) << size << " t=" << t;
      EXPECT_EQ(got_a.fn, want_a.fn) << size << " t=" << t;
      EXPECT_EQ(got_b.tp, want_b.tp) << size << " t=" << t;
      EXPECT_EQ(got_b.fp, want_b.fp) << size << " t=" << t;
      EXPECT_EQ(got_b.tn, want_b.tn) << size << " t=" << t;
      EXPECT_EQ(got_b.fn, want_b.fn) << size << " t=" << t;
    }
  }
}

TEST(Counts, ThresholdIsStrict) {
  cv::Mat values = (cv::Mat_<float>(1, 2) << 100.0f, 100.5f);
  cv::Mat mask = (cv::Mat_<unsigned char>(1, 2) << 255, 255);
  const cgpip::Counts c = cgpip::count_thresholded(values, 100.0f, mask);
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fn, 1);
}

}  // namespace

TEST(Metrics, IouF1PrecisionRecallOfKnownCounts) {
  cgpip::Counts c;
  c.tp = 30;
  c.fp = 10;
  c.fn = 20;
  c.tn = 940;
  const cgpip::Metrics m = cgpip::metrics(c);
  EXPECT_DOUBLE_EQ(m.iou, 30.0 / 60.0);
  EXPECT_DOUBLE_EQ(m.f1, 60.0 / 90.0);
  EXPECT_DOUBLE_EQ(m.precision, 30.0 / 40.0);
  EXPECT_DOUBLE_EQ(m.recall, 30.0 / 50.0);
  EXPECT_DOUBLE_EQ(m.mcc, cgpip::mcc(c));
}

TEST(Metrics, EmptyTruthAndEmptyPrediction) {
  cgpip::Counts nothing;
  nothing.tn = 100;  // no object, none found: perfect
  const auto a = cgpip::metrics(nothing);
  EXPECT_EQ(a.iou, 1.0);
  EXPECT_EQ(a.f1, 1.0);
  EXPECT_EQ(a.precision, 1.0);
  EXPECT_EQ(a.recall, 1.0);
  cgpip::Counts missed;
  missed.fn = 5;
  missed.tn = 95;  // an object, none found
  const auto b = cgpip::metrics(missed);
  EXPECT_EQ(b.iou, 0.0);
  EXPECT_EQ(b.precision, 0.0);
  EXPECT_EQ(b.recall, 0.0);
  cgpip::Counts false_alarm;
  false_alarm.fp = 5;
  false_alarm.tn = 95;  // no object, something found
  const auto c = cgpip::metrics(false_alarm);
  EXPECT_EQ(c.precision, 0.0);
  EXPECT_EQ(c.recall, 0.0);
  EXPECT_EQ(c.iou, 0.0);
}
