// Bad input to the segmentation: pairs of different sizes or types, a fixation off the image
// (exceptions naming the problem); an empty scene, a scene the other eye does not see, a fixation
// far from any feature, a cluster too small to train on, a margin leaving no background (results
// with ok = false, a reason and no mask). Never a crash, never a made-up segmentation.
#include <gtest/gtest.h>

#include "icv/base/error.hpp"
#include "icv/stereo/segment.hpp"
#include "stereo_test_util.hpp"

namespace {

namespace st = icv::stereo;

std::string segment_error(const cv::Mat& l, const cv::Mat& r, cv::Point fixation) {
  try {
    st::segment_at(l, r, fixation);
  } catch (const icv::InputError& e) {
    return e.what();
  }
  return "";
}

void expect_failed(const st::SegmentResult& r, st::SegmentFailure failure, const std::string& words) {
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.failure, failure) << st::to_string(r.failure) << ": " << r.reason;
  EXPECT_NE(r.reason.find(words), std::string::npos) << r.reason;
  EXPECT_TRUE(r.training_mask.empty());
}

TEST(SegmentBadInput, PairsOfDifferentSizesOrTypes) {
  const auto pair = stereo_test::box_pair();
  cv::Mat smaller;
  cv::resize(pair.right, smaller, {300, 240});
  EXPECT_NE(
      segment_error(pair.left, smaller, {10, 10}).find("the left image is 320x240 but the right is 300x240"),
      std::string::npos);
  cv::Mat grey;
  cv::cvtColor(pair.right, grey, cv::COLOR_BGR2GRAY);
  EXPECT_NE(segment_error(pair.left, grey, {10, 10}).find("differ in type"), std::string::npos);
  EXPECT_NE(segment_error(cv::Mat(), pair.right, {10, 10}).find("empty"), std::string::npos);
  const cv::Mat f(240, 320, CV_32FC3, cv::Scalar::all(0));
  EXPECT_NE(segment_error(f, f, {10, 10}).find("8-bit"), std::string::npos);
}

TEST(SegmentBadInput, FixationOffTheImage) {
  const auto pair = stereo_test::box_pair();
  for (const cv::Point p : {cv::Point(-1, 10), cv::Point(320, 10), cv::Point(10, 240)}) {
    EXPECT_NE(segment_error(pair.left, pair.right, p).find("outside the 320x240 image"), std::string::npos);
  }
}

TEST(SegmentBadInput, AnEmptySceneHasNoFeatures) {
  const cv::Mat blank(240, 320, CV_8UC3, cv::Scalar(90, 120, 150));
  expect_failed(st::segment_at(blank, blank, {160, 120}), st::SegmentFailure::no_features, "left image");
  // Sensor noise alone stays under FAST's threshold.
  cv::Mat noisy = blank.clone();
  cv::randn(noisy, cv::Scalar::all(0), cv::Scalar::all(2));
  noisy += blank;
  expect_failed(st::segment_at(noisy, noisy, {160, 120}), st::SegmentFailure::no_features, "textureless");
  // Texture in one eye only.
  const auto pair = stereo_test::box_pair();
  const st::SegmentResult r = st::segment_at(pair.left, blank, {160, 110});
  expect_failed(r, st::SegmentFailure::no_features, "right image");
  EXPECT_GT(r.left_features, 100);
}

TEST(SegmentBadInput, TheOtherEyeSeesAnotherScene) {
  cv::Mat a, b;
  cv::cvtColor(stereo_test::texture({320, 240}, 7), a, cv::COLOR_GRAY2BGR);
  cv::cvtColor(stereo_test::texture({320, 240}, 8), b, cv::COLOR_GRAY2BGR);
  const st::SegmentResult r = st::segment_at(a, b, {160, 120});
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.failure == st::SegmentFailure::no_matches || r.failure == st::SegmentFailure::no_cluster ||
              r.failure == st::SegmentFailure::cluster_too_small)
      << st::to_string(r.failure);
  EXPECT_TRUE(r.training_mask.empty());
}

TEST(SegmentBadInput, FixationFarFromEveryFeature) {
  // A textured box on a blank background: the fixation in the blank corner.
  const auto textured = stereo_test::box_pair();
  cv::Mat left(240, 320, CV_8UC3, cv::Scalar::all(128)), right = left.clone();
  const cv::Rect box = textured.box;
  textured.left(box).copyTo(left(box));
  textured.left(box).copyTo(right(box - cv::Point(20, 0)));
  expect_failed(st::segment_at(left, right, {10, 230}), st::SegmentFailure::no_cluster,
                "no matched feature within");
  // At the box it works.
  const st::SegmentResult ok = st::segment_at(left, right, {160, 110});
  EXPECT_TRUE(ok.ok) << ok.reason;
  EXPECT_NEAR(ok.disparity, 20.0f, 0.5f);
}

TEST(SegmentBadInput, AClusterTooSmallToTrainOn) {
  // A small box (14 x 12 px) at its own disparity over a textured background.
  const auto pair = stereo_test::box_pair({320, 240}, {150, 100, 14, 12}, 20, 6, 3);
  const st::SegmentResult r = st::segment_at(pair.left, pair.right, {157, 106});
  expect_failed(r, st::SegmentFailure::cluster_too_small, "too small to train on");
  // What it found is still reported, in the box.
  ASSERT_FALSE(r.cluster.empty());
  EXPECT_LT(static_cast<int>(r.cluster.size()), 8);
}

TEST(SegmentBadInput, NoBackgroundLeft) {
  const auto pair = stereo_test::box_pair();
  st::SegmentOptions wide;
  wide.margin = 200;
  expect_failed(st::segment_at(pair.left, pair.right, {160, 110}, wide), st::SegmentFailure::no_background,
                "no background");
}

TEST(SegmentBadInput, FailureNames) {
  EXPECT_STREQ(st::to_string(st::SegmentFailure::no_features), "no_features");
  EXPECT_STREQ(st::to_string(st::SegmentFailure::cluster_too_small), "cluster_too_small");
}

}  // namespace
