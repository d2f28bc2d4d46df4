// One labelled sample of the demo data set: a random scene rendered to an 8-bit image with its
// exact mask. Masks come from the same geometry as the image: the scene is rendered at kSuper
// times the output size, and a pixel's coverage by the visible target decides 0 / 255; partial
// coverage (the object's border) is 128, "don't care".
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "icv/demo/scene.hpp"

namespace icv_demo {

constexpr int kSuper = 2;  // supersampling: anti-aliasing, and exact partial coverage for masks

// What all images of one data set share: the table and the wall.
struct Room {
  std::uint64_t texture_seed = 0;
  V3 wood, wall;
  double plank = 0.12;  // plank width, metres
};

Room random_room(std::uint64_t seed);

struct Sample {
  cv::Mat image;  // CV_8UC3, BGR
  cv::Mat mask;   // CV_8UC1: 0 background, 128 don't care, 255 target
  bool train = false;
  std::string lighting;  // name of the lighting condition
};

// Sample `index` of the data set for `seed`: 0 and 1 are training images under the two typical
// conditions, the rest are test images under other lighting, poses and camera placements. Each
// index draws from its own random stream, so an image does not depend on how many are made.
Sample make_sample(std::uint64_t seed, const Room& room, int index, cv::Size size);

}  // namespace icv_demo
