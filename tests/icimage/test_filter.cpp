// icFilter: a hand-written filter is two lines and applies exactly as cgpip::apply_filter.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "cgpip/evaluate.hpp"
#include "cgpip/functions.hpp"
#include "icv/icimage/icimage.hpp"

namespace {

// The first example of docs/filters.md, verbatim.
struct BlueAbove150 : icv::icFilter {
  icv::icImage runFilter() override { return InputImages[Blue].threshold(150.0f); }
};

cv::Mat test_frame(cv::Size size, std::uint64_t seed) {
  cv::Mat image(size, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::circle(image, {size.width / 2, size.height / 2}, size.height / 4, cv::Scalar(230, 40, 20), cv::FILLED);
  return image;
}

TEST(IcFilter, BlueChannelThresholdedAt150) {
  const cv::Mat image = test_frame({97, 61}, 5);
  const cv::Mat mask = BlueAbove150().apply(image);
  std::vector<cv::Mat> bgr;
  cv::split(image, bgr);
  const cv::Mat expected = bgr[0] > 150;
  ASSERT_EQ(mask.type(), CV_8UC1);
  ASSERT_EQ(mask.size(), image.size());
  EXPECT_EQ(cv::countNonZero(mask != expected), 0);
  EXPECT_GT(cv::countNonZero(mask), 0);
  EXPECT_LT(cv::countNonZero(mask), static_cast<int>(mask.total()));
}

TEST(IcFilter, AppliesAsTheInterpreterAtAWorkingScale) {
  // The same filter as a genome: THRESHOLD(B, 150) thresholded at 0, at a working scale of 40.
  cgpip::LoadedGenome g;
  cgpip::NodeGenes n;
  n.function = cgpip::function_index("THRESHOLD");
  n.in0 = 3;
  n.params.p0 = 150.0f;
  g.genome.nodes = {n};
  g.genome.output = 0;
  g.genome.threshold = 0.0f;
  g.max_side = 40;
  g.mcc = 0.5;
  struct Scaled : BlueAbove150 {
    int maxSide() const override { return 40; }
  };
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const cv::Mat image = test_frame({97 + static_cast<int>(seed), 61}, seed);
    const cv::Mat mine = Scaled().apply(image), reference = cgpip::apply_filter(g, image);
    ASSERT_EQ(mine.size(), image.size());
    EXPECT_EQ(cv::countNonZero(mine != reference), 0) << "seed " << seed;
    // The unscaled filter differs: the scale really was applied.
    if (seed == 1) {
      EXPECT_NE(cv::countNonZero(BlueAbove150().apply(image) != mine), 0);
    }
  }
}

TEST(IcFilter, RejectsAnOutputOfAnotherSize) {
  struct Wrong : icv::icFilter {
    icv::icImage runFilter() override { return icv::icImage(cv::Mat(3, 3, CV_32F, cv::Scalar(0))); }
  };
  EXPECT_THROW(Wrong().apply(test_frame({20, 10}, 1)), std::invalid_argument);
  EXPECT_THROW(BlueAbove150().apply(cv::Mat()), std::invalid_argument);
}

}  // namespace
