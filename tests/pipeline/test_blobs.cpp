// Blobs: connected components, largest first, with min-area, a cap, and morphological clean-up.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "icv/pipeline/blobs.hpp"

namespace {

TEST(Blobs, LargestFirstWithCentroidBoxAndArea) {
  cv::Mat mask = cv::Mat::zeros(100, 120, CV_8U);
  cv::rectangle(mask, cv::Rect(10, 20, 30, 10), cv::Scalar(255), cv::FILLED);  // 300 px
  cv::rectangle(mask, cv::Rect(70, 50, 20, 40), cv::Scalar(255), cv::FILLED);  // 800 px
  cv::rectangle(mask, cv::Rect(100, 5, 3, 3), cv::Scalar(255), cv::FILLED);    // 9 px
  const auto blobs = icv::find_blobs(mask, {});
  ASSERT_EQ(blobs.size(), 3u);
  EXPECT_EQ(blobs[0].area, 800);
  EXPECT_EQ(blobs[0].box, cv::Rect(70, 50, 20, 40));
  EXPECT_DOUBLE_EQ(blobs[0].centroid.x, 79.5);
  EXPECT_DOUBLE_EQ(blobs[0].centroid.y, 69.5);
  EXPECT_EQ(blobs[1].area, 300);
  EXPECT_EQ(blobs[2].area, 9);
}

TEST(Blobs, MinAreaAndMaxBlobs) {
  cv::Mat mask = cv::Mat::zeros(50, 50, CV_8U);
  for (int i = 0; i < 5; ++i)
    cv::rectangle(mask, cv::Rect(2 + 9 * i, 2, 1 + i, 5), cv::Scalar(255), cv::FILLED);
  EXPECT_EQ(icv::find_blobs(mask, {.min_area = 11}).size(), 3u);  // widths 3, 4, 5 -> 15, 20, 25
  const auto two = icv::find_blobs(mask, {.min_area = 1, .max_blobs = 2});
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].area, 25);
  EXPECT_EQ(two[1].area, 20);
  EXPECT_EQ(icv::find_blobs(mask, {.min_area = 1, .max_blobs = 0}).size(), 5u);
}

TEST(Blobs, DiagonalNeighboursAreOneBlob) {
  cv::Mat mask = cv::Mat::zeros(10, 10, CV_8U);
  for (int i = 0; i < 6; ++i) mask.at<uchar>(i, i) = 255;
  const auto blobs = icv::find_blobs(mask, {});
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_EQ(blobs[0].area, 6);
}

TEST(Blobs, OpeningRemovesSpecklesAndClosingJoinsParts) {
  cv::Mat mask = cv::Mat::zeros(60, 60, CV_8U);
  cv::rectangle(mask, cv::Rect(10, 10, 15, 20), cv::Scalar(255), cv::FILLED);
  cv::rectangle(mask, cv::Rect(26, 10, 15, 20), cv::Scalar(255), cv::FILLED);  // a 1-px gap
  mask.at<uchar>(50, 50) = 255;                                                // a speckle
  EXPECT_EQ(icv::find_blobs(mask, {}).size(), 3u);
  EXPECT_EQ(icv::find_blobs(mask, {.open_radius = 1}).size(), 2u);
  const auto cleaned = icv::find_blobs(mask, {.open_radius = 1, .close_radius = 1});
  ASSERT_EQ(cleaned.size(), 1u);
  EXPECT_EQ(cleaned[0].box, cv::Rect(10, 10, 31, 20));
}

TEST(Blobs, EqualAreasAreOrderedByPosition) {
  cv::Mat mask = cv::Mat::zeros(40, 40, CV_8U);
  cv::rectangle(mask, cv::Rect(30, 30, 4, 4), cv::Scalar(255), cv::FILLED);
  cv::rectangle(mask, cv::Rect(2, 30, 4, 4), cv::Scalar(255), cv::FILLED);
  cv::rectangle(mask, cv::Rect(20, 2, 4, 4), cv::Scalar(255), cv::FILLED);
  const auto blobs = icv::find_blobs(mask, {});
  ASSERT_EQ(blobs.size(), 3u);
  EXPECT_EQ(blobs[0].box.tl(), cv::Point(20, 2));
  EXPECT_EQ(blobs[1].box.tl(), cv::Point(2, 30));
  EXPECT_EQ(blobs[2].box.tl(), cv::Point(30, 30));
}

TEST(Blobs, EmptyAndFullMasks) {
  EXPECT_TRUE(icv::find_blobs(cv::Mat::zeros(8, 8, CV_8U), {}).empty());
  const auto full = icv::find_blobs(cv::Mat(8, 8, CV_8U, cv::Scalar(255)), {});
  ASSERT_EQ(full.size(), 1u);
  EXPECT_EQ(full[0].area, 64);
  EXPECT_TRUE(icv::find_blobs(cv::Mat(), {}).empty());
  EXPECT_THROW(icv::find_blobs(cv::Mat::zeros(4, 4, CV_32F), {}), std::invalid_argument);
}

}  // namespace
