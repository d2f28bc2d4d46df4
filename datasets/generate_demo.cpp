// icv-make-demo: renders the project's own demo data set, so `make demo` needs no external data.
//
// Each image is a table scene seen by a camera looking down at it: a wood table top in
// perspective, a wall behind, distractor objects (cans, mugs, boxes, a yellow-green ball) and the
// target, a green tea box with a lighter label stripe. Lighting changes between images (brightness,
// colour cast, light direction, directional gradient, vignetting, soft shadows, sensor noise).
// Images 000 and 001 (training) use two typical conditions; the rest (test) use other lighting,
// poses and camera placements. Masks come from the same geometry: the scene is rendered at 2x and
// a pixel's coverage by the visible target decides 0 / 255, partial coverage is 128 (don't care).
//
// Everything random comes from std::mt19937_64 with our own mapping to numbers (std
// distributions differ between standard libraries), so a seed gives the same bytes everywhere.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "cgpip/dataset.hpp"
#include "cgpip/version.hpp"

namespace fs = std::filesystem;

namespace {

constexpr int kSuper = 2;  // supersampling: anti-aliasing, and exact partial coverage for masks
constexpr double kPi = 3.14159265358979323846;
constexpr double kWallY = 1.3;  // the wall stands at y = 1.3 m; the table top is z = 0
using V3 = cv::Vec3d;

V3 normalized(const V3& v) { return v * (1.0 / std::sqrt(v.dot(v))); }

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int integer(int lo, int hi) { return lo + static_cast<int>(uniform() * (hi - lo + 1)); }
  bool chance(double p) { return uniform() < p; }
  // Irwin-Hall approximation of N(0, 1): no libm call, so bit-identical on every platform.
  double normal() {
    double s = 0.0;
    for (int k = 0; k < 12; ++k) s += uniform();
    return s - 6.0;
  }
  std::uint64_t bits() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

std::uint64_t mix64(std::uint64_t x) {  // splitmix64 finaliser
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

double lattice(std::uint64_t seed, std::int64_t ix, std::int64_t iy) {
  const std::uint64_t h =
      mix64(seed ^ mix64(static_cast<std::uint64_t>(ix) * 0x632BE59BD9B4E019ULL +
                         static_cast<std::uint64_t>(iy)));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

double value_noise(std::uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const double a = lattice(seed, ix, iy), b = lattice(seed, ix + 1, iy);
  const double c = lattice(seed, ix, iy + 1), d = lattice(seed, ix + 1, iy + 1);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

double fbm(std::uint64_t seed, double x, double y, int octaves) {  // in [0, 1)
  double sum = 0.0, amplitude = 1.0, norm = 0.0;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * value_noise(seed + static_cast<std::uint64_t>(o), x, y);
    norm += amplitude;
    amplitude *= 0.5;
    x *= 2.03;
    y *= 2.03;
  }
  return sum / norm;
}

struct Camera {
  V3 pos, right, up, fwd;
  double f = 1, cx = 0, cy = 0;

  Camera(cv::Size size, double height, double pitch_deg, double yaw_deg, double x_offset) {
    const double p = pitch_deg * kPi / 180, y = yaw_deg * kPi / 180;
    auto yawed = [&](V3 v) {
      return V3(v[0] * std::cos(y) - v[1] * std::sin(y), v[0] * std::sin(y) + v[1] * std::cos(y),
                v[2]);
    };
    pos = V3(x_offset, 0, height);
    fwd = yawed(V3(0, std::cos(p), -std::sin(p)));
    up = yawed(V3(0, std::sin(p), std::cos(p)));
    right = yawed(V3(1, 0, 0));
    f = 0.95 * size.width;
    cx = size.width / 2.0;
    cy = size.height / 2.0;
  }
  double depth(const V3& p) const { return (p - pos).dot(fwd); }
  cv::Point2d project(const V3& p) const {
    const V3 v = p - pos;
    const double z = v.dot(fwd);
    return {cx + f * v.dot(right) / z, cy - f * v.dot(up) / z};
  }
  V3 ray(double px, double py) const {
    return fwd + right * ((px - cx) / f) - up * ((py - cy) / f);
  }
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

  V3 light_dir() const {
    const double a = azimuth * kPi / 180, e = elevation * kPi / 180;
    return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
  }
  // Diffuse shading normalised so the table top gets 1 under every light elevation.
  double shade(const V3& n) const {
    const V3 l = light_dir();
    const double direct = std::max(0.0, n.dot(l)) / std::max(0.2, l[2]);
    return std::min(1.5, ambient + (1 - ambient) * direct);
  }
};

Lighting daylight_lighting() { return {}; }
Lighting office_lighting() {
  Lighting l;
  l.name = "office";
  l.brightness = 0.92;
  l.cast = {0.92, 1.0, 1.06};
  l.azimuth = 60;
  l.elevation = 65;
  l.ambient = 0.55;
  l.gradient = 0.15;
  l.gradient_angle = 200;
  l.vignette = 0.2;
  l.shadow = 0.3;
  l.shadow_blur = 0.02;
  l.noise = 3;
  return l;
}

// Test conditions, deliberately unlike the two training conditions; jittered per image.
Lighting test_lighting(int k, Rng& rng) {
  Lighting l;
  switch (k % 6) {
    case 0:
      l = {"dim-tungsten", 0.55, {0.68, 0.92, 1.22}, 100, 45, 0.5, 0.25, 30, 0.35, {0.1, 0}, 0.4,
           0.015,          6};
      break;
    case 1:
      l = {"cool-overcast",
           0.95,
           {1.15, 1.02, 0.86},
           200,
           70,
           0.75,
           0.1,
           90,
           0.2,
           {0, 0},
           0.15,
           0.04,
           3};
      break;
    case 2:
      l = {"low-sun", 1.1, {0.88, 1.0, 1.12}, 20, 22, 0.35, 0.45, 0, 0.15, {0, 0}, 0.55, 0.006, 3};
      break;
    case 3:
      l = {"overexposed", 1.35, {1.0, 1.0, 1.0}, 150, 60,    0.5, 0.1,
           120,           0.1,  {0, 0},          0.3, 0.012, 2};
      break;
    case 4:
      l = {"dusk-vignette",
           0.7,
           {1.12, 0.95, 1.02},
           250,
           40,
           0.45,
           0.2,
           270,
           0.6,
           {-0.1, 0.05},
           0.35,
           0.02,
           8};
      break;
    default:
      l = {"spot-lamp", 0.85, {0.95, 1.0, 1.04}, 300,  50,   0.3, 0.3,
           315,         0.5,  {0.2, -0.1},       0.45, 0.01, 4};
      break;
  }
  l.brightness *= rng.uniform(0.92, 1.08);
  l.azimuth += rng.uniform(-25, 25);
  l.elevation = std::clamp(l.elevation + rng.uniform(-6, 6), 15.0, 80.0);
  l.gradient_angle += rng.uniform(-40, 40);
  for (int c = 0; c < 3; ++c) l.cast[c] *= rng.uniform(0.97, 1.03);
  l.noise *= rng.uniform(0.85, 1.15);
  return l;
}

struct Object {
  enum class Kind { kBox, kCylinder, kBall } kind = Kind::kBox;
  V3 base;                                          // centre of the footprint on the table
  double yaw = 0;                                   // radians
  double w = 0.1, d = 0.1, h = 0.1, r = 0.04;       // box extents; cylinder and ball radius r
  V3 colour{0.5, 0.5, 0.5}, accent{0.9, 0.9, 0.9};  // BGR albedo in [0, 1]
  int style = 0;      // box: 0 plain, 1 tea label, 2 big panel; cylinder: 0 plain, 1 can, 2 mug
  double handle = 0;  // mug handle direction, radians
  bool target = false;

  double radius() const {
    if (kind == Kind::kBox) return 0.5 * std::hypot(w, d);
    return kind == Kind::kCylinder && style == 2 ? r + 0.025 : r;
  }
  std::array<V3, 8> corners() const {
    const V3 a(std::cos(yaw), std::sin(yaw), 0), b(-std::sin(yaw), std::cos(yaw), 0);
    std::array<V3, 8> c;
    for (int k = 0; k < 8; ++k) {
      c[k] = base + a * ((k & 1 ? 0.5 : -0.5) * w) + b * ((k & 2 ? 0.5 : -0.5) * d) +
             V3(0, 0, k & 4 ? h : 0);
    }
    return c;
  }
  std::vector<V3> rim(double z, double radius_scale = 1.0, int n = 40) const {
    std::vector<V3> p;
    for (int k = 0; k < n; ++k) {
      const double t = 2 * kPi * k / n;
      p.push_back(base + V3(r * radius_scale * std::cos(t), r * radius_scale * std::sin(t), z));
    }
    return p;
  }
  // Points whose convex hull bounds the object (for shadows).
  std::vector<V3> hull_points() const {
    if (kind == Kind::kBox) {
      const auto c = corners();
      return {c.begin(), c.end()};
    }
    if (kind == Kind::kCylinder) {
      auto p = rim(0);
      const auto top = rim(h);
      p.insert(p.end(), top.begin(), top.end());
      return p;
    }
    std::vector<V3> p;
    for (int i = 0; i <= 6; ++i) {
      for (int j = 0; j < 12; ++j) {
        const double el = kPi * i / 6 - kPi / 2, az = 2 * kPi * j / 12;
        p.push_back(base + V3(0, 0, r) +
                    V3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)) * r);
      }
    }
    return p;
  }
};

class Renderer {
 public:
  Renderer(cv::Size size, const Camera& cam, const Lighting& light, std::uint64_t texture_seed)
      : colour_(size, cv::Vec3f(0, 0, 0)),
        id_(size, 0),
        table_(size, 0),
        cam_(cam),
        light_(light),
        seed_(texture_seed) {}

  const cv::Mat3f& colour() const { return colour_; }
  const cv::Mat1b& ids() const { return id_; }

  void background(const V3& wood, const V3& wall, double plank_width) {
    for (int y = 0; y < colour_.rows; ++y) {
      for (int x = 0; x < colour_.cols; ++x) {
        const V3 d = cam_.ray(x + 0.5, y + 0.5);
        double t = d[2] < 0 ? -cam_.pos[2] / d[2] : 1e9;
        V3 p = cam_.pos + d * t;
        V3 c;
        if (p[1] < kWallY) {
          table_(y, x) = 1;
          c = wood_at(p[0], p[1], wood, plank_width) * light_.shade(V3(0, 0, 1));
          if (kWallY - p[1] < 0.012) c *= 0.55;  // the table's back edge
        } else {
          t = (kWallY - cam_.pos[1]) / d[1];
          p = cam_.pos + d * t;
          const double plaster = 0.93 + 0.07 * fbm(seed_ + 11, p[0] * 9, p[2] * 9, 3);
          const double corner = 1 - 0.3 * std::exp(-std::max(0.0, p[2]) / 0.06);  // occlusion
          c = wall * (plaster * corner * std::max(0.55, light_.shade(V3(0, -1, 0))));
        }
        colour_(y, x) =
            cv::Vec3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
      }
    }
  }

  // Soft cast shadows and contact shadows of all objects, darkening the table only.
  void shadows(const std::vector<Object>& objects) {
    cv::Mat1f cast(colour_.size(), 0.0f), contact(colour_.size(), 0.0f);
    const V3 l = light_.light_dir();
    for (const auto& o : objects) {
      std::vector<cv::Point2f> shadow_pts, foot_pts;
      for (const V3& p : o.hull_points()) {
        shadow_pts.push_back(cv::Point2f(cam_.project(p - l * (p[2] / l[2]))));
        if (p[2] < 1e-9 || o.kind == Object::Kind::kBall) {
          const V3 q = o.kind == Object::Kind::kBall ? o.base + (p - o.base) * 0.6 : p;
          foot_pts.push_back(cv::Point2f(cam_.project(V3(q[0], q[1], 0))));
        }
      }
      fill_hull(cast, shadow_pts);
      fill_hull(contact, foot_pts);
    }
    const double w = colour_.cols;
    cv::GaussianBlur(cast, cast, cv::Size(), std::max(0.5, light_.shadow_blur * w));
    cv::GaussianBlur(contact, contact, cv::Size(), 0.008 * w);
    for (int y = 0; y < colour_.rows; ++y) {
      for (int x = 0; x < colour_.cols; ++x) {
        if (!table_(y, x)) continue;
        const double s = std::min(0.85, light_.shadow * cast(y, x) + 0.35 * contact(y, x));
        colour_(y, x) *= static_cast<float>(1 - s);
      }
    }
  }

  void draw(const Object& o, std::uint8_t id) {
    switch (o.kind) {
      case Object::Kind::kBox:
        return draw_box(o, id);
      case Object::Kind::kCylinder:
        return draw_cylinder(o, id);
      case Object::Kind::kBall:
        return draw_ball(o, id);
    }
  }

 private:
  V3 wood_at(double u, double v, const V3& base, double plank_width) const {
    const double q = u / plank_width + 0.37;
    const double plank = std::floor(q), local = q - plank;
    const auto pk = static_cast<std::int64_t>(plank);
    const double tone = 0.86 + 0.2 * lattice(seed_, pk, 7);
    const double warp = fbm(seed_ + 1, u * 3, v * 0.6 + static_cast<double>(pk) * 5, 3);
    const double grain = 0.5 + 0.5 * std::sin(2 * kPi * (u * 38 + warp * 4 + plank * 0.37));
    const double fine = fbm(seed_ + 5, u * 60, v * 6, 2);
    double k = tone * (0.8 + 0.13 * grain + 0.12 * fine);
    if (local < 0.006 / plank_width || local > 1 - 0.003 / plank_width) k *= 0.6;  // gaps
    return base * k;
  }

  template <class Points>
  static void fill_hull(cv::Mat1f& target, const Points& pts) {
    if (pts.size() < 3) return;
    std::vector<cv::Point2f> hull;
    cv::convexHull(pts, hull);
    std::vector<cv::Point> fixed;
    for (const auto& p : hull) fixed.emplace_back(cvRound(p.x * 16), cvRound(p.y * 16));
    cv::fillConvexPoly(target, fixed, cv::Scalar(1.0), cv::LINE_8, 4);
  }

  // Rasterises a shape (drawn by `paint` into a local 8-bit mask) and colours its pixels.
  template <class Paint, class Shader>
  void paint_region(cv::Rect box, Paint&& paint, std::uint8_t id, Shader&& shader) {
    box &= cv::Rect(0, 0, colour_.cols, colour_.rows);
    if (box.empty()) return;
    cv::Mat1b local(box.size(), 0);
    paint(local, box.tl());
    for (int y = 0; y < local.rows; ++y) {
      for (int x = 0; x < local.cols; ++x) {
        if (!local(y, x)) continue;
        const int gx = x + box.x, gy = y + box.y;
        const V3 c = shader(gx + 0.5, gy + 0.5);
        colour_(gy, gx) =
            cv::Vec3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
        id_(gy, gx) = id;
      }
    }
  }

  template <class Shader>
  void fill_polygon(const std::vector<cv::Point2d>& poly, std::uint8_t id, Shader&& shader) {
    if (poly.size() < 3) return;
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const auto& p : poly) {
      x0 = std::min(x0, p.x);
      y0 = std::min(y0, p.y);
      x1 = std::max(x1, p.x);
      y1 = std::max(y1, p.y);
    }
    x0 = std::clamp(x0, -1.0, colour_.cols + 1.0);
    x1 = std::clamp(x1, -1.0, colour_.cols + 1.0);
    y0 = std::clamp(y0, -1.0, colour_.rows + 1.0);
    y1 = std::clamp(y1, -1.0, colour_.rows + 1.0);
    const cv::Rect box(
        cv::Point(static_cast<int>(std::floor(x0)), static_cast<int>(std::floor(y0))),
        cv::Point(static_cast<int>(std::ceil(x1)) + 1, static_cast<int>(std::ceil(y1)) + 1));
    auto paint = [&](cv::Mat1b& local, cv::Point origin) {
      std::vector<cv::Point> fixed;  // 4 fractional bits: sub-pixel accurate edges
      for (const auto& p : poly) {
        fixed.emplace_back(cvRound((p.x - origin.x) * 16), cvRound((p.y - origin.y) * 16));
      }
      cv::fillPoly(local, std::vector<std::vector<cv::Point>>{fixed}, cv::Scalar(255), cv::LINE_8,
                   4);
    };
    paint_region(box, paint, id, shader);
  }

  std::vector<cv::Point2d> project(const std::vector<V3>& pts) const {
    std::vector<cv::Point2d> out;
    for (const auto& p : pts) out.push_back(cam_.project(p));
    return out;
  }

  V3 textured(const V3& albedo, double shade, double px, double py, double amount) const {
    return albedo * (shade * (1 + amount * (fbm(seed_ + 21, px * 0.08, py * 0.08, 2) - 0.5)));
  }

  void draw_box(const Object& o, std::uint8_t id) {
    const auto c = o.corners();
    // Faces as (corner s0t0, s1t0, s1t1, s0t1): t runs bottom to top on the sides.
    const std::array<std::array<int, 4>, 5> faces = {
        {{0, 2, 6, 4}, {3, 1, 5, 7}, {1, 0, 4, 5}, {2, 3, 7, 6}, {4, 5, 7, 6}}};
    for (std::size_t fi = 0; fi < faces.size(); ++fi) {
      const auto& f = faces[fi];
      const V3 centre = (c[f[0]] + c[f[1]] + c[f[2]] + c[f[3]]) * 0.25;
      const V3 n = normalized(centre - (o.base + V3(0, 0, o.h / 2)));  // box is convex
      if ((cam_.pos - centre).dot(n) <= 0) continue;                   // back face
      const double shade = light_.shade(n);
      auto quad = [&](double s0, double s1, double t0, double t1) {
        auto at = [&](double s, double t) {
          return c[f[0]] * ((1 - s) * (1 - t)) + c[f[1]] * (s * (1 - t)) + c[f[2]] * (s * t) +
                 c[f[3]] * ((1 - s) * t);
        };
        return project({at(s0, t0), at(s1, t0), at(s1, t1), at(s0, t1)});
      };
      auto flat = [&](const V3& albedo, double texture) {
        return [&, albedo, texture](double px, double py) {
          return textured(albedo, shade, px, py, texture);
        };
      };
      fill_polygon(quad(0, 1, 0, 1), id, flat(o.colour, 0.08));
      const bool top = fi == 4, long_side = fi == 2 || fi == 3;
      if (o.style == 1) {  // tea box: label stripe round the sides, a label and marks on top
        if (!top) {
          fill_polygon(quad(0, 1, 0.36, 0.64), id, flat(o.accent, 0.04));
          if (long_side) {
            for (double s : {0.12, 0.42, 0.7}) {
              fill_polygon(quad(s, s + 0.16, 0.45, 0.55), id, flat(o.colour * 0.55, 0.1));
            }
          }
        } else {
          fill_polygon(quad(0.22, 0.78, 0.25, 0.75), id, flat(o.accent, 0.04));
          fill_polygon(quad(0.35, 0.65, 0.42, 0.58), id, flat(o.colour * 0.8, 0.1));
        }
      } else if (o.style == 2 && !top) {  // product box: a big panel of another colour
        fill_polygon(quad(0.1, 0.9, 0.15, 0.7), id, flat(o.accent, 0.06));
      }
    }
  }

  void draw_cylinder(const Object& o, std::uint8_t id) {
    V3 toward = cam_.pos - o.base;
    toward[2] = 0;
    toward = normalized(toward);
    const V3 side(-toward[1], toward[0], 0);
    const cv::Point2d a0 = cam_.project(o.base), a1 = cam_.project(o.base + V3(0, 0, o.h));
    auto body_shader = [&](const V3& albedo) {
      return [&, albedo](double px, double py) {
        const double t = std::clamp((py - a0.y) / (a1.y - a0.y), 0.0, 1.0);
        const double ax = a0.x + t * (a1.x - a0.x);
        const double half = cam_.f * o.r / cam_.depth(o.base + V3(0, 0, o.h * t));
        const double s = std::clamp((px - ax) / half, -1.0, 1.0);
        const V3 n = toward * std::sqrt(1 - s * s) + side * s;
        return textured(albedo, light_.shade(n) * (0.85 + 0.15 * std::sqrt(1 - s * s)), px, py,
                        0.04);
      };
    };
    auto front_band = [&](double z0, double z1) {  // the visible part of a ring of the side
      std::vector<V3> pts;
      for (int k = 0; k <= 24; ++k) {
        const double phi = -kPi / 2 + kPi * k / 24;
        pts.push_back(o.base + (toward * std::cos(phi) + side * std::sin(phi)) * o.r +
                      V3(0, 0, z1));
      }
      for (int k = 24; k >= 0; --k) {
        const double phi = -kPi / 2 + kPi * k / 24;
        pts.push_back(o.base + (toward * std::cos(phi) + side * std::sin(phi)) * o.r +
                      V3(0, 0, z0));
      }
      return project(pts);
    };
    const V3 hdir(std::cos(o.handle), std::sin(o.handle), 0);
    const bool handle_behind = hdir.dot(toward) < 0;
    if (o.style == 2 && handle_behind) draw_handle(o, id, hdir, side);
    auto rims = o.rim(0);
    const auto top = o.rim(o.h);
    rims.insert(rims.end(), top.begin(), top.end());
    std::vector<cv::Point2f> pts;
    for (const auto& p : project(rims)) pts.emplace_back(p);
    std::vector<cv::Point2f> hull;
    cv::convexHull(pts, hull);
    std::vector<cv::Point2d> hull_d(hull.begin(), hull.end());
    fill_polygon(hull_d, id, body_shader(o.colour));
    if (o.style == 1) fill_polygon(front_band(o.h * 0.3, o.h * 0.7), id, body_shader(o.accent));
    const double top_shade = light_.shade(V3(0, 0, 1));
    auto flat = [&](const V3& albedo) {
      return
          [&, albedo](double px, double py) { return textured(albedo, top_shade, px, py, 0.05); };
    };
    if (o.style == 2) {  // mug: rim, then the darker inside
      fill_polygon(project(o.rim(o.h)), id, flat(o.colour));
      fill_polygon(project(o.rim(o.h, 0.86)), id, flat(o.colour * 0.45));
      if (!handle_behind) draw_handle(o, id, hdir, side);
    } else {  // can: metal lid
      fill_polygon(project(o.rim(o.h)), id, flat(V3(0.72, 0.72, 0.74)));
      fill_polygon(project(o.rim(o.h, 0.8)), id, flat(V3(0.6, 0.6, 0.62)));
    }
  }

  void draw_handle(const Object& o, std::uint8_t id, const V3& dir, const V3& side) {
    const V3 centre = o.base + dir * (o.r + 0.013) + V3(0, 0, 0.55 * o.h);
    const cv::Point2d c = cam_.project(centre);
    const double scale = cam_.f / cam_.depth(centre);
    const double hw = std::max(1.5, scale * 0.016 * std::abs(dir.dot(side))), hh = scale * 0.022;
    const int thick = std::max(2, static_cast<int>(std::lround(scale * 0.007)));
    const int ext = static_cast<int>(std::ceil(std::max(hw, hh))) + thick + 2;
    const cv::Rect box(static_cast<int>(c.x) - ext, static_cast<int>(c.y) - ext, 2 * ext, 2 * ext);
    auto paint = [&](cv::Mat1b& local, cv::Point origin) {
      cv::ellipse(local, cv::Point(cvRound((c.x - origin.x) * 16), cvRound((c.y - origin.y) * 16)),
                  cv::Size(cvRound(hw * 16), cvRound(hh * 16)), 0, 0, 360, cv::Scalar(255), thick,
                  cv::LINE_8, 4);
    };
    const double shade = light_.shade(dir);
    paint_region(box, paint, id, [&](double px, double py) {
      return textured(o.colour * 0.9, shade, px, py, 0.04);
    });
  }

  void draw_ball(const Object& o, std::uint8_t id) {
    const V3 centre = o.base + V3(0, 0, o.r);
    const cv::Point2d c = cam_.project(centre);
    const double rho = cam_.f * o.r / cam_.depth(centre);
    std::vector<cv::Point2d> circle;
    for (int k = 0; k < 64; ++k) {
      circle.push_back(
          c + cv::Point2d(rho * std::cos(2 * kPi * k / 64), rho * std::sin(2 * kPi * k / 64)));
    }
    const V3 half = normalized(light_.light_dir() - cam_.fwd);
    const double ca = std::cos(o.yaw), sa = std::sin(o.yaw);
    fill_polygon(circle, id, [&](double px, double py) {
      const double dx = std::clamp((px - c.x) / rho, -1.0, 1.0),
                   dy = std::clamp((py - c.y) / rho, -1.0, 1.0);
      const double nz = std::sqrt(std::max(0.0, 1 - dx * dx - dy * dy));
      const V3 n = cam_.right * dx - cam_.up * dy - cam_.fwd * nz;
      // A tennis-ball seam: a curve fixed to the (rotated) ball.
      const V3 nl(n[0] * ca - n[1] * sa, n[0] * sa + n[1] * ca, n[2]);
      const bool seam = std::abs(nl[2] - 0.45 * std::cos(2 * std::atan2(nl[1], nl[0]))) < 0.07;
      const double spec = std::pow(std::max(0.0, n.dot(half)), 30) * 0.25;
      const V3 albedo = seam ? o.accent : o.colour;
      return textured(albedo, light_.shade(n), px, py, 0.12) + V3(spec, spec, spec);
    });
  }

  cv::Mat3f colour_;
  cv::Mat1b id_, table_;
  Camera cam_;
  Lighting light_;
  std::uint64_t seed_;
};

V3 bgr(int r, int g, int b) { return {b / 255.0, g / 255.0, r / 255.0}; }

// Distractor catalogue; the ball is always present (yellow-green, a trap for "G > t").
Object distractor(int kind, Rng& rng) {
  Object o;
  auto jitter = [&](V3 c) {
    for (int k = 0; k < 3; ++k) c[k] = std::clamp(c[k] * rng.uniform(0.9, 1.1), 0.0, 1.0);
    return c;
  };
  o.yaw = rng.uniform(0, kPi);
  switch (kind) {
    case 0:  // tennis ball
      o.kind = Object::Kind::kBall;
      o.r = rng.uniform(0.032, 0.04);
      o.colour = jitter(bgr(178, 214, 48));
      o.accent = bgr(235, 235, 220);
      break;
    case 1:  // red can with a white band
      o.kind = Object::Kind::kCylinder;
      o.style = 1;
      o.r = 0.033;
      o.h = rng.uniform(0.11, 0.125);
      o.colour = jitter(bgr(190, 30, 35));
      o.accent = bgr(235, 230, 225);
      break;
    case 2:  // blue mug
    case 3:  // teal mug: green-ish hue, wrong shape
    case 4:  // white cup
      o.kind = Object::Kind::kCylinder;
      o.style = 2;
      o.r = rng.uniform(0.036, 0.043);
      o.h = rng.uniform(0.08, 0.095);
      o.handle = rng.uniform(0, 2 * kPi);
      o.colour = jitter(kind == 2   ? bgr(40, 80, 170)
                        : kind == 3 ? bgr(30, 150, 140)
                                    : bgr(228, 228, 222));
      break;
    case 5:   // orange cereal-like box
    case 6:   // brown cardboard box
    default:  // yellow sponge-like box
      o.kind = Object::Kind::kBox;
      o.style = kind == 5 ? 2 : 0;
      o.w = kind == 5 ? rng.uniform(0.11, 0.13) : rng.uniform(0.08, 0.14);
      o.d = kind == 5 ? 0.05 : rng.uniform(0.06, 0.09);
      o.h = kind == 5 ? rng.uniform(0.12, 0.15) : kind == 6 ? rng.uniform(0.05, 0.08) : 0.035;
      o.colour = jitter(kind == 5   ? bgr(225, 120, 30)
                        : kind == 6 ? bgr(160, 120, 80)
                                    : bgr(230, 200, 50));
      o.accent = bgr(240, 225, 200);
      break;
  }
  return o;
}

struct Scene {
  Camera cam;
  std::vector<Object> objects;  // objects[0] is the target
};

bool inside(const Camera& cam, const Object& o, cv::Size size, double margin) {
  for (const V3& p : o.hull_points()) {
    const cv::Point2d q = cam.project(p);
    if (q.x < margin || q.y < margin || q.x > size.width - margin || q.y > size.height - margin) {
      return false;
    }
  }
  return true;
}

// `size` is the rendering size (the output size times kSuper).
Scene random_scene(Rng& rng, bool typical, cv::Size size) {
  // Every draw is its own statement: argument evaluation order differs between compilers.
  const double cam_height = typical ? rng.uniform(0.54, 0.56) : rng.uniform(0.45, 0.65);
  const double cam_pitch = typical ? rng.uniform(37, 39) : rng.uniform(32, 46);
  const double cam_yaw = typical ? 0.0 : rng.uniform(-10, 10);
  const double cam_x = typical ? 0.0 : rng.uniform(-0.08, 0.08);
  const Camera cam(size, cam_height, cam_pitch, cam_yaw, cam_x);
  Object target;
  target.target = true;
  target.kind = Object::Kind::kBox;
  target.style = 1;
  const int green_r = rng.integer(30, 50), green_g = rng.integer(125, 150);
  const int green_b = rng.integer(55, 75);
  target.colour = bgr(green_r, green_g, green_b);
  const int label_r = rng.integer(190, 215), label_g = rng.integer(225, 240);
  const int label_b = rng.integer(180, 200);
  target.accent = bgr(label_r, label_g, label_b);
  do {
    const double s = typical ? rng.uniform(0.95, 1.05) : rng.uniform(0.8, 1.25);
    target.w = 0.15 * s;
    target.d = 0.075 * s;
    target.h = 0.068 * s;
    target.yaw = typical ? rng.uniform(0.35, 1.2) : rng.uniform(0, kPi);
    const double bx = typical ? rng.uniform(-0.08, 0.08) : rng.uniform(-0.25, 0.25);
    const double by = typical ? rng.uniform(0.55, 0.68) : rng.uniform(0.42, 0.95);
    target.base = V3(bx, by, 0);
  } while (!inside(cam, target, size, size.width * 0.02));
  Scene scene{cam, {target}};
  std::vector<int> kinds = {0};
  const int extra = typical ? 4 : rng.integer(3, 6);
  while (static_cast<int>(kinds.size()) <= extra) {
    const int k = rng.integer(1, 7);
    if (std::find(kinds.begin(), kinds.end(), k) == kinds.end()) kinds.push_back(k);
  }
  for (int k : kinds) {
    Object o = distractor(k, rng);
    for (int attempt = 0; attempt < 100; ++attempt) {
      const double bx = rng.uniform(-0.45, 0.45);
      const double by = rng.uniform(0.35, 1.2);
      o.base = V3(bx, by, 0);
      bool clear = true;
      for (const auto& other : scene.objects) {
        const V3 gap = o.base - other.base;
        clear &= std::sqrt(gap.dot(gap)) > o.radius() + other.radius() + 0.02;
      }
      // Keep it in view, at least mostly: a distractor nobody sees teaches nothing.
      if (clear && cam.project(o.base).x > 0 && cam.project(o.base).x < size.width &&
          cam.project(o.base).y < size.height) {
        scene.objects.push_back(o);
        break;
      }
    }
  }
  return scene;
}

struct Rendered {
  cv::Mat image, mask;
};

// Painter's algorithm: far objects first (footprints do not overlap, so centres order them).
void draw_objects(Renderer& r, const Scene& scene) {
  std::vector<std::size_t> order(scene.objects.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return scene.cam.depth(scene.objects[a].base) > scene.cam.depth(scene.objects[b].base);
  });
  for (std::size_t i : order) r.draw(scene.objects[i], static_cast<std::uint8_t>(i + 1));
}

// The fraction of the target's silhouette (convex hull) that no object in front hides.
double target_visibility(const Scene& scene, cv::Size big) {
  Renderer r(big, scene.cam, Lighting{}, 0);
  draw_objects(r, scene);
  std::vector<cv::Point2f> pts;
  for (const V3& p : scene.objects[0].hull_points()) pts.emplace_back(scene.cam.project(p));
  std::vector<cv::Point2f> hull;
  cv::convexHull(pts, hull);
  return cv::countNonZero(r.ids() == 1) / std::max(1.0, cv::contourArea(hull));
}

Rendered render(const Scene& scene, const Lighting& light, cv::Size out_size,
                std::uint64_t room_seed, const V3& wood, const V3& wall, double plank, Rng& rng) {
  const cv::Size big(out_size.width * kSuper, out_size.height * kSuper);
  Renderer r(big, scene.cam, light, room_seed);
  r.background(wood, wall, plank);
  r.shadows(scene.objects);
  draw_objects(r, scene);
  Rendered out;

  const cv::Mat target8 = r.ids() == 1;
  cv::Mat1f coverage;
  target8.convertTo(coverage, CV_32F, 1.0 / 255.0);
  cv::resize(coverage, coverage, out_size, 0, 0, cv::INTER_AREA);  // exact multiples of 1/4
  cv::Mat1b mask(out_size, 0);
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      const float c = coverage(y, x);
      mask(y, x) = c >= 1.0f ? 255 : c > 0.0f ? 128 : 0;
    }
  }
  // A full pixel that touches background directly is on the border too: the band is 1 px wide.
  cv::Mat1b band = mask.clone();
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (mask(y, x) != 255) continue;
      static constexpr std::array<std::array<int, 2>, 4> kNeighbours = {
          {{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};
      for (const auto& [dx, dy] : kNeighbours) {
        const int nx = x + dx, ny = y + dy;
        if (nx >= 0 && ny >= 0 && nx < mask.cols && ny < mask.rows && mask(ny, nx) == 0) {
          band(y, x) = 128;
        }
      }
    }
  }
  out.mask = band;

  // Camera and lighting effects at the output resolution.
  cv::Mat3f small;
  cv::resize(r.colour(), small, out_size, 0, 0, cv::INTER_AREA);
  const double ga = light.gradient_angle * kPi / 180;
  const double half_diag = 0.5 * std::hypot(out_size.width, out_size.height);
  const double vx = (0.5 + light.vignette_centre.x) * out_size.width;
  const double vy = (0.5 + light.vignette_centre.y) * out_size.height;
  cv::Mat3b image(out_size);
  for (int y = 0; y < out_size.height; ++y) {
    for (int x = 0; x < out_size.width; ++x) {
      const double px = x + 0.5 - out_size.width / 2.0, py = y + 0.5 - out_size.height / 2.0;
      const double ramp = 1 + light.gradient * (px * std::cos(ga) + py * std::sin(ga)) / half_diag;
      const double rr = std::hypot(x + 0.5 - vx, y + 0.5 - vy) / half_diag;
      const double gain = light.brightness * ramp * std::max(0.0, 1 - light.vignette * rr * rr);
      const double luma_noise = 0.5 * rng.normal();
      cv::Vec3b& o = image(y, x);
      for (int c = 0; c < 3; ++c) {
        const double v = 255.0 * small(y, x)[c] * gain * light.cast[c];
        const double sigma = light.noise * (0.6 + 0.4 * std::sqrt(std::max(0.0, v) / 255.0));
        o[c] = cv::saturate_cast<unsigned char>(v + sigma * (rng.normal() + luma_noise));
      }
    }
  }
  out.image = image;
  return out;
}

std::string numbered(int i) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%03d.png", i);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Renders the demo data set (a green tea box on a table) with exact masks"};
  app.set_version_flag("--version", std::string(cgpip::kVersion));
  std::string out_dir;
  std::uint64_t seed = 1;
  int count = 8, width = 320, height = 240;
  app.add_option("--out", out_dir, "Output folder (images/, masks/, manifest.json)")->required();
  app.add_option("--seed", seed, "Random seed; the same seed gives the same bytes")
      ->capture_default_str();
  app.add_option("--count", count, "Number of images; 000 and 001 train, the rest test")
      ->check(CLI::Range(2, 1000))
      ->capture_default_str();
  app.add_option("--width", width, "Image width")
      ->check(CLI::Range(64, 4096))
      ->capture_default_str();
  app.add_option("--height", height, "Image height")
      ->check(CLI::Range(48, 4096))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "icv-make-demo: " << e.what() << " (see --help)\n";
    return 2;
  }

  try {
    const fs::path dir(out_dir);
    std::error_code ec;
    fs::create_directories(dir / "images", ec);
    fs::create_directories(dir / "masks", ec);
    if (!fs::is_directory(dir / "images") || !fs::is_directory(dir / "masks")) {
      throw cgpip::InputError("'" + dir.string() + "': cannot create the output folders");
    }
    const cv::Size size(width, height);
    // One room for the whole set (table, wall); per image its own stream, so image i does not
    // depend on --count.
    Rng room(mix64(seed));
    const std::uint64_t room_seed = room.bits();
    const std::array<V3, 3> woods = {bgr(196, 150, 102), bgr(150, 100, 62), bgr(205, 170, 125)};
    const std::array<V3, 3> walls = {bgr(222, 218, 205), bgr(196, 205, 214), bgr(214, 200, 186)};
    const V3 wood = woods[static_cast<std::size_t>(room.integer(0, 2))];
    const V3 wall = walls[static_cast<std::size_t>(room.integer(0, 2))];
    const double plank = room.uniform(0.1, 0.17);

    nlohmann::json manifest = {{"format", "cgpip-dataset"},
                               {"version", 1},
                               {"name", "demo-teabox"},
                               {"train", nlohmann::json::array()},
                               {"test", nlohmann::json::array()}};
    for (int i = 0; i < count; ++i) {
      Rng rng(mix64(seed ^ mix64(static_cast<std::uint64_t>(i) + 1)));
      const bool train = i < 2;
      const Lighting light = i == 0   ? daylight_lighting()
                             : i == 1 ? office_lighting()
                                      : test_lighting(i - 2, rng);
      Scene scene = random_scene(rng, train, size * kSuper);
      for (int attempt = 0; attempt < 50 && target_visibility(scene, size * kSuper) < 0.8;
           ++attempt) {
        scene = random_scene(rng, train, size * kSuper);  // re-pose: the box was hidden
      }
      const Rendered r = render(scene, light, size, room_seed, wood, wall, plank, rng);
      const std::string name = numbered(i);
      cgpip::write_image_atomically(dir / "images" / name, r.image);
      cgpip::write_image_atomically(dir / "masks" / name, r.mask);
      manifest[train ? "train" : "test"].push_back(
          {{"image", "images/" + name}, {"mask", "masks/" + name}});
      std::cout << name << "  " << (train ? "train" : "test ") << "  " << light.name << "\n";
    }
    cgpip::write_file_atomically(dir / "manifest.json", manifest.dump(2) + "\n");
    std::cout << "wrote " << count << " images to " << (dir / "manifest.json").string() << "\n";
  } catch (const cgpip::InputError& e) {
    std::cerr << "icv-make-demo: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
