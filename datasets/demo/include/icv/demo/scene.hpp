// The demo scene's world: a camera looking down at a table (z = 0) with a wall behind it, the
// lighting of one shot, and the objects standing on the table. Units are metres; colours are BGR
// albedos in [0, 1], matching OpenCV's channel order so no conversion is needed when rendering.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "icv/base/rng.hpp"

namespace icv_demo {

using V3 = cv::Vec3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kWallY = 1.3;  // the wall stands at y = 1.3 m; the table top is z = 0

inline V3 normalized(const V3& v) { return v * (1.0 / std::sqrt(v.dot(v))); }
// Colours are written as familiar 0..255 RGB triples but stored as BGR in [0, 1].
inline V3 bgr(int r, int g, int b) { return {b / 255.0, g / 255.0, r / 255.0}; }

// A pinhole camera at `height` above the table, pitched down by `pitch_deg` and turned by
// `yaw_deg`, shifted sideways by `x_offset`.
struct Camera {
  V3 pos, right, up, fwd;
  double f = 1, cx = 0, cy = 0;  // focal length and principal point, in pixels

  Camera(cv::Size size, double height, double pitch_deg, double yaw_deg, double x_offset);
  double depth(const V3& p) const { return (p - pos).dot(fwd); }
  cv::Point2d project(const V3& p) const;
  V3 ray(double px, double py) const;  // direction through pixel position (px, py), not unit
};

struct Lighting {
  std::string name = "daylight";
  double brightness = 1.0;
  V3 cast{1, 1, 1};                      // BGR gains: colour temperature
  double azimuth = 135, elevation = 55;  // degrees; where the light comes from
  double ambient = 0.45;
  double gradient = 0.1, gradient_angle = 0;  // directional brightness ramp, +-gradient
  double vignette = 0.15;
  cv::Point2d vignette_centre{0, 0};          // relative to the image centre, in image sizes
  double shadow = 0.35, shadow_blur = 0.012;  // strength, blur sigma in image widths
  double noise = 2.0;                         // sensor noise sigma, 8-bit units

  V3 light_dir() const;
  // Diffuse shading normalised so the table top gets 1 under every light elevation.
  double shade(const V3& n) const;
};

// The two training conditions, and test condition k (deliberately unlike them; jittered).
Lighting daylight_lighting();
Lighting office_lighting();
Lighting test_lighting(int k, icv::Rng& rng);

struct Object {
  enum class Kind { kBox, kCylinder, kBall } kind = Kind::kBox;
  V3 base;                                          // centre of the footprint on the table
  double yaw = 0;                                   // radians
  double w = 0.1, d = 0.1, h = 0.1, r = 0.04;       // box extents; cylinder and ball radius r
  V3 colour{0.5, 0.5, 0.5}, accent{0.9, 0.9, 0.9};  // BGR albedo in [0, 1]
  int style = 0;      // box: 0 plain, 1 tea label, 2 big panel; cylinder: 0 plain, 1 can, 2 mug
  double handle = 0;  // mug handle direction, radians
  bool target = false;

  // Radius of a circle on the table that contains the footprint (for non-overlapping placement).
  double radius() const;
  std::array<V3, 8> corners() const;  // box corners; bit 0: +w, bit 1: +d, bit 2: top
  // `n` points on a horizontal circle of radius r * radius_scale at height z.
  std::vector<V3> rim(double z, double radius_scale = 1.0, int n = 40) const;
  // Points whose convex hull bounds the object (for shadows and visibility).
  std::vector<V3> hull_points() const;
};

struct Scene {
  Camera cam;
  std::vector<Object> objects;  // objects[0] is the target
};

// A random camera, the tea box and 3-6 distractors (always the ball). `typical` keeps camera and
// pose close to the training conditions. `size` is the rendering size, used to keep the target in
// view.
Scene random_scene(icv::Rng& rng, bool typical, cv::Size size);

}  // namespace icv_demo
