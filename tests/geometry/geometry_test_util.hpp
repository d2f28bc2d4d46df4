// Helpers of the geometry tests: random robot poses within the joint limits, a typical iCub camera.
#pragma once

#include <random>

#include "icv/geometry/calibration.hpp"
#include "icv/geometry/stereo.hpp"

namespace geo_test {

namespace g = icv::geometry;

inline double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// Torso, neck and eye tilt anywhere within their links' limits; version and vergence such that
// both eye pans stay within theirs and the eyes fixate somewhere between about 0.25 m and infinity.
inline g::Encoders random_encoders(std::mt19937& rng, g::HeadVersion version = g::HeadVersion::v1) {
  const auto& chain = g::eye_chain(version, g::Eye::left);
  auto within = [&](int link) {
    return uniform(rng, chain[static_cast<std::size_t>(link)].min_deg,
                   chain[static_cast<std::size_t>(link)].max_deg);
  };
  g::Encoders e;
  e.torso_deg << within(2), within(1), within(0);  // yaw, roll, pitch
  e.head_deg << within(3), within(4), within(5), within(6), uniform(rng, -30.0, 30.0),
      uniform(rng, 0.0, 15.0);
  return e;
}

// Typical 320x240 iCub intrinsics (the facts page: fx about 229, cx 163, cy 124, k1 -0.4, k2 0.16).
inline g::PinholeCamera typical_camera() {
  return {320, 240, 229.0, 228.0, 163.0, 124.0, g::Distortion{-0.4, 0.16, 0.001, -0.0005}};
}

inline g::StereoCalibration typical_calibration() {
  return {typical_camera(),
          g::PinholeCamera(320, 240, 226.0, 227.0, 158.0, 118.0, {-0.38, 0.15, -0.0007, 0.0003}),
          std::nullopt, "typical"};
}

}  // namespace geo_test
