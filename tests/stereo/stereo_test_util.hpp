// Helpers of the stereo tests: the two real pairs with their ground truth, and a synthetic
// rectified pair (a textured box at one disparity over a textured background at another).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "icv/stereo/disparity.hpp"
#include "icv/stereo/ground_truth.hpp"
#include "test_support.hpp"

// The test images as 8-bit BGR (an empty image fails the test that reads it).
inline cv::Mat read_colour(const std::filesystem::path& file) {
  return cv::imread(file.string(), cv::IMREAD_COLOR);
}

namespace stereo_test {

inline constexpr const char* kAloe = "stereo-opencv-aloe-and-chessboards/aloe";
inline constexpr const char* kMotorcycle = "stereo-middlebury2014-motorcycle-skimage";

struct RealPair {
  cv::Mat left, right;
  cv::Mat1f truth;
};

// aloeL/aloeR.jpg with aloeGT.png (8-bit, value = disparity, 0 = unknown; PROVENANCE.txt).
inline RealPair load_aloe(const std::filesystem::path& dir) {
  return {read_colour(dir / "aloeL.jpg"), read_colour(dir / "aloeR.jpg"),
          icv::stereo::read_ground_truth(dir / "aloeGT.png", 1.0)};
}

// motorcycle_left/right.png with motorcycle_disp.pfm (float, inf = unknown).
inline RealPair load_motorcycle(const std::filesystem::path& dir) {
  return {read_colour(dir / "motorcycle_left.png"), read_colour(dir / "motorcycle_right.png"),
          icv::stereo::read_ground_truth(dir / "motorcycle_disp.pfm")};
}

// Blurred random blocks: plenty of corners, and no repetition to confuse the matcher.
inline cv::Mat texture(cv::Size size, std::uint64_t seed, int block = 3) {
  cv::RNG rng(seed);
  cv::Mat coarse(size.height / block + 2, size.width / block + 2, CV_8UC1);
  rng.fill(coarse, cv::RNG::UNIFORM, 0, 256);
  cv::Mat fine;
  cv::resize(coarse, fine, cv::Size(coarse.cols * block, coarse.rows * block), 0, 0, cv::INTER_NEAREST);
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), 1.0);
  return fine(cv::Rect(0, 0, size.width, size.height)).clone();
}

struct SyntheticPair {
  cv::Mat left, right;  // 8-bit BGR
  cv::Mat1f truth;      // left-image disparity, exact
  cv::Rect box;
};

// A rectified pair (x_right = x_left - d): the background at disparity `background`, the box at
// `near` (larger: nearer), the box hiding the background in both views.
inline SyntheticPair box_pair(cv::Size size = {320, 240}, cv::Rect box = {120, 80, 80, 60}, int near = 20,
                              int background = 6, std::uint64_t seed = 1) {
  const cv::Mat bg = texture({size.width + background, size.height}, seed);
  const cv::Mat fg = texture(box.size(), seed + 1000);
  SyntheticPair p;
  p.box = box;
  cv::Mat left(size, CV_8UC1), right(size, CV_8UC1);
  p.truth.create(size);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const bool in_left = box.contains({x, y});
      left.at<uchar>(y, x) = in_left ? fg.at<uchar>(y - box.y, x - box.x) : bg.at<uchar>(y, x);
      p.truth(y, x) = static_cast<float>(in_left ? near : background);
      const bool in_right = box.contains({x + near, y});
      right.at<uchar>(y, x) =
          in_right ? fg.at<uchar>(y - box.y, x + near - box.x) : bg.at<uchar>(y, x + background);
    }
  }
  cv::cvtColor(left, p.left, cv::COLOR_GRAY2BGR);
  cv::cvtColor(right, p.right, cv::COLOR_GRAY2BGR);
  return p;
}

}  // namespace stereo_test
